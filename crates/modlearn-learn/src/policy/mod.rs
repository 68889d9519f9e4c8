//! The tabular Boltzmann policy (SPEC section 8) with cached rows; its
//! numeric kernels are in [`softmax`].

//! The tabular Boltzmann policy (SPEC section 8) with cached rows.

use modlearn_sim::{Action, ActionSet, NUM_ACTIONS, SimRng, unit};

mod softmax;

pub use softmax::softmax;
use softmax::*;
pub(crate) use softmax::{argmax, exp_nonpositive, pick_probabilities};

/// A table of Boltzmann policy parameters `θ[o][a]` (9 actions) at temperature
/// `τ`: `π(a|o) = exp(θ[o][a]/τ) / Σ exp(θ[o][a']/τ)`, computed stably (the row
/// maximum is subtracted first).
///
/// Each row's distribution is cached and recomputed only when that row's `θ`
/// changed (lazily, at its next use), so sampling costs one uniform draw and a
/// scan of nine running sums: no `exp` in the hot loop. The running sums are
/// kept apart from the weights so that the sampling path touches one compact
/// array (18 KB for 256 observations, which stays in the L1 cache).
///
/// With masking, each row also remembers the masked distribution of the
/// last legal set it was sampled under (the legal set of an observation is
/// usually the same from one visit to the next), so that a repeated draw
/// costs no divisions; it is built only once masked sampling is used.
#[derive(Clone, Debug)]
pub struct BoltzmannTable {
    tau: f64,
    inv_tau: f64,
    theta: Vec<[f64; NUM_ACTIONS]>,
    cumulative: Vec<[f64; NUM_ACTIONS]>,
    weight: Vec<[f64; NUM_ACTIONS]>,
    /// Per row, what of the cache is stale: [`STALE`], [`SUMS_STALE`] or
    /// [`FRESH`].
    dirty: Vec<u8>,
    masked: Vec<MaskedRow>,
    /// Whether every `θ` is a finite number. Kept exactly at almost no
    /// cost: while `bound` is far from overflowing nothing can have
    /// overflowed; past it (a step size far too large) every row an update
    /// wrote is checked.
    finite: bool,
    /// An upper bound on every `|θ|`, grown by each update's largest step.
    bound: f64,
}

/// A row's masked distribution under one legal set.
#[derive(Clone, Copy, Debug, Default)]
struct MaskedRow {
    /// The legal set's bits; 0 (no set holds no `Nop`) when empty or stale.
    legal: u16,
    /// The masked distribution, as [`masked`] computes it.
    p: [f64; NUM_ACTIONS],
    /// Its running sums over the actions of positive probability, as
    /// [`pick_probabilities`] adds them up.
    sums: [f64; NUM_ACTIONS],
}

/// A row's cache is up to date.
const FRESH: u8 = 0;
/// A row's weights are, its running sums are not.
const SUMS_STALE: u8 = 1;
/// A row's cache is stale (its `θ` or `τ` changed).
const STALE: u8 = 2;

/// Below this bound on `|θ|` (far from `f64::MAX ≈ 1.8e308`) no update can
/// overflow before the bound is grown again.
const SAFE_BOUND: f64 = 1e300;

impl PartialEq for BoltzmannTable {
    /// Tables are equal when their temperature and parameters are (the cache is derived).
    fn eq(&self, other: &BoltzmannTable) -> bool {
        self.tau == other.tau && self.theta == other.theta
    }
}

impl BoltzmannTable {
    /// A table of `obs_size` rows, all `θ = 0` (uniform policy).
    pub fn new(obs_size: usize, tau: f64) -> BoltzmannTable {
        BoltzmannTable::from_theta(vec![[0.0; NUM_ACTIONS]; obs_size], tau)
    }

    /// A table with the given parameters.
    pub fn from_theta(theta: Vec<[f64; NUM_ACTIONS]>, tau: f64) -> BoltzmannTable {
        let n = theta.len();
        let finite = theta.iter().flatten().all(|x| x.is_finite());
        let bound = if finite { theta.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs())) } else { f64::INFINITY };
        BoltzmannTable {
            finite,
            bound,
            tau,
            inv_tau: 1.0 / tau,
            theta,
            cumulative: vec![[0.0; NUM_ACTIONS]; n],
            weight: vec![[0.0; NUM_ACTIONS]; n],
            dirty: vec![STALE; n],
            masked: Vec::new(),
        }
    }

    /// The number of observations (rows).
    pub fn obs_size(&self) -> usize {
        self.theta.len()
    }

    /// The temperature `τ`.
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// Changes the temperature (a temperature schedule); every row's cache
    /// is recomputed at its next use.
    pub fn set_tau(&mut self, tau: f64) {
        self.tau = tau;
        self.inv_tau = 1.0 / tau;
        self.dirty.iter_mut().for_each(|d| *d = STALE);
    }

    /// All parameters, row by row.
    pub fn theta(&self) -> &[[f64; NUM_ACTIONS]] {
        &self.theta
    }

    /// One row of parameters.
    pub fn row(&self, o: usize) -> &[f64; NUM_ACTIONS] {
        &self.theta[o]
    }

    /// Sets one row's parameters.
    pub fn set_row(&mut self, o: usize, theta: [f64; NUM_ACTIONS]) {
        self.finite &= theta.iter().all(|x| x.is_finite());
        self.bound = self.bound.max(theta.iter().fold(0.0f64, |m, x| m.max(x.abs())));
        self.theta[o] = theta;
        self.dirty[o] = STALE;
    }

    /// Whether every parameter is a finite number (false once an update
    /// overflowed, for good: the table is then not a usable policy).
    pub fn is_finite(&self) -> bool {
        self.finite
    }

    /// Notes that [`BoltzmannTable::add_row_unchecked`] changed the rows
    /// `rows` by at most `max_step` each: they are checked for non-finite
    /// values only once the bound on `|θ|` nears overflow.
    #[inline]
    pub(crate) fn note_steps(&mut self, max_step: f64, rows: impl Iterator<Item = usize>) {
        self.bound += max_step;
        // A NaN bound (a NaN step) is checked too.
        if self.bound > SAFE_BOUND || self.bound.is_nan() {
            for o in rows {
                self.finite &= self.theta[o].iter().all(|x| x.is_finite());
            }
        }
    }

    /// Adds `delta[a]` to `θ[o][a]` for every action.
    #[inline]
    pub fn add_row(&mut self, o: usize, delta: &[f64; NUM_ACTIONS]) {
        self.add_row_unchecked(o, delta);
        let largest = delta.iter().fold(0.0f64, |m, x| if x.is_nan() { f64::NAN } else { m.max(x.abs()) });
        self.note_steps(largest, std::iter::once(o));
    }

    /// [`BoltzmannTable::add_row`] without the finiteness bookkeeping: the
    /// caller (the GAPS update) reports its largest step to
    /// [`BoltzmannTable::note_steps`] after its rows.
    #[inline]
    pub(crate) fn add_row_unchecked(&mut self, o: usize, delta: &[f64; NUM_ACTIONS]) {
        let row = &mut self.theta[o];
        for a in 0..NUM_ACTIONS {
            row[a] += delta[a];
        }
        self.dirty[o] = STALE;
    }

    /// Brings row `o`'s cache up to date.
    #[inline]
    fn refresh(&mut self, o: usize) {
        if self.dirty[o] != FRESH {
            self.recompute(o);
        }
    }

    #[inline(never)]
    fn recompute(&mut self, o: usize) {
        if self.dirty[o] == STALE {
            self.update_weights(o);
        }
        self.cumulative[o] = running_sums(&self.weight[o]);
        self.dirty[o] = FRESH;
    }

    /// Brings row `o`'s weights up to date (masked sampling needs no more),
    /// its running sums only at their next use.
    #[inline(never)]
    fn recompute_weights(&mut self, o: usize) {
        self.update_weights(o);
    }

    #[inline(always)]
    fn update_weights(&mut self, o: usize) {
        self.weight[o] = weights(&self.theta[o], self.inv_tau);
        self.dirty[o] = SUMS_STALE;
        if let Some(m) = self.masked.get_mut(o) {
            m.legal = 0;
        }
    }

    /// `π(·|o)`, summing to 1.
    pub fn probabilities(&mut self, o: usize) -> [f64; NUM_ACTIONS] {
        self.refresh(o);
        let total = self.cumulative[o][NUM_ACTIONS - 1];
        self.weight[o].map(|w| w / total)
    }

    /// The masked distribution over `legal` (which must contain `Nop`):
    /// 0 for illegal actions, renormalised over the legal ones.
    pub fn masked_probabilities(&mut self, o: usize, legal: ActionSet) -> [f64; NUM_ACTIONS] {
        self.refresh(o);
        masked(&self.weight[o], &self.theta[o], self.inv_tau, legal)
    }

    /// Samples `a ~ π(·|o)` with one uniform draw.
    #[inline]
    pub fn sample(&mut self, o: usize, rng: &mut SimRng) -> Action {
        let u = unit(rng);
        self.refresh(o);
        let c = &self.cumulative[o];
        Action::ALL[pick(c, u * c[NUM_ACTIONS - 1])]
    }

    /// Samples from the masked distribution over `legal` (which must contain
    /// `Nop`) with one uniform draw, and returns that distribution too (for
    /// the masked gradient). The same draw as picking from
    /// [`BoltzmannTable::masked_probabilities`] with [`pick_probabilities`].
    #[inline(always)]
    pub fn sample_masked(&mut self, o: usize, legal: ActionSet, rng: &mut SimRng) -> (Action, &[f64; NUM_ACTIONS]) {
        let u = unit(rng);
        // A changed row (whose cache forgot its legal set) and a new legal
        // set are one miss.
        if self.masked.get(o).is_none_or(|m| m.legal != legal.bits() || self.dirty[o] == STALE) {
            self.remember_masked(o, legal);
        }
        let row = &self.masked[o];
        (Action::ALL[pick_sums(&row.p, &row.sums, u)], &row.p)
    }

    /// Brings row `o`'s weights up to date and caches its masked
    /// distribution under `legal`.
    #[inline(never)]
    fn remember_masked(&mut self, o: usize, legal: ActionSet) {
        if self.masked.is_empty() {
            self.allocate_masked();
        }
        if self.dirty[o] == STALE {
            self.recompute_weights(o);
        }
        let row = &mut self.masked[o];
        masked_into(&self.weight[o], &self.theta[o], self.inv_tau, legal, &mut row.p);
        // Adding an action's zero probability leaves a sum as it was, so
        // these are the sums `pick_probabilities` forms over the positive ones.
        let mut sum = 0.0;
        for a in 0..NUM_ACTIONS {
            sum += row.p[a];
            row.sums[a] = sum;
        }
        row.legal = legal.bits();
    }

    #[cold]
    fn allocate_masked(&mut self) {
        self.masked = vec![MaskedRow::default(); self.theta.len()];
    }

    /// The action of largest `θ[o][·]` (ties: NOP if it is among them, else the lowest index).
    pub fn greedy(&self, o: usize) -> Action {
        Action::ALL[argmax(&self.theta[o], ActionSet::ALL)]
    }

    /// The legal action of largest `θ[o][·]` (ties: NOP if it is among them, else the lowest index).
    pub fn greedy_masked(&self, o: usize, legal: ActionSet) -> Action {
        Action::ALL[argmax(&self.theta[o], legal)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use modlearn_sim::rng_from_seed;

    #[test]
    fn softmax_is_finite_and_normalised_for_huge_parameters() {
        let rows = [
            [1e6, -1e6, 0.0, 1e6, -1e6, 3.0, 0.0, 0.0, -5.0],
            [-1e6; 9],
            [1e6; 9],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e6],
            [-1e6, 1e6 - 1.0, -1e6, 1e6, 0.0, 0.0, 0.0, 0.0, 0.0],
        ];
        for tau in [0.01, 1.0, 100.0] {
            for r in &rows {
                let p = softmax(r, tau);
                assert!(p.iter().all(|x| x.is_finite() && *x >= 0.0), "{p:?}");
                assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{p:?}");
                let mut t = BoltzmannTable::from_theta(vec![*r], tau);
                let mut rng = rng_from_seed(1);
                for _ in 0..100 {
                    let a = t.sample(0, &mut rng);
                    assert!(p[a.index()] > 0.0);
                }
                // Masked to Nop and S only, while the maximum may be elsewhere.
                let legal = ActionSet::EMPTY.with(Action::Nop).with(Action::S);
                let q = t.masked_probabilities(0, legal);
                assert!(q.iter().all(|x| x.is_finite()), "{q:?}");
                assert!((q.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{q:?}");
                assert!(q.iter().enumerate().all(|(a, &x)| x == 0.0 || a == 4 || a == 8));
            }
        }
    }

    #[test]
    fn exp_matches_the_library_exp() {
        let mut x = 0.0f64;
        while x > -720.0 {
            let (got, want) = (exp_nonpositive(x), x.exp());
            if x >= -708.0 {
                assert!((got - want).abs() <= 4e-16 * want, "exp({x}) = {got}, expected {want}");
            } else {
                assert_eq!(got, 0.0);
            }
            x -= 0.001_234_567;
        }
        assert_eq!(exp_nonpositive(0.0), 1.0);
        // The weights' maximum may be either zero (see `weights`).
        assert_eq!(exp_nonpositive(-0.0).to_bits(), 1.0f64.to_bits());
        let signed_zeros = [0.0, -0.0, -1.5, 0.0, -0.0, -3.0, -0.0, 0.0, -2.0];
        let scan = signed_zeros.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let scanned = exp_nonpositive_n(signed_zeros.map(|t| (t - scan) * 0.3));
        assert_eq!(weights(&signed_zeros, 0.3).map(f64::to_bits), scanned.map(f64::to_bits));
        assert_eq!(exp_nonpositive(f64::NEG_INFINITY), 0.0);
    }

    #[test]
    fn sampling_follows_the_distribution() {
        let theta = [0.0, 1.0, 2.0, 0.0, -1.0, 0.0, 0.5, 0.0, 1.5];
        let p = softmax(&theta, 1.0);
        let mut t = BoltzmannTable::from_theta(vec![theta], 1.0);
        let mut rng = rng_from_seed(3);
        let n = 200_000;
        let mut counts = [0usize; 9];
        for _ in 0..n {
            counts[t.sample(0, &mut rng).index()] += 1;
        }
        for a in 0..9 {
            let f = counts[a] as f64 / n as f64;
            assert!((f - p[a]).abs() < 0.005, "action {a}: {f} vs {}", p[a]);
        }
    }

    /// The masked distribution as first written: weights times 0 or 1.
    fn masked_by_products(weight: &[f64; NUM_ACTIONS], legal: ActionSet) -> [f64; NUM_ACTIONS] {
        let keep: [f64; NUM_ACTIONS] = std::array::from_fn(|a| f64::from((legal.bits() >> a) & 1));
        let mut p = [0.0; NUM_ACTIONS];
        let mut total = 0.0;
        for a in 0..NUM_ACTIONS {
            p[a] = weight[a] * keep[a];
            total += p[a];
        }
        p.map(|x| x / total)
    }

    #[test]
    fn masked_cache_is_the_masked_distribution_bit_for_bit() {
        let mut rng = rng_from_seed(11);
        let mut t = BoltzmannTable::new(3, 0.7);
        for step in 0..20_000u32 {
            let o = (step % 3) as usize;
            if step % 7 == 0 {
                let delta = std::array::from_fn(|_| (unit(&mut rng) - 0.5) * 4.0);
                t.add_row(o, &delta);
            }
            let legal = ActionSet::from_bits((unit(&mut rng) * 512.0) as u16 | 1 << 8);
            let want = t.masked_probabilities(o, legal);
            t.refresh(o);
            let weight = t.weight[o];
            assert_eq!(want.map(f64::to_bits), masked_by_products(&weight, legal).map(f64::to_bits));
            let mut r1 = rng.clone();
            let u = unit(&mut r1);
            let (a, p) = t.sample_masked(o, legal, &mut rng);
            assert_eq!(p.map(f64::to_bits), want.map(f64::to_bits));
            assert_eq!(a.index(), pick_probabilities(&want, u));
        }
    }

    #[test]
    fn cache_follows_parameter_changes() {
        let mut t = BoltzmannTable::new(2, 1.0);
        assert_eq!(t.probabilities(0), [1.0 / 9.0; 9]);
        t.add_row(0, &[0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(t.probabilities(0), softmax(t.row(0), 1.0));
        assert_eq!(t.probabilities(1), [1.0 / 9.0; 9]);
    }
}
