//! The numeric kernels of the Boltzmann policy: stable weights, the row
//! maximum, running sums and picking, a portable `exp`, masked
//! distributions, argmax. Plain functions over one row of nine values.

use modlearn_sim::{Action, ActionSet, NUM_ACTIONS};

/// A row's weights `w_a = exp((θ_a − max θ)/τ)`. The largest weight is
/// exactly 1, so their sum lies in `[1, 9]` and never overflows or underflows.
#[inline]
pub(super) fn weights(theta: &[f64; NUM_ACTIONS], inv_tau: f64) -> [f64; NUM_ACTIONS] {
    let max = row_max(theta);
    exp_nonpositive_n(theta.map(|t| (t - max) * inv_tau))
}

/// `max θ` as `θ.fold(−∞, f64::max)` finds it (but maybe the sign of a zero
/// maximum, which changes no difference `θ − max` but `±0 − ±0`, and `e^±0`
/// is 1 either way). Without NaN (which `f64::max` skips, step by step) the
/// plain comparisons pair up lane-wise.
#[inline(always)]
pub(super) fn row_max(theta: &[f64; NUM_ACTIONS]) -> f64 {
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
pub(super) fn running_sums(w: &[f64; NUM_ACTIONS]) -> [f64; NUM_ACTIONS] {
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
pub(super) fn pick(c: &[f64; NUM_ACTIONS], target: f64) -> usize {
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
pub(super) fn last_positive(c: &[f64; NUM_ACTIONS]) -> usize {
    (1..NUM_ACTIONS).rev().find(|&a| c[a] > c[a - 1]).unwrap_or(0)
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
pub(super) fn masked(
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
pub(super) fn masked_into(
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
pub(super) fn pick_sums(p: &[f64; NUM_ACTIONS], sums: &[f64; NUM_ACTIONS], u: f64) -> usize {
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
