//! Figure 3: the incremental learner's episodes to convergence per stage of
//! the ladder 2, 3, …, largest, for the paper's IGAPS and for the `best`
//! preset. The ladders also give Figure 4 its per-stage rewards.

use super::context::{Ctx, csv_num, fmt_int, fmt_num, mean_of, stage_reward, stage_stats, world_spec};
use super::table_one::best;
use crate::plot::{Plot, Series};
use anyhow::{Context, Result};
use modlearn_learn::SeedRun;
use modlearn_learn::{Algo, LastStage, LearnConfig, PolicyFile, Trainer};
use modlearn_sim::{MotionModel, percent_of_t};
use plotters::chart::SeriesLabelPosition;
use rayon::prelude::*;
use std::fmt::Write as _;

pub(super) struct Ladders {
    pub paper: Vec<SeedRun>,
    pub best: Vec<SeedRun>,
    /// Per seed of the paper's ladder, θ at the end of its 10-module stage.
    pub ten: Vec<PolicyFile>,
}

fn ladder_config(learn: LearnConfig, largest: usize, budget: u64) -> LearnConfig {
    LearnConfig { algo: Algo::Igaps, schedule: Some((2..=largest).collect()), stage_budget: budget, ..learn }
}

/// The progress steps of [`run`]: the two ladders and the 10-module policies.
pub(super) fn steps() -> usize {
    3
}

/// Runs both ladders and keeps the paper's 10-module policies.
pub(super) fn run(ctx: &mut Ctx, seeds: u64) -> Result<Ladders> {
    let p = ctx.profile;
    let largest = p.largest;
    let total = p.stage_budget * (largest as u64 - 1);
    let spec = world_spec(MotionModel::Free, largest, 50);
    let paper_cfg = ladder_config(LearnConfig::default(), largest, p.stage_budget);
    let paper = ctx.train(&format!("free-igaps-2-to-{largest}"), &spec, &paper_cfg, seeds, total)?;
    // The best preset's schedules fit the 9-module run; on the ladder every
    // stage ends when it has learned, and the last one too (no run-on: its
    // episodes would be those every other stage saved).
    let mut best_cfg = ladder_config(best(Algo::Igaps, p.episodes), largest, p.stage_budget);
    best_cfg.last_stage = LastStage::Stop;
    let best = ctx.train(&format!("free-igaps-best-2-to-{largest}"), &spec, &best_cfg, p.ladder_seeds, total)?;
    // The 10-module policy: re-run each seed to the end of its 10-module stage
    // (the run is deterministic, so this is the θ the ladder had there).
    ctx.announce("free: the 10-module IGAPS policies");
    let mut learn = paper_cfg;
    learn.convergence.epsilon = Some(learn.convergence.resolve(50).epsilon);
    let ten: Result<Vec<PolicyFile>> = paper
        .par_iter()
        .map(|run| {
            let mut t = Trainer::new(&spec, &learn, run.seed)?;
            let stage = run.stages.iter().find(|s| s.modules == 10).context("the ladder has no 10-module stage")?;
            t.run_until(stage.start_episode + stage.episodes, |_| {});
            Ok(t.policy())
        })
        .collect();
    Ok(Ladders { paper, best, ten: ten? })
}

/// Per stage: `(modules, mean, std)` of the stage's own episodes to convergence.
fn stage_points(runs: &[SeedRun], largest: usize) -> Vec<(f64, f64, f64)> {
    (2..=largest).map(|n| (n as f64, stage_stats(runs, n).1, stage_stats(runs, n).2)).collect()
}

/// The sentence on one ladder: small stages against large ones (the paper's
/// claim is for robots as large as the 8-cell neighbourhood and larger), with
/// the reward the large stages end at, since a stage that stops at once on a
/// poor plateau "converges" fast without learning.
fn describe(who: &str, runs: &[SeedRun], largest: usize) -> String {
    let pts = stage_points(runs, largest);
    let small = mean_of(pts.iter().filter(|x| x.0 < 8.0).map(|x| x.1));
    let large = mean_of(pts.iter().filter(|x| x.0 >= 8.0).map(|x| x.1));
    let rewards: Vec<f64> =
        (8..=largest).flat_map(|n| runs.iter().filter_map(move |r| stage_reward(r, n, 1000))).collect();
    let reward = percent_of_t(mean_of(rewards.into_iter()), 50);
    let conv: usize = (2..=largest).map(|n| stage_stats(runs, n).0).sum();
    let total = (largest - 1) * runs.len();
    let trend = if !(small.is_finite() && large.is_finite()) {
        "too few stages converged to compare small robots with large ones".to_string()
    } else if large > small {
        "unlike the paper, the stages do not get cheaper once the robot is as large as the neighbourhood".to_string()
    } else if reward < 50.0 {
        "the large stages end sooner, but on poor plateaus: they stop learning rather than learn fast, so this is not the paper's finding".to_string()
    } else {
        "as in the paper, convergence stays low once the robot is as large as the neighbourhood".to_string()
    };
    format!(
        "{who} ({} seeds): stages of 2–7 modules converged after {} episodes on average, stages of 8–{largest} after \
         {}, ending at {}% of T (mean of each stage's last 1,000 episodes); {}; {trend}.",
        runs.len(),
        fmt_int(small),
        fmt_int(large),
        fmt_num(reward, 0),
        match total - conv {
            0 => format!("all {total} stages ended on a plateau"),
            n if n == total => format!("none of the {total} stages ended on a plateau: all ran to their budget"),
            n => format!("{conv} of {total} stages ended on a plateau, the other {n} at their budget"),
        },
    )
}

/// Figure 3's data, plot and paragraph.
pub(super) fn section(ctx: &Ctx, ladders: &Ladders) -> Result<String> {
    let p = ctx.profile;
    let largest = p.largest;
    let mut csv = String::from(
        "learner,modules,converged,seeds,stage_episodes_mean,stage_episodes_std,cumulative_mean,cumulative_std\n",
    );
    for (name, runs) in [("igaps", &ladders.paper), ("igaps-best", &ladders.best)] {
        for n in 2..=largest {
            let (c, m, s, um, us) = stage_stats(runs, n);
            let _ = writeln!(
                csv,
                "{name},{n},{c},{},{},{},{},{}",
                runs.len(),
                csv_num(m),
                csv_num(s),
                csv_num(um),
                csv_num(us)
            );
        }
    }
    ctx.write_data("fig3_incremental_stages.csv", &csv)?;
    crate::plot::write(
        &Plot {
            title: "Figure 3: IGAPS episodes to convergence per stage (free)",
            x_label: "modules in the stage",
            y_label: "episodes to convergence (stage)",
            series: vec![
                Series { name: "IGAPS stage".into(), points: stage_points(&ladders.paper, largest) },
                Series { name: "IGAPS best stage".into(), points: stage_points(&ladders.best, largest) },
            ],
            log_y: false,
            log_x: false,
            x_ticks: Vec::new(),
            legend: SeriesLabelPosition::UpperLeft,
        },
        &ctx.plot("fig3_incremental_stages"),
    )?;
    Ok(format!(
        "## Figure 3 — incremental convergence time per stage\n\n\
         Paper: once the robot is as large as the 8-cell neighbourhood, the incremental learner's convergence times \
         \"stay steadily low\". Ours: IGAPS with schedule 2, 3, …, {largest}, each stage at most {} episodes; the \
         `best` preset's stages end once they have learned (`stage_end = learned`). Data: \
         `data/fig3_incremental_stages.csv`.\n\n![Figure 3](plots/fig3_incremental_stages.png)\n\n{} {}\n\n",
        fmt_int(p.stage_budget as f64),
        describe("The paper's IGAPS", &ladders.paper, largest),
        describe("IGAPS best", &ladders.best, largest),
    ))
}
