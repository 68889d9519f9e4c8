//! A running mean of past rewards: the reward baseline `b` of a learner,
//! of an observation, or of a world of a family.

use serde::{Deserialize, Serialize};

/// A running mean of past rewards (the baseline `b`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// The current `b` (0 before any episode).
    pub mean: f64,
    /// Rewards seen.
    pub count: u64,
}

impl Baseline {
    /// Takes in one reward with rate `β`: `b += max(β, 1/count) · (R − b)`.
    pub fn push(&mut self, reward: f64, rate: f64) {
        self.count += 1;
        let r = rate.max(1.0 / self.count as f64);
        self.mean += r * (reward - self.mean);
    }
}
