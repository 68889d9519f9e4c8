//! World families (SPEC v2 section 8): a run that trains on a list of worlds.
//!
//! A [`WorldFamily`] is a list of worlds (scenarios, robot sizes, or both)
//! that share every setting of [`WorldConfig`], the observation encoding
//! above all. Before each episode the [`crate::Trainer`] draws one member
//! uniformly with the run's generator (one `below(len)` draw, before the start
//! permutation), so a run stays a pure function of its config and seed. A
//! family of one world is that world: no draw is made, so its run is the
//! single-world run bit for bit.
//!
//! Every member's [`World`] is built once, when the trainer starts, and moved
//! in and out of the trainer's slot ([`FamilyWorlds`]): an episode on a family
//! allocates nothing that an episode on one world does not.

use modlearn_sim::{ObservationMode, Scenario, SimRng, World, WorldConfig, below};
use serde::{Deserialize, Serialize};

use crate::baseline::Baseline;
use crate::error::LearnError;
use crate::gaps::LearnerState;
use crate::world_spec::WorldSpec;

/// The most worlds a family may list.
pub const MAX_FAMILY: usize = 4096;

/// One world of a family: its spec, and the scenario it came from (a file's
/// name as given, for reports; `None` for the default flat world).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FamilyWorld {
    /// The scenario's name, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// The world.
    pub spec: WorldSpec,
}

impl FamilyWorld {
    /// A short label: `scenario × N modules`, or `flat × N modules`.
    pub fn label(&self) -> String {
        format!("{} × {} modules", self.scenario.as_deref().unwrap_or("flat ground"), self.spec.modules())
    }
}

/// A list of worlds to train on, all with the same settings. Drawing is
/// uniform over the list, so a world listed twice is drawn twice as often.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct WorldFamily {
    worlds: Vec<FamilyWorld>,
}

fn bad(msg: impl Into<String>) -> LearnError {
    LearnError::BadFamily(msg.into())
}

/// The first setting in which two world configs differ: `(name, a, b)`.
fn first_difference(a: &WorldConfig, b: &WorldConfig) -> Option<(&'static str, String, String)> {
    let pairs = [
        ("motion", a.motion.name(), b.motion.name()),
        ("observation", a.observation.name(), b.observation.name()),
        ("ground", a.ground.name(), b.ground.name()),
        ("order", a.order.name(), b.order.name()),
        ("timing", a.timing.name(), b.timing.name()),
    ];
    if let Some((k, x, y)) = pairs.into_iter().find(|(_, x, y)| x != y) {
        return Some((k, x.to_string(), y.to_string()));
    }
    (a.turns != b.turns).then(|| ("turns", a.turns.to_string(), b.turns.to_string()))
}

impl WorldFamily {
    /// A family of the given worlds. Refused if it is empty, longer than
    /// [`MAX_FAMILY`], or if two worlds differ in a setting (the error names
    /// both worlds and the setting).
    pub fn new(worlds: Vec<FamilyWorld>) -> Result<WorldFamily, LearnError> {
        let Some(first) = worlds.first() else { return Err(bad("a family needs at least one world")) };
        if worlds.len() > MAX_FAMILY {
            return Err(bad(format!("{} worlds: a family holds at most {MAX_FAMILY}", worlds.len())));
        }
        for w in &worlds[1..] {
            if let Some((key, x, y)) = first_difference(&first.spec.config, &w.spec.config) {
                return Err(bad(format!(
                    "every world of a family must have the same settings, but {} has {key} = {x} and {} has {key} = {y} \
                     (set it for all with --{key}, or `{key} = ...` in [world])",
                    first.label(),
                    w.label()
                )));
            }
        }
        Ok(WorldFamily { worlds })
    }

    /// The family of one world.
    pub fn single(spec: WorldSpec) -> WorldFamily {
        WorldFamily { worlds: vec![FamilyWorld { scenario: None, spec }] }
    }

    /// The worlds, in order.
    pub fn worlds(&self) -> &[FamilyWorld] {
        &self.worlds
    }

    /// How many worlds.
    pub fn len(&self) -> usize {
        self.worlds.len()
    }

    /// Whether it holds no world (never, for a family made by [`WorldFamily::new`]).
    pub fn is_empty(&self) -> bool {
        self.worlds.is_empty()
    }

    /// The settings every world shares.
    pub fn config(&self) -> &WorldConfig {
        &self.worlds[0].spec.config
    }

    /// The index of the first of the largest robots: the world DGAPS and
    /// Q-learning size their tables by (a smaller world uses the first `N`).
    pub fn largest(&self) -> usize {
        let max = self.max_modules();
        self.worlds.iter().position(|w| w.spec.modules() == max).unwrap_or(0)
    }

    /// The largest robot's size.
    pub fn max_modules(&self) -> usize {
        self.worlds.iter().map(|w| w.spec.modules()).max().unwrap_or(0)
    }

    /// The distinct robot sizes, increasing.
    pub fn sizes(&self) -> Vec<usize> {
        let mut s: Vec<usize> = self.worlds.iter().map(|w| w.spec.modules()).collect();
        s.sort_unstable();
        s.dedup();
        s
    }

    /// Builds every world (of `modules` modules if given, as IGAPS stages do),
    /// so that a bad world fails before training.
    pub fn build_all(&self, modules: Option<usize>) -> Result<Vec<World>, LearnError> {
        self.worlds.iter().map(|w| w.spec.build(modules).map_err(|e| bad(format!("{}: {e}", w.label())))).collect()
    }
}

/// The observation encoding of a family (SPEC sections 3 and 8): the one
/// given; else the one the scenarios' `observation` headers name (they must
/// agree); else ternary if any world has obstacles, binary if none has.
/// `scenarios` are `(name, scenario)`, one for each scenario of the family
/// (flat ground without a scenario has no header and no obstacles).
pub fn family_observation(
    given: Option<ObservationMode>,
    scenarios: &[(&str, &Scenario)],
) -> Result<ObservationMode, LearnError> {
    if let Some(mode) = given {
        return Ok(mode);
    }
    let mut named: Option<(&str, ObservationMode)> = None;
    for &(name, sc) in scenarios {
        if let Some(mode) = sc.observation {
            match named {
                Some((first, m)) if m != mode => {
                    return Err(bad(format!(
                        "{first} asks for {m} observations and {name} for {mode}; a family has one encoding \
                         (set it with --observation)"
                    )));
                }
                Some(_) => {}
                None => named = Some((name, mode)),
            }
        }
    }
    if let Some((_, mode)) = named {
        return Ok(mode);
    }
    let any_obstacles = scenarios.iter().any(|(_, sc)| !sc.obstacles.is_empty());
    Ok(ObservationMode::default_for(any_obstacles))
}

/// Robot sizes as the command line and configs write them: `9`, an inclusive
/// range `4..25` (or `4..=25`), or a list `4,9,16`. Zero, empty ranges and
/// more than [`MAX_FAMILY`] sizes are refused.
pub fn parse_sizes(s: &str) -> Result<Vec<usize>, String> {
    let t = s.trim();
    let bad = || format!("`{s}` is not a robot size, range or list (write 9, 4..25 or 4,9,16)");
    let number = |x: &str| x.trim().parse::<usize>().map_err(|_| bad());
    let sizes: Vec<usize> = if let Some((a, b)) = t.split_once("..") {
        let b = b.strip_prefix('=').unwrap_or(b);
        let (a, b) = (number(a)?, number(b)?);
        if b < a {
            return Err(format!("`{s}` is an empty range of robot sizes ({b} < {a})"));
        }
        if b - a >= MAX_FAMILY {
            return Err(format!("`{s}` holds {} sizes; a family holds at most {MAX_FAMILY} worlds", b - a + 1));
        }
        (a..=b).collect()
    } else {
        t.split(',').map(number).collect::<Result<_, _>>()?
    };
    if sizes.contains(&0) {
        return Err(format!("`{s}`: the number of modules must be at least 1"));
    }
    if sizes.len() > MAX_FAMILY {
        return Err(format!("`{s}` holds {} sizes; a family holds at most {MAX_FAMILY} worlds", sizes.len()));
    }
    Ok(sizes)
}

/// The family state of a [`crate::Checkpoint`]: the family and the member of
/// the last episode.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FamilyCheckpoint {
    /// The family.
    pub worlds: WorldFamily,
    /// The index of the last episode's world.
    pub current: usize,
    /// With `baseline_scope = world`: each world's baselines (one per table),
    /// as `[mean as f64::to_bits, count]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub baselines: Vec<Vec<[u64; 2]>>,
}

/// Every member's world, built once: the current one lives in the trainer's
/// world slot, the others are parked here, and [`FamilyWorlds::draw`] swaps
/// them (moves, no allocation).
#[derive(Clone, Debug)]
pub(crate) struct FamilyWorlds {
    family: WorldFamily,
    /// The member whose spec the trainer holds (the largest robot).
    home: usize,
    /// The member in the trainer's slot.
    current: usize,
    /// Every other member's world; `None` at `current`.
    parked: Vec<Option<World>>,
    /// With `baseline_scope = world`: each world's baselines, one per table.
    baselines: Vec<Vec<Baseline>>,
}

impl FamilyWorlds {
    /// The worlds of a family of at least two members, with `world` (the
    /// trainer's slot) given member `home`, of `modules` modules if given.
    pub(crate) fn new(
        family: WorldFamily,
        home: usize,
        world: &mut World,
        modules: Option<usize>,
    ) -> Result<FamilyWorlds, LearnError> {
        let mut f = FamilyWorlds { family, home, current: home, parked: Vec::new(), baselines: Vec::new() };
        f.rebuild(world, modules)?;
        Ok(f)
    }

    /// The family.
    pub(crate) fn family(&self) -> &WorldFamily {
        &self.family
    }

    /// The member in the trainer's slot.
    pub(crate) fn current(&self) -> usize {
        self.current
    }

    /// Builds every member again (an IGAPS stage's size, or a resume): the
    /// home member into `world`, the others parked.
    pub(crate) fn rebuild(&mut self, world: &mut World, modules: Option<usize>) -> Result<(), LearnError> {
        let mut all = self.family.build_all(modules)?;
        std::mem::swap(world, &mut all[self.home]);
        self.parked = all.into_iter().map(Some).collect();
        self.parked[self.home] = None;
        self.current = self.home;
        Ok(())
    }

    /// Moves member `i` into `world` (and the current one out).
    pub(crate) fn enter(&mut self, i: usize, world: &mut World) {
        if i != self.current {
            let next = self.parked[i].take().expect("every member but the current one is parked");
            self.parked[self.current] = Some(std::mem::replace(world, next));
            self.current = i;
        }
    }

    /// Keeps one baseline per world for learners of `tables` tables.
    pub(crate) fn with_world_baselines(mut self, tables: usize) -> FamilyWorlds {
        self.baselines = vec![vec![Baseline::default(); tables]; self.family.len()];
        self
    }

    /// Every world's baselines, for a checkpoint (empty with one baseline for the run).
    pub(crate) fn baseline_bits(&self) -> Vec<Vec<[u64; 2]>> {
        self.baselines.iter().map(|w| w.iter().map(|b| [b.mean.to_bits(), b.count]).collect()).collect()
    }

    /// Restores every world's baselines from a checkpoint's bits.
    pub(crate) fn set_baseline_bits(&mut self, bits: &[Vec<[u64; 2]>]) -> Result<(), LearnError> {
        let fits =
            bits.len() == self.baselines.len() && bits.iter().zip(&self.baselines).all(|(b, w)| b.len() == w.len());
        if !fits {
            return Err(LearnError::BadCheckpoint("its per-world baselines do not fit the family".to_string()));
        }
        self.baselines = bits
            .iter()
            .map(|w| w.iter().map(|b| Baseline { mean: f64::from_bits(b[0]), count: b[1] }).collect())
            .collect();
        if self.baselines.iter().flatten().any(|b| !b.mean.is_finite()) {
            return Err(LearnError::BadCheckpoint("a per-world baseline is not finite".to_string()));
        }
        Ok(())
    }

    /// Before an episode: the current world's baselines into the learner's states.
    #[inline]
    pub(crate) fn load_baselines(&self, states: &mut [LearnerState]) {
        if let Some(own) = self.baselines.get(self.current) {
            for (s, b) in states.iter_mut().zip(own) {
                s.baseline = *b;
            }
        }
    }

    /// After an episode's update: the learner's baselines back to the current world.
    #[inline]
    pub(crate) fn store_baselines(&mut self, states: &[LearnerState]) {
        if let Some(own) = self.baselines.get_mut(self.current) {
            for (b, s) in own.iter_mut().zip(states) {
                *b = s.baseline;
            }
        }
    }

    /// Draws the next episode's world uniformly with the run's generator (one
    /// draw) and moves it into `world`.
    #[inline]
    pub(crate) fn draw(&mut self, world: &mut World, rng: &mut SimRng) {
        let i = below(rng, self.parked.len() as u32) as usize;
        self.enter(i, world);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_sizes("9"), Ok(vec![9]));
        assert_eq!(parse_sizes("4..6"), Ok(vec![4, 5, 6]));
        assert_eq!(parse_sizes("4..=6"), Ok(vec![4, 5, 6]));
        assert_eq!(parse_sizes(" 4, 9,16 "), Ok(vec![4, 9, 16]));
        for bad in ["", "0", "a", "6..4", "1..0", "3,0", "1..100000", "4..x"] {
            assert!(parse_sizes(bad).is_err(), "{bad}");
        }
    }
}
