//! Learners for the modlearn world (SPEC v1, sections 8 and 9).
//!
//! - [`BoltzmannTable`]: the tabular Boltzmann policy `θ[o][a]` with cached
//!   rows (no `exp` in the hot loop) and the [`Mask`] option.
//! - Learners, each a [`modlearn_sim::Controller`] that learns from the
//!   episodes it is run in: [`Gaps`], [`Dgaps`], [`QLearning`]; IGAPS is a
//!   schedule of GAPS stages driven by the [`Trainer`].
//! - [`convergence`]: the convergence measure of SPEC section 9.
//! - [`Trainer`]: a deterministic, resumable training driver over a
//!   [`WorldSpec`] and a [`LearnConfig`], with [`Checkpoint`]s and the learned
//!   [`PolicyFile`], which turns back into a controller for evaluation.
//! - [`WorldFamily`]: training on a list of worlds (scenarios, robot sizes),
//!   one drawn per episode (SPEC v2 section 8).
//! - [`convert_policy`]: a binary policy as a ternary one that acts the same.
//! - [`extract_rules`]: the deterministic rules of a learned table.
//! - [`stats`]: statistics over seeds as the field reports them (IQM,
//!   stratified-bootstrap intervals, performance profiles, probability of
//!   improvement), bit-identical on every machine.
//!
//! This crate knows nothing of files or the command line: everything comes
//! in and goes out as values (serde-serialisable where it is data).
//!
//! ```
//! use modlearn_learn::{EvalMode, LearnConfig, Trainer, WorldSpec, extract_rules};
//! use modlearn_sim::{WorldConfig, rng_from_seed};
//!
//! let spec = WorldSpec::default_with(WorldConfig::default(), 4);
//! let mut trainer = Trainer::new(&spec, &LearnConfig::default(), 7)?;
//! trainer.run(200, |_progress| {});
//! assert_eq!(trainer.episodes_done(), 200);
//!
//! // Checkpoint, resume, and continue exactly as if never stopped.
//! let mut resumed = Trainer::builder(&spec, &LearnConfig::default()).resume(trainer.checkpoint())?;
//! trainer.run(50, |_| {});
//! resumed.run(50, |_| {});
//! assert_eq!(trainer.rewards(), resumed.rewards());
//!
//! // Evaluate the learned policy greedily and extract its rules.
//! let policy = trainer.policy();
//! let mut world = spec.build(None)?;
//! let mut controller = policy.controller(&world, EvalMode::Greedy)?;
//! let summary = world.run_episode(&mut controller, &mut rng_from_seed(1), &mut ());
//! assert!(summary.reward <= 50.0);
//! let rules = extract_rules(&policy, 0)?;
//! assert!(!rules.is_empty());
//! # Ok::<(), modlearn_learn::LearnError>(())
//! ```
#![warn(missing_docs)]
// Loops over the nine action indices read best as index loops over parallel arrays.
#![allow(clippy::needless_range_loop)]

mod baseline;
mod bytes;
mod config;
mod convergence;
mod convert;
mod counts;
mod error;
mod family;
mod gaps;
pub mod limits;
mod obs_baseline;
mod option_table;
mod options;
mod policy;
mod policy_file;
mod qlearn;
mod rules;
pub mod stats;
mod summary;
mod task_stats;
mod trainer;
mod warm_start;
mod world_spec;

pub use baseline::Baseline;
pub use config::{
    BEST_ALPHA, BEST_ALPHA_DECAY, BEST_BASELINE, BEST_DGAPS_ALPHA, BEST_EPISODES, BEST_IGAPS_BASELINE,
    BEST_SHARE_PARAMS, BEST_SHARE_REWARD, BEST_STAGE_SOFTEN, BEST_TAU_END, BEST_TAU_END_EPISODES, BEST_TAU_END_START,
    BEST_TAU_EPISODES, BEST_TAU_START, ConvergenceConfig, DEFAULT_ALPHA, DEFAULT_INIT_STRENGTH, DEFAULT_STAGE_BUDGET,
    LearnConfig, QParams, check_counters,
};
pub use convergence::{
    Convergence, ConvergenceParams, ConvergenceReport, block_means, convergence, is_plateau, plateau_at_end,
};
pub use convert::{binary_of_ternary, convert_policy};
pub use error::LearnError;
pub use family::{FamilyCheckpoint, FamilyWorld, MAX_FAMILY, WorldFamily, family_observation, parse_sizes};
pub use gaps::{Comm, Dgaps, DgapsReward, Gaps, GapsOptions, LearnerState};
pub use option_table::{OptionError, OptionKind, OptionSpec, OptionValue};
pub use options::{
    Algo, BaselinePer, BaselineScope, Credit, Exploration, Init, LastStage, Mask, Normalize, Preset, REFERENCE_VISITS,
    RewardOrigin, StageEnd, StageRestart,
};
pub use policy::{BoltzmannTable, softmax};
pub use policy_file::{
    EvalMode, POLICY_FORMAT, POLICY_VERSION, PolicyController, PolicyFile, PolicyTable, TableKind, TrainedIn,
};
pub use qlearn::QLearning;
pub use rules::{ExtractedRule, extract_rules, rules_to_table};
pub use summary::{Aggregate, FamilyEntry, SeedRun, TrainSummary, final_mean_reward, mean_std, verdict_name};
pub use task_stats::{TaskRecord, TaskStats, median};
pub use trainer::{
    CHECKPOINT_FORMAT, CHECKPOINT_VERSION, Checkpoint, EpisodeDone, StageReport, TrainWorlds, Trainer, TrainerBuilder,
};
pub use warm_start::{StartTables, start_from_policy, start_from_rules, table_from_rules};
pub use world_spec::{ShapeSpec, WorldSpec};
