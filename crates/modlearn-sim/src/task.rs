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

/// Why a task's cells do not fit it, and the cell to point at (if any).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskProblem {
    /// What is wrong.
    pub message: String,
    /// The cell it is about.
    pub cell: Option<Pos>,
}

/// Checks the task's cells against the world (SPEC v3 section 13): `reach`
/// needs a goal that is not an obstacle; `shape` needs exactly one target
/// cell per module, connected under the motion model's connectivity and
/// stable under gravity (a cell on the ground or on an obstacle), none on an
/// obstacle; the `target` sensor needs the `shape` task.
pub fn check_task(
    config: &crate::WorldConfig,
    cells: &TaskCells,
    obstacles: &[Pos],
    modules: usize,
) -> Result<(), TaskProblem> {
    let bad = |message: String, cell: Option<Pos>| Err(TaskProblem { message, cell });
    if config.sensors.contains(SensorKind::Target) && config.task != TaskKind::Shape {
        return bad(
            format!(
                "the `target` sensor senses target cells, which only the `shape` task has (this world's task is `{}`)",
                config.task
            ),
            None,
        );
    }
    match config.task {
        TaskKind::Reach => {
            let Some(g) = cells.goal else {
                return bad("the `reach` task needs a goal cell (`*` in the map, or a goal given)".into(), None);
            };
            if g.is_ground() {
                return bad(format!("the goal {g} is inside the ground (y < 0)"), Some(g));
            }
            if obstacles.contains(&g) {
                return bad(format!("the goal {g} is inside an obstacle"), Some(g));
            }
        }
        TaskKind::Shape => {
            let t = &cells.targets;
            if t.len() != modules {
                return bad(
                    format!(
                        "the `shape` task needs one target cell per module: {} target cells for {modules} modules",
                        t.len()
                    ),
                    t.first().copied(),
                );
            }
            if let Some(&p) = t.iter().find(|p| p.is_ground()) {
                return bad(format!("the target cell {p} is inside the ground (y < 0)"), Some(p));
            }
            if let Some(&p) = t.iter().find(|p| obstacles.contains(p)) {
                return bad(format!("the target cell {p} is inside an obstacle"), Some(p));
            }
            let pieces = crate::shape::pieces(t, config.motion);
            if pieces.len() > 1 {
                return bad(
                    format!(
                        "the target shape is disconnected: {} pieces under the {} connectivity of the `{}` model, so no robot can hold it",
                        pieces.len(),
                        crate::connectivity_name(config.motion),
                        config.motion
                    ),
                    Some(pieces[1][0]),
                );
            }
            let stable = t.iter().any(|p| p.y == 0 || obstacles.contains(&Pos::new(p.x, p.y - 1)));
            if !stable {
                return bad(
                    "the target shape is not stable under gravity: none of its cells rests on the ground or an obstacle"
                        .into(),
                    t.first().copied(),
                );
            }
        }
        TaskKind::Locomotion | TaskKind::Tower => {}
    }
    Ok(())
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
