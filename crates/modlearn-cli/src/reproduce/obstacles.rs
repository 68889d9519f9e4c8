//! Section V.C: obstacles. The paper's GAPS learning the course from θ = 0
//! against learning without obstacles first; the `best` preset learning the
//! course; and hand-fast on it.

use super::context::{Ctx, LearnerStats, block_curve, csv_num, csv_text, fmt_num, learner_stats};
use super::table_one::best;
use crate::output::{mean_std, write_atomic};
use crate::plot::{Plot, Series};
use crate::train::SeedRun;
use anyhow::Result;
use modlearn_gaits::Gait;
use modlearn_learn::{Algo, LearnConfig, PolicyFile, ShapeSpec, WorldSpec};
use modlearn_sim::{ObservationMode, Pos, Scenario, WorldConfig, percent_of_t};
use plotters::chart::SeriesLabelPosition;
use std::fmt::Write as _;

/// The obstacle course of section V.C: steps of height 1 and 2 on the ground.
const OBSTACLE_COURSE: &str = "\
// The obstacle course of section V.C: a field of low steps east of the robot.
modules = 9
observation = ternary
...............#.......#.......#.......#........#..........
.......#......##......##...#...##......##...#...##.....#...
";

pub(super) struct Obstacles {
    pub from_zero: Vec<SeedRun>,
    pub pretrained: Vec<SeedRun>,
    pub warm: Vec<SeedRun>,
    pub best: Vec<SeedRun>,
    pub fast: Vec<f64>,
}

pub(super) fn run(ctx: &mut Ctx, seeds: u64) -> Result<Obstacles> {
    let p = ctx.profile;
    let sc = Scenario::parse("obstacle-course", OBSTACLE_COURSE)?;
    write_atomic(&ctx.out.join("configs").join("obstacle-course.txt"), OBSTACLE_COURSE.as_bytes())?;
    let config = WorldConfig { observation: ObservationMode::Ternary, ..WorldConfig::default() };
    let with = WorldSpec {
        config,
        obstacles: sc.obstacles.clone(),
        shape: ShapeSpec::Default { modules: 9, origin: Pos::new(0, 0) },
    };
    let without = WorldSpec { obstacles: Vec::new(), ..with.clone() };
    let learn = LearnConfig::default();
    let k = p.obstacle_episodes;
    let from_zero = ctx.train("obstacles-from-zero", &with, &learn, seeds, k)?;
    let pretrained = ctx.train("obstacles-pretrain-without", &without, &learn, seeds, k)?;
    let sources: Vec<(u64, PolicyFile)> = pretrained.iter().filter_map(|r| Some((r.seed, r.policy.clone()?))).collect();
    let starts: Vec<(u64, &PolicyFile)> = sources.iter().map(|(s, pol)| (*s, pol)).collect();
    let what = "θ of obstacles-pretrain-without (same seed) after its episodes";
    let warm = ctx.train_from("obstacles-warm-start", &with, &learn, &starts, k, what)?;
    let best = ctx.train("obstacles-best-from-zero", &with, &best(Algo::Gaps, k), seeds, k)?;
    let fast = ctx.gait_rewards_on("eval-hand-fast-obstacle-course", Gait::HandFast, &with)?;
    Ok(Obstacles { from_zero, pretrained, warm, best, fast })
}

pub(super) fn section(ctx: &Ctx, o: &Obstacles) -> Result<String> {
    let p = ctx.profile;
    let mut csv = String::from(
        "condition,seeds,converged,episodes_to_convergence_mean,episodes_to_convergence_std,mean_reward,std_reward,percent_of_t\n",
    );
    let mut md = String::from(
        "| condition | converged / seeds | episodes to convergence (± std) | final mean reward (± std) |\n|---|---|---|---|\n",
    );
    let (fm, fs) = mean_std(&o.fast);
    let _ = writeln!(csv, "\"hand-fast\",,,,,{},{},{}", csv_num(fm), csv_num(fs), csv_num(percent_of_t(fm, 50)));
    let _ = writeln!(
        md,
        "| hand-fast (ternary rules) | – | – | {} ± {} ({}%) |",
        fmt_num(fm, 1),
        fmt_num(fs, 1),
        fmt_num(percent_of_t(fm, 50), 0)
    );
    for (name, runs) in rows(o) {
        let s = learner_stats(runs);
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{}",
            csv_text(name),
            s.seeds,
            s.converged,
            csv_num(s.conv_mean),
            csv_num(s.conv_std),
            csv_num(s.reward_mean),
            csv_num(s.reward_std),
            csv_num(percent_of_t(s.reward_mean, 50))
        );
        let _ = writeln!(
            md,
            "| {name} | {}/{} | {} ± {} | {} ± {} ({}%) |",
            s.converged,
            s.seeds,
            fmt_num(s.conv_mean, 0),
            fmt_num(s.conv_std, 0),
            fmt_num(s.reward_mean, 1),
            fmt_num(s.reward_std, 1),
            fmt_num(percent_of_t(s.reward_mean, 50), 0)
        );
    }
    ctx.write_data("sectionVC_obstacles.csv", &csv)?;
    let curves = [
        ("GAPS from θ = 0", &o.from_zero),
        ("GAPS from the obstacle-free θ", &o.warm),
        ("GAPS best from θ = 0", &o.best),
    ]
    .into_iter()
    .map(|(name, runs)| Series { name: name.into(), points: block_curve(runs, 200) })
    .collect();
    crate::plot::write(
        &Plot {
            title: "Section V.C: learning on the obstacle course (ternary)",
            x_label: "episode",
            y_label: "mean reward (block of 200)",
            series: curves,
            log_y: false,
            log_x: false,
            legend: SeriesLabelPosition::LowerRight,
        },
        &ctx.plot("sectionVC_obstacles"),
    )?;
    let seeds = o.from_zero.len();
    Ok(format!(
        "## Section V.C — obstacles\n\n\
         Paper: learning obstacle-free locomotion first and then adding obstacles \"does not work well\". Ours: the \
         course in `configs/obstacle-course.txt` (steps of height 1 and 2), ternary observations, {} episodes per \
         phase, {seeds} seeds.\n\n{md}\n{}\n\n![Section V.C](plots/sectionVC_obstacles.png)\n\n",
        p.obstacle_episodes,
        verdict(&learner_stats(&o.from_zero), &learner_stats(&o.warm), &learner_stats(&o.best), fm),
    ))
}

fn rows(o: &Obstacles) -> [(&'static str, &[SeedRun]); 4] {
    [
        ("GAPS with obstacles from θ = 0", &o.from_zero),
        ("GAPS without obstacles (pre-training)", &o.pretrained),
        ("GAPS with obstacles, from the obstacle-free θ", &o.warm),
        ("GAPS best with obstacles from θ = 0", &o.best),
    ]
}

fn verdict(zero: &LearnerStats, warm: &LearnerStats, best: &LearnerStats, fast: f64) -> String {
    let eps = 0.02 * 50.0;
    let (w, z) = (warm.reward_mean, zero.reward_mean);
    let naive = if w < z - eps {
        "As in the paper, the naive incremental approach does not work well: it is worse than learning with obstacles from the start."
    } else if w > z + eps {
        "Unlike the paper, the obstacle-free start helps here."
    } else {
        "The two are within ε of each other: the obstacle-free start neither helps nor hurts here, where the paper found it did not work well."
    };
    format!(
        "Starting from the obstacle-free θ ends at {} against {} from θ = 0 (difference {}; ε = {eps}). {naive} \
         The `best` preset learning the course ends at {} ({}× hand-fast's {} on it).",
        fmt_num(w, 1),
        fmt_num(z, 1),
        fmt_num(w - z, 1),
        fmt_num(best.reward_mean, 1),
        fmt_num(best.reward_mean / fast, 2),
        fmt_num(fast, 1),
    )
}
