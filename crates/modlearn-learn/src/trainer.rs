//! The training driver: deterministic given `(spec, config, seed)`, resumable
//! from a [`Checkpoint`] with bit-identical results.

use modlearn_sim::{NUM_ACTIONS, ObservationMode, SimRng, World, rng_from_seed};
use serde::{Deserialize, Serialize};

use crate::config::LearnConfig;
use crate::convergence::{Convergence, ConvergenceParams, ConvergenceReport, block_means, convergence, plateau_at_end};
use crate::error::LearnError;
use crate::family::{FamilyWorlds, WorldFamily};
use crate::gaps::{Dgaps, Gaps};
use crate::options::Algo;
use crate::options::{Init, LastStage, StageEnd, StageRestart};
use crate::policy::BoltzmannTable;
use crate::policy_file::{POLICY_FORMAT, POLICY_VERSION, PolicyFile, PolicyTable, TableKind};
use crate::qlearn::QLearning;
use crate::task_stats::TaskRecord;
use crate::warm_start::{StartTables, start_from_policy, start_from_rules};
use crate::world_spec::WorldSpec;

mod builder;
mod checkpoint;
pub use builder::{TrainWorlds, TrainerBuilder};
use checkpoint::bad;
pub use checkpoint::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION, Checkpoint};
mod family;
use family::states_mut;
mod finite;

/// What the progress callback sees after every episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeDone {
    /// Episodes done so far, this one included (over all IGAPS stages).
    pub episode: u64,
    /// This episode's global reward `R`.
    pub reward: f64,
    /// The robot's size in this episode.
    pub modules: usize,
    /// The IGAPS stage (from 0), if IGAPS.
    pub stage: Option<usize>,
    /// Module-actions executed so far.
    pub actions: u64,
}

/// One IGAPS stage: a GAPS run on a robot of `modules` modules, started from
/// the previous stage's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    /// The robot's size.
    pub modules: usize,
    /// The global episode index at which the stage started.
    pub start_episode: u64,
    /// Episodes run in the stage so far.
    pub episodes: u64,
    /// Whether the stage is over (by its plateau rule or its budget).
    pub ended: bool,
    /// Whether it ended by the online plateau rule (SPEC section 9).
    pub converged: bool,
    /// Episodes from the stage's first to the first block of the plateau that
    /// ended it, `W · (i − 1)`; `None` if it did not converge.
    pub episodes_to_convergence: Option<u64>,
    /// The same counted from the run's first episode (all previous stages'
    /// episodes included): IGAPS's cumulative episodes to convergence.
    pub cumulative_episodes_to_convergence: Option<u64>,
    /// The mean of the plateau's `K` blocks, if it converged.
    pub plateau_mean: Option<f64>,
}

// One per trainer, so the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum Learner {
    Gaps(Gaps),
    Dgaps(Dgaps),
    Q(QLearning),
}

#[derive(Clone, Debug)]
struct Igaps {
    schedule: Vec<usize>,
    stages: Vec<StageReport>,
    block_means: Vec<f64>,
    finished: bool,
}

/// Drives one learner over episodes of one world; a pure function of
/// `(spec, config, seed)`: all randomness comes from one [`SimRng`] seeded
/// with `rng_from_seed(seed)`.
///
/// [`Trainer::run`] can be called repeatedly; a [`Trainer::checkpoint`] taken
/// between calls and given to [`TrainerBuilder::resume`] continues exactly as an
/// uninterrupted run would.
#[derive(Clone, Debug)]
pub struct Trainer {
    spec: WorldSpec,
    config: LearnConfig,
    params: ConvergenceParams,
    seed: u64,
    world: World,
    rng: SimRng,
    learner: Learner,
    rewards: Vec<f64>,
    /// Tasks but `locomotion`: every episode's success, turns, moves and measure.
    task_records: Vec<TaskRecord>,
    actions: u64,
    igaps: Option<Igaps>,
    /// The other worlds of a family (`None` for one world).
    family: Option<FamilyWorlds>,
    /// The episode after which a parameter or baseline was first seen not
    /// finite, and which (see [`Trainer::diverged`]).
    diverged: Option<(u64, String)>,
}

impl Trainer {
    /// A fresh run on one world, from `θ = 0` or the rules `config.init`
    /// names; the shorthand of `Trainer::builder(spec, config).start(seed)`.
    /// Fails with a clear error on a bad configuration or world.
    pub fn new(spec: &WorldSpec, config: &LearnConfig, seed: u64) -> Result<Trainer, LearnError> {
        Trainer::builder(spec, config).start(seed)
    }

    /// A fresh run on one world whose parameters start where `config.init`
    /// says (SPEC section 8, warm start); `policy` is the saved policy of
    /// `init = policy:FILE` (this crate reads no files).
    pub(super) fn start_one(
        spec: &WorldSpec,
        config: &LearnConfig,
        seed: u64,
        policy: Option<&PolicyFile>,
    ) -> Result<Trainer, LearnError> {
        let mut t = Trainer::build(spec, config, seed)?;
        if let Some(start) = start_tables(spec, config, policy)? {
            t.install(start);
        }
        Ok(t)
    }

    /// Puts the starting tables into the learner.
    fn install(&mut self, start: StartTables) {
        let c = &self.config;
        self.learner = match &self.learner {
            Learner::Gaps(_) => {
                let table = BoltzmannTable::from_theta(start.into_iter().next().expect("one table"), c.tau);
                Learner::Gaps(Gaps::with_table(table, c.alpha, c.mask).with_options(c.gaps_options()))
            }
            Learner::Dgaps(_) => {
                let tables = start.into_iter().map(|t| BoltzmannTable::from_theta(t, c.tau)).collect();
                Learner::Dgaps(
                    Dgaps::with_tables(tables, c.alpha, c.mask)
                        .with_options(c.gaps_options())
                        .with_comm(c.comm(), self.spec.config.motion),
                )
            }
            Learner::Q(_) => Learner::Q(QLearning::with_tables(start, c.q, c.tau, c.mask)),
        };
    }

    /// A fresh run with every parameter at zero.
    fn build(spec: &WorldSpec, config: &LearnConfig, seed: u64) -> Result<Trainer, LearnError> {
        let n = spec.modules();
        config.validate(n, spec.config.turns)?;
        let params = config.convergence.resolve(spec.config.turns);
        let obs = spec.config.observation_size();
        let (world, learner, igaps) = match config.algo {
            Algo::Gaps => (spec.build(None)?, Learner::Gaps(new_gaps(obs, config)), None),
            Algo::Dgaps => (
                spec.build(None)?,
                Learner::Dgaps(
                    Dgaps::new(n, obs, config.alpha, config.tau, config.mask)
                        .with_options(config.gaps_options())
                        .with_comm(config.comm(), spec.config.motion),
                ),
                None,
            ),
            Algo::QLearning => {
                (spec.build(None)?, Learner::Q(QLearning::new(n, obs, config.q, config.tau, config.mask)), None)
            }
            Algo::Igaps => {
                let schedule = config.schedule_for(n);
                // Build every stage's world now, so a bad stage fails before training.
                for &m in &schedule {
                    spec.build(Some(m))?;
                }
                let world = spec.build(Some(schedule[0]))?;
                let stage = new_stage(schedule[0], 0);
                let igaps = Igaps { schedule, stages: vec![stage], block_means: Vec::new(), finished: false };
                (world, Learner::Gaps(new_gaps(obs, config)), Some(igaps))
            }
        };
        Ok(Trainer {
            spec: spec.clone(),
            config: config.clone(),
            params,
            seed,
            world,
            rng: rng_from_seed(seed),
            learner,
            rewards: Vec::new(),
            task_records: Vec::new(),
            actions: 0,
            igaps,
            family: None,
            diverged: None,
        })
    }

    /// The world family, if the run trains on more than one world.
    pub fn family(&self) -> Option<&WorldFamily> {
        self.family.as_ref().map(|f| f.family())
    }

    /// The world spec (of a family: its largest robot's world).
    pub fn spec(&self) -> &WorldSpec {
        &self.spec
    }

    /// The configuration.
    pub fn config(&self) -> &LearnConfig {
        &self.config
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The resolved convergence parameters.
    pub fn convergence_params(&self) -> ConvergenceParams {
        self.params
    }

    /// The world of the current episode (for IGAPS, of the current stage; of
    /// a family, the last one drawn).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Episodes done.
    pub fn episodes_done(&self) -> u64 {
        self.rewards.len() as u64
    }

    /// Every episode's global reward `R`, in order (for IGAPS, of whichever
    /// robot size the episode ran with: see [`Trainer::stages`]).
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// Tasks but `locomotion`: every episode's success, turns, moves and
    /// final measure, in order (empty for `locomotion`).
    pub fn task_records(&self) -> &[TaskRecord] {
        &self.task_records
    }

    /// Module-actions executed.
    pub fn actions(&self) -> u64 {
        self.actions
    }

    /// The IGAPS stages so far, the current one last (empty for other algorithms).
    pub fn stages(&self) -> &[StageReport] {
        self.igaps.as_ref().map_or(&[], |g| &g.stages)
    }

    /// Whether training can go on: false only once IGAPS's last stage ended.
    pub fn is_finished(&self) -> bool {
        self.igaps.as_ref().is_some_and(|g| g.finished)
    }

    /// Runs up to `episodes` more episodes (fewer if IGAPS finishes) and
    /// returns how many ran. `on_episode` is called after each.
    pub fn run(&mut self, episodes: u64, mut on_episode: impl FnMut(&EpisodeDone)) -> u64 {
        let mut done = 0;
        while done < episodes && !self.is_finished() && self.diverged.is_none() {
            let progress = self.episode();
            done += 1;
            on_episode(&progress);
        }
        done
    }

    /// Runs until `total_episodes` are done in all (or IGAPS finishes).
    pub fn run_until(&mut self, total_episodes: u64, on_episode: impl FnMut(&EpisodeDone)) -> u64 {
        self.run(total_episodes.saturating_sub(self.episodes_done()), on_episode)
    }

    fn episode(&mut self) -> EpisodeDone {
        if let Some(f) = &mut self.family {
            f.draw(&mut self.world, &mut self.rng);
            f.load_baselines(states_mut(&mut self.learner));
        }
        let summary = match &mut self.learner {
            Learner::Gaps(l) => self.world.run_episode(l, &mut self.rng, &mut ()),
            Learner::Dgaps(l) => {
                let summary = self.world.run_episode(l, &mut self.rng, &mut ());
                l.finish_episode(&self.world);
                summary
            }
            Learner::Q(l) => self.world.run_episode(l, &mut self.rng, &mut ()),
        };
        if let Some(f) = &mut self.family {
            f.store_baselines(states_mut(&mut self.learner));
        }
        let modules = self.world.len();
        self.actions += modules as u64 * summary.turns as u64;
        self.rewards.push(summary.reward);
        if !self.spec.config.task.is_locomotion() {
            self.task_records.push(TaskRecord::of(&summary, &self.world));
        }
        let stage = self.igaps.as_ref().map(|g| g.stages.len() - 1);
        if self.igaps.is_some() {
            self.igaps_bookkeeping();
        }
        if self.diverged.is_none() {
            self.diverged = self.non_finite_flag().map(|what| (self.episodes_done(), what));
        }
        EpisodeDone { episode: self.episodes_done(), reward: summary.reward, modules, stage, actions: self.actions }
    }

    /// After an IGAPS episode: the stage's online convergence test and budget.
    fn igaps_bookkeeping(&mut self) {
        let w = self.params.block;
        let k = self.params.plateau_blocks;
        let eps = self.params.epsilon;
        let c = &self.config;
        let Some(g) = self.igaps.as_mut() else { return };
        let last = g.stages.len() == g.schedule.len();
        let run_on = last && c.last_stage == LastStage::RunOn;
        let stage = g.stages.last_mut().expect("a stage");
        stage.episodes += 1;
        if stage.episodes % w as u64 == 0 {
            let end = self.rewards.len();
            let b = &self.rewards[end - w..end];
            g.block_means.push(b.iter().sum::<f64>() / w as f64);
            if !stage.converged
                && stage.episodes >= c.stage_min_episodes
                && plateau_at_end(&g.block_means, &self.params)
            {
                let blocks = g.block_means.len();
                let first = (blocks - k) as u64 * w as u64;
                let mean = g.block_means[blocks - k..].iter().sum::<f64>() / k as f64;
                // `learned`: a flat start is not the end of a stage.
                if c.stage_end == StageEnd::Plateau || mean > g.block_means[0] + eps {
                    stage.converged = true;
                    stage.episodes_to_convergence = Some(first);
                    stage.cumulative_episodes_to_convergence = Some(stage.start_episode + first);
                    stage.plateau_mean = Some(mean);
                    stage.ended = !run_on;
                }
            }
        }
        if !stage.ended && !run_on && stage.episodes >= c.stage_budget {
            stage.ended = true;
        }
        if stage.ended {
            let next = g.stages.len();
            if next == g.schedule.len() {
                g.finished = true;
                return;
            }
            let modules = g.schedule[next];
            g.stages.push(new_stage(modules, self.rewards.len() as u64));
            g.block_means.clear();
            // The world was built once in `new`, so this cannot fail.
            self.world = self.spec.build(Some(modules)).expect("stage world");
            if let Some(f) = &mut self.family {
                f.rebuild(&mut self.world, Some(modules)).expect("stage worlds");
            }
            if let Learner::Gaps(l) = &mut self.learner {
                l.next_stage(c.stage_restart == StageRestart::Schedules, c.stage_soften);
            }
        }
    }

    /// The verdict of SPEC section 9 on the rewards so far. For IGAPS: the run
    /// converged iff its last stage ended by the plateau rule, after the
    /// cumulative episodes of [`StageReport::cumulative_episodes_to_convergence`];
    /// `block_means` are then the last stage's.
    pub fn convergence(&self) -> ConvergenceReport {
        match &self.igaps {
            None => convergence(&self.rewards, self.params),
            Some(g) => {
                let last = g.stages.last().expect("a stage");
                let own = &self.rewards[last.start_episode as usize..];
                let b = block_means(own, self.params.block);
                let k = self.params.plateau_blocks;
                let final_mean = (b.len() >= k).then(|| b[b.len() - k..].iter().sum::<f64>() / k as f64);
                let on_last = g.stages.len() == g.schedule.len();
                let verdict = if self.config.last_stage == LastStage::RunOn && on_last {
                    // The last stage learned on past its plateau: SPEC section
                    // 9's verdict on its own rewards, counted from the run's start.
                    match convergence(own, self.params).convergence {
                        Convergence::Converged { episodes, plateau_mean } => {
                            Convergence::Converged { episodes: last.start_episode + episodes, plateau_mean }
                        }
                        other => other,
                    }
                } else {
                    match (g.finished && last.converged, last.cumulative_episodes_to_convergence) {
                        (true, Some(episodes)) => {
                            Convergence::Converged { episodes, plateau_mean: last.plateau_mean.unwrap_or(f64::NAN) }
                        }
                        _ => Convergence::DidNotConverge,
                    }
                };
                ConvergenceReport { convergence: verdict, block_means: b, final_mean }
            }
        }
    }

    /// The learned policy: its table(s) and cumulative visit counts (for
    /// IGAPS, the visits of the current stage's robot).
    pub fn policy(&self) -> PolicyFile {
        let (kind, tables): (TableKind, Vec<PolicyTable>) = match &self.learner {
            Learner::Gaps(l) => (
                TableKind::Preferences,
                vec![PolicyTable { theta: l.table().theta().to_vec(), visits: l.visits().to_vec() }],
            ),
            Learner::Dgaps(l) => (
                TableKind::Preferences,
                l.tables()
                    .iter()
                    .zip(l.visits())
                    .map(|(t, v)| PolicyTable { theta: t.theta().to_vec(), visits: v.clone() })
                    .collect(),
            ),
            Learner::Q(l) => (
                TableKind::QValues,
                l.tables()
                    .iter()
                    .zip(l.visits())
                    .map(|(t, v)| PolicyTable { theta: t.clone(), visits: v.clone() })
                    .collect(),
            ),
        };
        let observation = self.spec.config.observation;
        PolicyFile {
            format: POLICY_FORMAT.to_string(),
            version: POLICY_VERSION,
            algo: self.config.algo,
            observation,
            obs_size: self.spec.config.observation_size(),
            tau: self.current_tau(),
            mask: self.config.mask,
            kind,
            modules: match (&self.family, &self.igaps) {
                (Some(f), None) => f.family().max_modules(),
                _ => self.world.len(),
            },
            tables,
            trained_in: Some(crate::policy_file::TrainedIn {
                motion: self.spec.config.motion,
                turns: self.spec.config.turns,
                timing: self.spec.config.timing,
            }),
            task: self.spec.config.task,
            sensors: self.spec.config.sensors,
        }
    }

    /// The temperature the learned table(s) are at now (the final `τ` unless
    /// a temperature schedule is still running).
    fn current_tau(&self) -> f64 {
        match &self.learner {
            Learner::Gaps(l) => l.table().tau(),
            Learner::Dgaps(l) => l.tables().first().map_or(self.config.tau, |t| t.tau()),
            Learner::Q(_) => self.config.tau,
        }
    }

    fn tables(&self) -> (Vec<&[[f64; NUM_ACTIONS]]>, Vec<&[u64]>) {
        match &self.learner {
            Learner::Gaps(l) => (vec![l.table().theta()], vec![l.visits()]),
            Learner::Dgaps(l) => {
                (l.tables().iter().map(|t| t.theta()).collect(), l.visits().iter().map(|v| v.as_slice()).collect())
            }
            Learner::Q(l) => {
                (l.tables().iter().map(|t| t.as_slice()).collect(), l.visits().iter().map(|v| v.as_slice()).collect())
            }
        }
    }

    /// The observation mode of the learned tables.
    pub fn observation_mode(&self) -> ObservationMode {
        self.spec.config.observation
    }
}

/// The starting tables `config.init` asks for, or `None` for zeros.
fn start_tables(
    spec: &WorldSpec,
    config: &LearnConfig,
    policy: Option<&PolicyFile>,
) -> Result<Option<StartTables>, LearnError> {
    let (motion, observation) = (spec.config.motion, spec.config.observation);
    let modules = spec.modules();
    let gait = match &config.init {
        Init::Zero => return Ok(None),
        Init::HandFast => modlearn_gaits::Gait::HandFast,
        Init::HandShape => modlearn_gaits::Gait::HandShape,
        Init::Policy(path) => {
            let policy = policy.ok_or_else(|| {
                LearnError::BadPolicy(format!("init = policy:{path}, but the policy's tables were not given"))
            })?;
            return start_from_policy(policy, config.algo, modules, observation).map(Some);
        }
    };
    let rules = gait.table(motion, observation);
    Ok(Some(start_from_rules(&rules, config.init_strength, config.algo, modules)))
}

fn new_gaps(obs: usize, config: &LearnConfig) -> Gaps {
    Gaps::new(obs, config.alpha, config.tau, config.mask).with_options(config.gaps_options())
}

fn new_stage(modules: usize, start_episode: u64) -> StageReport {
    StageReport {
        modules,
        start_episode,
        episodes: 0,
        ended: false,
        converged: false,
        episodes_to_convergence: None,
        cumulative_episodes_to_convergence: None,
        plateau_mean: None,
    }
}
