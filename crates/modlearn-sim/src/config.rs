//! The world's settings (SPEC sections 3, 4 and 6), each an enum with its SPEC name.

/// Generates `name()`, `ALL`, `Display` and `FromStr` for a settings enum
/// from its SPEC names: `named_enum!(Type, "what it is", { Variant => "name", ... })`.
/// Every crate's option enums use it, so that names, messages and parsing
/// are the same everywhere (an unknown name is an [`UnknownValue`]).
#[macro_export]
macro_rules! named_enum {
    ($ty:ident, $what:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value, in declaration order.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];

            /// Every value's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The name of this value, as used in configs, scenarios and traces.
            pub const fn name(self) -> &'static str {
                match self { $($ty::$variant => $name),+ }
            }
        }

        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.pad(self.name())
            }
        }

        impl ::std::str::FromStr for $ty {
            type Err = $crate::UnknownValue;

            fn from_str(s: &str) -> ::std::result::Result<Self, $crate::UnknownValue> {
                match s {
                    $($name => Ok($ty::$variant),)+
                    _ => Err($crate::UnknownValue {
                        what: $what,
                        value: s.to_string(),
                        expected: &[$($name),+],
                    }),
                }
            }
        }
    };
}

/// A setting's value that is not one of its names.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{value}` (expected one of: {})", expected.join(", "))]
pub struct UnknownValue {
    /// Which setting.
    pub what: &'static str,
    /// The value given.
    pub value: String,
    /// The accepted names.
    pub expected: &'static [&'static str],
}

/// How modules may move (SPEC section 4); in its own leaf module, since the
/// start shapes' connectivity needs it and the task's checks need those.
pub use crate::motion::MotionModel;

/// How a module encodes its 8 neighbour cells (SPEC section 3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ObservationMode {
    /// One bit a cell: occupied (module, obstacle or ground) or empty; 256 observations.
    #[default]
    Binary,
    /// Three codes a cell: empty, module, obstacle-or-ground; 6561 observations.
    Ternary,
}
named_enum!(ObservationMode, "observation mode", { Binary => "binary", Ternary => "ternary" });

impl ObservationMode {
    /// The SPEC default: binary where the world has no obstacles, ternary where it has.
    pub const fn default_for(has_obstacles: bool) -> ObservationMode {
        if has_obstacles { ObservationMode::Ternary } else { ObservationMode::Binary }
    }

    /// The number of distinct observations (256 or 6561).
    pub const fn size(self) -> usize {
        match self {
            ObservationMode::Binary => 256,
            ObservationMode::Ternary => 6561,
        }
    }
}

/// Whether modules feel the ground (SPEC section 3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum GroundMode {
    /// Ground reads like an obstacle.
    #[default]
    Solid,
    /// Ground reads as empty (it is still solid for motion and gravity).
    Hidden,
}
named_enum!(GroundMode, "ground mode", { Solid => "solid", Hidden => "hidden" });

/// The order in which modules act within a turn (SPEC section 6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ModuleOrder {
    /// A fresh uniformly random order every turn.
    #[default]
    Random,
    /// By module id, every turn.
    Fixed,
    /// One random order per episode.
    PerEpisode,
}
named_enum!(ModuleOrder, "module order", { Random => "random", Fixed => "fixed", PerEpisode => "per-episode" });

/// When a module observes and chooses, relative to the other modules' moves
/// in the same turn (SPEC v2 section 6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum DecisionTiming {
    /// Each module observes just before it acts, seeing the moves made earlier
    /// in the turn (the paper's, and the AEC environment's).
    #[default]
    Sequential,
    /// Every module observes and chooses at the start of the turn; the chosen
    /// moves then execute in the turn's order, and a move that earlier moves
    /// made impossible is not executed (the Parallel environment's).
    TurnStart,
}
named_enum!(DecisionTiming, "decision timing", { Sequential => "sequential", TurnStart => "turn-start" });

impl DecisionTiming {
    /// Whether this is the default, [`DecisionTiming::Sequential`] (serde skips it,
    /// so that files of sequential worlds keep their bytes).
    pub fn is_sequential(&self) -> bool {
        *self == DecisionTiming::Sequential
    }
}

use crate::task::{Sensors, TaskKind};

/// The SPEC default episode length `T`.
pub const DEFAULT_TURNS: u32 = 50;

/// Every setting of the world, passed explicitly (no hidden global state).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WorldConfig {
    /// The motion model.
    pub motion: MotionModel,
    /// The observation encoding.
    pub observation: ObservationMode,
    /// Whether the ground is felt.
    pub ground: GroundMode,
    /// The module order within a turn.
    pub order: ModuleOrder,
    /// Turns per episode, `T`.
    pub turns: u32,
    /// When modules observe and choose within a turn.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "DecisionTiming::is_sequential"))]
    pub timing: DecisionTiming,
    /// What the robot is rewarded for (SPEC v3 section 13).
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "TaskKind::is_locomotion"))]
    pub task: TaskKind,
    /// What a module senses beyond its neighbours, folded into its observation.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Sensors::is_empty"))]
    pub sensors: Sensors,
}

impl WorldConfig {
    /// The number of distinct observations: the neighbours' (256 binary,
    /// 6561 ternary) times the sensors' values (SPEC v3 section 13).
    pub fn observation_size(&self) -> usize {
        self.observation.size() * self.sensors.values() as usize
    }
}

impl Default for WorldConfig {
    fn default() -> WorldConfig {
        WorldConfig {
            motion: MotionModel::Free,
            observation: ObservationMode::Binary,
            ground: GroundMode::Solid,
            order: ModuleOrder::Random,
            turns: DEFAULT_TURNS,
            timing: DecisionTiming::Sequential,
            task: TaskKind::Locomotion,
            sensors: Sensors::NONE,
        }
    }
}
