//! Checkpoints: everything a [`Trainer`] needs to continue a run exactly,
//! and resuming from one (a checkpoint of another world or configuration is
//! refused with the reason).

use modlearn_sim::NUM_ACTIONS;
use serde::{Deserialize, Serialize};

use super::{Learner, StageReport, Trainer};
use crate::baseline::Baseline;
use crate::config::LearnConfig;
use crate::convergence::block_means;
use crate::error::LearnError;
use crate::family::FamilyCheckpoint;
use crate::gaps::{Dgaps, Gaps, LearnerState};
use crate::obs_baseline::ObservationBaselines;
use crate::options::Algo;
use crate::policy::BoltzmannTable;
use crate::qlearn::QLearning;
use crate::world_spec::WorldSpec;
use modlearn_sim::SimRng;

/// Everything a [`Trainer`] needs to continue: parameters, RNG state,
/// counters, reward history and IGAPS stage state. Floating-point parameters
/// and rewards are stored as their IEEE bit patterns (`u64`), so that any
/// serde format restores them exactly (use a format with full `u64` range,
/// such as JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Always [`CHECKPOINT_FORMAT`].
    pub format: String,
    /// Always [`CHECKPOINT_VERSION`].
    pub version: u32,
    /// The run's seed.
    pub seed: u64,
    /// The world it was trained on.
    pub spec: WorldSpec,
    /// The configuration.
    pub config: LearnConfig,
    /// Episodes done.
    pub episodes_done: u64,
    /// Module-actions done.
    pub actions: u64,
    /// The generator's state.
    pub rng: SimRng,
    /// Every episode's global reward, as `f64::to_bits`.
    pub reward_bits: Vec<u64>,
    /// The tables (one, or one per module), each row as `f64::to_bits`.
    pub table_bits: Vec<Vec<[u64; NUM_ACTIONS]>>,
    /// Cumulative visits per observation, one list per table.
    pub visits: Vec<Vec<u64>>,
    /// IGAPS stages so far (empty for other algorithms).
    pub stages: Vec<StageReport>,
    /// Whether IGAPS has finished its last stage.
    pub finished: bool,
    /// Each table's learner state beyond the table, as
    /// `[episodes, baseline mean as f64::to_bits, baseline count]` (empty in
    /// checkpoints written before the state existed: a fresh state).
    #[serde(default)]
    pub learner_states: Vec<[u64; 3]>,
    /// With `baseline_per = observation`: each table's per-observation
    /// baselines, `[mean as f64::to_bits, count]` per observation (absent otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub observation_baselines: Vec<Vec<[u64; 2]>>,
    /// Tasks but `locomotion`: every episode's record (absent otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub task_records: Vec<crate::task_stats::TaskRecord>,
    /// The world family of a run on more than one world (absent otherwise;
    /// `spec` is then its largest robot's world).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub family: Option<FamilyCheckpoint>,
}

pub(super) fn state_bits(s: &LearnerState) -> [u64; 3] {
    [s.episodes, s.baseline.mean.to_bits(), s.baseline.count]
}

fn state_from_bits(b: &[u64; 3]) -> LearnerState {
    LearnerState { episodes: b[0], baseline: Baseline { mean: f64::from_bits(b[1]), count: b[2] } }
}

/// The `format` tag of a [`Checkpoint`].
pub const CHECKPOINT_FORMAT: &str = "modlearn-checkpoint";
/// The current checkpoint version.
pub const CHECKPOINT_VERSION: u32 = 1;

pub(super) fn bad(msg: impl Into<String>) -> LearnError {
    LearnError::BadCheckpoint(msg.into())
}

impl Trainer {
    fn learner_states(&self) -> Vec<[u64; 3]> {
        match &self.learner {
            Learner::Gaps(l) => vec![state_bits(&l.state())],
            Learner::Dgaps(l) => l.states().iter().map(state_bits).collect(),
            Learner::Q(_) => Vec::new(),
        }
    }

    fn observation_baseline_bits(&self) -> Vec<Vec<[u64; 2]>> {
        match &self.learner {
            Learner::Gaps(l) => l.observation_baselines_ref().map(ObservationBaselines::bits).into_iter().collect(),
            Learner::Dgaps(l) => l.observation_baselines_ref().iter().map(ObservationBaselines::bits).collect(),
            Learner::Q(_) => Vec::new(),
        }
    }

    /// Everything needed to continue this run exactly.
    pub fn checkpoint(&self) -> Checkpoint {
        let (tables, visits) = self.tables();
        Checkpoint {
            format: CHECKPOINT_FORMAT.to_string(),
            version: CHECKPOINT_VERSION,
            seed: self.seed,
            spec: self.spec.clone(),
            config: self.config.clone(),
            episodes_done: self.episodes_done(),
            actions: self.actions,
            rng: self.rng.clone(),
            reward_bits: self.rewards.iter().map(|r| r.to_bits()).collect(),
            task_records: self.task_records.clone(),
            table_bits: tables.iter().map(|t| t.iter().map(|row| row.map(f64::to_bits)).collect()).collect(),
            visits: visits.iter().map(|v| v.to_vec()).collect(),
            stages: self.stages().to_vec(),
            finished: self.is_finished(),
            learner_states: self.learner_states(),
            observation_baselines: self.observation_baseline_bits(),
            family: self.family.as_ref().map(|f| FamilyCheckpoint {
                worlds: f.family().clone(),
                current: f.current(),
                baselines: f.baseline_bits(),
            }),
        }
    }

    /// Continues a run on one world from `checkpoint`. The spec must be the
    /// checkpoint's and the config the same (floating-point values may differ
    /// by rounding, as after a text round trip; the values given here are
    /// used), else a [`LearnError::BadCheckpoint`] says what differs.
    pub(super) fn resume_one(
        spec: &WorldSpec,
        config: &LearnConfig,
        checkpoint: Checkpoint,
    ) -> Result<Trainer, LearnError> {
        let c = checkpoint;
        if c.format != CHECKPOINT_FORMAT || c.version != CHECKPOINT_VERSION {
            return Err(bad(format!(
                "format `{}` version {} (expected `{CHECKPOINT_FORMAT}` {CHECKPOINT_VERSION})",
                c.format, c.version
            )));
        }
        if &c.spec != spec {
            return Err(bad("it was made for another world"));
        }
        if c.family.is_some() {
            return Err(bad("it was made for a family of worlds (resume it with its family)"));
        }
        if !same_config(config, &c.config) {
            return Err(bad("it was made with another learning configuration"));
        }
        // The checkpoint's tables replace the start's.
        let mut t = Trainer::build(spec, config, c.seed)?;
        let obs = spec.config.observation_size();
        let n = spec.modules();
        let expected_tables = if config.algo.per_module() { n } else { 1 };
        if c.table_bits.len() != expected_tables || c.visits.len() != expected_tables {
            return Err(bad(format!("{} tables, expected {expected_tables}", c.table_bits.len())));
        }
        if c.table_bits.iter().any(|t| t.len() != obs) || c.visits.iter().any(|v| v.len() != obs) {
            return Err(bad(format!("a table's size is not the observation space's ({obs})")));
        }
        if c.episodes_done != c.reward_bits.len() as u64 {
            return Err(bad("episode count and reward history disagree"));
        }
        let tables: Vec<Vec<[f64; NUM_ACTIONS]>> =
            c.table_bits.iter().map(|t| t.iter().map(|row| row.map(f64::from_bits)).collect()).collect();
        if tables.iter().flatten().flatten().any(|x| !x.is_finite()) {
            return Err(bad("a parameter is not finite"));
        }
        {
            // xoshiro's all-zero state is degenerate: it only ever yields 0.
            let mut probe = c.rng.clone();
            if (0..4).all(|_| modlearn_sim::below(&mut probe, u32::MAX) == 0) {
                return Err(bad("the generator's state is degenerate"));
            }
        }
        t.rng = c.rng;
        t.rewards = c.reward_bits.iter().map(|&b| f64::from_bits(b)).collect();
        let tasked = !spec.config.task.is_locomotion();
        if c.task_records.len() != if tasked { t.rewards.len() } else { 0 } {
            return Err(bad("its task records do not match its episodes"));
        }
        t.task_records = c.task_records;
        t.actions = c.actions;
        let states: Vec<LearnerState> = c.learner_states.iter().map(state_from_bits).collect();
        let per_table_states = config.algo != Algo::QLearning;
        if per_table_states && !states.is_empty() && states.len() != expected_tables {
            return Err(bad(format!("{} learner states, expected {expected_tables}", states.len())));
        }
        if states.iter().any(|s| !s.baseline.mean.is_finite()) {
            return Err(bad("a baseline is not finite"));
        }
        let mut tables = tables.into_iter();
        let mut visits = c.visits.into_iter();
        match &mut t.learner {
            Learner::Gaps(l) => {
                let table = BoltzmannTable::from_theta(tables.next().unwrap_or_default(), config.tau);
                *l = Gaps::with_table(table, config.alpha, config.mask).with_options(config.gaps_options());
                *l.visits_mut() = visits.next().unwrap_or_default();
                l.set_state(states.first().copied().unwrap_or_default());
            }
            Learner::Dgaps(l) => {
                let ts = tables.map(|th| BoltzmannTable::from_theta(th, config.tau)).collect();
                *l = Dgaps::with_tables(ts, config.alpha, config.mask)
                    .with_options(config.gaps_options())
                    .with_comm(config.comm(), spec.config.motion);
                *l.visits_mut() = visits.collect();
                if !states.is_empty() {
                    l.set_states(states);
                }
            }
            Learner::Q(l) => {
                *l = QLearning::with_tables(tables.collect(), config.q, config.tau, config.mask);
                *l.visits_mut() = visits.collect();
            }
        }
        t.restore_observation_baselines(&c.observation_baselines)?;
        if let Some(g) = &mut t.igaps {
            let stages = c.stages;
            let consistent = !stages.is_empty()
                && stages.len() <= g.schedule.len()
                && stages.iter().zip(&g.schedule).all(|(s, &m)| s.modules == m)
                && stages.iter().rev().skip(1).all(|s| s.ended)
                && stages.last().is_some_and(|s| s.start_episode.checked_add(s.episodes) == Some(c.episodes_done))
                && c.finished == (stages.len() == g.schedule.len() && stages.last().is_some_and(|s| s.ended));
            if !consistent {
                return Err(bad("its IGAPS stages do not fit the schedule and episode count"));
            }
            let last = stages.last().expect("checked");
            let own = &t.rewards[last.start_episode as usize..];
            g.block_means = block_means(own, t.params.block);
            g.finished = c.finished;
            let modules = last.modules;
            g.stages = stages;
            t.world = spec.build(Some(modules))?;
        } else if !c.stages.is_empty() || c.finished {
            return Err(bad("IGAPS stage state in a checkpoint of another algorithm"));
        }
        Ok(t)
    }

    /// Puts a checkpoint's per-observation baselines into the learner: one
    /// list per table with `baseline_per = observation`, none otherwise.
    fn restore_observation_baselines(&mut self, bits: &[Vec<[u64; 2]>]) -> Result<(), LearnError> {
        let slots: Vec<&mut ObservationBaselines> = match &mut self.learner {
            Learner::Gaps(l) => l.observation_baselines_mut().into_iter().collect(),
            Learner::Dgaps(l) => l.observation_baselines_mut().iter_mut().collect(),
            Learner::Q(_) => Vec::new(),
        };
        if bits.len() != slots.len() {
            return Err(bad(format!("{} tables of observation baselines, expected {}", bits.len(), slots.len())));
        }
        for (slot, b) in slots.into_iter().zip(bits) {
            slot.set_bits(b).map_err(bad)?;
        }
        Ok(())
    }

    /// Continues a run from a checkpoint with the spec (or family) and config stored in it.
    pub fn from_checkpoint(checkpoint: Checkpoint) -> Result<Trainer, LearnError> {
        let config = checkpoint.config.clone();
        if let Some(f) = &checkpoint.family {
            let family = f.worlds.clone();
            return Trainer::builder(&family, &config).resume(checkpoint);
        }
        let spec = checkpoint.spec.clone();
        Trainer::builder(&spec, &config).resume(checkpoint)
    }
}

/// Configs equal up to floating-point rounding (relative 1e-12).
fn same_config(a: &LearnConfig, b: &LearnConfig) -> bool {
    fn close(x: f64, y: f64) -> bool {
        x == y || (x - y).abs() <= 1e-12 * x.abs().max(y.abs())
    }
    let mut b = b.clone();
    let fix = |x: f64, y: &mut f64| {
        if close(x, *y) {
            *y = x;
        }
    };
    fix(a.alpha, &mut b.alpha);
    fix(a.tau, &mut b.tau);
    fix(a.q.alpha, &mut b.q.alpha);
    fix(a.q.gamma, &mut b.q.gamma);
    fix(a.q.epsilon, &mut b.q.epsilon);
    fix(a.baseline, &mut b.baseline);
    fix(a.tau_start, &mut b.tau_start);
    fix(a.share_params, &mut b.share_params);
    if let (Some(x), Some(y)) = (a.convergence.epsilon, b.convergence.epsilon.as_mut()) {
        fix(x, y);
    }
    *a == b
}
