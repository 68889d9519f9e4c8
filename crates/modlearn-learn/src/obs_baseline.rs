//! Per-observation reward baselines (option `baseline_per = observation`).
//!
//! With `baseline_per = run` (the default) a GAPS-family learner keeps one
//! running baseline `b` and every visit's gradient term uses `R − b` (or
//! `G_t − b_t` with `credit = to-go`). With `baseline_per = observation` each
//! observation `o` of each table keeps its own running baseline `b_o`, and a
//! visit to `o` uses `R − b_o` (`credit = episode`) or `G_t − b_o`
//! (`credit = to-go`, where `G_t = X(T) − X(t)` is the progress after the
//! visit). A baseline that depends only on the observation seen, and on past
//! episodes, leaves the policy gradient unbiased.
//!
//! The rule: after each episode, for every observation `o` visited in it,
//! `b_o ← b_o + max(β, 1/k_o) (ḡ_o − b_o)`, where `ḡ_o` is the mean return
//! credited to `o`'s visits in this episode (`R` with `credit = episode`,
//! the mean of `G_t` over `o`'s visits with `to-go`) and `k_o` the number of
//! episodes in which `o` was visited (so `b_o` is the exact mean of its first
//! `1/β` episodes, then exponential with rate `β`, as the run's baseline is).
//! The update of the episode uses the `b_o` from before it. Unvisited
//! observations keep their baseline.
//!
//! With `credit = to-go` the run's baseline is time-shaped, `b_t = b (1 −
//! k/K)`, and follows the fall of `G_t` over the episode; a pure `b_o` does
//! not (an observation seen early and late gets the average of both). So
//! `baseline_per = observation-offset` keeps the run's baseline and adds a
//! per-observation offset `c_o`: a visit uses `R − b − c_o` (`G_t − b_t − c_o`
//! with `to-go`), and `c_o` learns by the same rule from the mean of `R − b`
//! (`G_t − b_t`) over `o`'s visits. Both `b_t` and `c_o` depend only on the
//! visit's observation, its time and past episodes: still unbiased.

use crate::baseline::Baseline;

/// One table's per-observation baselines and their rate `β`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ObservationBaselines {
    pub(crate) rows: Vec<Baseline>,
    pub(crate) rate: f64,
    /// `observation-offset`: the rows are offsets `c_o` on top of the run's baseline.
    pub(crate) offset: bool,
}

impl ObservationBaselines {
    /// `obs_size` baselines (or offsets) at 0, learning at rate `rate`.
    pub(crate) fn new(obs_size: usize, rate: f64, offset: bool) -> ObservationBaselines {
        ObservationBaselines { rows: vec![Baseline::default(); obs_size], rate, offset }
    }

    /// `b_o` now.
    #[inline]
    pub(crate) fn get(&self, o: usize) -> f64 {
        self.rows[o].mean
    }

    /// Takes in `o`'s mean credited return of one episode (see the module docs).
    #[inline]
    pub(crate) fn push(&mut self, o: usize, mean_return: f64) {
        self.rows[o].push(mean_return, self.rate);
    }

    /// Back to zero (an IGAPS stage that restarts its schedules).
    pub(crate) fn reset(&mut self) {
        self.rows.iter_mut().for_each(|b| *b = Baseline::default());
    }

    /// `[mean as f64::to_bits, count]` per observation, for a checkpoint.
    pub(crate) fn bits(&self) -> Vec<[u64; 2]> {
        self.rows.iter().map(|b| [b.mean.to_bits(), b.count]).collect()
    }

    /// Restores the baselines from a checkpoint's bits (same length, finite).
    pub(crate) fn set_bits(&mut self, bits: &[[u64; 2]]) -> Result<(), String> {
        if bits.len() != self.rows.len() {
            return Err(format!("{} observation baselines, expected {}", bits.len(), self.rows.len()));
        }
        let rows: Vec<Baseline> = bits.iter().map(|b| Baseline { mean: f64::from_bits(b[0]), count: b[1] }).collect();
        if rows.iter().any(|b| !b.mean.is_finite()) {
            return Err("an observation baseline is not finite".to_string());
        }
        self.rows = rows;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counts::{EpisodeCounts, Step};
    use crate::options::{BaselinePer, Credit, Mask, Normalize};
    use crate::policy::BoltzmannTable;
    use modlearn_sim::{Action, NUM_ACTIONS};

    #[test]
    fn each_observation_keeps_the_exact_mean_then_forgets_at_rate_beta() {
        let mut b = ObservationBaselines::new(3, 0.25, false);
        // Observation 0: exact mean over its first 1/β = 4 episodes.
        for r in [4.0, 8.0, 0.0, 4.0] {
            b.push(0, r);
        }
        assert_eq!(b.get(0), 4.0);
        // Then exponential with rate β.
        b.push(0, 8.0);
        assert_eq!(b.get(0), 5.0);
        // Observation 1 learned only from its own visits; 2 was never visited.
        b.push(1, -2.0);
        assert_eq!((b.get(1), b.rows[1].count), (-2.0, 1));
        assert_eq!((b.get(2), b.rows[2].count), (0.0, 0));
        assert_eq!(b.rows[0].count, 5);
        // A checkpoint round trip is exact; a wrong length is refused.
        let mut c = ObservationBaselines::new(3, 0.25, false);
        c.set_bits(&b.bits()).unwrap();
        assert_eq!(c, b);
        assert!(c.set_bits(&b.bits()[..2]).is_err());
        c.reset();
        assert_eq!(c, ObservationBaselines::new(3, 0.25, false));
    }

    /// Two rows with their own baselines, one episode of `R = 5`: row 0
    /// (`b_0 = 3`, visited once, action 0) steps by `α (R − b_0)(C − πN)`,
    /// row 1 (`b_1 = −1`, visited twice) by `α (R − b_1)(C − πN)`; then each
    /// takes `R` in at rate `β = 0.5`.
    #[test]
    fn episode_credit_uses_each_rows_own_baseline() {
        let mut table = BoltzmannTable::new(3, 1.0);
        let mut counts = EpisodeCounts::new(3, Mask::None, Credit::Episode, true);
        let mut b = ObservationBaselines::new(3, 0.5, false);
        b.rows[0] = Baseline { mean: 3.0, count: 5 };
        b.rows[1] = Baseline { mean: -1.0, count: 5 };
        counts.record(0, Action::N);
        counts.record(1, Action::E);
        counts.record(1, Action::Nop);
        // `advantage` (the run's `R − b`) must not be used.
        let step = Step { alpha: 0.1, advantage: 99.0, reward: 5.0 };
        counts.apply_normalized(&mut table, step, Normalize::None, &mut [0; 3], Some(&mut b));
        for a in 0..NUM_ACTIONS {
            let c0 = if a == Action::N.index() { 1.0 } else { 0.0 };
            let c1 = if a == Action::E.index() || a == Action::Nop.index() { 1.0 } else { 0.0 };
            assert!((table.theta()[0][a] - 0.1 * 2.0 * (c0 - 1.0 / 9.0)).abs() < 1e-15);
            assert!((table.theta()[1][a] - 0.1 * 6.0 * (c1 - 2.0 / 9.0)).abs() < 1e-15);
            assert_eq!(table.theta()[2][a], 0.0);
        }
        assert_eq!(b.rows[0], Baseline { mean: 4.0, count: 6 });
        assert_eq!(b.rows[1], Baseline { mean: 2.0, count: 6 });
        assert_eq!(b.rows[2], Baseline::default());
    }

    /// `observation-offset`, `credit = episode`: the run's `R − b` (the
    /// step's advantage, 2 here) less the row's offset `c_o = 0.5`, and `c_o`
    /// learns `R − b`.
    #[test]
    fn offsets_learn_what_the_run_baseline_leaves_over() {
        let mut table = BoltzmannTable::new(1, 1.0);
        let mut counts = EpisodeCounts::new(1, Mask::None, Credit::Episode, true);
        let mut c = ObservationBaselines::new(1, 0.5, true);
        c.rows[0] = Baseline { mean: 0.5, count: 3 };
        counts.record(0, Action::S);
        counts.apply_normalized(
            &mut table,
            Step { alpha: 0.1, advantage: 2.0, reward: 7.0 },
            Normalize::None,
            &mut [0],
            Some(&mut c),
        );
        for a in 0..NUM_ACTIONS {
            let e = if a == Action::S.index() { 1.0 } else { 0.0 };
            assert!((table.theta()[0][a] - 0.1 * 1.5 * (e - 1.0 / 9.0)).abs() < 1e-15);
        }
        assert_eq!(c.rows[0], Baseline { mean: 1.25, count: 4 });
    }

    /// `credit = to-go`: a visit with progress-so-far `Y_t` is credited with
    /// `G_t = R − Y_t`, and steps by `α (G_t − b_o)(e_a − π)`; `b_o` takes in
    /// the mean `G_t` of the row's visits. Masked, so `π` is the masked policy.
    #[test]
    fn to_go_credit_uses_each_rows_own_baseline() {
        let mut table = BoltzmannTable::new(1, 1.0);
        let mut counts = EpisodeCounts::new(1, Mask::Illegal, Credit::ToGo, true);
        let mut b = ObservationBaselines::new(1, 0.25, false);
        b.rows[0] = Baseline { mean: 1.0, count: 10 };
        // Two visits: only N and Nop legal, π = ½ each.
        let p = {
            let mut p = [0.0; NUM_ACTIONS];
            p[Action::N.index()] = 0.5;
            p[Action::Nop.index()] = 0.5;
            p
        };
        for (a, y) in [(Action::N, 0.0), (Action::Nop, 2.0)] {
            counts.record_expected(0, &p);
            counts.record_progress(0, a, y, Some(&p));
            counts.record(0, a);
        }
        let (alpha, r) = (0.1, 3.0);
        counts.apply_normalized(
            &mut table,
            Step { alpha, advantage: 99.0, reward: r },
            Normalize::None,
            &mut [0],
            Some(&mut b),
        );
        // G = 3 and 1, less b = 1: 2 (e_N − π) + 0 (e_Nop − π).
        let mut want = [0.0; NUM_ACTIONS];
        for (a, g) in [(Action::N, 3.0 - 1.0), (Action::Nop, 1.0 - 1.0)] {
            for k in 0..NUM_ACTIONS {
                want[k] += alpha * g * (if k == a.index() { 1.0 } else { 0.0 } - p[k]);
            }
        }
        for k in 0..NUM_ACTIONS {
            assert!(
                (table.theta()[0][k] - want[k]).abs() < 1e-15,
                "θ[0][{k}] = {} expected {}",
                table.theta()[0][k],
                want[k]
            );
        }
        // Mean G = 2: b = 1 + 0.25 (2 − 1).
        assert_eq!(b.rows[0], Baseline { mean: 1.25, count: 11 });
    }

    #[test]
    fn names_round_trip() {
        for p in [BaselinePer::Run, BaselinePer::Observation, BaselinePer::ObservationOffset] {
            assert_eq!(p.name().parse::<BaselinePer>().unwrap(), p);
        }
        assert!("module".parse::<BaselinePer>().is_err());
    }
}
