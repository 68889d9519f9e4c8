//! A learner's state beyond its table (its clock and baseline), and where
//! an episode stands for `credit = to-go`.

use serde::{Deserialize, Serialize};

use super::options::GapsOptions;
use crate::baseline::Baseline;
use crate::counts::Step;
use crate::options::BaselinePer;

/// A learner's state beyond its table: episodes learned from (the clock of
/// the schedules) and its baseline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LearnerState {
    /// Episodes this learner has updated from.
    pub episodes: u64,
    /// Its reward baseline.
    pub baseline: Baseline,
}

impl LearnerState {
    /// The step `α_t · (R − b)` of the episode just run; then advances the
    /// clock and takes `reward` into the baseline.
    pub fn step(&mut self, options: &GapsOptions, alpha: f64, reward: f64) -> f64 {
        let s = self.take_episode(options, alpha, 1.0, reward);
        s.alpha * s.advantage
    }

    /// The step of the episode just run (`α_t`, `R − b`, `R`); then advances
    /// the clock and takes `reward` into the baseline.
    pub(crate) fn take_episode(&mut self, options: &GapsOptions, alpha: f64, tau: f64, reward: f64) -> Step {
        let a = options.sharpened_alpha_at(alpha, tau, self.episodes);
        let advantage = if options.baseline > 0.0 {
            let adv = reward - self.baseline.mean;
            self.baseline.push(reward, options.baseline);
            adv
        } else {
            reward
        };
        self.episodes += 1;
        Step { alpha: a, advantage, reward }
    }

    /// The baseline credited to an episode about to run (0 when off, or
    /// when each observation has its own in place of the run's).
    pub(crate) fn baseline_now(&self, options: &GapsOptions) -> f64 {
        if options.baseline > 0.0 && options.baseline_per != BaselinePer::Observation {
            self.baseline.mean
        } else {
            0.0
        }
    }
}

/// Where an episode stands, for `credit = to-go`: a visit's `Y_t` is the
/// progress so far plus the share of the baseline still to come.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct RewardSoFar {
    /// `Σ x` (GAPS) or the module's `x` (DGAPS) at the episode's start.
    start: i64,
    /// Divides `Σ x` into the centre of mass (`N`; 1 for one module).
    per: f64,
    /// The baseline of this episode.
    baseline: f64,
    /// Decisions so far this episode, and in all.
    decisions: u64,
    total: f64,
}

impl RewardSoFar {
    pub(crate) fn begin(start: i64, per: f64, baseline: f64, total: u64) -> RewardSoFar {
        RewardSoFar { start, per, baseline, decisions: 0, total: total as f64 }
    }

    /// `Y_t` of the next decision, whose own `x` (or `Σ x`) is `now`.
    #[inline]
    pub(crate) fn next(&mut self, now: i64) -> f64 {
        let y = (now - self.start) as f64 / self.per + self.baseline * (1.0 - self.decisions as f64 / self.total);
        self.decisions += 1;
        y
    }
}
