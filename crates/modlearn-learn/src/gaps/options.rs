//! The ingredients of a GAPS-family update beyond the paper's.

use crate::obs_baseline::ObservationBaselines;
use crate::options::Credit;
use crate::options::{BaselinePer, Normalize};

/// The ingredients of a GAPS-family update beyond the paper's (every one off
/// in [`GapsOptions::default`], which is the paper's algorithm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GapsOptions {
    /// Reward baseline rate `β` (0 = off): the update uses `R − b`, where `b`
    /// is the running mean of the learner's past rewards (exact mean over the
    /// first `1/β` episodes, then exponential with rate `β`).
    pub baseline: f64,
    /// Step-size schedule `t0` (0 = off): `α_t = α / (1 + t / t0)` at the
    /// learner's episode `t` (from 0).
    pub alpha_decay: u64,
    /// Temperature schedule (0 = off): the episode-`t` temperature goes from
    /// `tau_start` to the final `τ` over `tau_episodes` episodes, linearly in
    /// `1/τ`, then stays at `τ`.
    pub tau_start: f64,
    /// The length of the temperature schedule, in episodes.
    pub tau_episodes: u64,
    /// Step normalisation by visits.
    pub normalize: Normalize,
    /// Which reward each visit is credited with.
    pub credit: Credit,
    /// Late sharpening (0 = off): from episode `tau_end_start` on, the
    /// temperature goes from the final `τ` to `tau_end` over
    /// `tau_end_episodes` episodes, linearly in `1/τ`, and `α` follows it
    /// (`α τ_t / τ`), so that the policy sharpens towards its best actions
    /// while the step in `θ/τ` stays the same size.
    pub tau_end: f64,
    /// The episode at which sharpening starts.
    pub tau_end_start: u64,
    /// The length of the sharpening, in episodes.
    pub tau_end_episodes: u64,
    /// One baseline per learner, or one per observation of each table
    /// (`crate::obs_baseline`; needs `baseline > 0`).
    pub baseline_per: BaselinePer,
    /// An extra weight on a task's success bonus in the reward learned from (0 = the task's own).
    pub success_bonus: f64,
    /// Walking east: what the reward learned from is measured from.
    pub reward_origin: crate::options::RewardOrigin,
}

impl GapsOptions {
    /// The step size of the learner's episode `t` (from 0).
    pub fn alpha_at(&self, alpha: f64, t: u64) -> f64 {
        if self.alpha_decay == 0 { alpha } else { alpha / (1.0 + t as f64 / self.alpha_decay as f64) }
    }

    /// The step size of episode `t` with late sharpening applied (`α τ_t / τ`).
    pub fn sharpened_alpha_at(&self, alpha: f64, tau: f64, t: u64) -> f64 {
        let a = self.alpha_at(alpha, t);
        match self.sharpening(tau, t) {
            Some(ratio) => a / ratio,
            None => a,
        }
    }

    /// The temperature of episode `t` (from 0) for a final temperature `tau`.
    pub fn tau_at(&self, tau: f64, t: u64) -> f64 {
        if let Some(ratio) = self.sharpening(tau, t) {
            return tau / ratio;
        }
        if self.tau_start <= 0.0 || t >= self.tau_episodes {
            return tau;
        }
        let f = t as f64 / self.tau_episodes as f64;
        let inv = (1.0 - f) / self.tau_start + f / tau;
        1.0 / inv
    }

    /// During late sharpening, `τ / τ_t` at episode `t` (`1/τ_t` linear from
    /// `1/τ` to `1/τ_end`).
    fn sharpening(&self, tau: f64, t: u64) -> Option<f64> {
        if self.tau_end <= 0.0 || t < self.tau_end_start {
            return None;
        }
        let f = ((t - self.tau_end_start) as f64 / self.tau_end_episodes.max(1) as f64).min(1.0);
        Some((1.0 - f) + f * tau / self.tau_end)
    }

    /// Whether each observation keeps its own baseline (or offset).
    pub fn per_observation(&self) -> bool {
        self.baseline > 0.0 && self.baseline_per != BaselinePer::Run
    }

    /// Per-observation baselines for a table of `obs_size` rows, if they are on.
    pub(crate) fn observation_baselines(&self, obs_size: usize) -> Option<ObservationBaselines> {
        let offset = self.baseline_per == BaselinePer::ObservationOffset;
        self.per_observation().then(|| ObservationBaselines::new(obs_size, self.baseline, offset))
    }

    pub(crate) fn tau_scheduled(&self) -> bool {
        (self.tau_start > 0.0 && self.tau_episodes > 0) || self.tau_end > 0.0
    }
}
