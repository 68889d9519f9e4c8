//! `modlearn reproduce`: every table and figure of the paper, beside the
//! paper's numbers, and why ours differ, in one deterministic run.
//!
//! One file per experiment: [`table_one`] (with its run statistics in
//! [`statistics`]), [`sensitivity`] (the paper's GAPS against every choice
//! the paper leaves unstated), [`figure_two`], [`figure_three`],
//! [`figure_four`], [`obstacles`] (section V.C), [`rule_tables`] (Tables II
//! and III) and [`sliding`]; [`context`] is what they share.

mod context;
mod figure_four;
mod figure_three;
mod figure_two;
mod generalists;
mod obstacles;
mod rule_tables;
mod sensitivity;
mod sliding;
mod statistics;
mod table_one;

use crate::output::{mean_std, write_atomic};
use anyhow::Result;
use clap::{Args, ValueEnum};
use context::{Ctx, final_rewards, fmt_num, git_commit, learner_stats, thousands};
use modlearn_learn::LearnConfig;
use modlearn_sim::{MotionModel, percent_of_t};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;
use table_one::TableOne;

/// How much to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ProfileName {
    /// Fewer seeds and episodes, the same pipeline and report (10–30 s on 2 cores)
    Quick,
    /// The published numbers in docs/results: 20 seeds for Table I, 10 for the rest (about 7 minutes on 2 cores)
    Full,
}

/// Flags of `modlearn reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// quick (a smoke test of the whole pipeline) or full (the published numbers)
    #[arg(long, value_enum, default_value = "quick")]
    pub profile: ProfileName,
    /// Output folder: REPORT.md, plots (PNG, SVG), CSV, configs
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub out: PathBuf,
    /// Worker threads (0 = one per core); never changes a number
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bars
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The sizes of every experiment.
pub(crate) struct Profile {
    name: &'static str,
    /// Seeds of the Table I learners (free model).
    seeds: u64,
    /// Episodes of every 9-module learner (an IGAPS run counts all its stages).
    episodes: u64,
    /// Budget of one stage of the paper's IGAPS.
    stage_budget: u64,
    /// Seeds of the figures, the sliding section and section V.C.
    figure_seeds: u64,
    /// Seeds of the `best` IGAPS ladder of Figure 3.
    ladder_seeds: u64,
    /// Episodes of GAPS from θ = 0 at 2–6 modules (Figure 2).
    small_episodes: u64,
    /// Episodes per evaluation of a fixed controller at 9 modules.
    eval_episodes: usize,
    /// Largest robot of the IGAPS ladders (Figure 3) and of Figure 4's dense part.
    largest: usize,
    /// Figure 4: sizes whose learner starts from θ = 0.
    zero_sizes: &'static [usize],
    /// Figure 4: sizes whose learner starts from the θ learned at the largest `zero_sizes`.
    warm_sizes: &'static [usize],
    /// Episodes of each phase of the obstacle experiment.
    obstacle_episodes: u64,
    /// Seeds of every sensitivity setting.
    sensitivity_seeds: u64,
    /// Episodes of every sensitivity setting; equal to `episodes`, so that
    /// Table I's runs are the default level's.
    sensitivity_episodes: u64,
    /// Episodes of the paper's GAPS in the budget experiment.
    long_episodes: u64,
}

const QUICK: Profile = Profile {
    name: "quick",
    seeds: 4,
    episodes: 3000,
    stage_budget: 2000,
    figure_seeds: 2,
    ladder_seeds: 2,
    small_episodes: 2000,
    eval_episodes: 200,
    largest: 10,
    zero_sizes: &[4, 9],
    warm_sizes: &[25],
    obstacle_episodes: 2000,
    sensitivity_seeds: 2,
    sensitivity_episodes: 3000,
    long_episodes: 6000,
};

const FULL: Profile = Profile {
    name: "full",
    seeds: 20,
    episodes: 20_000,
    stage_budget: 10_000,
    figure_seeds: 10,
    ladder_seeds: 10,
    small_episodes: 20_000,
    eval_episodes: 1000,
    largest: 20,
    zero_sizes: &[4, 9, 16, 25],
    warm_sizes: &[50, 100, 1000],
    obstacle_episodes: 20_000,
    sensitivity_seeds: 10,
    sensitivity_episodes: 20_000,
    long_episodes: 100_000,
};

pub fn main(args: ReproduceArgs) -> Result<()> {
    let profile = match args.profile {
        ProfileName::Quick => &QUICK,
        ProfileName::Full => &FULL,
    };
    if args.out.join("REPORT.md").exists() && !args.out.join(".reproduce-complete").exists() {
        eprintln!("note: {} holds an unfinished run; it is overwritten", args.out.display());
    }
    modlearn_run::check_threads(args.threads)?;
    rayon::ThreadPoolBuilder::new().num_threads(args.threads).build_global().ok();
    let mut ctx = Ctx {
        out: args.out.clone(),
        profile,
        quiet: args.quiet,
        step: 0,
        steps: steps(profile),
        started: Instant::now(),
        threads: args.threads,
    };
    let _ = std::fs::remove_file(args.out.join(".reproduce-complete"));
    let report = run_all(&mut ctx)?;
    write_atomic(&args.out.join("REPORT.md"), report.as_bytes())?;
    write_atomic(&args.out.join(".reproduce-complete"), b"")?;
    eprintln!("done in {:.0} s: {}", ctx.started.elapsed().as_secs_f64(), args.out.join("REPORT.md").display());
    Ok(())
}

/// The steps [`run_all`] announces (`[k/steps]`), counted before it starts:
/// each experiment's, in the order it runs them.
fn steps(p: &Profile) -> usize {
    2 * table_one::steps()
        + sensitivity::steps()
        + 2 * figure_two::steps()
        + figure_three::steps()
        + figure_four::steps(p)
        + obstacles::steps()
}

/// Runs every experiment, then assembles the report (its header last, when
/// the wall time is known).
fn run_all(ctx: &mut Ctx) -> Result<String> {
    let p = ctx.profile;
    let free = table_one::run(ctx, MotionModel::Free, p.seeds)?;
    let sensitivity = sensitivity::run(ctx, &free.gaps, &free.dgaps)?;
    let fig2 = figure_two::run(ctx, &free, p.seeds)?;
    let ladders = figure_three::run(ctx, p.figure_seeds)?;
    let fig4 = figure_four::run(ctx, &free.gaps_best, p.figure_seeds)?;
    let obstacles =
        obstacles::run(ctx, p.figure_seeds, &free.gaps_best[..(p.figure_seeds as usize).min(free.gaps_best.len())])?;
    let sliding = table_one::run(ctx, MotionModel::Sliding, p.figure_seeds)?;
    let fig2_sliding = figure_two::run(ctx, &sliding, p.figure_seeds)?;

    let mut body = String::new();
    body.push_str(&table_one_section(ctx, &free)?);
    body.push_str(&sensitivity::section(ctx, &sensitivity)?);
    let _ = writeln!(body, "## Figure 2 — convergence time against robot size\n");
    let _ = writeln!(
        body,
        "Paper: \"a dramatic decrease in convergence time\" with incremental learning (its figure did not survive). \
         Ours: GAPS from θ = 0 at each size against the IGAPS stage at that size (schedule 2, 3, 4, 6, 9), for the \
         paper's algorithms and for the `best` presets ({} seeds; {} episodes from θ = 0 at 2–6 modules).\n\n{fig2}",
        p.seeds,
        thousands(p.small_episodes)
    );
    body.push_str(&figure_three::section(ctx, &ladders)?);
    let _ = writeln!(body, "## Figure 4 — reward against robot size\n");
    body.push_str(&figure_four::section(ctx, &fig4, &ladders)?);
    body.push_str(&obstacles::section(ctx, &obstacles)?);
    body.push_str(&rule_tables::section(ctx, &free)?);
    body.push_str(&sliding::section(ctx, &sliding, &fig2_sliding)?);

    let mut report = header(ctx);
    report.push_str(&summary(&free, &sliding));
    let _ = writeln!(
        report,
        "- {}\n- {}\n- {}\n",
        sensitivity::headline(&sensitivity),
        figure_four::headline(&fig4),
        obstacles::headline(&obstacles)
    );
    report.push_str(&body);
    Ok(report)
}

/// Title, provenance and the model's stand-ins for what the paper leaves unstated.
fn header(ctx: &Ctx) -> String {
    let p = ctx.profile;
    let wall = ctx.started.elapsed().as_secs_f64();
    let threads = if ctx.threads == 0 { rayon::current_num_threads() } else { ctx.threads };
    let defaults = LearnConfig::default();
    format!(
        "# modlearn reproduction of Varshavskaya, Kaelbling & Rus (IROS 2004)\n\n\
         Made by `modlearn reproduce --profile {}` at commit `{}` in {:.0} s of wall time on this machine ({threads} \
         thread{}). Every number below except the paper's was computed in that run; a rerun with the same profile \
         gives the same numbers at any thread count (only wall times differ). CSV files are in `data/` and `curves/`, \
         plots in `plots/`, the resolved configuration of every experiment in `configs/`.{}\n\n\
         ## How our model stands in for the paper's\n\n\
         The paper does not state its episode length, learning rate, temperature or the exact motion rules. We use \
         SPEC v2: `T = 50` turns (the paper's rewards, 37.7 = 94%, imply an achievable reward of about 40, so its `T` \
         was probably 40), `α = {}` and `τ = {}` (the defaults of `docs/learning-defaults.md`; only α/τ matters, see \
         the sensitivity section), a random module order every turn, sequential decision timing (a module observes \
         just before it acts, as in the paper), and the `free` motion model (Moore-connected \"dots\" moving over \
         their peers) as the headline, with the `sliding`-squares model as its own section. Convergence is SPEC \
         section 9's rule (blocks of 100 episodes, a plateau of 10 blocks within ±2% of T); the paper's own rule is \
         not stated. Percentages are of `T`. The sensitivity section measures how much each of these choices moves \
         the paper's GAPS.\n\n",
        p.name,
        git_commit(&ctx.out),
        wall,
        if threads == 1 { "" } else { "s" },
        if p.name == "quick" {
            " **This is the quick profile: a smoke test of the pipeline, with too few seeds and episodes for any \
             claim (most learners have not converged); the published numbers are the full profile's, in \
             `docs/results/`.**"
        } else {
            ""
        },
        defaults.alpha,
        defaults.tau,
    )
}

/// The findings in five lines, computed from the run.
fn summary(free: &TableOne, sliding: &TableOne) -> String {
    let (fast, _) = mean_std(&free.fast);
    let pct = |x: f64| fmt_num(percent_of_t(x, free.turns), 0);
    let g = learner_stats(&free.gaps);
    let gb = learner_stats(&free.gaps_best);
    let ib = learner_stats(&free.igaps_best);
    let (sfast, _) = mean_std(&sliding.fast);
    let sb = learner_stats(&sliding.gaps_best);
    let mut s = String::from("## Summary\n\n");
    let _ = writeln!(
        s,
        "- 9 modules, `free`: hand-fast scores {} ({}% of T; the paper's best hand design: 93%). The paper's GAPS, as \
         SPEC states it, ends at {} ({}% of T; the paper: 94%).",
        fmt_num(fast, 1),
        pct(fast),
        fmt_num(g.reward_mean, 1),
        pct(g.reward_mean)
    );
    let late = final_rewards(&free.igaps_best_late);
    let (late_mean, _) = mean_std(&late);
    let _ = writeln!(
        s,
        "- `--preset best` GAPS ends at {} ({}× hand-fast; {}), IGAPS best at {} ({}×; {}); IGAPS best with one \
         8-module stage before the 9 at {} ({}×; {}/{} seeds at or above hand-fast's mean).",
        fmt_num(gb.reward_mean, 1),
        fmt_num(gb.reward_mean / fast, 3),
        gb.convergence_phrase(free.episodes),
        fmt_num(ib.reward_mean, 1),
        fmt_num(ib.reward_mean / fast, 3),
        ib.convergence_phrase(free.episodes),
        fmt_num(late_mean, 2),
        fmt_num(late_mean / fast, 3),
        late.iter().filter(|&&l| l >= fast).count(),
        late.len()
    );
    let _ = writeln!(
        s,
        "- `sliding`: hand-fast {}, GAPS best {} ({}×).",
        fmt_num(sfast, 1),
        fmt_num(sb.reward_mean, 1),
        fmt_num(sb.reward_mean / sfast, 3)
    );
    s
}

/// Table I (free) with the paper's numbers, its curves and its run statistics.
fn table_one_section(ctx: &Ctx, t: &TableOne) -> Result<String> {
    let p = ctx.profile;
    let (md, csv) = table_one::markdown(t, true);
    ctx.write_data("table1_free.csv", &csv)?;
    let (q_sd, q_range) = table_one::q_spread(&t.q, 100);
    curves_plot(ctx, t)?;
    Ok(format!(
        "## Table I — 9 modules, `free` model ({} seeds for the learners, {} episodes each)\n\n{md}\n\
         Q-learning's oscillation: over the last 20% of each run the block means (100 episodes) spread with a \
         standard deviation of {:.2} and a range of {:.2} reward units on average per seed.\n\n{}\n\n{}\n\n\
         ![learning curves](plots/curves_free_9.png)\n\n{}\n",
        p.seeds,
        thousands(p.episodes),
        q_sd,
        q_range,
        table_one::agreement(t),
        table_one::presets(t),
        table_one::statistics(ctx, t)?,
    ))
}

fn curves_plot(ctx: &Ctx, t: &TableOne) -> Result<()> {
    use crate::plot::{Plot, Series};
    let series = [
        ("GAPS", &t.gaps),
        ("DGAPS", &t.dgaps),
        ("Q-learning", &t.q),
        ("IGAPS", &t.igaps),
        ("GAPS best", &t.gaps_best),
        ("DGAPS best", &t.dgaps_best),
        ("IGAPS best", &t.igaps_best),
        ("IGAPS best 8,9", &t.igaps_best_late),
    ]
    .into_iter()
    .map(|(name, runs)| Series { name: name.into(), points: context::block_curve(runs, 200) })
    .collect();
    crate::plot::write(
        &Plot {
            title: "Learning curves, 9 modules (free, T = 50)",
            x_label: "episode (IGAPS: all stages)",
            y_label: "mean reward (block of 200)",
            series,
            log_y: false,
            log_x: false,
            x_ticks: Vec::new(),
            legend: plotters::chart::SeriesLabelPosition::LowerRight,
        },
        &ctx.plot("curves_free_9"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_are_consistent() {
        for p in [&QUICK, &FULL] {
            // Table I's runs are the sensitivity's default level.
            assert_eq!(p.sensitivity_episodes, p.episodes, "{}", p.name);
            // Figure 4 needs the ladder's 10-module stage and a size to start the large robots from.
            assert!(p.largest >= 10 && !p.zero_sizes.is_empty(), "{}", p.name);
            assert!(p.warm_sizes.iter().all(|w| p.zero_sizes.iter().all(|z| w > z)), "{}", p.name);
        }
    }

    /// The quick profile cut down to a few seconds: the same experiments,
    /// so the same steps, with tiny budgets.
    const TINY: Profile = Profile {
        name: "tiny",
        seeds: 2,
        episodes: 200,
        stage_budget: 100,
        figure_seeds: 2,
        ladder_seeds: 1,
        small_episodes: 100,
        eval_episodes: 20,
        largest: 10,
        zero_sizes: &[4, 9],
        warm_sizes: &[12],
        obstacle_episodes: 100,
        sensitivity_seeds: 1,
        sensitivity_episodes: 200,
        long_episodes: 300,
    };

    /// The issue: `[k/69]` was announced, then `[70/70]`, `[71/71]`. The
    /// total is counted before the run and is exactly the steps it takes.
    #[test]
    fn the_step_count_is_known_before_the_run_and_exact() {
        let out = std::env::temp_dir().join(format!("modlearn-reproduce-steps-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let mut ctx = Ctx {
            out: out.clone(),
            profile: &TINY,
            quiet: true,
            step: 0,
            steps: steps(&TINY),
            started: Instant::now(),
            threads: 2,
        };
        let report = run_all(&mut ctx).unwrap();
        assert!(report.contains("## Figure 4"));
        assert_eq!(ctx.step, steps(&TINY), "the run took {} steps, announced as {}", ctx.step, steps(&TINY));
        // The tiny profile has the quick profile's sizes but for the warm one; the full profile two more of each.
        assert_eq!(steps(&QUICK), steps(&TINY));
        assert_eq!(steps(&FULL), steps(&QUICK) + 2 + 2);
        let _ = std::fs::remove_dir_all(&out);
    }
}
