//! Learned policies as data ([`PolicyFile`]) and back as controllers.

use modlearn_sim::{Action, Controller, Decision, NUM_ACTIONS, ObservationMode, Sensors, SimRng, TaskKind, World};
use serde::{Deserialize, Serialize};

use crate::config::Algo;
use crate::error::LearnError;
use crate::options::Mask;
use crate::policy::BoltzmannTable;

/// The `format` tag of a [`PolicyFile`].
pub const POLICY_FORMAT: &str = "modlearn-policy";
/// The current policy file version.
pub const POLICY_VERSION: u32 = 1;

/// What a policy's table values are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TableKind {
    /// Boltzmann preferences `θ` (GAPS, DGAPS, IGAPS).
    Preferences,
    /// Action values `Q` (Q-learning); a stochastic evaluation is Boltzmann over `Q/τ`.
    QValues,
}

/// One table of a policy and its cumulative visit counts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyTable {
    /// `θ[o][a]` (or `Q[o][a]`), one row per observation.
    pub theta: Vec<[f64; NUM_ACTIONS]>,
    /// How often each observation was visited during training.
    pub visits: Vec<u64>,
}

/// A learned policy, serialisable (JSON): one table shared by all modules
/// (GAPS, IGAPS) or one per module (DGAPS, Q-learning).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyFile {
    /// Always [`POLICY_FORMAT`].
    pub format: String,
    /// Always [`POLICY_VERSION`].
    pub version: u32,
    /// The algorithm that learned it.
    pub algo: Algo,
    /// The observation encoding the tables are indexed by.
    pub observation: ObservationMode,
    /// The number of rows of every table (256 or 6561).
    pub obs_size: usize,
    /// Temperature `τ`.
    pub tau: f64,
    /// The mask the policy was trained with (and is evaluated with).
    pub mask: Mask,
    /// What the table values are.
    pub kind: TableKind,
    /// The robot size it was trained on (the number of tables, if per module).
    pub modules: usize,
    /// The tables.
    pub tables: Vec<PolicyTable>,
    /// The world it was trained in (motion model and `T`), so that an
    /// evaluation can default to it; absent in files of older versions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trained_in: Option<TrainedIn>,
    /// The task it was trained for (SPEC v3 section 13; absent: locomotion).
    #[serde(default, skip_serializing_if = "TaskKind::is_locomotion")]
    pub task: TaskKind,
    /// The sensors its observations carry (absent: none); they are part of
    /// what an observation index means.
    #[serde(default, skip_serializing_if = "Sensors::is_empty")]
    pub sensors: Sensors,
}

/// The world settings a policy was trained in (and is evaluated in unless told otherwise).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrainedIn {
    /// The motion model.
    pub motion: modlearn_sim::MotionModel,
    /// Turns per episode.
    pub turns: u32,
    /// The decision timing (absent, so sequential, in files of sequential
    /// runs and of older versions).
    #[serde(default, skip_serializing_if = "modlearn_sim::DecisionTiming::is_sequential")]
    pub timing: modlearn_sim::DecisionTiming,
}

/// How a policy is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum EvalMode {
    /// Sample the Boltzmann distribution (masked if the policy is).
    #[default]
    Stochastic,
    /// Always the action of largest value (legal, if masked; ties: NOP if it is among them, else the lowest index).
    Greedy,
}

fn bad(msg: impl Into<String>) -> LearnError {
    LearnError::BadPolicy(msg.into())
}

impl PolicyFile {
    /// Checks that the file's parts fit together.
    pub fn validate(&self) -> Result<(), LearnError> {
        if self.format != POLICY_FORMAT || self.version != POLICY_VERSION {
            return Err(bad(format!(
                "format `{}` version {} (expected `{POLICY_FORMAT}` version {POLICY_VERSION})",
                self.format, self.version
            )));
        }
        let expected = self.observation.size() * self.sensors.values() as usize;
        if self.obs_size != expected {
            return Err(bad(format!(
                "obs_size {} does not match {} observations with sensors {} ({expected})",
                self.obs_size, self.observation, self.sensors
            )));
        }
        if !(self.tau > 0.0 && self.tau.is_finite()) {
            return Err(bad(format!("tau = {} must be finite and > 0", self.tau)));
        }
        let expected = if self.algo.per_module() { self.modules } else { 1 };
        if self.tables.len() != expected || expected == 0 {
            return Err(bad(format!(
                "{} tables for a {} policy of {} modules",
                self.tables.len(),
                self.algo,
                self.modules
            )));
        }
        for (i, t) in self.tables.iter().enumerate() {
            if t.theta.len() != self.obs_size || t.visits.len() != self.obs_size {
                return Err(bad(format!(
                    "table {i} has {} rows and {} visit counts, expected {}",
                    t.theta.len(),
                    t.visits.len(),
                    self.obs_size
                )));
            }
            if t.theta.iter().flatten().any(|x| !x.is_finite()) {
                return Err(bad(format!("table {i} holds a value that is not finite")));
            }
        }
        Ok(())
    }

    /// Whether there is one table per module.
    pub fn per_module(&self) -> bool {
        self.algo.per_module()
    }

    /// A controller that acts by this policy in `world`. Fails if the file is
    /// invalid, if the world's observation mode is not the policy's, or if a
    /// per-module policy has fewer tables than the world has modules (a
    /// smaller robot uses the first `N` tables, as in a world family's training).
    pub fn controller(&self, world: &World, mode: EvalMode) -> Result<PolicyController, LearnError> {
        self.validate()?;
        let wmode = world.config().observation;
        if wmode != self.observation {
            let hint = if self.observation == ObservationMode::Binary {
                " (convert it with `modlearn policy convert --to ternary IN OUT`: the ternary policy acts the same)"
            } else {
                ""
            };
            return Err(bad(format!(
                "the policy is for {} observations ({} rows) but the world uses {} observations ({} rows){hint}",
                self.observation,
                self.obs_size,
                wmode,
                wmode.size()
            )));
        }
        let (task, sensors) = (world.config().task, world.config().sensors);
        if sensors != self.sensors {
            return Err(bad(format!(
                "the policy was trained with sensors {} but the world's modules sense {sensors} (set --sensors {} to run it)",
                self.sensors, self.sensors
            )));
        }
        if task != self.task {
            return Err(bad(format!(
                "the policy was trained for the `{}` task but the world's task is `{task}` (set --task {} to run it)",
                self.task, self.task
            )));
        }
        if self.per_module() && world.len() > self.tables.len() {
            return Err(bad(format!(
                "the policy has one table for each of {} modules but the world has {} modules (a per-module policy runs robots of at most its size)",
                self.tables.len(),
                world.len()
            )));
        }
        let tables = self.tables.iter().map(|t| BoltzmannTable::from_theta(t.theta.clone(), self.tau)).collect();
        Ok(PolicyController { tables, per_module: self.per_module(), mask: self.mask, mode })
    }
}

/// A fixed (non-learning) controller built from a [`PolicyFile`].
#[derive(Clone, Debug)]
pub struct PolicyController {
    tables: Vec<BoltzmannTable>,
    per_module: bool,
    mask: Mask,
    mode: EvalMode,
}

impl Controller for PolicyController {
    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let t = if self.per_module { decision.module().index() } else { 0 };
        let o = decision.observation().index();
        let table = &mut self.tables[t];
        match (self.mode, self.mask) {
            (EvalMode::Stochastic, Mask::None) => table.sample(o, rng),
            (EvalMode::Stochastic, Mask::Illegal) => table.sample_masked(o, decision.legal_actions(), rng).0,
            (EvalMode::Greedy, Mask::None) => table.greedy(o),
            (EvalMode::Greedy, Mask::Illegal) => table.greedy_masked(o, decision.legal_actions()),
        }
    }
}
