//! How to learn: [`LearnConfig`], a plain serde struct validated once into
//! clear [`LearnError`]s. Each option is declared once, with its doc comment
//! and default, by [`option_struct!`]: the same lines are the TOML keys of
//! `[learn]`, the flags of `modlearn train` and the keyword arguments of
//! `modlearn.train` (see `LearnConfig::options`).

use serde::{Deserialize, Serialize};

use crate::convergence::ConvergenceParams;
use crate::error::LearnError;
use crate::gaps::{Comm, GapsOptions};
use crate::option_table::{OptionKind, OptionValue, option_struct};
pub use crate::options::{
    Algo, BaselinePer, BaselineScope, Credit, Exploration, Init, LastStage, Mask, Normalize, Preset, RewardOrigin,
    StageEnd, StageRestart,
};

/// The default GAPS learning rate for `N = 9, T = 50` at `τ = 1`, chosen by
/// the sweep recorded in `docs/learning-defaults.md`.
pub const DEFAULT_ALPHA: f64 = 0.02;
/// Default episode budget of one IGAPS stage.
pub const DEFAULT_STAGE_BUDGET: u64 = 10_000;
/// The default `init_strength`: at `τ = 1` a rule's action then has
/// probability `e⁴ / (e⁴ + 8) ≈ 0.87` (`docs/learning.md` says how it was chosen).
pub const DEFAULT_INIT_STRENGTH: f64 = 4.0;

option_struct! {
    /// The parameters of distributed Q-learning.
    #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct QParams {
        /// Q-learning: learning rate, in (0, 1].
        alpha: f64 = 0.1, [flag "q-alpha"];
        /// Q-learning: discount γ, in [0, 1].
        gamma: f64 = 0.9, [flag "gamma"];
        /// Q-learning: exploration rate ε of ε-greedy, in [0, 1].
        epsilon: f64 = 0.1, [flag "epsilon"];
        /// Q-learning: exploration rule, `epsilon-greedy` or `boltzmann` (over
        /// Q/τ at `--tau`).
        exploration: Exploration = Exploration::EpsilonGreedy, [flag "exploration"];
    }
}

option_struct! {
    /// The convergence settings of a config (SPEC section 9).
    #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct ConvergenceConfig {
        /// Convergence: block length `W` in episodes.
        block: usize = 100, [flag "block"];
        /// Convergence: blocks in a plateau, `K`.
        plateau_blocks: usize = 10, [toml];
        /// Convergence: the tolerance `ε` [default: 2% of T].
        epsilon: Option<f64> = None, [toml];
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

impl OptionValue for Option<f64> {
    const KIND: OptionKind = OptionKind::Float;
    fn parse_text(text: &str) -> Result<Option<f64>, String> {
        f64::parse_text(text).map(Some)
    }
    fn to_text(&self) -> String {
        self.map_or_else(|| "none".into(), |x| x.to_string())
    }
}

option_struct! {
    /// How to learn. `Default` is the paper's algorithm: GAPS, no mask,
    /// constant `α` and `τ`.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct LearnConfig {
        /// Learning algorithm: `gaps` (centralised), `dgaps` (distributed),
        /// `igaps` (incremental GAPS over `--schedule`), `qlearn` (distributed
        /// Q-learning).
        algo: Algo = Algo::Gaps, [flag "algo"];
        /// GAPS / DGAPS / IGAPS learning rate α > 0 [default: 0.02, chosen by
        /// the sweep in docs/learning-defaults.md].
        alpha: f64 = DEFAULT_ALPHA, [flag "alpha"];
        /// Boltzmann temperature τ > 0 (also Q-learning's, with Boltzmann exploration).
        tau: f64 = 1.0, [flag "tau"];
        /// Action masking: `none` (the paper's) or `illegal` (the softmax over
        /// the moves possible at that moment).
        mask: Mask = Mask::None, [flag "mask"];
        /// IGAPS: robot sizes, strictly increasing, ending at `--modules`
        /// [default: 2,3,...,N].
        schedule: Option<Vec<usize>> = None, [flag "schedule"];
        /// IGAPS: episode budget of each stage.
        stage_budget: u64 = DEFAULT_STAGE_BUDGET, [flag "stage-budget"];
        /// IGAPS: no stage ends before this many episodes (0 = the paper's rule).
        stage_min_episodes: u64 = 0, [flag "stage-min-episodes"];
        /// IGAPS: which plateau ends a stage: `plateau` (the first, the
        /// paper's) or `learned` (the first above the stage's first block by
        /// more than ε).
        stage_end: StageEnd = StageEnd::Plateau, [flag "stage-end"];
        /// IGAPS: what a new stage resets: `none` or `schedules` (the
        /// learner's clock and baseline: τ and α schedules start again).
        stage_restart: StageRestart = StageRestart::None, [flag "stage-restart"];
        /// IGAPS: the last stage, once converged: `stop` (the run ends) or
        /// `run-on` (it learns on until `--episodes`).
        last_stage: LastStage = LastStage::Stop, [flag "last-stage"];
        /// IGAPS: each new stage starts from the last θ times this factor in
        /// (0, 1] (1 = the paper's; less softens the policy, so that the
        /// larger robot explores again instead of keeping a small robot's habits).
        stage_soften: f64 = 1.0, [flag "stage-soften"];
        /// Q-learning parameters.
        q: QParams = QParams::default(), [nested];
        /// The convergence measure's parameters.
        convergence: ConvergenceConfig = ConvergenceConfig::default(), [nested];
        /// Reward baseline rate β: GAPS-family updates use R − b, b the
        /// running mean of past rewards (per module for DGAPS; 0 = off, the paper's).
        baseline: f64 = 0.0, [flag "baseline"];
        /// Step-size schedule α_t = α / (1 + t/T0), T0 in episodes (0 = constant α).
        alpha_decay: u64 = 0, [flag "alpha-decay"];
        /// Temperature schedule: start at this τ and reach `--tau` after
        /// `--tau-episodes`, linearly in 1/τ (0 = constant τ).
        tau_start: f64 = 0.0, [flag "tau-start"];
        /// Length of the temperature schedule, in episodes.
        tau_episodes: u64 = 0, [flag "tau-episodes"];
        /// Step normalisation by visits: `none` (the paper's), `episode`
        /// (×450/(N·T)) or `row` (each row's step ÷ its visits).
        normalize: Normalize = Normalize::None, [flag "normalize"];
        /// DGAPS: rounds of neighbour gossip of the local rewards before each
        /// update (0 = off).
        share_reward: u32 = 0, [flag "share-reward"];
        /// DGAPS: neighbour parameter mixing μ in [0, 1] after each update (0 = off).
        share_params: f64 = 0.0, [flag "share-params"];
        /// Which reward each visit is credited with: `episode` (the paper's:
        /// the episode's reward) or `to-go` (the progress made after the
        /// visit, less the baseline's share still to come).
        credit: Credit = Credit::Episode, [flag "credit"];
        /// Late sharpening: from `--tau-end-start` on, the temperature goes to
        /// this τ over `--tau-end-episodes` (linearly in 1/τ), α following it
        /// so that the step in θ/τ keeps its size (0 = off).
        tau_end: f64 = 0.0, [flag "tau-end"];
        /// The episode at which late sharpening starts.
        tau_end_start: u64 = 0, [flag "tau-end-start"];
        /// The length of the late sharpening, in episodes.
        tau_end_episodes: u64 = 0, [flag "tau-end-episodes"];
        /// Where θ starts: `zero` (the paper's), `hand-fast` or `hand-shape`
        /// (those rules at `--init-strength`), or `policy:FILE` (a saved
        /// policy's tables; a one-table policy starts every module of dgaps
        /// and qlearn).
        init: Init = Init::Zero, [flag "init"];
        /// The strength s of a rule start: θ[o][rule(o)] = s, every other entry 0.
        init_strength: f64 = DEFAULT_INIT_STRENGTH, [flag "init-strength"];
        /// On a world family: the reward baseline over the run's episodes
        /// (`run`) or one per world (`world`; `--preset best`).
        baseline_scope: BaselineScope = BaselineScope::Run, [flag "baseline-scope"];
        /// What the reward baseline is kept per: `run` (one b per learner),
        /// `observation` (each observation o its own b_o, learned at rate β
        /// from the returns credited to o's visits) or `observation-offset`
        /// (the run's b plus a learned offset c_o per observation); both need
        /// `--baseline` > 0, which `--preset best` sets. On a world family the
        /// per-observation baselines are shared by all worlds.
        baseline_per: BaselinePer = BaselinePer::Run, [flag "baseline-per"];
        /// GAPS and IGAPS on a task with a success (reach, shape): an extra
        /// weight w on the success bonus in the reward they learn from,
        /// R + w·(T − t)/T for a success at turn t (0 = the task's own reward,
        /// SPEC v3 section 13, whose bonus of at most 1 rewards speed little).
        /// The reported rewards stay the task's.
        success_bonus: f64 = 0.0, [flag "success-bonus"];
        /// GAPS and IGAPS walking east: the reward learned from is the
        /// centre of mass's travel from the episode's start, X(T) − X(0)
        /// (`start`, SPEC section 7), or its position X(T) measured from
        /// x = 0 (`zero`, the paper's words read literally). The reported
        /// rewards stay X(T) − X(0).
        reward_origin: RewardOrigin = RewardOrigin::Start, [flag "reward-origin"];
    }
}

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
            success_bonus: self.success_bonus,
            reward_origin: self.reward_origin,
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
        check_counters(self.algo, modules, turns)?;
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

/// Refuses a robot and episode whose visit counts overflow the learners'
/// per-episode counters (`u32`): GAPS counts every module's visits in one
/// table, up to `N · T` for one observation.
pub fn check_counters(algo: Algo, modules: usize, turns: u32) -> Result<(), LearnError> {
    let visits = (modules as u64).saturating_mul(turns as u64);
    if matches!(algo, Algo::Gaps | Algo::Igaps) && visits > u32::MAX as u64 {
        return Err(LearnError::Limit(format!(
            "{algo} counts the visits of all {modules} modules over {turns} turns in one table: {visits} visits in one episode is more than its counters hold ({}); use fewer modules or turns",
            u32::MAX
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The options table is the struct: one entry per serde field (nested
    /// tables' fields under their key), each default's text parses back to
    /// the default, and `set` refuses what does not parse.
    #[test]
    fn the_options_table_is_the_struct() {
        let specs = LearnConfig::options();
        let mut keys: Vec<String> = specs.iter().map(|s| s.key.clone()).collect();
        let value = toml::Value::try_from(LearnConfig::default()).unwrap();
        let mut fields = Vec::new();
        for (k, v) in value.as_table().unwrap() {
            match v.as_table() {
                Some(t) => fields.extend(t.keys().map(|k2| format!("{k}.{k2}"))),
                None => fields.push(k.clone()),
            }
        }
        // `schedule` and `convergence.epsilon` default to none, which TOML leaves out.
        fields.extend(["schedule".to_string(), "convergence.epsilon".to_string()]);
        keys.sort();
        fields.sort();
        assert_eq!(keys, fields);
        for spec in &specs {
            let mut c = LearnConfig::default();
            if spec.default != "none" {
                c.set(&spec.key, &spec.default).unwrap_or_else(|e| panic!("{}: {e}", spec.key));
                assert_eq!(c, LearnConfig::default(), "{} = {}", spec.key, spec.default);
            }
            assert!(!spec.doc.is_empty(), "{} has no doc", spec.key);
        }
        let flags: Vec<_> = specs.iter().filter_map(|s| s.flag).collect();
        let mut unique = flags.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), flags.len(), "two options share a flag");
        let mut c = LearnConfig::default();
        c.set("q.epsilon", "0.25").unwrap();
        c.set("schedule", "2,4,9").unwrap();
        c.set("mask", "illegal").unwrap();
        assert_eq!((c.q.epsilon, c.schedule.clone(), c.mask), (0.25, Some(vec![2, 4, 9]), Mask::Illegal));
        assert!(c.set("alpha", "fast").unwrap_err().to_string().contains("`fast` is not a number"));
        assert!(c.set("mask", "some").unwrap_err().to_string().contains("unknown mask `some`"));
        assert!(c.set("alpha_decay", "-3").unwrap_err().to_string().contains("not a whole number"));
        assert_eq!(c.set("gamma", "1").unwrap_err().problem, "unknown option");
    }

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
