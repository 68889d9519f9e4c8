//! Section V.C: obstacles. The paper's GAPS learning the course from θ = 0
//! against learning without obstacles first; the `best` preset learning the
//! course; and hand-fast on it.

use super::context::{Ctx, block_curve, csv_num, csv_text, final_rewards, fmt_int, fmt_num, learner_stats, thousands};
use super::generalists::{WorldScore, course_family, gait_scores, generated, policy_scores};
use super::statistics::{how_sure, improvement};
use super::table_one::best;
use crate::output::{mean_std, write_atomic};
use crate::plot::{Plot, Series};
use anyhow::Result;
use modlearn_gaits::Gait;
use modlearn_learn::SeedRun;
use modlearn_learn::{Algo, LearnConfig, PolicyFile, ShapeSpec, WorldSpec};
use modlearn_sim::{CourseKind, ObservationMode, Pos, Scenario, WorldConfig, percent_of_t};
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

/// The terrain generalist: trained on generated courses and flat ground,
/// evaluated with the course specialist and hand-fast on held-out worlds.
pub(super) struct Terrain {
    pub worlds: usize,
    pub runs: Vec<SeedRun>,
    /// Per held-out world: the generalist, the course specialist, hand-fast.
    pub rows: Vec<(WorldScore, WorldScore, WorldScore)>,
    /// How many of `rows` are the held-out step courses 1–2 high (they come first).
    pub steps: usize,
    /// The rows of the mixed held-out set, the report's course and flat ground.
    pub mixed: std::ops::Range<usize>,
    pub course: usize,
    pub flat: usize,
    /// GAPS best of Table I (flat ground, binary) evaluated as the generalist is: mean and std over seeds.
    pub flat_specialist: (f64, f64),
    pub episodes: usize,
}

pub(super) struct Obstacles {
    pub from_zero: Vec<SeedRun>,
    pub pretrained: Vec<SeedRun>,
    pub warm: Vec<SeedRun>,
    pub best: Vec<SeedRun>,
    pub fast: Vec<f64>,
    pub terrain: Terrain,
}

/// The progress steps of [`run`]: four runs on the course, then the terrain
/// generalist and its evaluation.
pub(super) fn steps() -> usize {
    4 + 2
}

pub(super) fn run(ctx: &mut Ctx, seeds: u64, flat: &[SeedRun]) -> Result<Obstacles> {
    let p = ctx.profile;
    let sc = Scenario::parse("obstacle-course", OBSTACLE_COURSE)?;
    write_atomic(&ctx.out.join("configs").join("obstacle-course.txt"), OBSTACLE_COURSE.as_bytes())?;
    let config = WorldConfig { observation: ObservationMode::Ternary, ..WorldConfig::default() };
    let with = WorldSpec {
        config,
        obstacles: sc.obstacles.clone(),
        shape: ShapeSpec::Default { modules: 9, origin: Pos::new(0, 0) },
        task_cells: Default::default(),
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
    let terrain = terrain(ctx, seeds, &best, flat)?;
    Ok(Obstacles { from_zero, pretrained, warm, best, fast, terrain })
}

/// The training family: steps 1–2 high (4), up to 3 high (2), irregular,
/// overhang, ramps (2 each) and flat ground (4 copies: a quarter of the
/// episodes). The held-out worlds: steps 1–2 high and a mixed set (steps up
/// to 3 high, irregular, overhang), all from seeds never trained on, then
/// the report's course and flat ground.
fn terrain(ctx: &mut Ctx, seeds: u64, specialist: &[SeedRun], flat: &[SeedRun]) -> Result<Terrain> {
    let p = ctx.profile;
    let mut train = generated(CourseKind::Steps, (1, 2), &[1, 2, 3, 4])?;
    train.extend(generated(CourseKind::Steps, (1, 3), &[5, 6])?);
    for kind in [CourseKind::Irregular, CourseKind::Overhang, CourseKind::Ramps] {
        train.extend(generated(kind, (1, 2), &[1, 2])?);
    }
    train.extend(generated(CourseKind::Flat, (1, 2), &[1, 2, 3, 4])?);
    let mut held = generated(CourseKind::Steps, (1, 2), &[101, 102, 103, 104])?;
    let steps = held.len();
    held.extend(generated(CourseKind::Steps, (1, 3), &[201, 202])?);
    held.extend(generated(CourseKind::Irregular, (1, 2), &[301, 302])?);
    held.extend(generated(CourseKind::Overhang, (1, 2), &[401, 402])?);
    let mixed = steps..held.len();
    held.push(("report-course".to_string(), OBSTACLE_COURSE.to_string()));
    held.push(("flat-ground".to_string(), generated(CourseKind::Flat, (1, 2), &[100])?.remove(0).1));
    let (course, flat_row) = (held.len() - 2, held.len() - 1);
    let train = course_family(ctx, "train", &train)?;
    let held = course_family(ctx, "held-out", &held)?;
    let runs = ctx.train_family(
        "terrain-generalist",
        &train,
        &best(Algo::Gaps, p.obstacle_episodes),
        seeds,
        p.obstacle_episodes,
    )?;
    ctx.announce("section V.C: the terrain generalist, the course specialist and hand-fast on held-out worlds");
    let episodes = (p.eval_episodes / 5).max(20);
    let policies = |runs: &[SeedRun]| runs.iter().filter_map(|r| r.policy.clone()).collect::<Vec<PolicyFile>>();
    let general = policy_scores(&held, &policies(&runs), episodes)?;
    let special = policy_scores(&held, &policies(specialist), episodes)?;
    let fast = gait_scores(&held, Gait::HandFast, episodes)?;
    let rows = general.into_iter().zip(special).zip(fast).map(|((g, s), f)| (g, s, f)).collect();
    let flat_policies = policies(flat);
    let refs: Vec<&PolicyFile> = flat_policies.iter().collect();
    let spec = super::context::world_spec(modlearn_sim::MotionModel::Free, 9, 50);
    ctx.write_eval_config("eval-gaps-best-free-9-flat", "the GAPS best policies of Table I", &spec, 7, episodes)?;
    let flat_specialist = mean_std(&ctx.policy_means_for(&refs, &spec, 7, episodes)?);
    Ok(Terrain { worlds: train.len(), runs, rows, steps, mixed, course, flat: flat_row, flat_specialist, episodes })
}

/// The terrain generalist's table and verdicts; `flat_best` is GAPS best's
/// final reward on flat ground (Table I).
fn terrain_section(ctx: &Ctx, t: &Terrain) -> Result<String> {
    let flat_best = t.flat_specialist.0;
    let mut csv = String::from("world,generalist_mean,generalist_std,specialist_mean,specialist_std,hand_fast_mean\n");
    let mut md = String::from(
        "| held-out world | terrain generalist (± std over seeds) | report-course specialist | hand-fast |\n|---|---|---|---|\n",
    );
    for (g, s, f) in &t.rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            csv_text(&g.label),
            csv_num(g.mean),
            csv_num(g.std),
            csv_num(s.mean),
            csv_num(s.std),
            csv_num(f.mean)
        );
        let _ = writeln!(
            md,
            "| {} | {} ± {} | {} ± {} | {} |",
            g.label,
            fmt_num(g.mean, 1),
            fmt_num(g.std, 1),
            fmt_num(s.mean, 1),
            fmt_num(s.std, 1),
            fmt_num(f.mean, 1)
        );
    }
    ctx.write_data("sectionVC_generalisation.csv", &csv)?;
    let bar = 0.75 * flat_best;
    let steps = &t.rows[..t.steps];
    let above = steps.iter().filter(|r| r.0.mean >= bar).count();
    let mixed = &t.rows[t.mixed.clone()];
    let g_mixed = mixed.iter().map(|r| r.0.mean).sum::<f64>() / mixed.len() as f64;
    let f_mixed = mixed.iter().map(|r| r.2.mean).sum::<f64>() / mixed.len() as f64;
    let course = &t.rows[t.course];
    let flat = &t.rows[t.flat];
    let g = learner_stats(&t.runs);
    Ok(format!(
        "**A terrain generalist.** One GAPS best policy per seed trained over {} generated worlds (steps 1–2 and up \
         to 3 high, irregular steps, overhangs, ramps, and flat ground as a quarter of the draws; `configs/courses/train/`, \
         `configs/terrain-generalist.toml`; final training reward {} ± {}), then evaluated with the course specialist \
         above (GAPS best trained on the report's course alone) and hand-fast on worlds made from seeds never trained \
         on (`configs/courses/held-out/`), {} episodes each. Data: `data/sectionVC_generalisation.csv`.\n\n{md}\n\
         On the held-out step courses 1–2 high the generalist reaches {} to {}; {above} of {} reach 75% ({}) of the \
         flat-ground specialist's {} (GAPS best of Table I, evaluated on flat ground as the generalist is). Over the mixed held-out set it averages {} against hand-fast's {} ({}×). On the \
         report's course, which it never saw, it reaches {} against the specialist's {}; on flat ground {} ({}% of the \
         flat-ground specialist's {}).\n\n",
        t.worlds,
        fmt_num(g.reward_mean, 1),
        fmt_num(g.reward_std, 1),
        t.episodes,
        fmt_num(steps.iter().map(|r| r.0.mean).fold(f64::INFINITY, f64::min), 1),
        fmt_num(steps.iter().map(|r| r.0.mean).fold(f64::NEG_INFINITY, f64::max), 1),
        steps.len(),
        fmt_num(bar, 1),
        fmt_num(flat_best, 1),
        fmt_num(g_mixed, 1),
        fmt_num(f_mixed, 1),
        fmt_num(g_mixed / f_mixed, 2),
        fmt_num(course.0.mean, 1),
        fmt_num(course.1.mean, 1),
        fmt_num(flat.0.mean, 1),
        fmt_num(100.0 * flat.0.mean / flat_best, 0),
        fmt_num(flat_best, 1),
    ))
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
            fmt_int(s.conv_mean),
            fmt_int(s.conv_std),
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
            x_ticks: Vec::new(),
            legend: SeriesLabelPosition::LowerRight,
        },
        &ctx.plot("sectionVC_obstacles"),
    )?;
    let seeds = o.from_zero.len();
    Ok(format!(
        "## Section V.C — obstacles\n\n\
         Paper: learning obstacle-free locomotion first and then adding obstacles \"does not work well\". Ours: the \
         course in `configs/obstacle-course.txt` (steps of height 1 and 2), ternary observations, {} episodes per \
         phase, {seeds} seeds.\n\n{md}\n{}\n\n![Section V.C](plots/sectionVC_obstacles.png)\n\n{}",
        thousands(p.obstacle_episodes),
        verdict(o, fm),
        terrain_section(ctx, &o.terrain)?,
    ))
}

/// The summary's line: the `best` preset on the course and the terrain generalist on held-out courses.
pub(super) fn headline(o: &Obstacles) -> String {
    let (fast, _) = mean_std(&o.fast);
    let best = learner_stats(&o.best).reward_mean;
    let t = &o.terrain;
    let mixed = &t.rows[t.mixed.clone()];
    let g = mixed.iter().map(|r| r.0.mean).sum::<f64>() / mixed.len() as f64;
    let f = mixed.iter().map(|r| r.2.mean).sum::<f64>() / mixed.len() as f64;
    format!(
        "On the obstacle course (section V.C) GAPS best reaches {}× hand-fast; a terrain generalist trained on \
         generated courses reaches {}× hand-fast on a mixed set of courses it never saw.",
        fmt_num(best / fast, 2),
        fmt_num(g / f, 2)
    )
}

fn rows(o: &Obstacles) -> [(&'static str, &[SeedRun]); 4] {
    [
        ("GAPS with obstacles from θ = 0", &o.from_zero),
        ("GAPS without obstacles (pre-training)", &o.pretrained),
        ("GAPS with obstacles, from the obstacle-free θ", &o.warm),
        ("GAPS best with obstacles from θ = 0", &o.best),
    ]
}

fn verdict(o: &Obstacles, fast: f64) -> String {
    let (zero, warm, best) = (learner_stats(&o.from_zero), learner_stats(&o.warm), learner_stats(&o.best));
    let (p, lo, hi) = improvement(&final_rewards(&o.warm), &final_rewards(&o.from_zero));
    let naive = if hi < 0.5 {
        "As in the paper, the naive incremental approach does not work well: it is worse than learning with obstacles from the start."
    } else if lo > 0.5 {
        "Unlike the paper, the obstacle-free start helps here."
    } else {
        "The runs cannot tell the two apart: the obstacle-free start neither clearly helps nor clearly hurts here, where the paper found it did not work well."
    };
    format!(
        "Starting from the obstacle-free θ ends at {} against {} from θ = 0 (P(warm start > from zero) = {} [{}, {}]: {}; \
         the warm start also had the pre-training's episodes before its own). {naive} The `best` preset learning the \
         course ends at {} ({}× hand-fast's {} on it).",
        fmt_num(warm.reward_mean, 1),
        fmt_num(zero.reward_mean, 1),
        fmt_num(p, 2),
        fmt_num(lo, 2),
        fmt_num(hi, 2),
        how_sure(lo, hi),
        fmt_num(best.reward_mean, 1),
        fmt_num(best.reward_mean / fast, 2),
        fmt_num(fast, 1),
    )
}
