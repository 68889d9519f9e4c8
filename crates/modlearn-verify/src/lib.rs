//! Exact analysis of deterministic controllers (SPEC v2 section 12).
//!
//! On flat ground without obstacles the world is translation invariant, so a
//! deterministic controller's robot is a finite-state system: its shape
//! (cells shifted so the smallest `x` is 0), which modules have acted in the
//! current turn, and, where it matters, which module stands where. [`verify`]
//! explores every state reachable from the start, running the simulator
//! ([`modlearn_sim::World`]) once for every (shape, cell, table) it meets, so
//! the analysis has exactly the simulator's semantics, and reports:
//!
//! - the exact expected reward `E[R]` for `T` turns: random order by forward
//!   propagation of the distribution over turn-boundary states, each turn's
//!   transition computed from the distribution over (shape, acted set);
//!   fixed and per-episode order by following every start permutation;
//! - the recurrent classes and their speeds (stationary distribution at turn
//!   boundaries), and whether one of speed 0 (a **stall**) is reachable, with
//!   the probability of being in one after `T` turns;
//! - the **worst-case speed**: the minimum mean cycle, per turn, of the graph
//!   of every turn order an adversary could choose;
//! - a [`Witness`]: a schedule into a stall (or around the worst-case cycle)
//!   as a SPEC section-11 trace written by the simulator.
//!
//! ```
//! use modlearn_sim::{default_shape, ModuleOrder, Pos, WorldConfig};
//! use modlearn_verify::{Deterministic, Options, Problem, verify};
//!
//! // Every module moves east when it can: a 2×1 robot cannot move at all.
//! let mut rules = modlearn_sim::RuleTable::new(modlearn_sim::ObservationMode::Binary);
//! for o in 0..256 {
//!     rules.set(modlearn_sim::Observation(o), modlearn_sim::Action::E);
//! }
//! let controller = Deterministic::shared(rules);
//! let start = default_shape(2, Pos::new(0, 0));
//! let config = WorldConfig { turns: 10, ..WorldConfig::default() };
//! let problem = Problem { config, obstacles: &[], start: &start, controller: &controller };
//! let analysis = verify(&problem, &Options::default(), &mut |_| {})?;
//! assert_eq!(analysis.expected_reward, 0.0);
//! assert!(analysis.stall);
//! assert_eq!(analysis.worst_case.unwrap().speed, 0.0);
//! # Ok::<(), modlearn_verify::VerifyError>(())
//! ```
//!
//! This crate knows nothing of files or the command line.
#![warn(missing_docs)]
// Loops over state indices read best as index loops over parallel arrays.
#![allow(clippy::needless_range_loop)]

mod chain;
mod classes;
mod controller;
mod error;
mod graph;
mod ordered;
mod physics;
mod witness;

pub use chain::Progress;
pub use controller::{Deterministic, greedy_table};
pub use error::VerifyError;
pub use physics::MAX_MODULES;
pub use witness::{Witness, WitnessKind, record};

use chain::TurnGraph;
use modlearn_sim::{ModuleId, ModuleOrder, Pos, World, WorldConfig};
use ordered::OrderedGraph;
use physics::{Physics, ShapeId};

/// A speed below this (in columns per turn) counts as zero: the stationary
/// distribution of a random-order class is computed in floating point.
pub const ZERO_SPEED: f64 = 1e-9;

/// What to analyse.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// The world's settings (motion, observation, ground, order, `T`).
    pub config: WorldConfig,
    /// Obstacle cells: the analysis refuses any.
    pub obstacles: &'a [Pos],
    /// The start shape's cells (module ids are assigned to them at random, SPEC section 2).
    pub start: &'a [Pos],
    /// The controller.
    pub controller: &'a Deterministic,
}

/// Limits and choices of an analysis.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Stop with [`VerifyError::TooManyStates`] beyond this many turn-boundary states.
    pub max_states: usize,
    /// Compute the worst-case speed (needs the adversary's graph, which for
    /// per-module tables holds which module is where).
    pub worst_case: bool,
    /// Find a witness schedule and record its trace.
    pub witness: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options { max_states: 2_000_000, worst_case: true, witness: true }
    }
}

/// Recurrent classes of one speed.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedGroup {
    /// The speed: the long-run change of `X` per turn.
    pub speed: f64,
    /// How many recurrent classes have it.
    pub classes: usize,
    /// How many turn-boundary states they hold.
    pub states: usize,
    /// The probability of being in one of them after `T` turns.
    pub probability_at_t: f64,
    /// The probability of ending in one of them (long run).
    pub probability: f64,
    /// Whether the speed is zero (a stall).
    pub stall: bool,
}

/// The adversary's slowest cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorstCase {
    /// Its speed: the change of `X` per turn around it.
    pub speed: f64,
    /// Its length in turns.
    pub cycle_turns: usize,
    /// The turn-boundary states of the adversary's graph.
    pub states: usize,
}

/// The result of [`verify`].
#[derive(Clone, Debug)]
pub struct Analysis {
    /// `N`.
    pub modules: usize,
    /// `T`.
    pub turns: u32,
    /// The module order analysed.
    pub order: ModuleOrder,
    /// Whether the controller has one table per module (then states hold which module is where).
    pub per_module: bool,
    /// Reachable turn-boundary states of the analysed chain: (shape[, who is
    /// where]) under random order, (shape, turn order on the cells[, tables])
    /// under fixed and per-episode order.
    pub states: usize,
    /// (shape, acted set[, who is where]) states visited while computing the
    /// random-order or adversary turns, counted once per turn they were met
    /// in (a measure of the work).
    pub intra_states: u64,
    /// Distinct shapes met.
    pub shapes: usize,
    /// Equally likely start states.
    pub starts: usize,
    /// The exact expected reward `E[R]` over `T` turns.
    pub expected_reward: f64,
    /// `E[R]` as a percentage of `T`.
    pub percent_of_t: f64,
    /// The recurrent classes, grouped by speed (fastest first).
    pub speeds: Vec<SpeedGroup>,
    /// The expected long-run speed from the start: Σ probability × speed.
    pub asymptotic_speed: f64,
    /// Whether a stall (a recurrent class of speed 0) is reachable.
    pub stall: bool,
    /// The probability of being in a stall after `T` turns.
    pub stall_probability: f64,
    /// The probability mass not yet in a recurrent class when the long-run
    /// probabilities were taken (0 for fixed and per-episode order).
    pub unsettled: f64,
    /// The worst case under an adversarial turn order, if asked for.
    pub worst_case: Option<WorstCase>,
    /// A witness (of a stall if there is one, else of the worst case), if asked for.
    pub witness: Option<Witness>,
    /// Why there is no witness, where one was asked for and none is given.
    pub witness_note: Option<String>,
}

/// Analyses `problem` (see the crate docs). `progress` is called now and then
/// while states are explored.
pub fn verify(
    problem: &Problem<'_>,
    options: &Options,
    progress: &mut dyn FnMut(Progress),
) -> Result<Analysis, VerifyError> {
    let Problem { config, obstacles, start, controller } = *problem;
    if !obstacles.is_empty() {
        return Err(VerifyError::Obstacles(obstacles.len()));
    }
    let n = start.len();
    if n == 0 || n > MAX_MODULES {
        return Err(VerifyError::Modules(n));
    }
    if controller.observation() != config.observation {
        return Err(VerifyError::Controller(format!(
            "the controller reads {} observations but the world gives {}",
            controller.observation(),
            config.observation
        )));
    }
    let per_module = controller.is_per_module();
    if per_module && controller.table_count() != n {
        return Err(VerifyError::Controller(format!(
            "the controller has one table for each of {} modules but the robot has {n}",
            controller.table_count()
        )));
    }
    // The start as the simulator settles it.
    let world = World::new(config, &[], start).map_err(|e| VerifyError::Simulator(e.to_string()))?;
    let start_cells = world.start_cells().to_vec();
    let mut physics = Physics::new(config, n, controller);
    let (s0, x_offset) = physics.intern_cells(&start_cells)?;
    let ctx = Context { config, n, per_module, controller, s0, x_offset };

    let need_random = config.order == ModuleOrder::Random || options.worst_case;
    let random = if need_random {
        let starts: Vec<(ShapeId, u64)> = if per_module {
            ordered::permutations(n).into_iter().map(|labels| (s0, labels)).collect()
        } else {
            vec![(s0, 0)]
        };
        Some(chain::explore(&mut physics, n, &starts, per_module, options.max_states, progress)?)
    } else {
        None
    };
    let mut analysis = match config.order {
        ModuleOrder::Random => {
            let g = random.as_ref().expect("explored above");
            random_order(&ctx, &mut physics, g, options, progress)?
        }
        ModuleOrder::Fixed | ModuleOrder::PerEpisode => {
            let g = explore_ordered(&ctx, &mut physics, options, progress)?;
            fixed_order(&ctx, &mut physics, &g, options)?
        }
    };
    if let Some(g) = &random {
        analysis.intra_states = g.intra_states as u64;
        if options.worst_case {
            progress(Progress { stage: "worst case", done: 0, known: 1, states: g.len() as u64 });
            let csr = graph::Csr { start: &g.start, target: &g.target };
            let cycle = graph::min_mean_cycle(&csr, &g.min_dsum)
                .expect("a finite graph where every state has a successor has a cycle");
            analysis.worst_case =
                Some(WorstCase { speed: cycle.mean() / n as f64, cycle_turns: cycle.nodes.len(), states: g.len() });
            if options.witness && analysis.witness.is_none() && analysis.witness_note.is_none() {
                analysis.witness = Some(worst_witness(&ctx, &mut physics, g, &cycle)?);
            }
        }
    }
    analysis.shapes = physics.len();
    Ok(analysis)
}

/// What every part of an analysis needs to know.
struct Context<'a> {
    config: WorldConfig,
    n: usize,
    per_module: bool,
    controller: &'a Deterministic,
    s0: ShapeId,
    x_offset: i32,
}

impl Context<'_> {
    /// The start cells, in world coordinates, with module `ids[j]` on the start shape's cell `j`.
    fn start_by_id(&self, physics: &Physics<'_>, ids: &[u32]) -> Vec<Pos> {
        let cells = physics.cells(self.s0);
        let mut start = vec![Pos::default(); self.n];
        for (j, &id) in ids.iter().enumerate() {
            start[id as usize] = Pos::new(cells[j].x + self.x_offset, cells[j].y);
        }
        start
    }

    fn finish(&self, expected_sum: f64) -> (f64, f64) {
        let r = expected_sum / self.n as f64;
        (r, modlearn_sim::percent_of_t(r, self.config.turns))
    }
}

fn random_order(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    g: &TurnGraph,
    options: &Options,
    progress: &mut dyn FnMut(Progress),
) -> Result<Analysis, VerifyError> {
    let n = ctx.n;
    progress(Progress { stage: "expected reward", done: 0, known: 1, states: g.len() as u64 });
    let (total, at_t) = chain::propagate(g, ctx.config.turns);
    let (expected_reward, percent_of_t) = ctx.finish(total);
    progress(Progress { stage: "recurrent classes", done: 0, known: 1, states: g.len() as u64 });
    let (classes, class_of) = classes::recurrent_classes(g);
    // Long-run probabilities: a finite chain ends in some recurrent class
    // with probability 1, so with classes of one speed only there is nothing
    // to split; else keep propagating (within a work budget) until (almost)
    // all mass is in classes.
    let speeds: Vec<f64> = classes.iter().map(|c| c.speed_sum / n as f64).collect();
    let one_speed = speeds.iter().all(|&v| (v - speeds[0]).abs() < 1e-12);
    let mut p = at_t.clone();
    let mut unsettled = transient_mass(&p, &class_of);
    let budget = (400_000_000 / (g.target.len() + g.len()).max(1)).min(100_000);
    let mut rounds = 0;
    while !one_speed && unsettled > 1e-12 && rounds < budget {
        p = step(g, &p);
        unsettled = transient_mass(&p, &class_of);
        rounds += 1;
    }
    let mut mass_t = vec![0.0; classes.len()];
    let mut mass = vec![0.0; classes.len()];
    for b in 0..g.len() {
        if class_of[b] != u32::MAX {
            mass_t[class_of[b] as usize] += at_t[b];
            mass[class_of[b] as usize] += p[b];
        }
    }
    let mut groups: Vec<SpeedGroup> = Vec::new();
    for (i, c) in classes.iter().enumerate() {
        let speed = speeds[i];
        let stall = speed.abs() < ZERO_SPEED;
        match groups.iter_mut().find(|gr| (gr.speed - speed).abs() < 1e-12) {
            Some(gr) => {
                gr.classes += 1;
                gr.states += c.states.len();
                gr.probability_at_t += mass_t[i];
                gr.probability += mass[i];
            }
            None => groups.push(SpeedGroup {
                speed,
                classes: 1,
                states: c.states.len(),
                probability_at_t: mass_t[i],
                probability: mass[i],
                stall,
            }),
        }
    }
    if one_speed {
        // All the mass ends in the one group.
        for gr in &mut groups {
            gr.probability = 1.0;
        }
        unsettled = 0.0;
    }
    groups.sort_by(|a, b| b.speed.total_cmp(&a.speed));
    let stall_classes: Vec<usize> = (0..classes.len()).filter(|&i| speeds[i].abs() < ZERO_SPEED).collect();
    let stall = !stall_classes.is_empty();
    let stall_probability = 0.0 + stall_classes.iter().map(|&i| mass_t[i]).sum::<f64>();
    let asymptotic_speed = if one_speed { speeds[0] } else { (0..classes.len()).map(|i| mass[i] * speeds[i]).sum() };
    let mut analysis = Analysis {
        modules: n,
        turns: ctx.config.turns,
        order: ModuleOrder::Random,
        per_module: ctx.per_module,
        states: g.len(),
        intra_states: g.intra_states as u64,
        shapes: 0,
        starts: g.starts.len(),
        expected_reward,
        percent_of_t,
        speeds: groups,
        asymptotic_speed,
        stall,
        stall_probability,
        unsettled,
        worst_case: None,
        witness: None,
        witness_note: None,
    };
    if stall && options.witness {
        match stall_witness(ctx, physics, g, &class_of, &stall_classes, options)? {
            Some(w) => analysis.witness = Some(w),
            None => {
                analysis.witness_note =
                    Some("no stall cycle with zero net displacement found within the search budget".into())
            }
        }
    }
    Ok(analysis)
}

fn transient_mass(p: &[f64], class_of: &[u32]) -> f64 {
    p.iter().zip(class_of).filter(|&(_, &c)| c == u32::MAX).map(|(&x, _)| x).sum()
}

fn step(g: &TurnGraph, p: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; p.len()];
    for (b, &pb) in p.iter().enumerate() {
        if pb != 0.0 {
            for e in g.edges(b) {
                q[g.target[e] as usize] += pb * g.prob[e];
            }
        }
    }
    q
}

/// The random-order start's module ids: module `labels[j]` (or `j`, for a
/// shared table) on the start shape's cell `j`.
fn ids_of(ctx: &Context<'_>, labels: u64) -> Vec<u32> {
    (0..ctx.n).map(|j| if ctx.per_module { physics::nibble(labels, j) as u32 } else { j as u32 }).collect()
}

fn boundary(g: &TurnGraph, b: u32) -> (ShapeId, u64) {
    let (shape, _, labels) = chain::unpack(g.keys[b as usize]);
    (shape, labels)
}

fn stall_witness(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    g: &TurnGraph,
    class_of: &[u32],
    stall_classes: &[usize],
    options: &Options,
) -> Result<Option<Witness>, VerifyError> {
    let csr = graph::Csr { start: &g.start, target: &g.target };
    let is_stall = |b: usize| class_of[b] != u32::MAX && stall_classes.contains(&(class_of[b] as usize));
    let Some((origin, path)) = graph::shortest_path(&csr, &g.starts, is_stall, |_| true) else {
        return Ok(None);
    };
    let entry = path.last().map_or(origin, |&e| g.target[e as usize]);
    let class = class_of[entry as usize];
    let in_class = |b: u32| class_of[b as usize] == class;
    let Some(cycle) = witness::zero_cycle(physics, g, ctx.n, ctx.per_module, &in_class, entry, options.max_states)?
    else {
        return Ok(None);
    };
    let mut turns = Vec::new();
    let mut at = origin;
    for &e in &path {
        let to = g.target[e as usize];
        turns.push((boundary(g, at), boundary(g, to), None));
        at = to;
    }
    for &(to, d) in &cycle {
        turns.push((boundary(g, at), boundary(g, to), Some(d)));
        at = to;
    }
    let labels = boundary(g, origin).1;
    let w = make_witness(ctx, physics, WitnessKind::Stall, labels, &turns, path.len(), ctx.config.order)?;
    Ok(Some(w))
}

fn worst_witness(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    g: &TurnGraph,
    cycle: &graph::MeanCycle,
) -> Result<Witness, VerifyError> {
    let csr = graph::Csr { start: &g.start, target: &g.target };
    let on_cycle = |b: usize| cycle.nodes.contains(&(b as u32));
    let (origin, path) = graph::shortest_path(&csr, &g.starts, on_cycle, |_| true)
        .ok_or_else(|| VerifyError::Internal("the worst-case cycle is not reachable from the start".into()))?;
    let entry = path.last().map_or(origin, |&e| g.target[e as usize]);
    let k = cycle.nodes.iter().position(|&b| b == entry).expect("the path ends on the cycle");
    let mut turns = Vec::new();
    let mut at = origin;
    for &e in &path {
        let to = g.target[e as usize];
        turns.push((boundary(g, at), boundary(g, to), Some(g.min_dsum[e as usize])));
        at = to;
    }
    let len = cycle.nodes.len();
    for i in 0..len {
        let e = cycle.edges[(k + i) % len] as usize;
        let to = g.target[e];
        turns.push((boundary(g, at), boundary(g, to), Some(g.min_dsum[e])));
        at = to;
    }
    let labels = boundary(g, origin).1;
    make_witness(ctx, physics, WitnessKind::WorstCase, labels, &turns, path.len(), ModuleOrder::Random)
}

fn make_witness(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    kind: WitnessKind,
    start_labels: u64,
    turns: &[witness::WitnessTurn],
    prefix_turns: usize,
    order: ModuleOrder,
) -> Result<Witness, VerifyError> {
    let ids = ids_of(ctx, start_labels);
    let start = ctx.start_by_id(physics, &ids);
    let schedule = witness::schedules(physics, ctx.n, ctx.per_module, turns, ids)?;
    finish_witness(ctx, kind, start, schedule, prefix_turns, order)
}

/// Records a witness schedule in the simulator and checks that the
/// simulator's episode is the one the analysis predicted: for a stall, the
/// robot ends on the cells it had when the cycle began.
fn finish_witness(
    ctx: &Context<'_>,
    kind: WitnessKind,
    start: Vec<Pos>,
    schedule: Vec<Vec<ModuleId>>,
    prefix_turns: usize,
    order: ModuleOrder,
) -> Result<Witness, VerifyError> {
    let (trace, snapshots) = record(ctx.config, ctx.controller, &start, &schedule, order)?;
    let cycle_turns = schedule.len() - prefix_turns;
    let sum = |cells: &[Pos]| cells.iter().map(|p| p.x as i64).sum::<i64>();
    let begin = &snapshots[prefix_turns];
    let end = &snapshots[schedule.len()];
    let cycle_displacement = (sum(end) - sum(begin)) as f64 / ctx.n as f64;
    if kind == WitnessKind::Stall {
        let (mut a, mut b) = (begin.clone(), end.clone());
        a.sort();
        b.sort();
        if a != b {
            return Err(VerifyError::Internal(
                "the simulator's run of a stall witness does not close its cycle".into(),
            ));
        }
    }
    Ok(Witness { kind, start, schedule, prefix_turns, cycle_turns, cycle_displacement, order, trace, snapshots })
}

fn explore_ordered(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    options: &Options,
    progress: &mut dyn FnMut(Progress),
) -> Result<OrderedGraph, VerifyError> {
    let n = ctx.n;
    let ranks = ordered::permutations(n);
    let identity = if n >= 16 { physics::IDENTITY } else { physics::IDENTITY & ((1u64 << (4 * n)) - 1) };
    let tables: Vec<u64> = match (ctx.per_module, ctx.config.order) {
        (false, _) => vec![0],
        (true, ModuleOrder::Fixed) => vec![identity],
        (true, _) => ordered::permutations(n),
    };
    let count = ranks.len().saturating_mul(tables.len());
    if count > options.max_states {
        return Err(VerifyError::TooManyStates { limit: options.max_states, reached: count });
    }
    let mut starts = Vec::with_capacity(count);
    for &t in &tables {
        for &r in &ranks {
            starts.push(ordered::key(ctx.s0, r, t));
        }
    }
    ordered::explore(physics, n, &starts, ctx.per_module, options.max_states, progress)
}

fn fixed_order(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    g: &OrderedGraph,
    options: &Options,
) -> Result<Analysis, VerifyError> {
    let n = ctx.n;
    let turns = ctx.config.turns;
    let cyc = ordered::cycles(g);
    let stall_cycle = |c: u32| cyc.cycles[c as usize].2 == 0;
    let mut total: i128 = 0;
    let mut stalled = 0usize;
    let mut ends = vec![0usize; cyc.cycles.len()];
    for &s in &g.starts {
        let mut u = s as usize;
        for _ in 0..turns {
            total += g.dsum[u] as i128;
            u = g.next[u] as usize;
        }
        if cyc.distance[u] == 0 && stall_cycle(cyc.cycle_of[u]) {
            stalled += 1;
        }
        ends[cyc.cycle_of[s as usize] as usize] += 1;
    }
    let starts = g.starts.len();
    let (expected_reward, percent_of_t) = ctx.finish(total as f64 / starts as f64);
    // Group the cycles by exact speed (total / length).
    let mut groups: Vec<((i64, u64), SpeedGroup)> = Vec::new();
    for (c, &(_, len, sum)) in cyc.cycles.iter().enumerate() {
        let d = gcd(sum.unsigned_abs(), len as u64).max(1);
        let key = (sum / d as i64, len as u64 / d);
        let reached = ends[c] as f64 / starts as f64;
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, gr)) => {
                gr.classes += 1;
                gr.states += len as usize;
                gr.probability += reached;
            }
            None => groups.push((
                key,
                SpeedGroup {
                    speed: sum as f64 / (len as f64 * n as f64),
                    classes: 1,
                    states: len as usize,
                    probability_at_t: 0.0,
                    probability: reached,
                    stall: sum == 0,
                },
            )),
        }
    }
    // Probability of being on a cycle of each speed after T turns.
    for &s in &g.starts {
        let mut u = s as usize;
        for _ in 0..turns {
            u = g.next[u] as usize;
        }
        if cyc.distance[u] == 0 {
            let (_, len, sum) = cyc.cycles[cyc.cycle_of[u] as usize];
            let d = gcd(sum.unsigned_abs(), len as u64).max(1);
            let key = (sum / d as i64, len as u64 / d);
            if let Some((_, gr)) = groups.iter_mut().find(|(k, _)| *k == key) {
                gr.probability_at_t += 1.0 / starts as f64;
            }
        }
    }
    let mut speeds: Vec<SpeedGroup> = groups.into_iter().map(|(_, g)| g).collect();
    speeds.sort_by(|a, b| b.speed.total_cmp(&a.speed));
    let asymptotic_speed = speeds.iter().map(|s| s.probability * s.speed).sum();
    let stall = speeds.iter().any(|s| s.stall);
    let mut analysis = Analysis {
        modules: n,
        turns,
        order: ctx.config.order,
        per_module: ctx.per_module,
        states: g.keys.len(),
        intra_states: 0,
        shapes: 0,
        starts,
        expected_reward,
        percent_of_t,
        speeds,
        asymptotic_speed,
        stall,
        stall_probability: stalled as f64 / starts as f64,
        unsettled: 0.0,
        worst_case: None,
        witness: None,
        witness_note: None,
    };
    if stall && options.witness {
        // The start that enters a stall cycle soonest.
        let best = g
            .starts
            .iter()
            .copied()
            .filter(|&s| stall_cycle(cyc.cycle_of[s as usize]))
            .min_by_key(|&s| cyc.distance[s as usize])
            .expect("a stall cycle is reached from some start");
        let prefix = cyc.distance[best as usize] as usize;
        let cycle_len = cyc.cycles[cyc.cycle_of[best as usize] as usize].1 as usize;
        let (_, labels, tables) = ordered::parts(g.keys[best as usize]);
        let id_of_rank = |r: usize| if ctx.per_module { physics::nibble(tables, r) as u32 } else { r as u32 };
        let ids: Vec<u32> = (0..n).map(|j| id_of_rank(physics::nibble(labels, j))).collect();
        let start = ctx.start_by_id(physics, &ids);
        let order: Vec<ModuleId> = (0..n).map(|r| ModuleId(id_of_rank(r))).collect();
        let schedule = vec![order; prefix + cycle_len];
        analysis.witness = Some(finish_witness(ctx, WitnessKind::Stall, start, schedule, prefix, ctx.config.order)?);
    }
    Ok(analysis)
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}
