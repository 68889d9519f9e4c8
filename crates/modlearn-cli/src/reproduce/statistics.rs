//! The statistics of the field beside mean ± std (Agarwal et al., NeurIPS
//! 2021; `docs/statistics.md`): the interquartile mean with a 95%
//! stratified-bootstrap interval per learner row, performance profiles, and
//! the probability of improvement. The bootstrap seed is fixed, so a rerun
//! writes the same intervals.

use super::context::{Ctx, csv_num, csv_text, fmt_num};
use crate::output::mean_std;
use crate::plot::{Plot, Series};
use anyhow::Result;
use modlearn_learn::stats::{
    DEFAULT_BOOTSTRAP_REPS, DEFAULT_BOOTSTRAP_SEED, DEFAULT_CONFIDENCE, iqm, linspace, median, performance_profile,
    probability_of_improvement, probability_of_improvement_ci, stratified_bootstrap_ci,
};
use plotters::chart::SeriesLabelPosition;
use std::fmt::Write as _;

/// One row: a learner (or a fixed controller's evaluation blocks) and its
/// score per run, in reward units.
pub(super) struct Scores {
    pub name: String,
    pub scores: Vec<f64>,
}

impl Scores {
    pub fn new(name: impl Into<String>, scores: Vec<f64>) -> Scores {
        Scores { name: name.into(), scores }
    }
}

/// IQM and its 95% interval: `(iqm, lo, hi)`, NaN where there are no runs.
pub(super) fn iqm_ci(scores: &[f64]) -> (f64, f64, f64) {
    let point = iqm(scores).unwrap_or(f64::NAN);
    let ci = stratified_bootstrap_ci(
        &[scores],
        |x| iqm(x).unwrap_or(f64::NAN),
        DEFAULT_BOOTSTRAP_REPS,
        DEFAULT_CONFIDENCE,
        DEFAULT_BOOTSTRAP_SEED,
    );
    let (lo, hi) = ci.unwrap_or((f64::NAN, f64::NAN));
    (point, lo, hi)
}

/// `0.93 [0.80, 1.00]`: the probability that a run of `x` scores above a
/// run of `y`, with its 95% interval.
pub(super) fn improvement(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let p = probability_of_improvement(x, y);
    let ci =
        probability_of_improvement_ci(&[x], &[y], DEFAULT_BOOTSTRAP_REPS, DEFAULT_CONFIDENCE, DEFAULT_BOOTSTRAP_SEED);
    let (lo, hi) = ci.unwrap_or((f64::NAN, f64::NAN));
    (p, lo, hi)
}

/// How sure a comparison is, in words, from the interval of P(X > Y).
pub(super) fn how_sure(lo: f64, hi: f64) -> &'static str {
    if lo > 0.5 {
        "better, with the whole 95% interval above 0.5"
    } else if hi < 0.5 {
        "worse, with the whole 95% interval below 0.5"
    } else if lo.is_finite() {
        "not distinguishable at 95% (the interval contains 0.5)"
    } else {
        "not measurable (too few runs)"
    }
}

/// The statistics table of `rows` as Markdown and CSV (written as `data/{name}.csv`).
pub(super) fn table(ctx: &Ctx, name: &str, rows: &[Scores]) -> Result<String> {
    let mut md = String::from("| learner | runs | mean ± std | median | IQM [95% CI] |\n|---|---|---|---|---|\n");
    let mut csv = String::from("learner,runs,mean,std,median,iqm,iqm_ci_low,iqm_ci_high\n");
    for r in rows {
        let (m, s) = mean_std(&r.scores);
        let med = median(&r.scores).unwrap_or(f64::NAN);
        let (q, lo, hi) = iqm_ci(&r.scores);
        let _ = writeln!(
            md,
            "| {} | {} | {} ± {} | {} | {} [{}, {}] |",
            r.name,
            r.scores.len(),
            fmt_num(m, 2),
            fmt_num(s, 2),
            fmt_num(med, 2),
            fmt_num(q, 2),
            fmt_num(lo, 2),
            fmt_num(hi, 2)
        );
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{}",
            csv_text(&r.name),
            r.scores.len(),
            csv_num(m),
            csv_num(s),
            csv_num(med),
            csv_num(q),
            csv_num(lo),
            csv_num(hi)
        );
    }
    ctx.write_data(&format!("{name}.csv"), &csv)?;
    Ok(md)
}

/// Performance profiles: per row, the fraction of runs whose score is above
/// each threshold (in % of `T`), as a plot `plots/{name}` and `data/{name}.csv`.
pub(super) fn profiles(ctx: &Ctx, name: &str, title: &str, rows: &[Scores], turns: u32) -> Result<()> {
    let pct = |x: f64| 100.0 * x / turns as f64;
    let all: Vec<f64> = rows.iter().flat_map(|r| r.scores.iter().copied().map(pct)).collect();
    let lo = all.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() { ((lo - 2.0).floor().max(0.0), (hi + 2.0).ceil()) } else { (0.0, 100.0) };
    let thresholds = linspace(lo, hi, 101);
    let mut csv = String::from("learner,threshold_percent_of_t,fraction_above\n");
    let mut series = Vec::new();
    for r in rows {
        let scores: Vec<f64> = r.scores.iter().copied().map(pct).collect();
        let fractions = performance_profile(&scores, &thresholds);
        for (t, f) in thresholds.iter().zip(&fractions) {
            let _ = writeln!(csv, "{},{t},{}", csv_text(&r.name), csv_num(*f));
        }
        let points = thresholds.iter().zip(&fractions).map(|(&t, &f)| (t, f, f64::NAN)).collect();
        series.push(Series { name: r.name.clone(), points });
    }
    ctx.write_data(&format!("{name}.csv"), &csv)?;
    crate::plot::write(
        &Plot {
            title,
            x_label: "reward threshold (% of T)",
            y_label: "fraction of runs above",
            series,
            log_y: false,
            log_x: false,
            x_ticks: Vec::new(),
            legend: SeriesLabelPosition::LowerLeft,
        },
        &ctx.plot(name),
    )
}
