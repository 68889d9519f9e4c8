//! How IGAPS stages end and begin (options beyond the paper's rule, which
//! ends a stage at its first plateau, SPEC section 9, and carries the
//! learner over unchanged).

use serde::{Deserialize, Serialize};

use crate::error::LearnError;

/// Which plateau ends an IGAPS stage (option `stage_end`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StageEnd {
    /// The first plateau (SPEC section 9's online rule; the default).
    #[default]
    Plateau,
    /// The first plateau whose mean exceeds the stage's first block by more
    /// than `ε`: a stage that has not learned yet goes on (a small robot's
    /// rewards are flat, and so a plateau, before it learns anything).
    Learned,
}

/// What a new IGAPS stage resets in the learner (option `stage_restart`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StageRestart {
    /// Nothing: parameters, clock and baseline carry over (the default).
    #[default]
    None,
    /// The learner's clock and baseline: the temperature and step-size
    /// schedules start again, and the baseline is learned anew for the new
    /// size's rewards (a larger robot is slower, so the old mean misleads).
    Schedules,
}

/// What the last IGAPS stage does once it has converged (option `last_stage`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LastStage {
    /// The run ends (the default).
    #[default]
    Stop,
    /// The run goes on learning until its episode budget; its convergence is
    /// still where the stage first converged.
    RunOn,
}

macro_rules! named {
    ($t:ty, $what:literal, $( $v:path => $n:literal ),+) => {
        impl $t {
            /// The config name.
            pub const fn name(self) -> &'static str {
                match self { $( $v => $n ),+ }
            }
        }
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
        impl std::str::FromStr for $t {
            type Err = LearnError;
            fn from_str(s: &str) -> Result<$t, LearnError> {
                match s {
                    $( $n => Ok($v), )+
                    _ => Err(LearnError::UnknownName {
                        what: $what,
                        value: s.to_string(),
                        expected: concat!($( $n, " " ),+),
                    }),
                }
            }
        }
    };
}

named!(StageEnd, "stage_end", StageEnd::Plateau => "plateau", StageEnd::Learned => "learned");
named!(StageRestart, "stage_restart", StageRestart::None => "none", StageRestart::Schedules => "schedules");
named!(LastStage, "last_stage", LastStage::Stop => "stop", LastStage::RunOn => "run-on");
