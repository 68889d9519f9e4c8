//! The modlearn world: a 2D lattice robot of identical modules (SPEC v1,
//! sections 1–7, 10 and 11).
//!
//! The main types are [`World`] (lattice, obstacles and robot, with the motion
//! rules and gravity), [`Controller`] (observation in, action out) and
//! [`Observer`] (watches an episode, e.g. [`TraceWriter`]). Scenarios come from
//! ASCII maps ([`Scenario`]). This crate knows nothing of learning and does no
//! I/O beyond writing to a writer its caller hands it.
//!
//! ```
//! use modlearn_sim::{default_shape, rng_from_seed, Pos, RandomController, World, WorldConfig};
//!
//! let mut world = World::new(WorldConfig::default(), &[], &default_shape(9, Pos::new(0, 0)))?;
//! let mut rng = rng_from_seed(7);
//! let summary = world.run_episode(&mut RandomController, &mut rng, &mut ());
//! assert!(summary.reward <= 50.0);
//! # Ok::<(), modlearn_sim::SetupError>(())
//! ```
#![warn(missing_docs)]

mod board;
mod config;
mod episode;
mod geometry;
mod lattice;
pub mod limits;
mod picture;
mod random;
pub mod reference;
mod rule_table;
mod rules;
mod scenario;
mod shape;
mod stepper;
mod trace;
mod turn_start;
mod world;

pub use config::{
    DEFAULT_TURNS, DecisionTiming, GroundMode, ModuleOrder, MotionModel, ObservationMode, UnknownValue, WorldConfig,
};
pub use episode::{
    ActionEvent, Controller, Decision, EpisodeOutcome, EpisodeSummary, Observer, RandomController, percent_of_t,
};
pub use geometry::{Action, ActionSet, Direction, NUM_ACTIONS, OFFSETS, Pos};
pub use lattice::{Cell, Lattice};
pub use picture::draw as draw_picture;
pub use random::{SeedableRng, SimRng, below, rng_from_seed, unit};
pub use rule_table::{RuleTable, observation_picture};
pub use scenario::{Scenario, ScenarioError, ScenarioProblem};
pub use shape::{default_dimensions, default_shape};
pub use stepper::Stepper;
pub use trace::{TraceWriter, header_line, json_number};
pub use world::{LegalityStats, ModuleId, MoveOutcome, Observation, World};

/// Why a world could not be set up: an impossible robot or obstacle field.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SetupError {
    /// The robot has no modules.
    #[error("the robot has no modules")]
    NoModules,
    /// Two modules in one cell.
    #[error("two modules overlap at {0}")]
    Overlap(Pos),
    /// A module inside the ground.
    #[error("a module at {0} is under the ground (y < 0)")]
    UnderGround(Pos),
    /// An obstacle inside the ground.
    #[error("an obstacle at {0} is under the ground (y < 0)")]
    ObstacleUnderGround(Pos),
    /// A module on an obstacle's cell.
    #[error("a module at {0} overlaps an obstacle")]
    OnObstacle(Pos),
    /// The robot is not one piece.
    #[error("the robot is disconnected under the {motion} model's {} connectivity: {pieces} pieces (e.g. the one holding {example})", connectivity_name(*.motion))]
    Disconnected {
        /// The model whose connectivity was used.
        motion: MotionModel,
        /// How many pieces.
        pieces: usize,
        /// A cell outside the largest piece.
        example: Pos,
    },
    /// More modules than [`limits::MAX_MODULES`].
    #[error("{modules} modules is more than the simulator's limit of {max} modules")]
    TooManyModules {
        /// The robot's size.
        modules: usize,
        /// The limit.
        max: usize,
    },
    /// An episode longer than [`limits::MAX_TURNS`].
    #[error("{turns} turns is more than the simulator's limit of {max} turns per episode")]
    TooManyTurns {
        /// The episode length asked for.
        turns: u32,
        /// The limit.
        max: u32,
    },
    /// A cell beyond [`limits::MAX_COORD`].
    #[error("the cell {cell} is too far out: coordinates must lie within ±{max}")]
    TooFar {
        /// The cell.
        cell: Pos,
        /// The limit.
        max: i32,
    },
    /// `reset_to` was given cells that are not the start shape's.
    #[error("the cells given are not the world's start shape")]
    NotStartShape,
}

/// The name of a model's connectivity, for messages.
pub fn connectivity_name(motion: MotionModel) -> &'static str {
    match motion {
        MotionModel::Free => "8-neighbour (edge or corner)",
        MotionModel::Sliding => "4-neighbour (shared edge)",
    }
}
