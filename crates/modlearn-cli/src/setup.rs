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
    /// rectangle on the ground at x = 0) [default: 9, or the scenario's robot; eval:
    /// the policy's]
    #[arg(long, short = 'n')]
    pub modules: Option<usize>,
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
    /// line on the ground) with optional `key = value` header lines
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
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

impl WorldArgs {
    pub fn resolve(&self) -> Result<Resolved> {
        let scenario = match &self.scenario {
            Some(path) => {
                let text = crate::limits::read_text(path, "scenario")?;
                Some(Scenario::parse(&path.display().to_string(), &text)?)
            }
            None => None,
        };
        let sc = scenario.as_ref();
        let motion = self.motion.or(sc.and_then(|s| s.motion)).unwrap_or_default();
        let obstacles = sc.map(|s| s.obstacles.clone()).unwrap_or_default();
        let observation = self
            .observation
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
        let shape = match (self.modules, sc) {
            (Some(n), _) => {
                anyhow::ensure!(n > 0, "the number of modules must be at least 1, not {n}");
                if let Some(s) = sc.filter(|s| !s.modules.is_empty() && s.modules.len() != n) {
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
