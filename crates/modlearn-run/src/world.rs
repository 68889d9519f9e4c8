//! The world options every front end takes ([`WorldOptions`]: the world
//! flags, the `[world]` table of a config file, the world keyword arguments
//! of the Python package), and one world resolved from them: option, then
//! scenario header, then the SPEC default.

use anyhow::{Context, Result};
use clap::Args;
use modlearn_sim::{
    DEFAULT_TURNS, DecisionTiming, GroundMode, ModuleOrder, MotionModel, ObservationMode, Pos, Scenario, Sensors,
    TaskCells, TaskKind, World, WorldConfig, default_shape,
};
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::path::{Path, PathBuf};

use crate::checks::{check_default_world, check_world};

/// The world options. As flags: `--modules`, `--turns`, `--motion`, …; in a
/// config file: the `[world]` table (unknown keys refused); in Python: the
/// world keyword arguments ([`WorldOptions::set`]).
#[derive(Args, Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldOptions {
    /// Number of modules N, in the default start shape (a floor(sqrt N)-high
    /// rectangle on the ground at x = 0) [default: 9, or the scenario's robot; eval: the policy's].
    /// train, eval and run also take a family of sizes: an inclusive range
    /// A..B or a list A,B,C (train draws one per episode; eval and run report each)
    #[arg(long, short = 'n', value_name = "N|A..B|A,B,..", value_parser = parse_sizes_arg, allow_hyphen_values = true)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modules: Option<Sizes>,
    /// Turns per episode T [default: 50, or the scenario's `turns`]
    #[arg(long, short = 't', value_parser = parse_turns, allow_hyphen_values = true)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turns: Option<u32>,
    /// Motion model: `free` (Moore-connected "dots", the paper's) or `sliding`
    /// (sliding squares) [default: free, or the scenario's]
    #[arg(long)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionModel>,
    /// Module order within a turn: random (new each turn), fixed (by id),
    /// per-episode [default: random]
    #[arg(long)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order: Option<ModuleOrder>,
    /// Observation encoding: binary (256) or ternary (6561) [default: binary
    /// without obstacles, ternary with]
    #[arg(long)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observation: Option<ObservationMode>,
    /// Whether modules feel the ground: solid (reads as occupied) or hidden
    /// (reads as empty) [default: solid]
    #[arg(long)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundMode>,
    /// Decision timing: sequential (each module observes just before it acts,
    /// seeing the moves made earlier in the turn; the paper's) or turn-start
    /// (all observe and choose at the turn's start, then the moves execute in
    /// the turn's order; the Python Parallel environment's) [default:
    /// sequential, or the scenario's; eval: the policy's]
    #[arg(long)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<DecisionTiming>,
    /// Scenario file: an ASCII map (`o` module, `#` obstacle, `.` empty, last
    /// line on the ground) with optional `key = value` header lines. train,
    /// eval and run take several (repeat the flag) and folders (every `*.txt`
    /// file in it, sorted by name): a world family, every scenario × every
    /// --modules size (docs/families.md)
    #[arg(long, value_name = "FILE|DIR")]
    #[serde(with = "one_or_many", skip_serializing_if = "Vec::is_empty")]
    pub scenario: Vec<PathBuf>,
    /// Task (SPEC v3 section 13; docs/tasks.md): locomotion (walk east, the
    /// paper's), tower (build up: R = H(T) − H(0)), reach (a module on the
    /// goal cell, `*` in the map or --goal; the episode ends there) or shape
    /// (every module on a target cell, `+`/`@` in the map; the episode ends
    /// there) [default: the scenario's `task`; reach if its map has a goal,
    /// shape if it has targets; else locomotion]
    #[arg(long)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub task: Option<TaskKind>,
    /// Sensors, folded into the observation in the order listed: gradient8
    /// (the neighbour, of 8, where the task's field is lowest, or here: ×9
    /// observations), gradient4 (of the 4 edge neighbours: ×5), target (which
    /// of the 8 neighbours and the own cell are target cells; shape only:
    /// ×512); e.g. `gradient8` or `target,gradient8` [default: none, or the scenario's]
    #[arg(long, value_name = "LIST")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensors: Option<Sensors>,
    /// The goal cell of the reach task, `X,Y` (in place of a map's `*`)
    #[arg(long, value_name = "X,Y", value_parser = parse_cell, allow_hyphen_values = true)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal: Option<Pos>,
}

/// Parses a cell `X,Y`.
pub fn parse_cell(s: &str) -> Result<Pos, String> {
    let bad = || format!("`{s}` is not a cell (write X,Y, e.g. 12,0)");
    let (x, y) = s.split_once(',').ok_or_else(bad)?;
    Ok(Pos::new(x.trim().parse().map_err(|_| bad())?, y.trim().parse().map_err(|_| bad())?))
}

/// What kind of value a world option takes (for the Python package's checks).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorldKey {
    /// A whole number (or, for `modules`, a family's sizes).
    UInt,
    /// One of a few names.
    Choice(&'static [&'static str]),
    /// A scenario: a path, or (Python) the map's text.
    Scenario,
    /// Text in the flag's syntax (`gradient8,target`; `12,0`).
    Text,
}

impl WorldOptions {
    /// Every world option's key and kind, in flag order.
    pub const KEYS: &'static [(&'static str, WorldKey)] = &[
        ("modules", WorldKey::UInt),
        ("turns", WorldKey::UInt),
        ("motion", WorldKey::Choice(MotionModel::NAMES)),
        ("order", WorldKey::Choice(ModuleOrder::NAMES)),
        ("observation", WorldKey::Choice(ObservationMode::NAMES)),
        ("ground", WorldKey::Choice(GroundMode::NAMES)),
        ("timing", WorldKey::Choice(DecisionTiming::NAMES)),
        ("scenario", WorldKey::Scenario),
        ("task", WorldKey::Choice(TaskKind::NAMES)),
        ("sensors", WorldKey::Text),
        ("goal", WorldKey::Text),
    ];

    /// Sets one option from its text, as the flag would take it (`modules`
    /// as `9`, `4..25` or `4,9`; a scenario as a path).
    pub fn set(&mut self, key: &str, text: &str) -> Result<()> {
        fn named<T: std::str::FromStr>(text: &str) -> Result<Option<T>>
        where
            T::Err: std::error::Error + Send + Sync + 'static,
        {
            Ok(Some(text.parse::<T>()?))
        }
        match key {
            "modules" => self.modules = Some(parse_sizes_arg(text).map_err(anyhow::Error::msg)?),
            "turns" => self.turns = Some(parse_turns(text).map_err(anyhow::Error::msg)?),
            "motion" => self.motion = named(text)?,
            "order" => self.order = named(text)?,
            "observation" => self.observation = named(text)?,
            "ground" => self.ground = named(text)?,
            "timing" => self.timing = named(text)?,
            "scenario" => self.scenario.push(PathBuf::from(text)),
            "task" => self.task = named(text)?,
            "sensors" => self.sensors = named(text)?,
            "goal" => self.goal = Some(parse_cell(text).map_err(anyhow::Error::msg)?),
            _ => anyhow::bail!("unknown world option `{key}`"),
        }
        Ok(())
    }

    /// The options set in `self`, and where unset, those of `under` (flags
    /// over a config file's `[world]`); the scenarios are `self`'s if it
    /// names any, else `under`'s.
    pub fn over(&self, under: &WorldOptions) -> WorldOptions {
        WorldOptions {
            modules: self.modules.clone().or(under.modules.clone()),
            turns: self.turns.or(under.turns),
            motion: self.motion.or(under.motion),
            order: self.order.or(under.order),
            observation: self.observation.or(under.observation),
            ground: self.ground.or(under.ground),
            timing: self.timing.or(under.timing),
            scenario: if self.scenario.is_empty() { under.scenario.clone() } else { self.scenario.clone() },
            task: self.task.or(under.task),
            sensors: self.sensors.or(under.sensors),
            goal: self.goal.or(under.goal),
        }
    }

    /// The options of a resolved world with every setting explicit (for a
    /// run's written config).
    pub fn explicit(config: &WorldConfig, modules: Option<Sizes>, scenario: Vec<PathBuf>) -> WorldOptions {
        // The task and sensors only when they are not the defaults, so that
        // a locomotion run's config.toml keeps its bytes.
        WorldOptions {
            modules,
            turns: Some(config.turns),
            motion: Some(config.motion),
            order: Some(config.order),
            observation: Some(config.observation),
            ground: Some(config.ground),
            timing: Some(config.timing),
            scenario,
            task: (!config.task.is_locomotion()).then_some(config.task),
            sensors: (!config.sensors.is_empty()).then_some(config.sensors),
            goal: None,
        }
    }
}

/// Robot sizes as given: one size, an inclusive range `A..B`, or a list `A,B,C`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sizes {
    /// The text as written (`9`, `4..25`, `4,9,16`), kept for config files.
    pub text: String,
    /// The sizes, in order.
    pub sizes: Vec<usize>,
}

impl Sizes {
    /// One size.
    pub fn one(n: usize) -> Sizes {
        Sizes { text: n.to_string(), sizes: vec![n] }
    }

    /// The size, if this is one size written as one number (not a range or a list).
    pub fn single(&self) -> Option<usize> {
        (self.sizes.len() == 1 && !self.text.contains("..") && !self.text.contains(',')).then(|| self.sizes[0])
    }
}

/// Parses `--modules`: one size, a range `A..B` or a list `A,B,C`.
pub fn parse_sizes_arg(s: &str) -> Result<Sizes, String> {
    Ok(Sizes { text: s.trim().to_string(), sizes: modlearn_learn::parse_sizes(s)? })
}

/// Parses `--turns` (so that `-3` reaches this check, not the flag parser).
pub fn parse_turns(s: &str) -> Result<u32, String> {
    s.trim().parse::<u32>().map_err(|_| format!("`{s}` is not a number of turns (a whole number from 1)"))
}

/// A scenario's text and the name its messages give it (a file's path, or
/// `<scenario>` for a map given as text).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioSource {
    /// The name, for messages.
    pub name: String,
    /// The map and its header.
    pub text: String,
}

impl ScenarioSource {
    /// Reads a scenario file within the memory limit.
    pub fn read(path: &Path) -> Result<ScenarioSource> {
        Ok(ScenarioSource { name: path.display().to_string(), text: crate::budget::read_text(path, "scenario")? })
    }

    /// Parses it; errors name the source, line and column.
    pub fn parse(&self) -> Result<Scenario> {
        Ok(Scenario::parse(&self.name, &self.text)?)
    }
}

/// Reads and parses a scenario file.
pub fn read_scenario(path: &Path) -> Result<Scenario> {
    ScenarioSource::read(path)?.parse()
}

/// A resolved world: its settings, obstacles, task cells and start cells.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedWorld {
    /// The settings.
    pub config: WorldConfig,
    /// The obstacles.
    pub obstacles: Vec<Pos>,
    /// The task's cells (goal, targets).
    pub cells: TaskCells,
    /// The robot's start cells.
    pub shape: Vec<Pos>,
}

impl ResolvedWorld {
    /// Builds it, within the caps and the memory limit.
    pub fn world(&self) -> Result<World> {
        check_world(&self.config, &self.obstacles, &self.shape)?;
        World::with_task(self.config, &self.obstacles, &self.cells, &self.shape)
            .context("the start configuration is impossible")
    }
}

impl WorldOptions {
    /// The one world of these options with the scenario `sc` (already read,
    /// if any); a family (several scenarios, a folder, a range or list of
    /// sizes) is refused.
    pub fn resolve_one(&self, sc: Option<&ScenarioSource>) -> Result<ResolvedWorld> {
        anyhow::ensure!(
            !self.is_family(),
            "this command takes one world: give at most one --scenario FILE and one --modules N \
             (train, eval and run take families)"
        );
        let scenario = match sc {
            Some(s) => Some(s.parse()?),
            None => None,
        };
        self.resolve_parsed(scenario.as_ref(), self.modules.as_ref().map(|m| m.sizes[0]), self.observation, true)
    }

    /// The one world of these options, its scenario (if any) read from its file.
    pub fn resolve(&self) -> Result<ResolvedWorld> {
        anyhow::ensure!(
            !self.is_family(),
            "this command takes one world: give at most one --scenario FILE and one --modules N \
             (train, eval and run take families)"
        );
        let source = match self.scenario.first() {
            Some(path) => Some(ScenarioSource::read(path)?),
            None => None,
        };
        self.resolve_one(source.as_ref())
    }

    /// The world of scenario `sc` (already parsed) with `modules` modules and
    /// the given observation mode, every other setting from the options;
    /// `note` prints that a default shape replaces the scenario's drawn robot.
    pub fn resolve_parsed(
        &self,
        sc: Option<&Scenario>,
        modules: Option<usize>,
        observation: Option<ObservationMode>,
        note: bool,
    ) -> Result<ResolvedWorld> {
        let motion = self.motion.or(sc.and_then(|s| s.motion)).unwrap_or_default();
        let obstacles = sc.map(|s| s.obstacles.clone()).unwrap_or_default();
        let observation = observation
            .or(sc.and_then(|s| s.observation))
            .unwrap_or(ObservationMode::default_for(!obstacles.is_empty()));
        let mut cells = TaskCells {
            goal: self.goal.or(sc.and_then(|s| s.goal)),
            targets: sc.map(|s| s.targets.clone()).unwrap_or_default(),
        };
        // A map with a goal is a reach course, one with targets a shape to form.
        let inferred = if cells.goal.is_some() {
            TaskKind::Reach
        } else if !cells.targets.is_empty() {
            TaskKind::Shape
        } else {
            TaskKind::Locomotion
        };
        let config = WorldConfig {
            motion,
            observation,
            ground: self.ground.or(sc.and_then(|s| s.ground)).unwrap_or_default(),
            order: self.order.or(sc.and_then(|s| s.order)).unwrap_or_default(),
            turns: self.turns.or(sc.and_then(|s| s.turns)).unwrap_or(DEFAULT_TURNS),
            timing: self.timing.or(sc.and_then(|s| s.timing)).unwrap_or_default(),
            task: self.task.or(sc.and_then(|s| s.task)).unwrap_or(inferred),
            sensors: self.sensors.or(sc.and_then(|s| s.sensors)).unwrap_or_default(),
        };
        // Cells the task does not use are left out (a reach course run for locomotion).
        if config.task != TaskKind::Reach {
            cells.goal = None;
        }
        if config.task != TaskKind::Shape {
            cells.targets.clear();
        }
        anyhow::ensure!(config.turns > 0, "the number of turns must be at least 1");
        let shape = match (modules, sc) {
            (Some(n), _) => {
                anyhow::ensure!(n > 0, "the number of modules must be at least 1, not {n}");
                if let Some(s) = sc.filter(|s| note && !s.modules.is_empty() && s.modules.len() != n) {
                    eprintln!(
                        "note: {n} modules in the default start shape replace the scenario's robot of {}",
                        s.modules.len()
                    );
                }
                let origin =
                    sc.and_then(|s| s.modules.iter().map(|p| p.x).min()).map(|x| Pos::new(x, 0)).unwrap_or_default();
                check_default_world(&config, &obstacles, n, origin)?;
                default_shape(n, origin)
            }
            (None, Some(s)) => {
                s.check_connected(motion)?;
                s.modules.clone()
            }
            (None, None) => default_shape(9, Pos::new(0, 0)),
        };
        match sc {
            Some(s) => s.check_task(&config, &cells, shape.len())?,
            None => modlearn_sim::check_task(&config, &cells, &obstacles, shape.len())
                .map_err(|e| anyhow::anyhow!("{}", e.message))?,
        }
        Ok(ResolvedWorld { config, obstacles, cells, shape })
    }
}

/// `[world] modules`: one size (`9`), or a family's sizes as text (`"4..25"`,
/// `"4,9,16"`) or a list (`[4, 9, 16]`).
impl Serialize for Sizes {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.single() {
            Some(n) => s.serialize_u64(n as u64),
            None => s.serialize_str(&self.text),
        }
    }
}

impl<'de> Deserialize<'de> for Sizes {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Sizes, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Sizes;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a robot size (9), a range of sizes (\"4..25\") or a list of sizes ([4, 9, 16])")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Sizes, E> {
                let n = usize::try_from(v).ok().filter(|&n| n > 0);
                n.map(Sizes::one).ok_or_else(|| E::custom(format!("{v} is not a robot size (at least 1 module)")))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Sizes, E> {
                self.visit_i64(i64::try_from(v).unwrap_or(-1))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Sizes, E> {
                parse_sizes_arg(v).map_err(E::custom)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Sizes, A::Error> {
                let mut sizes: Vec<usize> = Vec::new();
                while let Some(n) = seq.next_element::<usize>()? {
                    sizes.push(n);
                }
                let text = sizes.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(",");
                parse_sizes_arg(&text).map_err(de::Error::custom)
            }
        }
        d.deserialize_any(V)
    }
}

/// `[world] scenario`: one file (`"course.txt"`) or a list (`["a.txt", "dir"]`).
mod one_or_many {
    use super::*;

    pub fn serialize<S: Serializer>(v: &[PathBuf], s: S) -> Result<S::Ok, S::Error> {
        match v {
            [one] => one.serialize(s),
            many => many.serialize(s),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<PathBuf>, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vec<PathBuf>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a scenario file or folder (\"course.txt\") or a list of them ([\"a.txt\", \"courses\"])")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Vec<PathBuf>, E> {
                Ok(vec![PathBuf::from(v)])
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<PathBuf>, A::Error> {
                let mut v = Vec::new();
                while let Some(p) = seq.next_element::<PathBuf>()? {
                    v.push(p);
                }
                if v.is_empty() {
                    return Err(de::Error::custom("an empty list of scenarios (leave `scenario` out for flat ground)"));
                }
                Ok(v)
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[derive(clap::Parser)]
    struct Flags {
        #[command(flatten)]
        world: WorldOptions,
    }

    /// The keys the Python package checks are the flags and the TOML keys.
    #[test]
    fn the_keys_are_the_flags_and_the_toml_keys() {
        let cmd = Flags::command();
        let flags: Vec<String> = cmd.get_arguments().filter_map(|a| a.get_long().map(str::to_string)).collect();
        let keys: Vec<String> = WorldOptions::KEYS.iter().map(|k| k.0.to_string()).collect();
        assert_eq!(flags, keys);
        let mut all = WorldOptions::default();
        for (k, _) in WorldOptions::KEYS {
            let text = match *k {
                "modules" => "4..6",
                "turns" => "30",
                "scenario" => "a.txt",
                "motion" => "sliding",
                "order" => "fixed",
                "observation" => "ternary",
                "ground" => "hidden",
                "timing" => "turn-start",
                "task" => "reach",
                "sensors" => "gradient8",
                "goal" => "3,1",
                _ => unreachable!(),
            };
            all.set(k, text).unwrap();
        }
        let table = toml::Value::try_from(&all).unwrap();
        let mut toml_keys: Vec<&String> = table.as_table().unwrap().keys().collect();
        toml_keys.sort();
        let mut sorted = keys.iter().collect::<Vec<_>>();
        sorted.sort();
        assert_eq!(toml_keys, sorted);
        assert!(all.clone().set("motion", "flying").unwrap_err().to_string().contains("unknown motion model `flying`"));
    }

    #[test]
    fn sizes_and_scenarios_read_from_toml() {
        let w: WorldOptions = toml::from_str("modules = 9\nscenario = \"a.txt\"").unwrap();
        assert_eq!((w.modules.as_ref().and_then(Sizes::single), w.scenario.len()), (Some(9), 1));
        assert_eq!(toml::to_string(&w).unwrap(), "modules = 9\nscenario = \"a.txt\"\n");
        let w: WorldOptions = toml::from_str("modules = \"4..6\"\nscenario = [\"a.txt\", \"b\"]").unwrap();
        assert_eq!(w.modules.as_ref().unwrap().sizes, vec![4, 5, 6]);
        assert_eq!(toml::to_string(&w).unwrap(), "modules = \"4..6\"\nscenario = [\"a.txt\", \"b\"]\n");
        let w: WorldOptions = toml::from_str("modules = [4, 9]\nscenario = \"a\"").unwrap();
        assert_eq!(w.modules.unwrap().sizes, vec![4, 9]);
        for bad in
            ["modules = 0\nscenario = \"a\"", "modules = \"3..1\"\nscenario = \"a\"", "modules = 9\nscenario = []"]
        {
            assert!(toml::from_str::<WorldOptions>(bad).is_err(), "{bad}");
        }
    }
}
