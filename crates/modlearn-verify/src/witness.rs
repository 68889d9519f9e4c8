//! Witnesses: a schedule of turns (which module acts when) from the start
//! into a stall or around the worst-case cycle, found on the analysis's
//! graph and then run by the simulator, which writes it as a SPEC section-11
//! trace.

use crate::chain::{self, TurnGraph};
use crate::controller::Deterministic;
use crate::physics::{Physics, ShapeId, nibble};
use crate::{Context, VerifyError, graph};
use modlearn_sim::{
    ActionEvent, EpisodeOutcome, ModuleId, ModuleOrder, Observer, Pos, TraceWriter, World, WorldConfig,
};
use rustc_hash::{FxHashMap, FxHashSet};

/// What a witness shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WitnessKind {
    /// A stall: the schedule enters a recurrent class of speed 0 and goes once
    /// around a cycle of it with no net displacement.
    Stall,
    /// The worst case: the schedule reaches the adversary's slowest cycle and goes once around it.
    WorstCase,
}

impl WitnessKind {
    /// `stall` or `worst-case`.
    pub fn name(self) -> &'static str {
        match self {
            WitnessKind::Stall => "stall",
            WitnessKind::WorstCase => "worst-case",
        }
    }
}

/// A witness schedule and its trace.
#[derive(Clone, Debug)]
pub struct Witness {
    /// What it shows.
    pub kind: WitnessKind,
    /// Module `i`'s start cell.
    pub start: Vec<Pos>,
    /// Per turn, the modules in the order they act.
    pub schedule: Vec<Vec<ModuleId>>,
    /// Turns from the start into the cycle.
    pub prefix_turns: usize,
    /// Turns once around the cycle (the last `cycle_turns` of the schedule).
    pub cycle_turns: usize,
    /// The change of the centre of mass `X` over the cycle.
    pub cycle_displacement: f64,
    /// The module order the trace's header names (`random` for a worst-case
    /// schedule, which an adversary picks turn by turn).
    pub order: ModuleOrder,
    /// The trace (SPEC section 11, JSON Lines) the simulator wrote running it.
    pub trace: String,
    /// The robot's cells, by module id, after each turn (the first entry is the start).
    pub snapshots: Vec<Vec<Pos>>,
}

/// Runs `schedule` in the simulator with `controller` from `start` (module
/// `i` on `start[i]`) and writes the trace; `order` goes in its header.
pub fn record(
    config: WorldConfig,
    controller: &Deterministic,
    start: &[Pos],
    schedule: &[Vec<ModuleId>],
    order: ModuleOrder,
) -> Result<(String, Vec<Vec<Pos>>), VerifyError> {
    let config = WorldConfig { turns: schedule.len().max(1) as u32, order, ..config };
    let mut world = World::new(config, &[], start).map_err(|e| VerifyError::Simulator(e.to_string()))?;
    world.reset_to(start).map_err(|e| VerifyError::Simulator(e.to_string()))?;
    let mut writer = TraceWriter::new(Vec::new());
    writer.episode_start(&world);
    let x0: Vec<i32> = start.iter().map(|p| p.x).collect();
    let sum0: i64 = x0.iter().map(|&x| x as i64).sum();
    let mut snapshots = vec![world.positions().to_vec()];
    for (turn, order) in schedule.iter().enumerate() {
        for &module in order {
            let observation = world.observe(module);
            let action = controller.decide(&mut world, module, controller.table_of(module));
            let outcome = world.try_move(module, action);
            writer.action(&world, &ActionEvent { turn: turn as u32, module, observation, action, outcome });
        }
        snapshots.push(world.positions().to_vec());
    }
    let local: Vec<i32> = world.positions().iter().zip(&x0).map(|(p, &x)| p.x - x).collect();
    let reward = (world.sum_x() - sum0) as f64 / world.len() as f64;
    writer.episode_end(
        &world,
        &EpisodeOutcome { reward, local_rewards: &local, turns: config.turns, success: None, success_turn: None },
    );
    let bytes = writer.finish().map_err(|e| VerifyError::Simulator(e.to_string()))?;
    Ok((String::from_utf8(bytes).expect("the simulator writes UTF-8"), snapshots))
}

/// The cells a turn's actors stood on, in the order they act (cell indices
/// of the shape at the time each acts), for a turn from boundary state
/// `from` to `to` whose change of `Σ x` is `want` (any, if `None`).
pub(crate) fn turn_cells(
    physics: &mut Physics<'_>,
    n: usize,
    labeled: bool,
    from: (ShapeId, u64),
    to: (ShapeId, u64),
    want: Option<i32>,
) -> Result<Option<Vec<usize>>, VerifyError> {
    struct Search<'a, 'b> {
        physics: &'a mut Physics<'b>,
        n: usize,
        labeled: bool,
        to: (ShapeId, u64),
        want: Option<i32>,
        failed: FxHashSet<(u128, i32)>,
        path: Vec<usize>,
    }
    impl Search<'_, '_> {
        fn go(&mut self, shape: ShapeId, acted: u32, labels: u64, cum: i32) -> Result<bool, VerifyError> {
            let full = (1u32 << self.n) - 1;
            if acted == full {
                return Ok((shape, labels) == self.to && self.want.is_none_or(|w| w == cum));
            }
            let key = chain::pack(shape, acted, labels);
            if self.failed.contains(&(key, cum)) {
                return Ok(false);
            }
            let mut free = full & !acted;
            while free != 0 {
                let j = free.trailing_zeros() as usize;
                free &= free - 1;
                let table = if self.labeled { nibble(labels, j) } else { 0 };
                let o = self.physics.outcome(shape, j, table)?;
                let acted2 = o.move_mask(acted | 1 << j);
                let labels2 = if self.labeled { o.move_labels(labels) } else { 0 };
                self.path.push(j);
                if self.go(o.shape, acted2, labels2, cum + o.dsum)? {
                    return Ok(true);
                }
                self.path.pop();
            }
            self.failed.insert((key, cum));
            Ok(false)
        }
    }
    let mut s = Search { physics, n, labeled, to, want, failed: FxHashSet::default(), path: Vec::new() };
    Ok(if s.go(from.0, 0, from.1, 0)? { Some(s.path) } else { None })
}

/// Every (next boundary state, change of `Σ x`) one turn from `from` can
/// reach under some order.
pub(crate) fn turn_options(
    physics: &mut Physics<'_>,
    n: usize,
    labeled: bool,
    from: (ShapeId, u64),
) -> Result<Vec<(u128, i32)>, VerifyError> {
    let full = (1u32 << n) - 1;
    let mut layer: FxHashMap<u128, Vec<i32>> = FxHashMap::default();
    layer.insert(chain::pack(from.0, 0, from.1), vec![0]);
    let mut order: Vec<u128> = vec![chain::pack(from.0, 0, from.1)];
    for k in 0..n {
        let mut next: FxHashMap<u128, Vec<i32>> = FxHashMap::default();
        let mut next_order = Vec::new();
        for key in &order {
            let (shape, acted, labels) = chain::unpack(*key);
            let cums = layer[key].clone();
            let mut free = full & !acted;
            while free != 0 {
                let j = free.trailing_zeros() as usize;
                free &= free - 1;
                let table = if labeled { nibble(labels, j) } else { 0 };
                let o = physics.outcome(shape, j, table)?;
                let acted2 = if k + 1 == n { 0 } else { o.move_mask(acted | 1 << j) };
                let labels2 = if labeled { o.move_labels(labels) } else { 0 };
                let key2 = chain::pack(o.shape, acted2, labels2);
                let entry = next.entry(key2).or_insert_with(|| {
                    next_order.push(key2);
                    Vec::new()
                });
                for &c in &cums {
                    if !entry.contains(&(c + o.dsum)) {
                        entry.push(c + o.dsum);
                    }
                }
            }
        }
        layer = next;
        order = next_order;
    }
    let mut out = Vec::new();
    for key in order {
        for &c in &layer[&key] {
            out.push((key, c));
        }
    }
    Ok(out)
}

/// A shortest closed walk from `c` back to `c` inside `class` whose change of
/// `Σ x` is 0: the (state, change) of each turn, or `None` within `budget` visits.
pub(crate) fn zero_cycle(
    physics: &mut Physics<'_>,
    g: &TurnGraph,
    n: usize,
    labeled: bool,
    in_class: &dyn Fn(u32) -> bool,
    c: u32,
    budget: usize,
) -> Result<Option<Vec<(u32, i32)>>, VerifyError> {
    let bound = 32 * n as i32;
    let index: FxHashMap<u128, u32> = g.keys.iter().enumerate().map(|(i, &k)| (k, i as u32)).collect();
    let mut parent: FxHashMap<(u32, i32), ((u32, i32), i32)> = FxHashMap::default();
    let mut queue = std::collections::VecDeque::new();
    queue.push_back((c, 0i32));
    let mut options_cache: FxHashMap<u32, Vec<(u32, i32)>> = FxHashMap::default();
    while let Some((b, cum)) = queue.pop_front() {
        if parent.len() > budget {
            return Ok(None);
        }
        if let std::collections::hash_map::Entry::Vacant(slot) = options_cache.entry(b) {
            let (shape, _, labels) = chain::unpack(g.keys[b as usize]);
            let opts = turn_options(physics, n, labeled, (shape, labels))?
                .into_iter()
                .filter_map(|(k, d)| index.get(&k).map(|&t| (t, d)))
                .collect();
            slot.insert(opts);
        }
        for &(t, d) in &options_cache[&b] {
            if !in_class(t) {
                continue;
            }
            let cum2 = cum + d;
            if t == c && cum2 == 0 {
                // Walk the parents back to the start.
                let mut steps = vec![(t, d)];
                let mut at = (b, cum);
                while at != (c, 0) {
                    let (prev, step) = parent[&at];
                    steps.push((at.0, step));
                    at = prev;
                }
                steps.reverse();
                return Ok(Some(steps));
            }
            if cum2.abs() > bound || (t, cum2) == (c, 0) || parent.contains_key(&(t, cum2)) {
                continue;
            }
            parent.insert((t, cum2), ((b, cum), d));
            queue.push_back((t, cum2));
        }
    }
    Ok(None)
}

/// One turn of a witness: from and to (shape, labels) at turn boundaries,
/// and the change of `Σ x` wanted (any, if `None`).
pub(crate) type WitnessTurn = ((ShapeId, u64), (ShapeId, u64), Option<i32>);

/// Turns a walk over turn-boundary states into module schedules: `turns[i]`
/// is (from, to, change of `Σ x` wanted). `ids[j]` is the module on the
/// start shape's cell `j`.
pub(crate) fn schedules(
    physics: &mut Physics<'_>,
    n: usize,
    labeled: bool,
    turns: &[WitnessTurn],
    mut ids: Vec<u32>,
) -> Result<Vec<Vec<ModuleId>>, VerifyError> {
    let mut out = Vec::with_capacity(turns.len());
    for &(from, to, want) in turns {
        let cells = turn_cells(physics, n, labeled, from, to, want)?
            .ok_or_else(|| VerifyError::Internal("a witness turn the analysis found has no schedule".into()))?;
        let mut shape = from.0;
        let mut labels = from.1;
        let mut order = Vec::with_capacity(n);
        for j in cells {
            order.push(ModuleId(ids[j]));
            let table = if labeled { nibble(labels, j) } else { 0 };
            let o = physics.outcome(shape, j, table)?;
            let mut moved = vec![0u32; n];
            for (k, &id) in ids.iter().enumerate() {
                moved[o.new_index(k)] = id;
            }
            ids = moved;
            labels = if labeled { o.move_labels(labels) } else { 0 };
            shape = o.shape;
        }
        out.push(order);
    }
    Ok(out)
}

pub(crate) fn worst_witness(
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

pub(crate) fn make_witness(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    kind: WitnessKind,
    start_labels: u64,
    turns: &[WitnessTurn],
    prefix_turns: usize,
    order: ModuleOrder,
) -> Result<Witness, VerifyError> {
    let ids = ids_of(ctx, start_labels);
    let start = ctx.start_by_id(physics, &ids);
    let schedule = schedules(physics, ctx.n, ctx.per_module, turns, ids)?;
    finish_witness(ctx, kind, start, schedule, prefix_turns, order)
}

/// Records a witness schedule in the simulator and checks that the
/// simulator's episode is the one the analysis predicted: for a stall, the
/// robot ends on the cells it had when the cycle began.
pub(crate) fn finish_witness(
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

/// The random-order start's module ids: module `labels[j]` (or `j`, for a
/// shared table) on the start shape's cell `j`.
fn ids_of(ctx: &Context<'_>, labels: u64) -> Vec<u32> {
    (0..ctx.n).map(|j| if ctx.per_module { nibble(labels, j) as u32 } else { j as u32 }).collect()
}

pub(crate) fn boundary(g: &TurnGraph, b: u32) -> (ShapeId, u64) {
    let (shape, _, labels) = chain::unpack(g.keys[b as usize]);
    (shape, labels)
}
