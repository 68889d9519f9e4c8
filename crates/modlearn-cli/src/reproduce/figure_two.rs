//! Figure 2: episodes to convergence against robot size, GAPS from θ = 0 at
//! each size against the IGAPS stage of that size, for the paper's
//! algorithms and for the `best` presets.

use super::context::{Ctx, csv_num, fmt_num, online_convergence, stage_stats, world_spec};
use super::table_one::{SCHEDULE, TableOne, best};
use crate::plot::{Plot, Series};
use anyhow::Result;
use modlearn_learn::SeedRun;
use modlearn_learn::{Algo, LearnConfig};
use modlearn_sim::MotionModel;
use plotters::chart::SeriesLabelPosition;
use std::fmt::Write as _;

/// Per size: `(modules, mean, std)` of episodes to convergence over converged seeds.
type Points = Vec<(f64, f64, f64)>;

struct Pair {
    zero: Points,
    incremental: Points,
}

/// One learner family: its config from zero, its 9-module runs (Table I's)
/// and its IGAPS runs.
struct Family<'a> {
    name: String,
    learn: LearnConfig,
    nine: &'a [SeedRun],
    igaps: &'a [SeedRun],
}

/// A family's Figure 2 data: from zero at each size (training the sizes
/// below 9) and its IGAPS stages; appends its CSV rows.
fn pair(ctx: &mut Ctx, f: &Family, motion: MotionModel, seeds: u64, csv: &mut String) -> Result<Pair> {
    let mut out = Pair { zero: Vec::new(), incremental: Vec::new() };
    for n in SCHEDULE {
        let trained;
        let runs = if n == 9 {
            f.nine
        } else {
            let spec = world_spec(motion, n, 50);
            trained = ctx.train(&format!("{}-{n}", f.name), &spec, &f.learn, seeds, ctx.profile.small_episodes)?;
            &trained[..]
        };
        let (zc, zm, zs) = online_convergence(runs, 50);
        let (ic, im, is, _, _) = stage_stats(f.igaps, n);
        let _ = writeln!(
            csv,
            "{},{n},{zc},{},{},{},{ic},{},{}",
            f.name,
            runs.len(),
            csv_num(zm),
            csv_num(zs),
            csv_num(im),
            csv_num(is)
        );
        out.zero.push((n as f64, zm, zs));
        out.incremental.push((n as f64, im, is));
    }
    Ok(out)
}

/// The sentence comparing the incremental stages with learning from zero.
fn compare(who: &str, p: &Pair) -> String {
    // The first stage (2 modules) is GAPS from θ = 0 itself: the same run on both sides.
    let both: Vec<(f64, f64, f64)> = p
        .zero
        .iter()
        .zip(&p.incremental)
        .skip(1)
        .filter(|(z, i)| z.1.is_finite() && i.1.is_finite())
        .map(|(z, i)| (z.0, z.1, i.1))
        .collect();
    let missing: Vec<String> = p.zero.iter().skip(1).filter(|z| !z.1.is_finite()).map(|z| format!("{}", z.0)).collect();
    let missing = if missing.is_empty() {
        String::new()
    } else {
        format!(" Learning from zero converged in no seed at {} modules.", missing.join(", "))
    };
    if both.is_empty() {
        return format!("{who}: at no size did both converge, so there is nothing to compare.{missing}");
    }
    let faster = both.iter().filter(|b| b.2 < b.1).count();
    // The ratio of total episodes, so that one size does not dominate as a mean of ratios would.
    let ratio = both.iter().map(|b| b.1).sum::<f64>() / both.iter().map(|b| b.2.max(1.0)).sum::<f64>();
    let overall = if ratio >= 1.0 {
        format!("{}× fewer episodes in all", fmt_num(ratio, 1))
    } else {
        format!("{}× more episodes in all", fmt_num(1.0 / ratio, 1))
    };
    format!(
        "{who}: of the {} sizes after the first where both converged, the incremental stage needed fewer episodes \
         than learning from zero at {faster} ({overall}).{missing}",
        both.len(),
    )
}

/// The progress steps of one [`run`]: two families, each trained from θ = 0
/// at every size of the schedule but 9 (Table I's run).
pub(super) fn steps() -> usize {
    2 * SCHEDULE.iter().filter(|&&n| n != 9).count()
}

/// Figure 2 for one motion model; returns its report paragraph.
pub(super) fn run(ctx: &mut Ctx, table: &TableOne, seeds: u64) -> Result<String> {
    let motion = table.motion;
    let tag = motion.name();
    let mut csv = String::from(
        "learner,modules,gaps_converged,gaps_seeds,gaps_mean,gaps_std,incremental_converged,incremental_mean,incremental_std\n",
    );
    let paper =
        Family { name: format!("{tag}-gaps"), learn: LearnConfig::default(), nine: &table.gaps, igaps: &table.igaps };
    let paper = pair(ctx, &paper, motion, seeds, &mut csv)?;
    let better = Family {
        name: format!("{tag}-gaps-best"),
        learn: best(Algo::Gaps, ctx.profile.small_episodes),
        nine: &table.gaps_best,
        igaps: &table.igaps_best,
    };
    let better = pair(ctx, &better, motion, seeds, &mut csv)?;
    ctx.write_data(&format!("fig2_convergence_vs_modules_{tag}.csv"), &csv)?;
    let agrees = |p: &Pair| {
        p.zero.iter().zip(&p.incremental).skip(1).all(|(z, i)| z.1.is_finite() && i.1.is_finite() && i.1 < z.1)
    };
    let verdict = if agrees(&paper) {
        "The paper's algorithms agree with its claim at every size after the first."
    } else {
        "The paper's algorithms do not agree with its claim at every size after the first."
    };
    crate::plot::write(
        &Plot {
            title: &format!("Figure 2: episodes to convergence ({tag}, T = 50)"),
            x_label: "modules",
            y_label: "episodes to convergence",
            series: vec![
                Series { name: "GAPS from θ = 0".into(), points: paper.zero.clone() },
                Series { name: "IGAPS stage".into(), points: paper.incremental.clone() },
                Series { name: "GAPS best from θ = 0".into(), points: better.zero.clone() },
                Series { name: "IGAPS best stage".into(), points: better.incremental.clone() },
            ],
            log_y: true,
            log_x: false,
            x_ticks: Vec::new(),
            legend: SeriesLabelPosition::UpperLeft,
        },
        &ctx.plot(&format!("fig2_convergence_vs_modules_{tag}")),
    )?;
    Ok(format!(
        "Both sides are measured by the online rule that ends an IGAPS stage (the start of the first plateau of 10 \
         blocks of 100 episodes within ±2% of T), over the seeds that reached one; the 2-module stage is GAPS from \
         θ = 0 itself, so it is left out of the comparison. {} {} {verdict} Error bars are one standard deviation \
         over converged seeds; a size where no seed converged has no point. Data: `data/fig2_convergence_vs_modules_{tag}.csv`.\n\n\
         ![Figure 2, {tag}](plots/fig2_convergence_vs_modules_{tag}.png)\n",
        compare("The paper's GAPS and IGAPS", &paper),
        compare("The `best` presets", &better),
    ))
}
