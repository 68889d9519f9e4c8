//! The one error type of this crate.

use modlearn_sim::{SetupError, UnknownValue};

/// Why a learner, trainer or policy could not be set up. Every bad input is one
/// of these, never a panic.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LearnError {
    /// A name (algorithm, mask, exploration) that is not one of the accepted ones.
    #[error("unknown {what} `{value}` (expected one of: {expected})")]
    UnknownName {
        /// Which setting.
        what: &'static str,
        /// The value given.
        value: String,
        /// The accepted names.
        expected: &'static str,
    },
    /// A name (motion model, mask, credit, ...) that is not one of the accepted ones.
    #[error(transparent)]
    Unknown(#[from] UnknownValue),
    /// An option set from text (a flag, a keyword argument) whose key or value is wrong.
    #[error(transparent)]
    Option(#[from] crate::option_table::OptionError),
    /// A numeric parameter outside its range.
    #[error("invalid {name} = {value}: {expected}")]
    BadParameter {
        /// The parameter's name, as in the config.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// An IGAPS size schedule that is empty, not strictly increasing, holds a
    /// zero, or does not end at the robot's size.
    #[error("invalid IGAPS schedule {schedule:?}: {reason}")]
    BadSchedule {
        /// The schedule given.
        schedule: Vec<usize>,
        /// What is wrong with it.
        reason: String,
    },
    /// The world could not be built.
    #[error("cannot build the world: {0}")]
    World(#[from] SetupError),
    /// A policy file whose contents do not fit together or do not fit the world.
    #[error("invalid policy: {0}")]
    BadPolicy(String),
    /// A world family that cannot be trained on (empty, too long, or worlds
    /// with different settings).
    #[error("invalid world family: {0}")]
    BadFamily(String),
    /// A run that needs more memory than the front end allows (see [`crate::limits`]).
    #[error("this needs {detail}, more than the limit of {} ({limit_source})", crate::bytes::format_bytes(*limit))]
    OverBudget {
        /// The estimate, in bytes.
        needed: u64,
        /// The limit, in bytes.
        limit: u64,
        /// The estimate described (its total and largest part).
        detail: String,
        /// Where the limit came from.
        limit_source: String,
    },
    /// A size past what the learners' counters hold.
    #[error("{0}")]
    Limit(String),
    /// A learner whose parameters or baseline stopped being finite numbers.
    #[error("seed {seed} diverged at episode {episode}: {what} is no longer a finite number; {cause}")]
    Diverged {
        /// The seed.
        seed: u64,
        /// The episode (from 1) after which it was first seen.
        episode: u64,
        /// What overflowed ("θ of table 3, row 17").
        what: String,
        /// The likely cause, e.g. "the step size alpha = 1e308 is likely too large".
        cause: String,
    },
    /// A checkpoint that does not belong to this world and configuration, or is corrupt.
    #[error("invalid checkpoint: {0}")]
    BadCheckpoint(String),
}
