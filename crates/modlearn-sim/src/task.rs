//! Tasks and sensors (SPEC v3 section 13): what ends an episode, the
//! rewards, and what a module senses beyond its 8 neighbours.
//!
//! The task and the sensors are settings of the world ([`crate::WorldConfig`]);
//! the task's cells (a goal, target cells) are part of the world like its
//! obstacles ([`TaskCells`]). The world keeps each task's measure up to date
//! as modules move (`world/task.rs`), so that rewards, episode ends and
//! sensors cost a lookup, not a search.

use crate::geometry::Pos;
use crate::named_enum;

/// What the robot is rewarded for (SPEC v3 section 13).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum TaskKind {
    /// Walk east: `R = X(T) − X(0)` (the paper's; sections 1–12).
    #[default]
    Locomotion,
    /// Build up: `R = H(T) − H(0)`, `H` the height of the highest module.
    Tower,
    /// Put a module on the goal cell; the episode ends when one is there.
    Reach,
    /// Become the target shape; the episode ends when every module is on a target cell.
    Shape,
}
named_enum!(TaskKind, "task", { Locomotion => "locomotion", Tower => "tower", Reach => "reach", Shape => "shape" });

impl TaskKind {
    /// Whether this is the default, [`TaskKind::Locomotion`] (serde skips it,
    /// so that files of locomotion worlds keep their bytes).
    pub fn is_locomotion(&self) -> bool {
        *self == TaskKind::Locomotion
    }

    /// Whether the task has a success that ends the episode.
    pub fn has_success(self) -> bool {
        matches!(self, TaskKind::Reach | TaskKind::Shape)
    }
}

/// One sensor of a module (SPEC v3 section 13).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum SensorKind {
    /// The neighbour (of 8) where the task's field is lowest, or `here` (9 values).
    Gradient8,
    /// The edge neighbour (of 4: N, E, S, W) where the field is lowest, or `here` (5 values).
    Gradient4,
    /// Which of the 8 neighbours and the module's own cell are target cells (512 values; `shape` only).
    Target,
}
named_enum!(SensorKind, "sensor", { Gradient8 => "gradient8", Gradient4 => "gradient4", Target => "target" });

impl SensorKind {
    /// How many values the sensor reads.
    pub const fn values(self) -> u32 {
        match self {
            SensorKind::Gradient8 => 9,
            SensorKind::Gradient4 => 5,
            SensorKind::Target => 512,
        }
    }
}

/// The sensors of a world, in the order they are listed (which fixes how
/// their values fold into the observation index). At most one of each.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Sensors {
    list: [Option<SensorKind>; 3],
}

impl Sensors {
    /// No sensor (the paper's).
    pub const NONE: Sensors = Sensors { list: [None; 3] };

    /// The sensors listed, in order; a sensor listed twice is refused.
    pub fn new(list: &[SensorKind]) -> Result<Sensors, crate::UnknownValue> {
        let mut s = Sensors::NONE;
        for (i, &k) in list.iter().enumerate() {
            if list[..i].contains(&k) || i >= 3 {
                return Err(crate::UnknownValue {
                    what: "sensor list (each sensor once)",
                    value: list.iter().map(|k| k.name()).collect::<Vec<_>>().join(","),
                    expected: SensorKind::NAMES,
                });
            }
            s.list[i] = Some(k);
        }
        Ok(s)
    }

    /// The sensors, in order.
    pub fn iter(&self) -> impl Iterator<Item = SensorKind> + '_ {
        self.list.iter().flatten().copied()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.list[0].is_none()
    }

    /// Whether `kind` is among them.
    pub fn contains(&self, kind: SensorKind) -> bool {
        self.iter().any(|k| k == kind)
    }

    /// How many values the sensors read together (`Π k_i`; 1 for none).
    pub fn values(&self) -> u32 {
        self.iter().map(SensorKind::values).product()
    }
}

impl std::fmt::Display for Sensors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_empty() {
            return f.pad("none");
        }
        f.pad(&self.iter().map(|k| k.name()).collect::<Vec<_>>().join(","))
    }
}

impl std::str::FromStr for Sensors {
    type Err = crate::UnknownValue;
    /// `none`, or a comma-separated list (`gradient8,target`).
    fn from_str(s: &str) -> Result<Sensors, crate::UnknownValue> {
        let t = s.trim();
        if t.is_empty() || t == "none" {
            return Ok(Sensors::NONE);
        }
        let list = t.split(',').map(|x| x.trim().parse::<SensorKind>()).collect::<Result<Vec<_>, _>>()?;
        Sensors::new(&list)
    }
}

#[cfg(feature = "serde")]
impl serde::Serialize for Sensors {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let names: Vec<&str> = self.iter().map(|k| k.name()).collect();
        names.serialize(s)
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for Sensors {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Sensors, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Form {
            Text(String),
            List(Vec<String>),
        }
        let text = match Form::deserialize(d)? {
            Form::Text(t) => t,
            Form::List(v) => v.join(","),
        };
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// The cells of a task: the goal of `reach`, the target cells of `shape`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TaskCells {
    /// The goal cell (`reach`).
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Option::is_none"))]
    pub goal: Option<Pos>,
    /// The target cells (`shape`), sorted.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Vec::is_empty"))]
    pub targets: Vec<Pos>,
}

impl TaskCells {
    /// No cells (locomotion, tower).
    pub fn none() -> TaskCells {
        TaskCells::default()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.goal.is_none() && self.targets.is_empty()
    }
}

/// `gradient8`'s and `gradient4`'s value for "no neighbour is lower than here".
pub const HERE8: u32 = 8;
/// See [`HERE8`].
pub const HERE4: u32 = 4;

/// The directions `gradient4` chooses among, as indices of section 3's order (N, E, S, W).
pub const EDGE_DIRECTIONS: [usize; 4] = [0, 2, 4, 6];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensor_lists_parse_in_order_and_fold_their_sizes() {
        let s: Sensors = "target, gradient8".parse().unwrap();
        assert_eq!(s.iter().collect::<Vec<_>>(), vec![SensorKind::Target, SensorKind::Gradient8]);
        assert_eq!(s.values(), 512 * 9);
        assert_eq!(s.to_string(), "target,gradient8");
        assert_eq!("none".parse::<Sensors>().unwrap(), Sensors::NONE);
        assert!("gradient8,gradient8".parse::<Sensors>().is_err());
        assert!("smell".parse::<Sensors>().unwrap_err().to_string().contains("unknown sensor `smell`"));
    }
}
