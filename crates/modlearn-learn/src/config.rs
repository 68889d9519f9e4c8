//! What to learn on and how: [`WorldSpec`] and [`LearnConfig`], both plain
//! serde structs validated once into clear [`LearnError`]s.

use modlearn_sim::{Pos, World, WorldConfig, default_shape};
use serde::{Deserialize, Serialize};

use crate::convergence::ConvergenceParams;
use crate::counts::Credit;
use crate::error::LearnError;
use crate::family::BaselineScope;
use crate::gaps::{Comm, GapsOptions, Normalize};
use crate::obs_baseline::BaselinePer;
use crate::policy::Mask;
use crate::qlearn::QParams;
use crate::stages::{LastStage, StageEnd, StageRestart};
use crate::warm_start::{DEFAULT_INIT_STRENGTH, Init};

/// The start shape of a [`WorldSpec`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeSpec {
    /// The SPEC default shape of `modules` modules, bottom-left cell at `origin`.
    Default {
        /// `N`.
        modules: usize,
        /// The bottom-left cell.
        origin: Pos,
    },
    /// Explicit cells (from a scenario map).
    Cells(Vec<Pos>),
}

/// A world to learn in: settings, obstacles and start shape.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WorldSpec {
    /// The world's settings.
    pub config: WorldConfig,
    /// Obstacle cells.
    pub obstacles: Vec<Pos>,
    /// The robot's start shape.
    pub shape: ShapeSpec,
}

impl WorldSpec {
    /// The SPEC default world of `modules` modules, no obstacles, at the origin.
    pub fn default_with(config: WorldConfig, modules: usize) -> WorldSpec {
        WorldSpec { config, obstacles: Vec::new(), shape: ShapeSpec::Default { modules, origin: Pos::new(0, 0) } }
    }

    /// The robot's size `N`.
    pub fn modules(&self) -> usize {
        match &self.shape {
            ShapeSpec::Default { modules, .. } => *modules,
            ShapeSpec::Cells(cells) => cells.len(),
        }
    }

    /// The start cells of a robot of `modules` modules (default: `N`).
    ///
    /// IGAPS stages need robots of other sizes: for a default shape they are
    /// the default shape of that size at the same origin; for explicit cells,
    /// a size equal to the cells' count gives the cells themselves and any
    /// other size the default shape of that size whose bottom-left cell is
    /// the bottom-left corner of the cells' bounding box (the world check then
    /// rejects it if it overlaps an obstacle).
    pub fn cells(&self, modules: Option<usize>) -> Vec<Pos> {
        match &self.shape {
            ShapeSpec::Default { modules: n, origin } => default_shape(modules.unwrap_or(*n), *origin),
            ShapeSpec::Cells(cells) => match modules {
                Some(n) if n != cells.len() => {
                    let x = cells.iter().map(|p| p.x).min().unwrap_or(0);
                    let y = cells.iter().map(|p| p.y).min().unwrap_or(0);
                    default_shape(n, Pos::new(x, y))
                }
                _ => cells.clone(),
            },
        }
    }

    /// Builds the world, optionally with another robot size (see [`WorldSpec::cells`]).
    pub fn build(&self, modules_override: Option<usize>) -> Result<World, LearnError> {
        Ok(World::new(self.config, &self.obstacles, &self.cells(modules_override))?)
    }
}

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
    type Err = LearnError;
    fn from_str(s: &str) -> Result<Algo, LearnError> {
        match s {
            "gaps" => Ok(Algo::Gaps),
            "dgaps" => Ok(Algo::Dgaps),
            "igaps" => Ok(Algo::Igaps),
            "qlearn" | "q-learning" => Ok(Algo::QLearning),
            _ => Err(LearnError::UnknownName {
                what: "algorithm",
                value: s.to_string(),
                expected: "gaps, dgaps, igaps, qlearn",
            }),
        }
    }
}

/// The convergence settings of a config; `epsilon = None` means 2% of `T`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConvergenceConfig {
    /// Block length `W` (default 100).
    pub block: usize,
    /// Blocks in a plateau, `K` (default 10).
    pub plateau_blocks: usize,
    /// Absolute tolerance `ε`; `None` = 2% of `T`.
    pub epsilon: Option<f64>,
}

impl Default for ConvergenceConfig {
    fn default() -> ConvergenceConfig {
        ConvergenceConfig { block: 100, plateau_blocks: 10, epsilon: None }
    }
}

impl ConvergenceConfig {
    /// The concrete parameters for episodes of `turns` turns.
    pub fn resolve(&self, turns: u32) -> ConvergenceParams {
        ConvergenceParams {
            block: self.block,
            plateau_blocks: self.plateau_blocks,
            epsilon: self.epsilon.unwrap_or(0.02 * turns as f64),
        }
    }
}

/// The default GAPS learning rate for `N = 9, T = 50` at `τ = 1`, chosen by
/// the sweep recorded in `docs/learning-defaults.md`.
pub const DEFAULT_ALPHA: f64 = 0.02;

/// `α` of the `best` preset (GAPS, IGAPS).
pub const BEST_ALPHA: f64 = 0.02;
/// `α` of the `best` preset for DGAPS.
pub const BEST_DGAPS_ALPHA: f64 = 0.1;
/// Baseline rate of the `best` preset (GAPS, DGAPS).
pub const BEST_BASELINE: f64 = 0.01;
/// Baseline rate of the `best` preset for IGAPS, with per-observation
/// offsets on the baseline (`docs/learning.md`, issue 11).
pub const BEST_IGAPS_BASELINE: f64 = 0.03;
/// Step-size schedule `t0` of the `best` preset.
pub const BEST_ALPHA_DECAY: u64 = 0;
/// Temperature schedule start of the `best` preset.
pub const BEST_TAU_START: f64 = 2.0;
/// Temperature schedule length of the `best` preset.
pub const BEST_TAU_EPISODES: u64 = 10_000;
/// Late sharpening of the `best` preset (GAPS, IGAPS): to this τ ...
pub const BEST_TAU_END: f64 = 0.25;
/// ... from this episode ...
pub const BEST_TAU_END_START: u64 = 14_000;
/// ... over this many episodes (so the last 1,500 of a 20,000-episode run are sharp).
pub const BEST_TAU_END_EPISODES: u64 = 4_500;
/// IGAPS stages of the `best` preset start from the last θ times this factor.
pub const BEST_STAGE_SOFTEN: f64 = 0.5;
/// DGAPS reward gossip rounds of the `best` preset.
pub const BEST_SHARE_REWARD: u32 = 10;
/// DGAPS parameter mixing of the `best` preset.
pub const BEST_SHARE_PARAMS: f64 = 1.0;
/// The run length `--preset best`'s episode-counted schedules were tuned for.
pub const BEST_EPISODES: u64 = 20_000;

/// Default episode budget of one IGAPS stage.
pub const DEFAULT_STAGE_BUDGET: u64 = 10_000;

/// How to learn. `Default` is the paper's algorithm: GAPS, no mask, constant
/// `α` and `τ`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnConfig {
    /// The algorithm.
    pub algo: Algo,
    /// GAPS / DGAPS / IGAPS learning rate `α > 0`.
    pub alpha: f64,
    /// Boltzmann temperature `τ > 0` (also Q-learning's, with Boltzmann exploration).
    pub tau: f64,
    /// Action masking.
    pub mask: Mask,
    /// IGAPS size schedule, strictly increasing and ending at `N`; `None` = `2, 3, …, N`.
    pub schedule: Option<Vec<usize>>,
    /// Episode budget of each IGAPS stage.
    pub stage_budget: u64,
    /// IGAPS: no stage ends before this many episodes (0 = the paper's rule).
    pub stage_min_episodes: u64,
    /// IGAPS: which plateau ends a stage.
    pub stage_end: StageEnd,
    /// IGAPS: what a new stage resets in the learner.
    pub stage_restart: StageRestart,
    /// IGAPS: what the last stage does once converged.
    pub last_stage: LastStage,
    /// IGAPS: each new stage starts from the previous stage's `θ` times
    /// this factor (1 = the paper's; below 1 softens the policy, so that the
    /// larger robot explores again instead of keeping a small robot's habits).
    pub stage_soften: f64,
    /// Q-learning parameters.
    pub q: QParams,
    /// The convergence measure's parameters.
    pub convergence: ConvergenceConfig,
    /// Reward baseline rate `β` (0 = off, the paper's): GAPS-family updates
    /// use `R − b`, `b` the running mean of past rewards (per module for DGAPS).
    pub baseline: f64,
    /// Step-size schedule `t0` in episodes (0 = off, constant `α`):
    /// `α_t = α / (1 + t / t0)`.
    pub alpha_decay: u64,
    /// Temperature schedule start `τ_0` (0 = off, constant `τ`): the
    /// temperature goes from `tau_start` to `tau` over `tau_episodes`, linearly in `1/τ`.
    pub tau_start: f64,
    /// Length of the temperature schedule, in episodes.
    pub tau_episodes: u64,
    /// Step normalisation by the episode's visits (`none` = the paper's).
    pub normalize: Normalize,
    /// DGAPS: rounds of neighbour gossip of the local rewards before the update (0 = off).
    pub share_reward: u32,
    /// DGAPS: neighbour parameter mixing `μ ∈ [0, 1]` after the update (0 = off).
    pub share_params: f64,
    /// Which reward each visit is credited with (`episode` = the paper's).
    pub credit: Credit,
    /// Late sharpening to this temperature (0 = off; see [`GapsOptions::tau_end`]).
    pub tau_end: f64,
    /// The episode at which late sharpening starts.
    pub tau_end_start: u64,
    /// The length of the late sharpening, in episodes.
    pub tau_end_episodes: u64,
    /// Where `θ` starts (SPEC section 8, warm start; `zero` = the paper's).
    pub init: Init,
    /// The strength `s` of a rule-table start (`init = hand-fast | hand-shape`).
    pub init_strength: f64,
    /// On a world family: one reward baseline for the run, or one per world
    /// (no effect on one world, or without a baseline).
    pub baseline_scope: BaselineScope,
    /// One reward baseline per learner (`run`, the default) or one per
    /// observation of each table (`observation`; needs `baseline > 0`; see
    /// `docs/learning.md`). On a world family the per-observation baselines
    /// are shared by all worlds.
    pub baseline_per: BaselinePer,
}

/// A named set of ingredients (`modlearn train --preset NAME`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The paper's algorithm: [`LearnConfig::default`].
    #[default]
    Paper,
    /// The ingredients that close the gap to the hand-designed gait
    /// (`docs/learning.md`).
    Best,
}

impl Preset {
    /// The command-line name.
    pub const fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Best => "best",
        }
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Preset {
    type Err = LearnError;
    fn from_str(s: &str) -> Result<Preset, LearnError> {
        match s {
            "paper" => Ok(Preset::Paper),
            "best" => Ok(Preset::Best),
            _ => Err(LearnError::UnknownName { what: "preset", value: s.to_string(), expected: "paper, best" }),
        }
    }
}

impl Default for LearnConfig {
    fn default() -> LearnConfig {
        LearnConfig {
            algo: Algo::Gaps,
            alpha: DEFAULT_ALPHA,
            tau: 1.0,
            mask: Mask::None,
            schedule: None,
            stage_budget: DEFAULT_STAGE_BUDGET,
            stage_min_episodes: 0,
            stage_end: StageEnd::Plateau,
            stage_restart: StageRestart::None,
            last_stage: LastStage::Stop,
            stage_soften: 1.0,
            q: QParams::default(),
            convergence: ConvergenceConfig::default(),
            baseline: 0.0,
            alpha_decay: 0,
            tau_start: 0.0,
            tau_episodes: 0,
            normalize: Normalize::None,
            share_reward: 0,
            share_params: 0.0,
            credit: Credit::Episode,
            tau_end: 0.0,
            tau_end_start: 0,
            tau_end_episodes: 0,
            init: Init::Zero,
            init_strength: DEFAULT_INIT_STRENGTH,
            baseline_scope: BaselineScope::Run,
            baseline_per: BaselinePer::Run,
        }
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), LearnError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(LearnError::BadParameter { name, value, expected: "finite and > 0" })
    }
}

fn in_unit(name: &'static str, value: f64, open_low: bool) -> Result<(), LearnError> {
    let ok = if open_low { value > 0.0 && value <= 1.0 } else { (0.0..=1.0).contains(&value) };
    if ok {
        Ok(())
    } else {
        Err(LearnError::BadParameter { name, value, expected: if open_low { "in (0, 1]" } else { "in [0, 1]" } })
    }
}

impl LearnConfig {
    /// The configuration of a [`Preset`] for `algo` (every other setting at its default).
    pub fn preset(preset: Preset, algo: Algo) -> LearnConfig {
        let base = LearnConfig { algo, ..LearnConfig::default() };
        match preset {
            Preset::Paper => base,
            Preset::Best => {
                let mut c = LearnConfig {
                    mask: Mask::Illegal,
                    alpha: BEST_ALPHA,
                    baseline: BEST_BASELINE,
                    alpha_decay: BEST_ALPHA_DECAY,
                    tau_start: BEST_TAU_START,
                    tau_episodes: BEST_TAU_EPISODES,
                    normalize: Normalize::None,
                    baseline_scope: BaselineScope::World,
                    ..base
                };
                match algo {
                    Algo::Dgaps => {
                        c.alpha = BEST_DGAPS_ALPHA;
                        c.share_reward = BEST_SHARE_REWARD;
                        c.share_params = BEST_SHARE_PARAMS;
                    }
                    Algo::Gaps | Algo::Igaps => {
                        c.credit = Credit::ToGo;
                        c.tau_end = BEST_TAU_END;
                        c.tau_end_start = BEST_TAU_END_START;
                        c.tau_end_episodes = BEST_TAU_END_EPISODES;
                    }
                    Algo::QLearning => {}
                }
                if algo == Algo::Igaps {
                    c.normalize = Normalize::Episode;
                    c.stage_end = StageEnd::Learned;
                    c.last_stage = LastStage::RunOn;
                    c.stage_soften = BEST_STAGE_SOFTEN;
                    c.baseline = BEST_IGAPS_BASELINE;
                    c.baseline_per = BaselinePer::ObservationOffset;
                }
                c
            }
        }
    }

    /// This configuration with every episode-counted schedule (the
    /// temperature schedule, late sharpening, α decay and IGAPS's least stage
    /// length) scaled by `episodes / BEST_EPISODES`, so that a run of
    /// `episodes` goes through them in the proportions of a
    /// [`BEST_EPISODES`]-episode run (for robots so large that a run gets
    /// fewer episodes, or for a short look). The identity at `BEST_EPISODES`.
    pub fn fit_to(mut self, episodes: u64) -> LearnConfig {
        let scale = |n: &mut u64| *n = ((*n as u128 * episodes as u128) / BEST_EPISODES as u128) as u64;
        scale(&mut self.tau_episodes);
        scale(&mut self.tau_end_start);
        scale(&mut self.tau_end_episodes);
        scale(&mut self.alpha_decay);
        scale(&mut self.stage_min_episodes);
        if self.tau_start > 0.0 && self.tau_episodes == 0 {
            self.tau_episodes = 1;
        }
        if self.tau_end > 0.0 && self.tau_end_episodes == 0 {
            self.tau_end_episodes = 1;
        }
        self
    }

    /// The GAPS-family ingredients of this configuration.
    pub fn gaps_options(&self) -> GapsOptions {
        GapsOptions {
            baseline: self.baseline,
            alpha_decay: self.alpha_decay,
            tau_start: self.tau_start,
            tau_episodes: self.tau_episodes,
            normalize: self.normalize,
            credit: self.credit,
            tau_end: self.tau_end,
            tau_end_start: self.tau_end_start,
            tau_end_episodes: self.tau_end_episodes,
            baseline_per: self.baseline_per,
        }
    }

    /// The DGAPS communication settings of this configuration.
    pub fn comm(&self) -> Comm {
        Comm { reward_rounds: self.share_reward, mix: self.share_params }
    }

    /// The IGAPS schedule for a robot of `n` modules: the given one, or `2, 3, …, n`.
    pub fn schedule_for(&self, n: usize) -> Vec<usize> {
        match &self.schedule {
            Some(s) => s.clone(),
            None if n >= 2 => (2..=n).collect(),
            None => vec![n],
        }
    }

    /// Checks every parameter, for a robot of `modules` modules of episodes of `turns` turns.
    pub fn validate(&self, modules: usize, turns: u32) -> Result<(), LearnError> {
        crate::limits::check_counters(self.algo, modules, turns)?;
        positive("alpha", self.alpha)?;
        positive("tau", self.tau)?;
        in_unit("baseline", self.baseline, false)?;
        if self.baseline_per == BaselinePer::Observation && self.baseline == 0.0 && self.algo != Algo::QLearning {
            return Err(LearnError::BadParameter {
                name: "baseline",
                value: 0.0,
                expected: "a rate in (0, 1] when baseline_per = observation",
            });
        }
        in_unit("share_params", self.share_params, false)?;
        if self.algo == Algo::Igaps {
            in_unit("stage_soften", self.stage_soften, true)?;
        }
        if self.tau_end != 0.0 {
            positive("tau_end", self.tau_end)?;
        }
        if matches!(self.init, Init::HandFast | Init::HandShape) {
            positive("init_strength", self.init_strength)?;
        }
        if self.tau_start != 0.0 {
            positive("tau_start", self.tau_start)?;
            if self.tau_episodes == 0 {
                return Err(LearnError::BadParameter {
                    name: "tau_episodes",
                    value: 0.0,
                    expected: "at least 1 episode when tau_start is set",
                });
            }
        }
        if self.algo == Algo::QLearning {
            in_unit("q.alpha", self.q.alpha, true)?;
            in_unit("q.gamma", self.q.gamma, false)?;
            in_unit("q.epsilon", self.q.epsilon, false)?;
        }
        self.convergence.resolve(turns).validate()?;
        if self.algo == Algo::Igaps {
            if self.stage_budget == 0 {
                return Err(LearnError::BadParameter {
                    name: "stage_budget",
                    value: 0.0,
                    expected: "at least 1 episode",
                });
            }
            let s = self.schedule_for(modules);
            let bad = |reason: &str| Err(LearnError::BadSchedule { schedule: s.clone(), reason: reason.to_string() });
            if s.is_empty() {
                return bad("it is empty");
            }
            if s.contains(&0) {
                return bad("a stage has 0 modules");
            }
            if s.windows(2).any(|w| w[1] <= w[0]) {
                return bad("sizes must strictly increase");
            }
            if s.last() != Some(&modules) {
                return bad(&format!("it must end at the robot's size, {modules}"));
            }
        }
        Ok(())
    }
}

/// Learning settings given explicitly (command-line flags, Python keyword
/// arguments): each one that is set replaces the config's value. One place,
/// so that every front end applies them alike.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LearnOverrides {
    /// `algo`.
    pub algo: Option<Algo>,
    /// `alpha`.
    pub alpha: Option<f64>,
    /// `tau`.
    pub tau: Option<f64>,
    /// `mask`.
    pub mask: Option<Mask>,
    /// `baseline`.
    pub baseline: Option<f64>,
    /// `alpha_decay`.
    pub alpha_decay: Option<u64>,
    /// `tau_start`.
    pub tau_start: Option<f64>,
    /// `tau_episodes`.
    pub tau_episodes: Option<u64>,
    /// `normalize`.
    pub normalize: Option<crate::gaps::Normalize>,
    /// `share_reward`.
    pub share_reward: Option<u32>,
    /// `share_params`.
    pub share_params: Option<f64>,
    /// `baseline_scope`.
    pub baseline_scope: Option<BaselineScope>,
    /// `baseline_per`.
    pub baseline_per: Option<BaselinePer>,
    /// `q.epsilon`.
    pub epsilon: Option<f64>,
    /// `q.gamma`.
    pub gamma: Option<f64>,
    /// `q.alpha`.
    pub q_alpha: Option<f64>,
    /// `q.exploration`.
    pub exploration: Option<crate::qlearn::Exploration>,
    /// `schedule`.
    pub schedule: Option<Vec<usize>>,
    /// `stage_budget`.
    pub stage_budget: Option<u64>,
    /// `stage_min_episodes`.
    pub stage_min_episodes: Option<u64>,
    /// `stage_end`.
    pub stage_end: Option<StageEnd>,
    /// `stage_restart`.
    pub stage_restart: Option<StageRestart>,
    /// `last_stage`.
    pub last_stage: Option<LastStage>,
    /// `stage_soften`.
    pub stage_soften: Option<f64>,
    /// `convergence.block`.
    pub block: Option<usize>,
    /// `credit`.
    pub credit: Option<Credit>,
    /// `tau_end`.
    pub tau_end: Option<f64>,
    /// `tau_end_start`.
    pub tau_end_start: Option<u64>,
    /// `tau_end_episodes`.
    pub tau_end_episodes: Option<u64>,
    /// `init`.
    pub init: Option<Init>,
    /// `init_strength`.
    pub init_strength: Option<f64>,
}

impl LearnOverrides {
    /// Replaces every value of `config` that is set here.
    pub fn apply(&self, config: &mut LearnConfig) {
        fn set<T: Clone>(slot: &mut T, value: &Option<T>) {
            if let Some(v) = value {
                *slot = v.clone();
            }
        }
        set(&mut config.algo, &self.algo);
        set(&mut config.alpha, &self.alpha);
        set(&mut config.tau, &self.tau);
        set(&mut config.mask, &self.mask);
        set(&mut config.baseline, &self.baseline);
        set(&mut config.alpha_decay, &self.alpha_decay);
        set(&mut config.tau_start, &self.tau_start);
        set(&mut config.tau_episodes, &self.tau_episodes);
        set(&mut config.normalize, &self.normalize);
        set(&mut config.share_reward, &self.share_reward);
        set(&mut config.share_params, &self.share_params);
        set(&mut config.baseline_scope, &self.baseline_scope);
        set(&mut config.baseline_per, &self.baseline_per);
        set(&mut config.q.epsilon, &self.epsilon);
        set(&mut config.q.gamma, &self.gamma);
        set(&mut config.q.alpha, &self.q_alpha);
        set(&mut config.q.exploration, &self.exploration);
        if self.schedule.is_some() {
            config.schedule = self.schedule.clone();
        }
        set(&mut config.stage_budget, &self.stage_budget);
        set(&mut config.stage_min_episodes, &self.stage_min_episodes);
        set(&mut config.stage_end, &self.stage_end);
        set(&mut config.stage_restart, &self.stage_restart);
        set(&mut config.last_stage, &self.last_stage);
        set(&mut config.stage_soften, &self.stage_soften);
        set(&mut config.convergence.block, &self.block);
        set(&mut config.credit, &self.credit);
        set(&mut config.tau_end, &self.tau_end);
        set(&mut config.tau_end_start, &self.tau_end_start);
        set(&mut config.tau_end_episodes, &self.tau_end_episodes);
        set(&mut config.init, &self.init);
        set(&mut config.init_strength, &self.init_strength);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_to_scales_the_episode_schedules_and_is_the_identity_at_the_tuned_length() {
        let best = LearnConfig::preset(Preset::Best, Algo::Igaps);
        assert_eq!(best.clone().fit_to(BEST_EPISODES), best);
        let half = best.clone().fit_to(BEST_EPISODES / 2);
        assert_eq!(half.tau_episodes, best.tau_episodes / 2);
        assert_eq!(half.tau_end_start, best.tau_end_start / 2);
        assert_eq!(half.stage_min_episodes, best.stage_min_episodes / 2);
        assert_eq!((half.alpha, half.tau, half.tau_end), (best.alpha, best.tau, best.tau_end));
        // A schedule never collapses to zero length while it is switched on.
        let tiny = best.clone().fit_to(1);
        assert!(tiny.tau_episodes >= 1 && tiny.tau_end_episodes >= 1);
    }
}
