//! What every modlearn front end shares: the `modlearn` command and the
//! Python package are adapters over this layer (they parse their arguments,
//! call it, convert its errors and write its output).
//!
//! - [`WorldOptions`]: the world options (flags, `[world]`, keyword
//!   arguments), resolved into one world ([`ResolvedWorld`]) or a family
//!   ([`Member`]s, [`world_family`]);
//! - [`LearnFlags`]: the learning options as flags and keyword arguments,
//!   built from `LearnConfig::options()`, where each option is declared once;
//! - [`TrainRequest`] → [`ResolvedTrain`]: options over a config file over a
//!   preset over the defaults, every default made explicit;
//! - [`SeedLoop`]: the seeds of a run in parallel, with checkpoints where
//!   the front end keeps them ([`CheckpointStore`]);
//! - [`controller`]: controllers by name; [`run_episodes`] and the records
//!   `run`/`eval` print ([`RunRecord`], [`family_rows`]);
//! - [`budget`] and [`checks`]: the memory limit and every check on user
//!   numbers, before anything is allocated.
//!
//! It reads input files (scenarios, policies, rule files, configs) within
//! the memory limit and writes none: writing results is the front end's.
//!
//! ```
//! use modlearn_run::{LearnFlags, RunFlags, TrainRequest, WorldOptions};
//!
//! let mut world = WorldOptions::default();
//! world.set("modules", "4")?;
//! let request = TrainRequest {
//!     world,
//!     learn: LearnFlags::given(vec![("alpha".into(), "0.05".into())]),
//!     run: RunFlags { episodes: Some(200), seeds: Some(vec![1, 2]), ..RunFlags::default() },
//!     ..TrainRequest::default()
//! };
//! let plan = request.resolve()?;
//! assert_eq!(plan.learn.alpha, 0.05);
//! let stop = std::sync::atomic::AtomicBool::new(false);
//! let seeds = modlearn_run::SeedLoop { store: None, watcher: &(), stop: &stop, stop_after: None };
//! let runs = seeds.run(&plan)?.expect("not stopped");
//! assert_eq!(runs.len(), 2);
//! # Ok::<(), anyhow::Error>(())
//! ```
#![warn(missing_docs)]

pub mod budget;
pub mod checks;
mod controllers;
mod family;
mod learn_flags;
mod records;
mod seeds;
mod train;
mod world;

pub use budget::{FrontEnd, read_text, set_front_end};
pub use checks::{
    MAX_SEEDS, MAX_THREADS, check_copies, check_default_world, check_image, check_items, check_seeds, check_threads,
    check_trace, check_world,
};
pub use controllers::{
    ACTION_NAMES, CONTROLLERS, action, action_table, controller, gait, gait_table, load_policy, load_rules,
    parse_policy, policy_controller, rules_table, rules_world_defaults,
};
pub use family::{Member, lexical, relative_to, world_family};
pub use learn_flags::{LearnFlags, flagged_options, help_of};
pub use records::{Episodes, FamilyRow, RunRecord, family_json, family_rows, family_text, run_episodes};
pub use seeds::{
    CheckpointStore, SeedCheckpoint, SeedLoop, SeedWatcher, check_run, new_trainer, resume_trainer, summary_json,
};
pub use train::{ResolvedTrain, RunFlags, RunSection, TrainFile, TrainRequest, default_world, load_toml};
pub use world::{
    ResolvedWorld, ScenarioSource, Sizes, WorldKey, WorldOptions, parse_sizes_arg, parse_turns, read_scenario,
};
