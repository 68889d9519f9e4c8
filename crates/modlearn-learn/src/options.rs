//! The named choices of the learning configuration: the algorithm, the
//! preset and every ingredient that is one of a few names. A leaf module:
//! the learners and the configuration import these, and these import no
//! other module of the crate, so no import goes back up.
//!
//! Each enum's names, `Display` and `FromStr` come from the simulator's
//! [`modlearn_sim::named_enum!`], so every option parses and reports an
//! unknown name the same way ([`modlearn_sim::UnknownValue`]).

use modlearn_sim::{UnknownValue, named_enum};
use serde::{Deserialize, Serialize};

/// The learning algorithm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algo {
    /// Centralised GAPS (one shared table, global reward).
    #[default]
    Gaps,
    /// Distributed GAPS (one table per module, local rewards).
    Dgaps,
    /// Incremental GAPS over a size schedule.
    Igaps,
    /// Distributed Q-learning.
    #[serde(rename = "qlearn", alias = "q-learning")]
    QLearning,
}

impl Algo {
    /// Every algorithm.
    pub const ALL: [Algo; 4] = [Algo::Gaps, Algo::Dgaps, Algo::Igaps, Algo::QLearning];

    /// The config / command-line name (`gaps`, `dgaps`, `igaps`, `qlearn`).
    pub const fn name(self) -> &'static str {
        match self {
            Algo::Gaps => "gaps",
            Algo::Dgaps => "dgaps",
            Algo::Igaps => "igaps",
            Algo::QLearning => "qlearn",
        }
    }

    /// Whether the algorithm keeps one table per module.
    pub const fn per_module(self) -> bool {
        matches!(self, Algo::Dgaps | Algo::QLearning)
    }
}

impl std::fmt::Display for Algo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Algo {
    type Err = UnknownValue;
    fn from_str(s: &str) -> Result<Algo, UnknownValue> {
        match s {
            "gaps" => Ok(Algo::Gaps),
            "dgaps" => Ok(Algo::Dgaps),
            "igaps" => Ok(Algo::Igaps),
            // The old name, still read.
            "qlearn" | "q-learning" => Ok(Algo::QLearning),
            _ => Err(UnknownValue {
                what: "algorithm",
                value: s.to_string(),
                expected: &["gaps", "dgaps", "igaps", "qlearn"],
            }),
        }
    }
}

/// A named set of ingredients (`modlearn train --preset NAME`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The paper's algorithm: `LearnConfig::default`.
    #[default]
    Paper,
    /// The ingredients that close the gap to the hand-designed gait
    /// (`docs/learning.md`).
    Best,
}
named_enum!(Preset, "preset", { Paper => "paper", Best => "best" });

/// Which actions the softmax is taken over (SPEC section 8, option `mask`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mask {
    /// All nine actions (the paper's setting).
    #[default]
    None,
    /// Only the actions physically possible at that moment (`Nop` always is).
    Illegal,
}
named_enum!(Mask, "mask", { None => "none", Illegal => "illegal" });

/// How the GAPS step is scaled by the episode's visits (option `normalize`).
///
/// The paper's step `α R (C − π N)` grows with the number of visits, about
/// `N · T`, so a good `α` depends on the robot's size and the episode's length.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Normalize {
    /// The paper's step (the default).
    #[default]
    None,
    /// The step times `450 / Σ_o N[o]` (450 = 9 modules × 50 turns): the same
    /// as `none` at `N = 9, T = 50`, and `α` keeps its meaning at other sizes
    /// (IGAPS stages, warm starts).
    Episode,
    /// Each visited row's step divided by its visits `N[o]`:
    /// `θ[o][a] += α R (C[o][a]/N[o] − π(a|o))`, so that a rarely seen
    /// observation learns as fast as a common one.
    Row,
}
named_enum!(Normalize, "normalize", { None => "none", Episode => "episode", Row => "row" });

/// The visits of one episode at `N = 9, T = 50`, the reference of [`Normalize::Episode`].
pub const REFERENCE_VISITS: f64 = 450.0;

/// Which reward each visit of an episode is credited with (option `credit`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Credit {
    /// The episode's reward, for every visit (the paper's).
    #[default]
    Episode,
    /// The progress made after the visit (reward-to-go).
    ToGo,
}
named_enum!(Credit, "credit", { Episode => "episode", ToGo => "to-go" });

/// What a GAPS-family reward baseline is kept per (option `baseline_per`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaselinePer {
    /// One baseline per learner (per module for DGAPS): the default.
    #[default]
    Run,
    /// One baseline per observation of each table, learned from the returns
    /// credited to that observation's visits.
    Observation,
    /// The run's baseline plus a per-observation offset `c_o`, learned from
    /// what the run's baseline leaves over at `o`'s visits (`R − b`, or
    /// `G_t − b_t` with `credit = to-go`).
    ObservationOffset,
}
named_enum!(BaselinePer, "baseline per", {
    Run => "run",
    Observation => "observation",
    ObservationOffset => "observation-offset",
});

/// Which past rewards a GAPS-family reward baseline averages on a world family
/// (option `baseline_scope`; it changes nothing on one world).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaselineScope {
    /// One baseline over every episode of the run, whatever its world.
    #[default]
    Run,
    /// One baseline per world of the family, from that world's episodes only:
    /// an episode is then judged against the usual reward of its own world, not
    /// against the mix of easy and hard worlds (part of `--preset best`). A
    /// world is drawn once in `K` episodes (`K` worlds), so its baseline's rate
    /// is `min(1, K·β)`: it forgets as fast, in episodes of the run, as one
    /// baseline for the run would.
    World,
}
named_enum!(BaselineScope, "baseline scope", { Run => "run", World => "world" });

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
named_enum!(StageEnd, "stage end", { Plateau => "plateau", Learned => "learned" });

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
named_enum!(StageRestart, "stage restart", { None => "none", Schedules => "schedules" });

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
named_enum!(LastStage, "last stage", { Stop => "stop", RunOn => "run-on" });

/// How Q-learning explores.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Exploration {
    /// With probability `ε` a uniformly random action, else a greedy one
    /// (ties broken uniformly at random).
    #[default]
    EpsilonGreedy,
    /// Boltzmann over `Q[o][·] / τ`.
    Boltzmann,
}
named_enum!(Exploration, "exploration", { EpsilonGreedy => "epsilon-greedy", Boltzmann => "boltzmann" });

/// What GAPS measures `locomotion`'s reward from (option `reward_origin`):
/// the paper says "the reward is the distance the center of mass travelled
/// ... at the end of the episode", which SPEC reads as the displacement.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardOrigin {
    /// From the episode's start: `R = X(T) − X(0)` (SPEC section 7).
    #[default]
    Start,
    /// From `x = 0`: the centre of mass's absolute position `X(T)` at the end
    /// (the paper's words read literally; our 3×3 start has `X(0) = 1`).
    Zero,
}
named_enum!(RewardOrigin, "reward origin", { Start => "start", Zero => "zero" });

/// Where `θ` starts (option `init`; SPEC v2 section 8, warm start).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum Init {
    /// Every `θ` at 0 (the paper's).
    #[default]
    Zero,
    /// The `hand-fast` rules of the world's motion model, at `init_strength`.
    HandFast,
    /// The `hand-shape` rules of the world's motion model, at `init_strength`.
    HandShape,
    /// A saved policy's tables (`policy:PATH`; the path is the caller's
    /// business: this crate reads no files).
    Policy(String),
}

impl Init {
    /// The config name: `zero`, `hand-fast`, `hand-shape` or `policy:PATH`.
    pub fn name(&self) -> String {
        match self {
            Init::Zero => "zero".into(),
            Init::HandFast => "hand-fast".into(),
            Init::HandShape => "hand-shape".into(),
            Init::Policy(p) => format!("policy:{p}"),
        }
    }
}

impl std::fmt::Display for Init {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl std::str::FromStr for Init {
    type Err = UnknownValue;
    fn from_str(s: &str) -> Result<Init, UnknownValue> {
        match s {
            "zero" => Ok(Init::Zero),
            "hand-fast" => Ok(Init::HandFast),
            "hand-shape" => Ok(Init::HandShape),
            _ => match s.strip_prefix("policy:") {
                Some(p) if !p.is_empty() => Ok(Init::Policy(p.to_string())),
                _ => Err(UnknownValue {
                    what: "init",
                    value: s.to_string(),
                    expected: &["zero", "hand-fast", "hand-shape", "policy:FILE"],
                }),
            },
        }
    }
}

impl Serialize for Init {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

impl<'de> Deserialize<'de> for Init {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Init, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}
