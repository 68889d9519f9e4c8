//! One episode's experience of one GAPS-family learner, and the update it
//! makes (SPEC section 8), with the credit option.
//!
//! - `credit = episode` (the paper's): every visit of an episode is credited
//!   with the episode's reward (less the baseline): `θ[o][a] += α (R − b)
//!   (C[o][a] − π(a|o) N[o])`.
//! - `credit = to-go`: each visit is credited only with the progress made
//!   after it, `G_t = X(T) − X(t)` (an action cannot have caused what came
//!   before it), less the share of the baseline still to come, `b (1 −
//!   k/K)` for the episode's `k`-th of `K` decisions. This is the policy
//!   gradient too (REINFORCE with reward-to-go), with less variance. The
//!   update is `α Σ_visits (G_t − b_t)(e_a − π)`, gathered per row as
//!   `R (C − πN) − (CY − π·NY)` with `Y_t = X(t) + b_t` summed per row.

use modlearn_sim::{Action, Decision, NUM_ACTIONS, SimRng};

use crate::obs_baseline::ObservationBaselines;
use crate::options::{Credit, Mask, Normalize, REFERENCE_VISITS};
use crate::policy::BoltzmannTable;

/// One episode's experience of one learner: `N[o]`, `C[o][a]` and, with
/// masking, `Σ_t π_t(a|o)`; with `credit = to-go` also the visits' `Y_t`
/// sums; plus the list of visited observations, so that the update touches
/// only those rows (no sweep of the whole table).
#[derive(Clone, Debug)]
pub(crate) struct EpisodeCounts {
    n: Vec<u32>,
    c: Vec<[u32; NUM_ACTIONS]>,
    expected: Vec<[f64; NUM_ACTIONS]>,
    visited: Vec<u32>,
    /// `credit = to-go`: `Σ Y_t` per row and action taken (`CY`), per row
    /// (`NY`, without masking or with per-observation baselines) or weighted
    /// by the masked `π_t` (`EY`).
    to_go: Option<ToGo>,
}

#[derive(Clone, Debug)]
struct ToGo {
    cy: Vec<[f64; NUM_ACTIONS]>,
    ny: Vec<f64>,
    ey: Vec<[f64; NUM_ACTIONS]>,
}

/// How one episode's counts become the update.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    /// `α_t`.
    pub(crate) alpha: f64,
    /// `R − b` (`R` without a baseline), credited to every visit with
    /// `credit = episode`.
    pub(crate) advantage: f64,
    /// `R` (or the module's own reward), for `credit = to-go`.
    pub(crate) reward: f64,
}

impl EpisodeCounts {
    /// Counts for a table of `obs_size` rows; `row_sums` keeps `NY` with
    /// masking too (per-observation baselines need each row's mean `Y_t`).
    pub(crate) fn new(obs_size: usize, mask: Mask, credit: Credit, row_sums: bool) -> EpisodeCounts {
        let expected = match mask {
            Mask::None => Vec::new(),
            Mask::Illegal => vec![[0.0; NUM_ACTIONS]; obs_size],
        };
        let to_go = (credit == Credit::ToGo).then(|| ToGo {
            cy: vec![[0.0; NUM_ACTIONS]; obs_size],
            ny: if mask == Mask::None || row_sums { vec![0.0; obs_size] } else { Vec::new() },
            ey: if mask == Mask::Illegal { vec![[0.0; NUM_ACTIONS]; obs_size] } else { Vec::new() },
        });
        EpisodeCounts {
            n: vec![0; obs_size],
            c: vec![[0; NUM_ACTIONS]; obs_size],
            expected,
            visited: Vec::new(),
            to_go,
        }
    }

    /// Whether visits carry `Y_t` (`credit = to-go`).
    #[inline]
    pub(crate) fn wants_progress(&self) -> bool {
        self.to_go.is_some()
    }

    #[inline]
    pub(crate) fn record(&mut self, o: usize, a: Action) {
        if self.n[o] == 0 {
            self.visited.push(o as u32);
        }
        self.n[o] += 1;
        self.c[o][a.index()] += 1;
    }

    #[inline]
    pub(crate) fn record_expected(&mut self, o: usize, p: &[f64; NUM_ACTIONS]) {
        let e = &mut self.expected[o];
        for a in 0..NUM_ACTIONS {
            e[a] += p[a];
        }
    }

    /// With `credit = to-go`: the visit's `Y_t` (and its masked `π_t`).
    #[inline]
    pub(crate) fn record_progress(&mut self, o: usize, a: Action, y: f64, p: Option<&[f64; NUM_ACTIONS]>) {
        let Some(t) = &mut self.to_go else { return };
        t.cy[o][a.index()] += y;
        if let Some(ny) = t.ny.get_mut(o) {
            *ny += y;
        }
        if let Some(p) = p {
            let ey = &mut t.ey[o];
            for a in 0..NUM_ACTIONS {
                ey[a] += y * p[a];
            }
        }
    }

    /// The episode's visits over all rows, `Σ_o N[o]`.
    pub(crate) fn total_visits(&self) -> u64 {
        self.visited.iter().map(|&o| self.n[o as usize] as u64).sum()
    }

    /// Applies the episode's update to every visited row (see the module
    /// docs), the step scaled as `normalize` says; adds the visits to
    /// `visits`, and clears the counts for the next episode. With
    /// per-observation baselines (`per_obs`), row `o` uses `R − b_o` and then
    /// takes this episode's mean credited return of `o` into `b_o`
    /// (`crate::obs_baseline`).
    pub(crate) fn apply_normalized(
        &mut self,
        table: &mut BoltzmannTable,
        step: Step,
        normalize: Normalize,
        visits: &mut [u64],
        mut per_obs: Option<&mut ObservationBaselines>,
    ) {
        let masked = !self.expected.is_empty();
        let total = if normalize == Normalize::Episode { self.total_visits() } else { 0 };
        let scale = |coefficient: f64| match normalize {
            Normalize::Episode if total != 0 => coefficient * REFERENCE_VISITS / total as f64,
            _ => coefficient,
        };
        // `credit = episode` multiplies the gradient by `α_t (R − b)`, as the
        // paper's formula reads; `to-go` gathers `R (C − πN) − (CY − π NY)`.
        let (coefficient, reward) = match &self.to_go {
            None => (step.alpha * step.advantage, 1.0),
            Some(_) => (step.alpha, step.reward),
        };
        let coefficient = scale(coefficient);
        // With per-observation baselines a row's `credit = episode`
        // coefficient is `α_t (R − b_o)`: some rows may step while others do not.
        let stepped = (per_obs.is_some() && step.alpha != 0.0) || coefficient != 0.0;
        // The largest change of any θ, for the table's finiteness bookkeeping.
        let mut largest = 0.0f64;
        for &o in &self.visited {
            let o = o as usize;
            let n = self.n[o];
            visits[o] += n as u64;
            let (coefficient, reward) = match per_obs.as_deref_mut() {
                None => (coefficient, reward),
                Some(b) => {
                    let b_o = b.get(o);
                    match &self.to_go {
                        None => {
                            // `observation-offset`: `c_o` learns the run baseline's leftover `R − b`.
                            let credited = if b.offset { step.advantage } else { step.reward };
                            b.push(o, credited);
                            (scale(step.alpha * (credited - b_o)), 1.0)
                        }
                        Some(t) => {
                            b.push(o, step.reward - t.ny[o] / n as f64);
                            (coefficient, step.reward - b_o)
                        }
                    }
                }
            };
            // A zero step leaves θ unchanged, so the row's cache stays valid.
            if coefficient != 0.0 {
                let k = if normalize == Normalize::Row { coefficient / n as f64 } else { coefficient };
                let c = &self.c[o];
                let mut delta = [0.0; NUM_ACTIONS];
                if masked {
                    let e = &self.expected[o];
                    for a in 0..NUM_ACTIONS {
                        delta[a] = k * (c[a] as f64 - e[a]);
                    }
                } else {
                    let p = table.probabilities(o);
                    let n = n as f64;
                    for a in 0..NUM_ACTIONS {
                        delta[a] = k * (c[a] as f64 - p[a] * n);
                    }
                }
                if let Some(t) = &self.to_go {
                    let cy = &t.cy[o];
                    if masked {
                        let ey = &t.ey[o];
                        for a in 0..NUM_ACTIONS {
                            delta[a] = reward * delta[a] - k * (cy[a] - ey[a]);
                        }
                    } else {
                        let p = table.probabilities(o);
                        for a in 0..NUM_ACTIONS {
                            delta[a] = reward * delta[a] - k * (cy[a] - p[a] * t.ny[o]);
                        }
                    }
                }
                largest =
                    delta.iter().fold(largest, |m, d| if m.is_nan() || d.is_nan() { f64::NAN } else { m.max(d.abs()) });
                table.add_row_unchecked(o, &delta);
            }
            self.n[o] = 0;
            self.c[o] = [0; NUM_ACTIONS];
            if masked {
                self.expected[o] = [0.0; NUM_ACTIONS];
            }
            if let Some(t) = &mut self.to_go {
                t.cy[o] = [0.0; NUM_ACTIONS];
                if masked {
                    t.ey[o] = [0.0; NUM_ACTIONS];
                }
                if let Some(ny) = t.ny.get_mut(o) {
                    *ny = 0.0;
                }
            }
        }
        if stepped {
            // A NaN change leaves `largest` NaN, which the bookkeeping checks too.
            table.note_steps(largest, self.visited.iter().map(|&o| o as usize));
        }
        self.visited.clear();
    }
}

/// Chooses one action from a table, recording the experience; `progress`
/// is the visit's `Y_t` (only asked for with `credit = to-go`).
#[inline]
pub(crate) fn choose(
    table: &mut BoltzmannTable,
    counts: &mut EpisodeCounts,
    mask: Mask,
    decision: &mut Decision<'_>,
    rng: &mut SimRng,
    progress: impl FnOnce(&Decision<'_>) -> f64,
) -> Action {
    let o = decision.observation().index();
    let a = match mask {
        Mask::None => {
            let a = table.sample(o, rng);
            if counts.wants_progress() {
                let y = progress(decision);
                counts.record_progress(o, a, y, None);
            }
            a
        }
        Mask::Illegal => {
            let legal = decision.legal_actions();
            let (a, p) = table.sample_masked(o, legal, rng);
            counts.record_expected(o, p);
            if counts.wants_progress() {
                let p = *p;
                let y = progress(decision);
                counts.record_progress(o, a, y, Some(&p));
            }
            a
        }
    };
    counts.record(o, a);
    a
}
