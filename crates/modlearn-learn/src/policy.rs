//! The tabular Boltzmann policy (SPEC section 8) with cached rows.

use modlearn_sim::{Action, ActionSet, NUM_ACTIONS, SimRng, unit};
use serde::{Deserialize, Serialize};

use crate::error::LearnError;

/// Which actions the softmax is taken over (SPEC section 8, option `mask`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mask {
    /// All nine actions (the paper's setting).
    #[default]
    None,
    /// Only the actions physically possible at that moment (`Nop` always is).
    Illegal,
}

impl Mask {
    /// The SPEC name (`none`, `illegal`).
    pub const fn name(self) -> &'static str {
        match self {
            Mask::None => "none",
            Mask::Illegal => "illegal",
        }
    }
}

impl std::fmt::Display for Mask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Mask {
    type Err = LearnError;
    fn from_str(s: &str) -> Result<Mask, LearnError> {
        match s {
            "none" => Ok(Mask::None),
            "illegal" => Ok(Mask::Illegal),
            _ => Err(LearnError::UnknownName { what: "mask", value: s.to_string(), expected: "none, illegal" }),
        }
    }
}

/// A row's weights `w_a = exp((θ_a − max θ)/τ)`. The largest weight is
/// exactly 1, so their sum lies in `[1, 9]` and never overflows or underflows.
#[inline]
fn weights(theta: &[f64; NUM_ACTIONS], inv_tau: f64) -> [f64; NUM_ACTIONS] {
    let max = row_max(theta);
    exp_nonpositive_n(theta.map(|t| (t - max) * inv_tau))
}

/// `max θ` as `θ.fold(−∞, f64::max)` finds it (but maybe the sign of a zero
/// maximum, which changes no difference `θ − max` but `±0 − ±0`, and `e^±0`
/// is 1 either way). Without NaN (which `f64::max` skips, step by step) the
/// plain comparisons pair up lane-wise.
#[inline(always)]
fn row_max(theta: &[f64; NUM_ACTIONS]) -> f64 {
    let t = theta;
    if t.iter().fold(false, |nan, x| nan | x.is_nan()) {
        return t.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }
    let m = |a: f64, b: f64| if a > b { a } else { b };
    let pairs: [f64; 4] = std::array::from_fn(|i| m(t[i], t[i + 4]));
    m(m(m(pairs[0], pairs[2]), m(pairs[1], pairs[3])), t[8])
}

/// Running sums of weights.
#[inline]
fn running_sums(w: &[f64; NUM_ACTIONS]) -> [f64; NUM_ACTIONS] {
    let mut c = [0.0; NUM_ACTIONS];
    let mut sum = 0.0;
    for a in 0..NUM_ACTIONS {
        sum += w[a];
        c[a] = sum;
    }
    c
}

/// The action whose interval of the running sums `c` holds `target ∈ [0, total)`.
#[inline]
fn pick(c: &[f64; NUM_ACTIONS], target: f64) -> usize {
    // Counting the running sums at or below the target finds the first one
    // above it: branch-free over eight comparisons. An action of zero weight
    // has the same sum as the one before, so it is always counted past; the
    // action found has `c[a] > target ≥ c[a-1]`, a positive weight, unless
    // rounding put `target` on the total itself (then take the last action
    // of positive weight).
    let mut a = 0;
    for s in &c[..NUM_ACTIONS - 1] {
        a += usize::from(target >= *s);
    }
    if target < c[NUM_ACTIONS - 1] { a } else { last_positive(c) }
}

#[cold]
fn last_positive(c: &[f64; NUM_ACTIONS]) -> usize {
    (1..NUM_ACTIONS).rev().find(|&a| c[a] > c[a - 1]).unwrap_or(0)
}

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

/// Each 4-bit part of a legal set as four lane masks (all ones where the
/// action is legal).
const NIBBLE_LANES: [[u64; 4]; 16] = {
    let mut t = [[0u64; 4]; 16];
    let mut n = 0;
    while n < 16 {
        let mut a = 0;
        while a < 4 {
            if n >> a & 1 == 1 {
                t[n][a] = u64::MAX;
            }
            a += 1;
        }
        n += 1;
    }
    t
};

/// The masked distribution from a row's cached weights. If every legal weight
/// is tiny (the row's maximum is an illegal action far above the legal ones),
/// the weights are recomputed relative to the legal maximum instead, so the
/// result stays exact for any `θ`.
fn masked(
    weight: &[f64; NUM_ACTIONS],
    theta: &[f64; NUM_ACTIONS],
    inv_tau: f64,
    legal: ActionSet,
) -> [f64; NUM_ACTIONS] {
    let mut p = [0.0; NUM_ACTIONS];
    masked_into(weight, theta, inv_tau, legal, &mut p);
    p
}

/// [`masked`], written into `p`.
#[inline(always)]
fn masked_into(
    weight: &[f64; NUM_ACTIONS],
    theta: &[f64; NUM_ACTIONS],
    inv_tau: f64,
    legal: ActionSet,
    p: &mut [f64; NUM_ACTIONS],
) {
    // Branch-free: an illegal action's weight is cleared to +0 by its bits
    // (the weights are finite and non-negative, so this is the product with
    // 0 or 1 exactly), adds nothing to the total (the legal weights are
    // summed in the same order), and 0 divided by the total stays 0.
    let bits = usize::from(legal.bits());
    let (low, high) = (&NIBBLE_LANES[bits & 15], &NIBBLE_LANES[bits >> 4 & 15]);
    let keep = |a: usize| {
        if a < 4 {
            low[a]
        } else if a < 8 {
            high[a - 4]
        } else {
            (bits >> 8 & 1).wrapping_neg() as u64
        }
    };
    *p = std::array::from_fn(|a| f64::from_bits(weight[a].to_bits() & keep(a)));
    let mut total = 0.0;
    for &x in p.iter() {
        total += x;
    }
    if total < 1e-200 {
        let max = (0..NUM_ACTIONS)
            .filter(|&a| legal.contains(Action::ALL[a]))
            .map(|a| theta[a])
            .fold(f64::NEG_INFINITY, f64::max);
        total = 0.0;
        for a in 0..NUM_ACTIONS {
            if legal.contains(Action::ALL[a]) {
                p[a] = exp_nonpositive((theta[a] - max) * inv_tau);
                total += p[a];
            }
        }
    }
    for x in p {
        *x /= total;
    }
}

/// `e^x` for `x ≤ 0` (`NaN` is not expected), in plain IEEE arithmetic:
/// Cody–Waite range reduction `x = k ln 2 + r` with `|r| ≤ ln 2 / 2` (fdlibm's
/// constants), a degree-12 Taylor polynomial for `e^r` (truncation below
/// 2e-16 relative; within 2 ulp of the library `exp`, tested), then scaling by
/// `2^k` through the exponent bits. Results below `e^-708` are flushed to 0
/// (next to the row maximum's weight 1 they are nothing).
///
/// Why not `f64::exp`: that calls the platform's libm, whose last bit may
/// differ between systems, and SPEC section 10 wants the same trajectories on
/// every machine; this uses only `+ − ×` and bit moves, which IEEE 754 fixes
/// exactly (Rust never fuses them). Written lane-wise over arrays, without
/// branches, it is vectorised by the compiler and costs less than the calls.
#[inline]
pub(crate) fn exp_nonpositive_n<const L: usize>(x: [f64; L]) -> [f64; L] {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // fdlibm's split of ln 2 (`ln2HI`, `ln2LO`), as bit patterns: `LN2_HI`
    // has 32 trailing zero bits, so `k * LN2_HI` is exact for |k| < 2^20.
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
    const TAYLOR: [f64; 12] = [
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ];
    // Adding 1.5 · 2^52 rounds to an integer, which then sits in the low mantissa bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    // One loop per step, so that each is a plain lane-wise loop the
    // compiler vectorises.
    let xc = x.map(|v| v.max(-708.0));
    let t = xc.map(|v| v * LOG2E + ROUND);
    let mut hi = [0.0; L];
    let mut lo = [0.0; L];
    for i in 0..L {
        let k = t[i] - ROUND;
        hi[i] = xc[i] - k * LN2_HI;
        lo[i] = k * LN2_LO;
    }
    let mut r = [0.0; L];
    for i in 0..L {
        r[i] = hi[i] - lo[i];
    }
    // Horner form of Σ_{n ≤ 12} r^n / n! (truncation below 2e-16 relative).
    let mut y = [1.0 / 479_001_600.0; L];
    for c in TAYLOR {
        for i in 0..L {
            y[i] = y[i] * r[i] + c;
        }
    }
    let mut out = [0.0; L];
    for i in 0..L {
        let ki = (t[i].to_bits() as i64).wrapping_sub(ROUND.to_bits() as i64);
        let scale = f64::from_bits((ki.wrapping_add(1023) as u64) << 52);
        let flush = x[i] < -708.0;
        out[i] = if flush { 0.0 } else { y[i] * scale };
    }
    out
}

/// `e^x` for one `x ≤ 0` (see [`exp_nonpositive_n`]).
#[inline]
pub(crate) fn exp_nonpositive(x: f64) -> f64 {
    exp_nonpositive_n([x])[0]
}

/// Picks from a probability vector with `u ∈ [0, 1)`; zero-probability
/// entries are never picked.
#[inline]
pub(crate) fn pick_probabilities(p: &[f64; NUM_ACTIONS], u: f64) -> usize {
    let mut sum = 0.0;
    let mut last = NUM_ACTIONS - 1;
    for (a, &pa) in p.iter().enumerate() {
        if pa > 0.0 {
            sum += pa;
            last = a;
            if u < sum {
                return a;
            }
        }
    }
    last
}

/// [`pick_probabilities`] from the running sums `sums` of `p` (as it adds
/// them up): the first action whose running sum exceeds `u`, which always
/// has positive probability (an action of zero probability repeats the sum
/// before it, and the first sum is at least 0 ≤ `u`); if none does
/// (rounding), the last action of positive probability, as there.
#[inline]
fn pick_sums(p: &[f64; NUM_ACTIONS], sums: &[f64; NUM_ACTIONS], u: f64) -> usize {
    let mut a = 0;
    for s in &sums[..NUM_ACTIONS - 1] {
        a += usize::from(u >= *s);
    }
    if u < sums[NUM_ACTIONS - 1] { a } else { (0..NUM_ACTIONS).rev().find(|&a| p[a] > 0.0).unwrap_or(NUM_ACTIONS - 1) }
}

/// Index of the largest value among `allowed` (ties: NOP if it is among them, else the lowest index).
pub(crate) fn argmax(v: &[f64; NUM_ACTIONS], allowed: ActionSet) -> usize {
    let mut best = Action::Nop.index();
    let mut best_v = f64::NEG_INFINITY;
    for a in 0..NUM_ACTIONS {
        if allowed.contains(Action::ALL[a]) && v[a] > best_v {
            best = a;
            best_v = v[a];
        }
    }
    // A tie that includes NOP (e.g. a row never updated) does nothing rather
    // than move north: the neutral choice.
    if allowed.contains(Action::Nop) && v[Action::Nop.index()] == best_v {
        return Action::Nop.index();
    }
    best
}

/// The softmax of one row at temperature `tau` (stable: the maximum is subtracted).
pub fn softmax(theta: &[f64; NUM_ACTIONS], tau: f64) -> [f64; NUM_ACTIONS] {
    let w = weights(theta, 1.0 / tau);
    let total = running_sums(&w)[NUM_ACTIONS - 1];
    w.map(|w| w / total)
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
