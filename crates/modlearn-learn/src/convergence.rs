//! The convergence measure of SPEC section 9, decided from the rewards alone.

use serde::{Deserialize, Serialize};

use crate::error::LearnError;

/// The longest plateau, `W · K` episodes, that [`ConvergenceParams::validate`]
/// accepts (2^48: far beyond any run, and far from overflowing a count).
pub const MAX_PLATEAU_EPISODES: u64 = 1 << 48;

/// The parameters of the convergence measure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConvergenceParams {
    /// Block length `W` in episodes (default 100).
    pub block: usize,
    /// Blocks in a plateau, `K` (default 10).
    pub plateau_blocks: usize,
    /// Tolerance `ε`, absolute, in reward units (default 2% of `T`).
    pub epsilon: f64,
}

impl ConvergenceParams {
    /// The SPEC defaults for episodes of `turns` turns: `W = 100`, `K = 10`, `ε = 0.02 · T`.
    pub fn for_turns(turns: u32) -> ConvergenceParams {
        ConvergenceParams { block: 100, plateau_blocks: 10, epsilon: 0.02 * turns as f64 }
    }

    /// Checks `W ≥ 1`, `K ≥ 2` (a line needs two points) and `ε > 0`.
    pub fn validate(&self) -> Result<(), LearnError> {
        if self.block == 0 {
            return Err(LearnError::BadParameter { name: "block", value: 0.0, expected: "at least 1 episode" });
        }
        if self.plateau_blocks < 2 {
            return Err(LearnError::BadParameter {
                name: "plateau_blocks",
                value: self.plateau_blocks as f64,
                expected: "at least 2 blocks",
            });
        }
        if self.block.checked_mul(self.plateau_blocks).is_none_or(|wk| wk as u64 > MAX_PLATEAU_EPISODES) {
            return Err(LearnError::BadParameter {
                name: "block",
                value: self.block as f64,
                expected: "such that a plateau, block × plateau_blocks episodes, is at most 2^48 episodes",
            });
        }
        if !(self.epsilon > 0.0 && self.epsilon.is_finite()) {
            return Err(LearnError::BadParameter { name: "epsilon", value: self.epsilon, expected: "finite and > 0" });
        }
        Ok(())
    }
}

/// The verdict on one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "verdict")]
pub enum Convergence {
    /// The last `K` blocks form a plateau whose mean `L` exceeds `b_1` by more than `ε`.
    Converged {
        /// Episodes to convergence, `W · (i − 1)` for the first block `i`
        /// that starts a plateau whose mean is within `ε` of `L`.
        episodes: u64,
        /// `L`, the mean of the last `K` blocks.
        plateau_mean: f64,
    },
    /// Still changing at the end, oscillating, or too short to tell (fewer than `K` blocks).
    DidNotConverge,
    /// A plateau at the end whose mean is within `ε` of the first block's, or
    /// no plateau but `L` within `ε` of `b_1`.
    DidNotLearn,
}

impl Convergence {
    /// Whether the run converged.
    pub fn is_converged(&self) -> bool {
        matches!(self, Convergence::Converged { .. })
    }

    /// Episodes to convergence, if it converged.
    pub fn episodes(&self) -> Option<u64> {
        match *self {
            Convergence::Converged { episodes, .. } => Some(episodes),
            _ => None,
        }
    }
}

/// The verdict with the numbers it was drawn from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConvergenceReport {
    /// The verdict.
    pub convergence: Convergence,
    /// `b_1, b_2, …`: the mean reward of each complete block (a trailing
    /// partial block is left out).
    pub block_means: Vec<f64>,
    /// `L`, the mean of the last `K` blocks, if there are `K`.
    pub final_mean: Option<f64>,
}

/// The mean reward of each complete block of `block` episodes.
pub fn block_means(rewards: &[f64], block: usize) -> Vec<f64> {
    rewards.chunks_exact(block.max(1)).map(mean).collect()
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// Whether the blocks `b` (all of them, `K = b.len() ≥ 2`) form a plateau:
/// every block within `±ε` of their mean, and the least-squares line through
/// `(j, b_j)` rising or falling by less than `ε/2` across the `K` blocks.
pub fn is_plateau(b: &[f64], epsilon: f64) -> bool {
    let k = b.len();
    if k < 2 {
        return false;
    }
    let m = mean(b);
    if b.iter().any(|&x| (x - m).abs() > epsilon) {
        return false;
    }
    let jm = (k - 1) as f64 / 2.0;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (j, &x) in b.iter().enumerate() {
        let dj = j as f64 - jm;
        sxy += dj * (x - m);
        sxx += dj * dj;
    }
    let rise = sxy / sxx * (k - 1) as f64;
    rise.abs() < epsilon / 2.0
}

/// The online rule (IGAPS stages, early stopping): whether the last `K` of
/// these block means form a plateau.
pub fn plateau_at_end(block_means: &[f64], params: &ConvergenceParams) -> bool {
    let k = params.plateau_blocks;
    block_means.len() >= k && is_plateau(&block_means[block_means.len() - k..], params.epsilon)
}

/// The convergence verdict of a run from its per-episode rewards (SPEC section 9).
///
/// ```
/// use modlearn_learn::{convergence, Convergence, ConvergenceParams};
/// // Rises for 2,000 episodes, then stays at 30.
/// let rewards: Vec<f64> = (0..6000).map(|e| (e as f64 / 2000.0).min(1.0) * 30.0).collect();
/// let report = convergence(&rewards, ConvergenceParams::for_turns(50));
/// assert!(matches!(report.convergence, Convergence::Converged { episodes, .. } if episodes <= 2000));
/// ```
pub fn convergence(rewards: &[f64], params: ConvergenceParams) -> ConvergenceReport {
    let b = block_means(rewards, params.block);
    let k = params.plateau_blocks;
    if k < 1 || b.len() < k {
        return ConvergenceReport { convergence: Convergence::DidNotConverge, block_means: b, final_mean: None };
    }
    let eps = params.epsilon;
    let last = &b[b.len() - k..];
    let l = mean(last);
    let verdict = if is_plateau(last, eps) && l > b[0] + eps {
        let first = (0..=b.len() - k)
            .find(|&i| is_plateau(&b[i..i + k], eps) && (mean(&b[i..i + k]) - l).abs() <= eps)
            .unwrap_or(b.len() - k);
        Convergence::Converged { episodes: (params.block * first) as u64, plateau_mean: l }
    } else if (l - b[0]).abs() <= eps {
        Convergence::DidNotLearn
    } else {
        Convergence::DidNotConverge
    };
    ConvergenceReport { convergence: verdict, block_means: b, final_mean: Some(l) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ConvergenceParams {
        ConvergenceParams::for_turns(50)
    }

    /// Deterministic noise in [-a, a].
    fn noise(e: usize, a: f64) -> f64 {
        let h = (e as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
        (h as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * a
    }

    #[test]
    fn flat_from_the_start_did_not_learn() {
        let r: Vec<f64> = (0..5000).map(|e| 5.0 + noise(e, 3.0)).collect();
        assert_eq!(convergence(&r, params()).convergence, Convergence::DidNotLearn);
    }

    #[test]
    fn rising_then_flat_converges_where_the_plateau_starts() {
        // 0 → 30 over 3,000 episodes (1 per block), then flat with noise.
        let r: Vec<f64> = (0..8000).map(|e| (e as f64 / 100.0).min(30.0) + noise(e, 2.0)).collect();
        let rep = convergence(&r, params());
        match rep.convergence {
            Convergence::Converged { episodes, plateau_mean } => {
                assert!((2800..=3000).contains(&episodes), "{episodes}");
                assert!((plateau_mean - 30.0).abs() < 0.5);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn still_rising_at_the_end_did_not_converge() {
        let r: Vec<f64> = (0..10_000).map(|e| e as f64 * 0.003 + noise(e, 1.0)).collect();
        assert_eq!(convergence(&r, params()).convergence, Convergence::DidNotConverge);
    }

    #[test]
    fn slow_climb_is_not_a_plateau() {
        // 0.08 per block: every block of the last ten is within ε = 1 of their
        // mean, but the line rises 0.72 > ε/2 across them.
        let b: Vec<f64> = (0..10).map(|j| 20.0 + 0.08 * j as f64).collect();
        assert!(!is_plateau(&b, 1.0));
        let b: Vec<f64> = (0..10).map(|j| 20.0 + 0.04 * j as f64).collect();
        assert!(is_plateau(&b, 1.0));
    }

    #[test]
    fn oscillating_did_not_converge() {
        // Alternates between 10 and 30 every 500 episodes after a rise.
        let r: Vec<f64> = (0..10_000).map(|e| if (e / 500) % 2 == 0 { 30.0 } else { 10.0 } + noise(e, 1.0)).collect();
        let rep = convergence(&r, params());
        assert_eq!(rep.convergence, Convergence::DidNotConverge, "{:?}", rep.final_mean);
    }

    #[test]
    fn too_short_did_not_converge() {
        let r = vec![10.0; 950];
        let rep = convergence(&r, params());
        assert_eq!(rep.convergence, Convergence::DidNotConverge);
        assert_eq!(rep.block_means.len(), 9);
        assert!(!plateau_at_end(&rep.block_means, &params()));
    }
}
