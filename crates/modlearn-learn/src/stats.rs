//! Statistics over seeds, as the field reports them: Agarwal et al., "Deep
//! Reinforcement Learning at the Edge of the Statistical Precipice", NeurIPS
//! 2021, and their library rliable (<https://github.com/google-research/rliable>).
//!
//! Every function follows rliable's definition, named in its documentation,
//! with the numbers computed here rather than by numpy: scores are `f64`
//! rewards, one per run (seed); a *task* (rliable's term; a *stratum* of the
//! bootstrap) is one setting the runs were made in, such as one world size.
//! Mean and sample standard deviation are [`mean_std`](crate::mean_std).
//!
//! Bootstrap resamples are drawn from the simulator's generator
//! ([`modlearn_sim::rng_from_seed`], xoshiro256++) with integer draws
//! ([`modlearn_sim::below`]), and every reported number is made of `+ − × ÷`
//! and sorting only (no `exp`, `ln` or other functions whose last bit may differ
//! between platforms), so a seed gives the same bits on every machine. The
//! resamples differ from rliable's (numpy's Mersenne twister), so intervals
//! agree with rliable's only up to Monte Carlo error, which shrinks as
//! `1/√reps`.
//!
//! Scores must not be NaN: a NaN anywhere makes a point statistic NaN and an
//! interval `None`.
//!
//! ```
//! use modlearn_learn::stats::{iqm, probability_of_improvement, stratified_bootstrap_ci};
//!
//! let best = [40.1, 39.5, 41.0, 12.0, 40.7, 38.9, 40.2, 39.8, 40.0, 41.2];
//! let hand = [35.8, 35.6, 36.1, 35.9, 35.7, 35.8, 36.0, 35.5, 35.9, 35.8];
//! let point = iqm(&best).unwrap();
//! let (lo, hi) = stratified_bootstrap_ci(&[&best], |x| iqm(x).unwrap(), 2000, 0.95, 7).unwrap();
//! assert!(lo <= point && point <= hi);
//! assert!(probability_of_improvement(&best, &hand) > 0.8);
//! ```

use modlearn_sim::{SimRng, below, rng_from_seed};

/// Bootstrap resamples per interval by default: 10,000 (rliable uses 50,000
/// for aggregate intervals and 2,000 for performance profiles; 10,000 puts the
/// Monte Carlo error of a 95% bound near 1% of the interval's width; see
/// `docs/statistics.md`).
pub const DEFAULT_BOOTSTRAP_REPS: usize = 10_000;

/// The confidence level of the intervals by default: 95%.
pub const DEFAULT_CONFIDENCE: f64 = 0.95;

/// The bootstrap seed by default, so that reruns report the same intervals.
pub const DEFAULT_BOOTSTRAP_SEED: u64 = 2021;

/// The interquartile mean (IQM): the mean of the middle half of the scores,
/// as rliable's `metrics.aggregate_iqm` computes it with
/// `scipy.stats.trim_mean(scores, proportiontocut=0.25)`.
///
/// With the `n` scores sorted, `k = ⌊n / 4⌋` (scipy's `int(0.25 * n)`) are cut
/// from each end and the remaining `n − 2k` are averaged:
/// `IQM = (x₍ₖ₊₁₎ + … + x₍ₙ₋ₖ₎) / (n − 2k)`. No score is weighted
/// fractionally, so for `n` = 1, 2, 3 the IQM is the plain mean, for `n` = 5
/// it is the mean of the middle 3, for `n` = 10 of the middle 6. `None` for no
/// scores; NaN if a score is NaN. The sum runs over the sorted scores, so the
/// result equals scipy's up to rounding in the last bits (numpy sums pairwise,
/// in partition order).
pub fn iqm(scores: &[f64]) -> Option<f64> {
    if scores.is_empty() {
        return None;
    }
    if has_nan(scores) {
        return Some(f64::NAN);
    }
    let sorted = sorted_copy(scores);
    Some(iqm_sorted(&sorted))
}

/// The IQM of sorted, non-empty, NaN-free scores.
fn iqm_sorted(sorted: &[f64]) -> f64 {
    let cut = sorted.len() / 4;
    let middle = &sorted[cut..sorted.len() - cut];
    middle.iter().sum::<f64>() / middle.len() as f64
}

/// The median, as `numpy.median`: the middle score, or the mean of the two
/// middle scores, `(a + b) / 2`, for an even count. `None` for no scores; NaN
/// if a score is NaN.
pub fn median(scores: &[f64]) -> Option<f64> {
    if scores.is_empty() {
        return None;
    }
    if has_nan(scores) {
        return Some(f64::NAN);
    }
    let sorted = sorted_copy(scores);
    let n = sorted.len();
    Some(if n % 2 == 1 { sorted[n / 2] } else { (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0 })
}

/// The `q`-quantile (`0 ≤ q ≤ 1`) by linear interpolation between order
/// statistics, numpy's default (`numpy.quantile(values, q)`, method `linear`,
/// Hyndman and Fan's type 7), which is what the percentile bootstrap uses.
///
/// With the `n` values sorted as `x₀ ≤ … ≤ xₙ₋₁`, let `h = (n − 1)·q`,
/// `j = ⌊h⌋`, `g = h − j`. The quantile is `xₙ₋₁` if `j ≥ n − 1`, otherwise
/// the interpolation of `a = xⱼ` and `b = xⱼ₊₁`, computed as numpy does, to the
/// bit: `a + (b − a)·g` for `g < ½` and `b − (b − a)·(1 − g)` for `g ≥ ½`.
/// `None` for no values, a `q` outside `[0, 1]` or a NaN value.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() || !(0.0..=1.0).contains(&q) || has_nan(values) {
        return None;
    }
    Some(quantile_sorted(&sorted_copy(values), q))
}

/// [`quantile`] of sorted, non-empty values, `q` in `[0, 1]`.
fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let last = sorted.len() - 1;
    let h = last as f64 * q;
    // `h ≥ 0`, so truncation is the floor.
    let j = h as usize;
    if j >= last {
        return sorted[last];
    }
    let g = h - j as f64;
    let (a, b) = (sorted[j], sorted[j + 1]);
    let d = b - a;
    if g >= 0.5 { b - d * (1.0 - g) } else { a + d * g }
}

/// A confidence interval for `statistic` by the stratified bootstrap and the
/// percentile method, as rliable's `library.get_interval_estimates` (its
/// default `method='percentile'`, which calls the `arch` package's
/// `IIDBootstrap.conf_int(method='percentile')`).
///
/// Each of `reps` resamples draws, from every task (stratum) in turn, as many
/// scores as the task has, uniformly with replacement from that task alone
/// (rliable's `StratifiedBootstrap`, without task resampling), and pools them
/// in task order; `statistic` is computed on the pooled resample. With one
/// task this is the ordinary bootstrap. For `confidence = 1 − 2α` the
/// interval is the [`quantile`]s `α` and `1 − α` of the `reps` statistics:
/// `(2.5%, 97.5%)` at 95%, numpy's linear rule as `arch` uses it.
///
/// The statistic receives the resample as a slice (for example
/// `|x| iqm(x).unwrap()`, `|x| mean_std(x).0`). The draws are a function of
/// `seed` alone, so the interval is identical on every run and machine.
/// `None` if there are no scores, a score is NaN, `reps` is 0, `confidence`
/// is not strictly between 0 and 1, or the statistic is NaN on a resample.
/// Empty tasks are skipped.
pub fn stratified_bootstrap_ci<S>(
    tasks: &[&[f64]],
    mut statistic: S,
    reps: usize,
    confidence: f64,
    seed: u64,
) -> Option<(f64, f64)>
where
    S: FnMut(&[f64]) -> f64,
{
    if !valid_data(tasks) || !valid_setup(reps, confidence) {
        return None;
    }
    let mut rng = rng_from_seed(seed);
    let mut pooled = Vec::new();
    let mut values = Vec::with_capacity(reps);
    for _ in 0..reps {
        resample_into(tasks, &mut rng, &mut pooled);
        values.push(statistic(&pooled));
    }
    percentile_interval(&mut values, confidence)
}

/// The performance profile of the scores, rliable's *score distribution*
/// (`library.create_performance_profile` with `use_score_distribution=True`,
/// `run_score_deviation`): for each threshold `τ`, the fraction of runs whose
/// score is strictly above it, `#{i : xᵢ > τ} / n`. The profile is a
/// non-increasing step function of `τ`, one step down at each score. For runs
/// of several tasks, pass all their scores together. Every entry is NaN for
/// no scores.
pub fn performance_profile(scores: &[f64], thresholds: &[f64]) -> Vec<f64> {
    if scores.is_empty() || has_nan(scores) {
        return vec![f64::NAN; thresholds.len()];
    }
    let sorted = sorted_copy(scores);
    let mut out = vec![0.0; thresholds.len()];
    profile_sorted(&sorted, thresholds, &mut out);
    out
}

/// [`performance_profile`] of sorted scores into `out`.
fn profile_sorted(sorted: &[f64], thresholds: &[f64], out: &mut [f64]) {
    let n = sorted.len();
    for (fraction, &tau) in out.iter_mut().zip(thresholds) {
        let at_or_below = sorted.partition_point(|&x| x <= tau);
        *fraction = (n - at_or_below) as f64 / n as f64;
    }
}

/// Pointwise confidence bands of the [`performance_profile`] of the pooled
/// tasks, one `(lower, upper)` per threshold, by the stratified bootstrap and
/// percentile method of [`stratified_bootstrap_ci`] (rliable's
/// `create_performance_profile`, which bootstraps the whole profile at once:
/// every threshold's statistic comes from the same resamples). The bands are
/// non-increasing in `τ`, as the profile is. `None` in the cases where
/// [`stratified_bootstrap_ci`] gives `None`.
pub fn performance_profile_ci(
    tasks: &[&[f64]],
    thresholds: &[f64],
    reps: usize,
    confidence: f64,
    seed: u64,
) -> Option<Vec<(f64, f64)>> {
    if !valid_data(tasks) || !valid_setup(reps, confidence) {
        return None;
    }
    let mut rng = rng_from_seed(seed);
    let mut pooled = Vec::new();
    let mut profile = vec![0.0; thresholds.len()];
    // One column of `reps` values per threshold.
    let mut columns = vec![Vec::with_capacity(reps); thresholds.len()];
    for _ in 0..reps {
        resample_into(tasks, &mut rng, &mut pooled);
        pooled.sort_unstable_by(f64::total_cmp);
        profile_sorted(&pooled, thresholds, &mut profile);
        for (column, &p) in columns.iter_mut().zip(&profile) {
            column.push(p);
        }
    }
    columns.iter_mut().map(|column| percentile_interval(column, confidence)).collect()
}

/// The probability of improvement of `X` over `Y` on one task, as rliable's
/// `metrics.probability_of_improvement`: the probability that a run of `X`
/// scores above a run of `Y`, ties counting half,
/// `P(X > Y) + ½ P(X = Y) = (#{(i, j) : xᵢ > yⱼ} + ½ #{(i, j) : xᵢ = yⱼ}) / (n·m)`
/// over all `n·m` pairs. This is the Mann–Whitney `U` statistic of `X`
/// divided by `n·m` (scipy's `mannwhitneyu(x, y).statistic / (n·m)`); it is 1
/// when every run of `X` beats every run of `Y`, 0 in the reverse case, ½ for
/// identical samples. The pairs are counted as integers, so the result is
/// exact up to the final division. NaN if either sample is empty or has a NaN.
pub fn probability_of_improvement(x: &[f64], y: &[f64]) -> f64 {
    if x.is_empty() || y.is_empty() || has_nan(x) || has_nan(y) {
        return f64::NAN;
    }
    probability_sorted(x, &sorted_copy(y))
}

/// [`probability_of_improvement`] of non-empty, NaN-free `x` over sorted `y`.
fn probability_sorted(x: &[f64], sorted_y: &[f64]) -> f64 {
    // Twice the U statistic: 2 per win, 1 per tie.
    let mut twice_u: u64 = 0;
    for &xi in x {
        let below = sorted_y.partition_point(|&y| y < xi);
        let at_or_below = sorted_y.partition_point(|&y| y <= xi);
        twice_u += 2 * below as u64 + (at_or_below - below) as u64;
    }
    twice_u as f64 / (2 * x.len() as u64 * sorted_y.len() as u64) as f64
}

/// The probability of improvement over several tasks, as rliable's
/// `metrics.probability_of_improvement` for score matrices: the mean over
/// tasks of each task's [`probability_of_improvement`] of `x_tasks[m]` over
/// `y_tasks[m]`. `None` if there are no tasks, the two lists differ in length,
/// or a task of either side is empty or has a NaN.
pub fn probability_of_improvement_tasks(x_tasks: &[&[f64]], y_tasks: &[&[f64]]) -> Option<f64> {
    if !valid_pairs(x_tasks, y_tasks) {
        return None;
    }
    let sum: f64 = x_tasks.iter().zip(y_tasks).map(|(x, y)| probability_of_improvement(x, y)).sum();
    Some(sum / x_tasks.len() as f64)
}

/// A confidence interval for [`probability_of_improvement_tasks`] by the
/// stratified bootstrap and percentile method, as rliable computes it with
/// `StratifiedIndependentBootstrap`: in each resample, every task of `X` and
/// then every task of `Y` is resampled with replacement on its own (the two
/// algorithms' runs are independent), and the statistic is recomputed. The
/// interval is the `α` and `1 − α` [`quantile`]s as in
/// [`stratified_bootstrap_ci`]. `None` in the cases where
/// [`probability_of_improvement_tasks`] is `None`, or if `reps` is 0 or
/// `confidence` is not strictly between 0 and 1.
pub fn probability_of_improvement_ci(
    x_tasks: &[&[f64]],
    y_tasks: &[&[f64]],
    reps: usize,
    confidence: f64,
    seed: u64,
) -> Option<(f64, f64)> {
    if !valid_pairs(x_tasks, y_tasks) || !valid_setup(reps, confidence) {
        return None;
    }
    let mut rng = rng_from_seed(seed);
    let mut x_resamples: Vec<Vec<f64>> = x_tasks.iter().map(|t| Vec::with_capacity(t.len())).collect();
    let mut y_resamples: Vec<Vec<f64>> = y_tasks.iter().map(|t| Vec::with_capacity(t.len())).collect();
    let mut values = Vec::with_capacity(reps);
    for _ in 0..reps {
        for (task, resample) in x_tasks.iter().zip(&mut x_resamples) {
            resample.clear();
            resample_task_into(task, &mut rng, resample);
        }
        for (task, resample) in y_tasks.iter().zip(&mut y_resamples) {
            resample.clear();
            resample_task_into(task, &mut rng, resample);
            resample.sort_unstable_by(f64::total_cmp);
        }
        let sum: f64 = x_resamples.iter().zip(&y_resamples).map(|(x, y)| probability_sorted(x, y)).sum();
        values.push(sum / x_tasks.len() as f64);
    }
    percentile_interval(&mut values, confidence)
}

/// `num` evenly spaced values from `start` to `stop`, both included, as
/// `numpy.linspace(start, stop, num)`: `start + i·(stop − start)/(num − 1)`,
/// the last set to `stop` exactly. Thresholds for a performance profile.
pub fn linspace(start: f64, stop: f64, num: usize) -> Vec<f64> {
    match num {
        0 => Vec::new(),
        1 => vec![start],
        _ => {
            let step = (stop - start) / (num - 1) as f64;
            let mut out: Vec<f64> = (0..num).map(|i| i as f64 * step + start).collect();
            out[num - 1] = stop;
            out
        }
    }
}

fn has_nan(xs: &[f64]) -> bool {
    xs.iter().any(|x| x.is_nan())
}

fn sorted_copy(xs: &[f64]) -> Vec<f64> {
    let mut sorted = xs.to_vec();
    // `total_cmp` is a total order, so the sorted bits are unique.
    sorted.sort_unstable_by(f64::total_cmp);
    sorted
}

/// Some score, none NaN, and every task small enough for a `u32` draw.
fn valid_data(tasks: &[&[f64]]) -> bool {
    tasks.iter().any(|t| !t.is_empty()) && tasks.iter().all(|t| t.len() <= u32::MAX as usize && !has_nan(t))
}

fn valid_pairs(x_tasks: &[&[f64]], y_tasks: &[&[f64]]) -> bool {
    !x_tasks.is_empty()
        && x_tasks.len() == y_tasks.len()
        && x_tasks.iter().chain(y_tasks).all(|t| !t.is_empty() && t.len() <= u32::MAX as usize && !has_nan(t))
}

fn valid_setup(reps: usize, confidence: f64) -> bool {
    reps > 0 && confidence > 0.0 && confidence < 1.0
}

/// One stratified resample of the tasks, pooled in task order.
fn resample_into(tasks: &[&[f64]], rng: &mut SimRng, pooled: &mut Vec<f64>) {
    pooled.clear();
    for task in tasks {
        resample_task_into(task, rng, pooled);
    }
}

/// Appends `task.len()` draws with replacement from `task`.
fn resample_task_into(task: &[f64], rng: &mut SimRng, out: &mut Vec<f64>) {
    let n = task.len() as u32;
    for _ in 0..task.len() {
        out.push(task[below(rng, n) as usize]);
    }
}

/// The percentile interval of bootstrap statistics; `None` if one is NaN.
fn percentile_interval(values: &mut [f64], confidence: f64) -> Option<(f64, f64)> {
    if has_nan(values) {
        return None;
    }
    values.sort_unstable_by(f64::total_cmp);
    let alpha = (1.0 - confidence) / 2.0;
    Some((quantile_sorted(values, alpha), quantile_sorted(values, 1.0 - alpha)))
}
