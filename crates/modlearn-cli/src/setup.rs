//! World flags shared by every command, resolved into a world: flag, then
//! scenario header, then the SPEC default.

use anyhow::{Context, Result};
use clap::Args;
use modlearn_sim::{
    DEFAULT_TURNS, DecisionTiming, GroundMode, ModuleOrder, MotionModel, ObservationMode, Pos, Scenario, World,
    WorldConfig, default_shape,
};
use std::path::PathBuf;

/// The world flags.
#[derive(Args, Debug, Clone, Default)]
pub struct WorldArgs {
    /// Number of modules N, in the default start shape (a floor(sqrt N)-high
    /// rectangle on the ground at x = 0) [default: 9, or the scenario's robot; eval: the policy's].
    /// train, eval and run also take a family of sizes: an inclusive range
    /// A..B or a list A,B,C (train draws one per episode; eval and run report each)
    #[arg(long, short = 'n', value_name = "N|A..B|A,B,..", value_parser = parse_sizes_arg)]
    pub modules: Option<Sizes>,
    /// Turns per episode T [default: 50, or the scenario's `turns`]
    #[arg(long, short = 't')]
    pub turns: Option<u32>,
    /// Motion model: `free` (Moore-connected "dots", the paper's) or `sliding`
    /// (sliding squares) [default: free, or the scenario's]
    #[arg(long)]
    pub motion: Option<MotionModel>,
    /// Module order within a turn: random (new each turn), fixed (by id),
    /// per-episode [default: random]
    #[arg(long)]
    pub order: Option<ModuleOrder>,
    /// Observation encoding: binary (256) or ternary (6561) [default: binary
    /// without obstacles, ternary with]
    #[arg(long)]
    pub observation: Option<ObservationMode>,
    /// Whether modules feel the ground: solid (reads as occupied) or hidden
    /// (reads as empty) [default: solid]
    #[arg(long)]
    pub ground: Option<GroundMode>,
    /// Decision timing: sequential (each module observes just before it acts,
    /// seeing the moves made earlier in the turn; the paper's) or turn-start
    /// (all observe and choose at the turn's start, then the moves execute in
    /// the turn's order; the Python Parallel environment's) [default:
    /// sequential, or the scenario's; eval: the policy's]
    #[arg(long)]
    pub timing: Option<DecisionTiming>,
    /// Scenario file: an ASCII map (`o` module, `#` obstacle, `.` empty, last
    /// line on the ground) with optional `key = value` header lines. train,
    /// eval and run take several (repeat the flag) and folders (every `*.txt`
    /// file in it, sorted by name): a world family, every scenario × every
    /// --modules size (docs/families.md)
    #[arg(long, value_name = "FILE|DIR")]
    pub scenario: Vec<PathBuf>,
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

pub fn parse_sizes_arg(s: &str) -> Result<Sizes, String> {
    Ok(Sizes { text: s.trim().to_string(), sizes: modlearn_learn::parse_sizes(s)? })
}

/// A resolved world description.
#[derive(Debug, Clone)]
pub struct Resolved {
    pub config: WorldConfig,
    pub obstacles: Vec<Pos>,
    pub shape: Vec<Pos>,
}

impl Resolved {
    pub fn world(&self) -> Result<World> {
        crate::limits::check_world(&self.config, &self.obstacles, &self.shape)?;
        World::new(self.config, &self.obstacles, &self.shape).context("the start configuration is impossible")
    }
}

/// Reads and parses a scenario file.
pub fn read_scenario(path: &std::path::Path) -> Result<Scenario> {
    let text = crate::limits::read_text(path, "scenario")?;
    Ok(Scenario::parse(&path.display().to_string(), &text)?)
}

impl WorldArgs {
    /// The one world of the flags; a family (several scenarios, a folder, a
    /// range or list of sizes) is refused.
    pub fn resolve(&self) -> Result<Resolved> {
        anyhow::ensure!(
            !self.is_family(),
            "this command takes one world: give at most one --scenario FILE and one --modules N \
             (train, eval and run take families)"
        );
        let scenario = match self.scenario.first() {
            Some(path) => Some(read_scenario(path)?),
            None => None,
        };
        self.resolve_parsed(scenario.as_ref(), self.modules.as_ref().map(|m| m.sizes[0]), self.observation, true)
    }

    /// The world of scenario `sc` (already read) with `modules` modules and
    /// the given observation mode, every other setting from the flags; `note`
    /// prints that a default shape replaces the scenario's drawn robot.
    pub fn resolve_parsed(
        &self,
        sc: Option<&Scenario>,
        modules: Option<usize>,
        observation: Option<ObservationMode>,
        note: bool,
    ) -> Result<Resolved> {
        let motion = self.motion.or(sc.and_then(|s| s.motion)).unwrap_or_default();
        let obstacles = sc.map(|s| s.obstacles.clone()).unwrap_or_default();
        let observation = observation
            .or(sc.and_then(|s| s.observation))
            .unwrap_or(ObservationMode::default_for(!obstacles.is_empty()));
        let config = WorldConfig {
            motion,
            observation,
            ground: self.ground.or(sc.and_then(|s| s.ground)).unwrap_or_default(),
            order: self.order.or(sc.and_then(|s| s.order)).unwrap_or_default(),
            turns: self.turns.or(sc.and_then(|s| s.turns)).unwrap_or(DEFAULT_TURNS),
            timing: self.timing.or(sc.and_then(|s| s.timing)).unwrap_or_default(),
        };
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
                crate::limits::check_default_world(&config, &obstacles, n, origin)?;
                default_shape(n, origin)
            }
            (None, Some(s)) => {
                s.check_connected(motion)?;
                s.modules.clone()
            }
            (None, None) => default_shape(9, Pos::new(0, 0)),
        };
        Ok(Resolved { config, obstacles, shape })
    }
}
