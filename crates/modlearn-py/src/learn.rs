//! `modlearn.train` and `modlearn.run`: the CLI's `modlearn train` and
//! `modlearn run` from Python, with the GIL released while Rust works.
//!
//! The summary is built by `modlearn_learn::TrainSummary`, as the CLI builds
//! `summary.json`; tests/test_cli_equality.py checks that both agree.

use crate::setup::{Family, WorldOpts};
use modlearn_learn::{
    Algo, Credit, EvalMode, Exploration, Init, LastStage, LearnConfig, LearnOverrides, Mask, Normalize, PolicyFile,
    Preset, SeedRun, StageEnd, StageRestart, TrainSummary, Trainer, mean_std,
};
use modlearn_sim::{
    Controller, ObservationMode, RandomController, RuleTable, TraceWriter, World, percent_of_t, rng_from_seed,
};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The learning settings of `modlearn.train` (the flags of `modlearn train`).
#[derive(Clone, Debug, Default)]
pub struct LearnOpts {
    pub algo: Option<String>,
    pub alpha: Option<f64>,
    pub tau: Option<f64>,
    pub mask: Option<String>,
    pub epsilon: Option<f64>,
    pub gamma: Option<f64>,
    pub q_alpha: Option<f64>,
    pub exploration: Option<String>,
    pub schedule: Option<Vec<usize>>,
    pub stage_budget: Option<u64>,
    pub block: Option<usize>,
    pub preset: Option<String>,
    pub baseline: Option<f64>,
    pub alpha_decay: Option<u64>,
    pub tau_start: Option<f64>,
    pub tau_episodes: Option<u64>,
    pub normalize: Option<String>,
    pub share_reward: Option<u32>,
    pub share_params: Option<f64>,

    pub stage_min_episodes: Option<u64>,
    pub stage_end: Option<String>,
    pub stage_restart: Option<String>,
    pub last_stage: Option<String>,
    pub stage_soften: Option<f64>,
    pub credit: Option<String>,
    pub tau_end: Option<f64>,
    pub tau_end_start: Option<u64>,
    pub tau_end_episodes: Option<u64>,
    pub init: Option<String>,
    pub init_strength: Option<f64>,
    /// The text of the policy file of `init = "policy:FILE"` (the Python
    /// side reads the file).
    pub init_policy_json: Option<String>,
    pub baseline_scope: Option<String>,
    pub baseline_per: Option<String>,
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

impl LearnOpts {
    fn resolve(&self, n: usize, turns: u32) -> PyResult<LearnConfig> {
        fn parse<T: std::str::FromStr>(v: &Option<String>) -> PyResult<Option<T>>
        where
            T::Err: std::fmt::Display,
        {
            v.as_deref().map(|s| s.parse::<T>().map_err(value_error)).transpose()
        }
        // As the CLI: defaults < preset < explicit keys.
        let algo: Option<Algo> = parse(&self.algo)?;
        let mut l = match parse::<Preset>(&self.preset)? {
            Some(p) => LearnConfig::preset(p, algo.unwrap_or_default()),
            None => LearnConfig::default(),
        };
        LearnOverrides {
            algo,
            alpha: self.alpha,
            tau: self.tau,
            mask: parse::<Mask>(&self.mask)?,
            baseline: self.baseline,
            alpha_decay: self.alpha_decay,
            tau_start: self.tau_start,
            tau_episodes: self.tau_episodes,
            normalize: parse::<Normalize>(&self.normalize)?,
            share_reward: self.share_reward,
            share_params: self.share_params,
            baseline_scope: parse(&self.baseline_scope)?,
            baseline_per: parse(&self.baseline_per)?,
            epsilon: self.epsilon,
            gamma: self.gamma,
            q_alpha: self.q_alpha,
            exploration: parse::<Exploration>(&self.exploration)?,
            schedule: self.schedule.clone(),
            stage_budget: self.stage_budget,
            stage_min_episodes: self.stage_min_episodes,
            stage_end: parse::<StageEnd>(&self.stage_end)?,
            stage_restart: parse::<StageRestart>(&self.stage_restart)?,
            last_stage: parse::<LastStage>(&self.last_stage)?,
            stage_soften: self.stage_soften,
            block: self.block,
            credit: parse::<Credit>(&self.credit)?,
            tau_end: self.tau_end,
            tau_end_start: self.tau_end_start,
            tau_end_episodes: self.tau_end_episodes,
            init: parse::<Init>(&self.init)?,
            init_strength: self.init_strength,
        }
        .apply(&mut l);
        // As the CLI: every default made explicit (this changes no number).
        l.convergence.epsilon = Some(l.convergence.resolve(turns).epsilon);
        if l.algo == Algo::Igaps {
            l.schedule = Some(l.schedule_for(n));
        }
        l.validate(n, turns).map_err(value_error)?;
        Ok(l)
    }
}

/// One seed, in blocks of `W` episodes as the CLI (so that a stop request is
/// seen at a block boundary); the results do not depend on the blocking.
fn run_seed(
    world: &Family,
    learn: &LearnConfig,
    start: Option<&PolicyFile>,
    episodes: u64,
    seed: u64,
    stop: &AtomicBool,
) -> Result<Option<SeedRun>, String> {
    let trainer = match &world.family {
        Some(f) => Trainer::new_family_from_policy(f, learn, seed, start),
        None => Trainer::new_from_policy(&world.home.spec, learn, seed, start),
    };
    let mut trainer = trainer.map_err(|e| e.to_string())?;
    let block = learn.convergence.block.max(1) as u64;
    let actions_before = trainer.actions();
    let mut compute = 0.0;
    while trainer.episodes_done() < episodes && !trainer.is_finished() {
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        let next = (trainer.episodes_done() / block + 1) * block;
        let t = Instant::now();
        trainer.run_until(next.min(episodes), |_| {});
        compute += t.elapsed().as_secs_f64();
        // A diverged learner runs no further: stop with its error.
        if let Some(e) = trainer.diverged() {
            return Err(e.to_string());
        }
    }
    trainer.check_finite().map_err(|e| e.to_string())?;
    let actions = trainer.actions() - actions_before;
    let speed = if compute > 0.0 { actions as f64 / compute } else { 0.0 };
    Ok(Some(SeedRun::of(&trainer, compute, speed)))
}

fn summary_json(world: &Family, learn: &LearnConfig, episodes: u64, runs: &[SeedRun]) -> serde_json::Value {
    let summary = TrainSummary::new(&world.home.spec, learn, episodes, runs).with_family(world.family.as_ref());
    serde_json::to_value(summary).expect("a summary is plain data")
}

/// Runs `work` with the GIL released on a helper thread while this thread
/// watches for Ctrl-C (Python signal handlers run only with the GIL, on the
/// main thread). On an interrupt, `stop` is raised and KeyboardInterrupt returned.
fn detached<T: Send>(py: Python<'_>, stop: &AtomicBool, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    let mut interrupted = None;
    let out = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = std::sync::mpsc::channel();
            s.spawn(move || {
                let _ = tx.send(work());
            });
            loop {
                match rx.recv_timeout(Duration::from_millis(50)) {
                    Ok(v) => return Some(v),
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return None,
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if interrupted.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            stop.store(true, Ordering::Relaxed);
                            interrupted = Some(e);
                        }
                    }
                }
            }
        })
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    out.ok_or_else(|| PyKeyboardInterrupt::new_err("training stopped"))
}

/// Trains as `modlearn train` does and returns summary.json's text, plus each
/// seed's reward history and policy (JSON) when asked. `scenarios` and
/// `sizes` make a world family (none: the one world of `world`).
#[allow(clippy::too_many_arguments)]
pub fn train(
    py: Python<'_>,
    world: WorldOpts,
    scenarios: Vec<(String, String)>,
    sizes: Option<Vec<usize>>,
    learn: LearnOpts,
    episodes: u64,
    seeds: Vec<u64>,
    threads: usize,
    with_rewards: bool,
    with_policy: bool,
) -> PyResult<String> {
    if episodes == 0 {
        return Err(PyValueError::new_err("episodes must be at least 1"));
    }
    if seeds.is_empty() {
        return Err(PyValueError::new_err("no seeds"));
    }
    let scenarios = if scenarios.is_empty() { world.scenario.iter().cloned().collect() } else { scenarios };
    let resolved = world.resolve_family(&scenarios, sizes.as_deref())?;
    resolved.home.spec.build(None).map_err(value_error)?;
    let start = match (&learn.init_policy_json, &learn.init) {
        (Some(json), _) => {
            let p: PolicyFile = serde_json::from_str(json)
                .map_err(|e| value_error(format!("init: not a modlearn policy file: {e}")))?;
            Some(p)
        }
        (None, Some(i)) if i.starts_with("policy:") => {
            return Err(value_error("init = policy:FILE needs the policy (the Python side reads FILE)"));
        }
        _ => None,
    };
    let home = &resolved.home;
    let learn = learn.resolve(home.shape.len(), home.config.turns)?;
    if let Some(p) = &start {
        modlearn_learn::start_from_policy(p, learn.algo, home.spec.modules(), home.spec.config.observation)
            .map_err(value_error)?;
    }
    if let Some(f) = &resolved.family {
        // Builds every world, and refuses what a family cannot do (IGAPS over sizes).
        let check = LearnConfig { init: Init::Zero, ..learn.clone() };
        Trainer::new_family(f, &check, 0).map_err(value_error)?;
    }
    crate::limits::check_train(&home.spec, &learn, episodes, seeds.len(), threads)?;
    let stop = AtomicBool::new(false);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(value_error)?;
    let outcomes = detached(py, &stop, || {
        pool.install(|| {
            seeds
                .par_iter()
                .map(|&seed| run_seed(&resolved, &learn, start.as_ref(), episodes, seed, &stop))
                .collect::<Vec<_>>()
        })
    })?;
    let mut runs = Vec::new();
    for o in outcomes {
        match o.map_err(value_error)? {
            Some(r) => runs.push(r),
            None => return Err(PyKeyboardInterrupt::new_err("training stopped")),
        }
    }
    let mut summary = summary_json(&resolved, &learn, episodes, &runs);
    if with_rewards || with_policy {
        let extra = summary["runs"].as_array_mut().expect("runs");
        for (v, r) in extra.iter_mut().zip(&runs) {
            if with_rewards {
                v["rewards"] = serde_json::json!(r.rewards);
            }
            if with_policy && let Some(p) = &r.policy {
                v["policy"] = serde_json::to_value(p).map_err(value_error)?;
            }
        }
    }
    serde_json::to_string(&summary).map_err(value_error)
}

/// A controller by name, as the CLI's `policy::controller`; or a rule table.
pub enum ControllerSpec {
    Name(String),
    Table(Vec<i64>),
    Policy { json: String, greedy: bool },
}

fn build_controller(spec: &ControllerSpec, world: &World) -> PyResult<Box<dyn Controller + Send>> {
    let cfg = world.config();
    let load = |json: &str| -> PyResult<PolicyFile> {
        let p: PolicyFile =
            serde_json::from_str(json).map_err(|e| value_error(format!("not a modlearn policy file: {e}")))?;
        p.validate().map_err(|e| value_error(format!("not a usable policy: {e}")))?;
        Ok(p)
    };
    Ok(match spec {
        ControllerSpec::Name(name) => match name.as_str() {
            "random" => Box::new(RandomController),
            "hand-fast" => Box::new(modlearn_gaits::hand_fast(cfg.motion, cfg.observation)),
            "hand-shape" => Box::new(modlearn_gaits::hand_shape(cfg.motion, cfg.observation)),
            other => {
                return Err(value_error(format!(
                    "unknown controller `{other}` (expected one of: random, hand-fast, hand-shape, policy:FILE, greedy:FILE, or a table of actions by observation)"
                )));
            }
        },
        ControllerSpec::Policy { json, greedy } => {
            let mode = if *greedy { EvalMode::Greedy } else { EvalMode::Stochastic };
            Box::new(load(json)?.controller(world, mode).map_err(value_error)?)
        }
        ControllerSpec::Table(actions) => Box::new(table(actions, cfg.observation)?),
    })
}

/// A rule table from a list of actions indexed by observation.
pub fn table(actions: &[i64], mode: ObservationMode) -> PyResult<RuleTable> {
    if actions.len() != mode.size() {
        return Err(value_error(format!(
            "a controller table needs one action per observation: {} for {} observations, got {}",
            mode.size(),
            mode,
            actions.len()
        )));
    }
    let mut t = RuleTable::new(mode);
    for (o, &a) in actions.iter().enumerate() {
        t.set(modlearn_sim::Observation(o as u32), crate::episode::action(a)?);
    }
    Ok(t)
}

/// The actions of a hand-designed gait, indexed by observation.
pub fn gait_table(name: &str, motion: &str, observation: &str) -> PyResult<Vec<u8>> {
    let motion = motion.parse().map_err(value_error)?;
    let mode: ObservationMode = observation.parse().map_err(value_error)?;
    let t = match name {
        "hand-fast" => modlearn_gaits::hand_fast(motion, mode),
        "hand-shape" => modlearn_gaits::hand_shape(motion, mode),
        other => return Err(value_error(format!("unknown gait `{other}` (expected hand-fast or hand-shape)"))),
    };
    Ok((0..mode.size()).map(|o| t.action(modlearn_sim::Observation(o as u32)).index() as u8).collect())
}

/// Runs episodes as `modlearn run --json` does; returns its JSON (plus the
/// rewards) and the first episode's trace if asked.
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    world: WorldOpts,
    controller: ControllerSpec,
    controller_name: String,
    episodes: usize,
    seed: u64,
    trace: bool,
) -> PyResult<(String, Option<String>)> {
    if episodes == 0 {
        return Err(PyValueError::new_err("episodes must be at least 1"));
    }
    let mut world = world;
    if let (None, ControllerSpec::Policy { json, .. }) = (&world.timing, &controller) {
        // As `modlearn eval`: a policy is evaluated with the timing it was trained with.
        if let Ok(p) = serde_json::from_str::<PolicyFile>(json)
            && let Some(t) = p.trained_in
        {
            world.timing = Some(t.timing.name().to_string());
        }
    }
    let resolved = world.resolve()?;
    let mut w = resolved.world()?;
    crate::limits::check_items("episodes' rewards", episodes as u64, 8)?;
    if trace {
        let c = w.config();
        let bytes = modlearn_sim::limits::trace_bytes(w.len(), w.obstacles().len(), c.turns);
        crate::limits::check_items("bytes of the trace", bytes, 1)?;
    }
    let mut ctrl = build_controller(&controller, &w)?;
    let stop = AtomicBool::new(false);
    let (rewards, wall, trace_text) = detached(py, &stop, || {
        let mut rng = rng_from_seed(seed);
        let mut rewards = Vec::with_capacity(episodes);
        let started = Instant::now();
        let mut trace_text = None;
        if trace {
            let mut tw = TraceWriter::new(Vec::new());
            rewards.push(w.run_episode(&mut ctrl, &mut rng, &mut tw).reward);
            trace_text = Some(String::from_utf8(tw.finish().unwrap_or_default()).unwrap_or_default());
        }
        while rewards.len() < episodes && !stop.load(Ordering::Relaxed) {
            rewards.push(w.run_episode(&mut ctrl, &mut rng, &mut ()).reward);
        }
        (rewards, started.elapsed().as_secs_f64(), trace_text)
    })?;
    let (mean, std) = mean_std(&rewards);
    let turns = resolved.config.turns;
    let v = serde_json::json!({
        "episodes": episodes,
        "modules": w.len(),
        "turns": turns,
        "motion": resolved.config.motion.name(),
        "observation": resolved.config.observation.name(),
        "timing": resolved.config.timing.name(),
        "controller": controller_name,
        "seed": seed,
        "mean_reward": mean,
        "std_reward": std,
        "percent_of_t": percent_of_t(mean, turns),
        "std_percent_of_t": percent_of_t(std, turns),
        "wall_seconds": wall,
        "rewards": rewards,
    });
    Ok((serde_json::to_string(&v).map_err(value_error)?, trace_text))
}
