//! Training results in the shape of `summary.json`: one implementation for
//! every front end (the `modlearn` command and the Python package), so that
//! they report the same numbers for the same run.

use crate::config::LearnConfig;
use crate::convergence::Convergence;
use crate::family::WorldFamily;
use crate::policy_file::PolicyFile;
use crate::task_stats::TaskStats;
use crate::trainer::{StageReport, Trainer};
use crate::world_spec::WorldSpec;
use modlearn_sim::percent_of_t;
use serde::Serialize;

/// Mean and sample standard deviation; the deviation is NaN (reported as
/// missing) for fewer than two samples, since one sample says nothing about spread.
pub fn mean_std(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// SPEC section 9's `L`: the mean reward of the last `K` blocks of `W`
/// episodes, or of all episodes if there are fewer.
pub fn final_mean_reward(rewards: &[f64], learn: &LearnConfig) -> f64 {
    let tail = &rewards[final_window(rewards.len(), learn)..];
    tail.iter().sum::<f64>() / tail.len().max(1) as f64
}

/// Where the last `K` blocks of `W` episodes of `episodes` begin (0 if there are fewer).
fn final_window(episodes: usize, learn: &LearnConfig) -> usize {
    let n = (learn.convergence.block * learn.convergence.plateau_blocks).min(episodes).max(1);
    episodes.saturating_sub(n)
}

/// The verdict's name in summaries.
pub fn verdict_name(v: &Convergence) -> &'static str {
    match v {
        Convergence::Converged { .. } => "converged",
        Convergence::DidNotConverge => "did not converge",
        Convergence::DidNotLearn => "did not learn",
    }
}

/// One seed's result: what `summary.json` says of it, plus its rewards and
/// policy (kept for curves and policy files, not serialised).
#[derive(Clone, Debug, Serialize)]
pub struct SeedRun {
    /// The seed.
    pub seed: u64,
    /// SPEC section 9's verdict: converged or not.
    pub converged: bool,
    /// The verdict's name.
    pub verdict: String,
    /// Episodes to convergence, if it converged.
    pub episodes_to_convergence: Option<u64>,
    /// `L`, the mean reward of the last `K` blocks.
    pub final_mean_reward: f64,
    /// `L` as a percentage of `T`.
    pub percent_of_t: f64,
    /// Episodes run.
    pub episodes: u64,
    /// Wall time of the training, in seconds.
    pub wall_seconds: f64,
    /// Module-actions per second of computing.
    pub actions_per_sec: f64,
    /// IGAPS stages (empty for the other algorithms).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<StageReport>,
    /// Tasks but `locomotion`: the task's figures over the last `K` blocks
    /// (the episodes of `final_mean_reward`).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub task: Option<TaskStats>,
    /// Every episode's global reward.
    #[serde(skip)]
    pub rewards: Vec<f64>,
    /// The learned policy.
    #[serde(skip)]
    pub policy: Option<PolicyFile>,
}

impl SeedRun {
    /// The result of a trainer as it stands, given its timings.
    pub fn of(trainer: &Trainer, wall_seconds: f64, actions_per_sec: f64) -> SeedRun {
        let report = trainer.convergence();
        let rewards = trainer.rewards().to_vec();
        let final_mean = final_mean_reward(&rewards, trainer.config());
        let records = trainer.task_records();
        let window = final_window(records.len(), trainer.config());
        let task_kind = trainer.spec().config.task;
        let task = (!task_kind.is_locomotion()).then(|| TaskStats::of(task_kind, &records[window..]));
        SeedRun {
            seed: trainer.seed(),
            converged: report.convergence.is_converged(),
            verdict: verdict_name(&report.convergence).to_string(),
            episodes_to_convergence: report.convergence.episodes(),
            final_mean_reward: final_mean,
            percent_of_t: percent_of_t(final_mean, trainer.spec().config.turns),
            episodes: trainer.episodes_done(),
            wall_seconds,
            actions_per_sec,
            stages: trainer.stages().to_vec(),
            task,
            rewards,
            policy: Some(trainer.policy()),
        }
    }
}

/// Statistics over seeds; `None` where a figure does not exist (no converged
/// seed, or a deviation of fewer than two).
#[derive(Clone, Debug, Serialize)]
pub struct Aggregate {
    /// How many seeds.
    pub seeds: usize,
    /// How many converged.
    pub converged: usize,
    /// Mean over seeds of `L`.
    pub final_mean_reward: Option<f64>,
    /// Standard deviation over seeds of `L`.
    pub final_std_reward: Option<f64>,
    /// The mean as a percentage of `T`.
    pub percent_of_t: Option<f64>,
    /// Mean episodes to convergence over the converged seeds.
    pub episodes_to_convergence_mean: Option<f64>,
    /// Their standard deviation.
    pub episodes_to_convergence_std: Option<f64>,
    /// Tasks but `locomotion`: the mean over seeds of each task figure.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub task: Option<TaskStats>,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct TrainSummary {
    /// The algorithm's name.
    pub algo: &'static str,
    /// `N`.
    pub modules: usize,
    /// `T`.
    pub turns: u32,
    /// The motion model's name.
    pub motion: &'static str,
    /// The decision timing's name (SPEC v2 section 6).
    pub timing: &'static str,
    /// Episodes per seed.
    pub episodes: u64,
    /// One entry per seed.
    pub runs: Vec<SeedRun>,
    /// Over all seeds.
    pub aggregate: Aggregate,
    /// The worlds of a family run, in the family's order (absent for one
    /// world; `modules` is then the largest robot's size).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub family: Option<Vec<FamilyEntry>>,
}

/// One world of a family, as `summary.json` lists it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct FamilyEntry {
    /// The scenario's name (`None`: flat ground).
    pub scenario: Option<String>,
    /// The robot's size.
    pub modules: usize,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl TrainSummary {
    /// The summary of `runs` of `learn` on `spec` with `episodes` per seed.
    pub fn new(spec: &WorldSpec, learn: &LearnConfig, episodes: u64, runs: &[SeedRun]) -> TrainSummary {
        let finals: Vec<f64> = runs.iter().map(|r| r.final_mean_reward).collect();
        let (fm, fs) = mean_std(&finals);
        let conv: Vec<f64> = runs.iter().filter_map(|r| r.episodes_to_convergence).map(|e| e as f64).collect();
        let (cm, cs) = mean_std(&conv);
        let turns = spec.config.turns;
        TrainSummary {
            algo: learn.algo.name(),
            modules: spec.modules(),
            turns,
            motion: spec.config.motion.name(),
            timing: spec.config.timing.name(),
            episodes,
            runs: runs.to_vec(),
            aggregate: Aggregate {
                seeds: runs.len(),
                converged: conv.len(),
                final_mean_reward: finite(fm),
                final_std_reward: finite(fs),
                percent_of_t: finite(percent_of_t(fm, turns)),
                episodes_to_convergence_mean: finite(cm),
                episodes_to_convergence_std: finite(cs),
                task: (!spec.config.task.is_locomotion()).then(|| {
                    let each: Vec<TaskStats> = runs.iter().filter_map(|r| r.task).collect();
                    TaskStats::mean(spec.config.task, &each)
                }),
            },
            family: None,
        }
    }

    /// The same summary listing the worlds of `family` (if the run had one).
    pub fn with_family(mut self, family: Option<&WorldFamily>) -> TrainSummary {
        self.family = family.map(|f| {
            f.worlds().iter().map(|w| FamilyEntry { scenario: w.scenario.clone(), modules: w.spec.modules() }).collect()
        });
        self
    }
}
