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
mod fixed;
mod graph;
mod layer;
mod ordered;
mod physics;
mod random;
mod witness;

pub use chain::Progress;
pub use controller::{Deterministic, greedy_table};
pub use error::VerifyError;
pub use physics::MAX_MODULES;
pub use witness::{Witness, WitnessKind, record};

use modlearn_sim::{ModuleOrder, Pos, World, WorldConfig};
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
    /// The expected number of turns until the robot is in a recurrent class
    /// (for a chain whose classes are all stalls: the mean time to stall);
    /// `None` where the random-order chain has too many transient states to
    /// solve for it directly (more than 2,000).
    pub mean_turns_to_class: Option<f64>,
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
    if config.timing == modlearn_sim::DecisionTiming::TurnStart {
        return Err(VerifyError::TurnStart);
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
            random::random_order(&ctx, &mut physics, g, options, progress)?
        }
        ModuleOrder::Fixed | ModuleOrder::PerEpisode => {
            let g = fixed::explore_ordered(&ctx, &mut physics, options, progress)?;
            fixed::fixed_order(&ctx, &mut physics, &g, options)?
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
                analysis.witness = Some(witness::worst_witness(&ctx, &mut physics, g, &cycle)?);
            }
        }
    }
    analysis.shapes = physics.len();
    Ok(analysis)
}

/// What every part of an analysis needs to know.
pub(crate) struct Context<'a> {
    pub config: WorldConfig,
    pub n: usize,
    pub per_module: bool,
    pub controller: &'a Deterministic,
    pub s0: ShapeId,
    pub x_offset: i32,
}

impl Context<'_> {
    /// The start cells, in world coordinates, with module `ids[j]` on the start shape's cell `j`.
    pub fn start_by_id(&self, physics: &Physics<'_>, ids: &[u32]) -> Vec<Pos> {
        let cells = physics.cells(self.s0);
        let mut start = vec![Pos::default(); self.n];
        for (j, &id) in ids.iter().enumerate() {
            start[id as usize] = Pos::new(cells[j].x + self.x_offset, cells[j].y);
        }
        start
    }

    pub fn finish(&self, expected_sum: f64) -> (f64, f64) {
        let r = expected_sum / self.n as f64;
        (r, modlearn_sim::percent_of_t(r, self.config.turns))
    }
}
