//! `modlearn reproduce`: every table and figure of the paper, with this
//! project's model, beside the paper's own numbers, in one command.
//!
//! Each experiment is a set of seeds trained (in parallel) from a resolved
//! configuration that is written next to its results; every number in
//! `REPORT.md` is computed in the same run. The paper's numbers are quoted
//! from its text (Table I); its figures did not survive, so for them only
//! its qualitative claims are quoted.

use crate::output::{mean_std, write_atomic};
use crate::plot::{Plot, Series};
use crate::rules::format_rules;
use crate::train::{ResolvedTrain, SeedRun, curve_csv, progress_bar, train_seeds};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use modlearn_gaits::Gait;
use modlearn_learn::{Algo, EvalMode, LearnConfig, PolicyFile, ShapeSpec, Trainer, WorldSpec, extract_rules};
use modlearn_sim::{
    Action, Controller, MotionModel, ObservationMode, Pos, Scenario, World, WorldConfig, percent_of_t, rng_from_seed,
};
use plotters::chart::SeriesLabelPosition;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// How much to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ProfileName {
    /// Fewer seeds and episodes, same pipeline (about 10 seconds on 2 cores).
    Quick,
    /// The published numbers: 20 seeds (about 3 minutes on 2 cores).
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
    /// Worker threads (0 = one per core)
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bars
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The sizes of every experiment.
struct Profile {
    name: &'static str,
    /// Seeds of the Table I learners.
    seeds: u64,
    /// Episodes of GAPS, DGAPS and Q-learning at 9 modules.
    episodes: u64,
    /// Budget of one IGAPS stage.
    stage_budget: u64,
    /// Seeds of the figures and the sliding section.
    figure_seeds: u64,
    /// Episodes of GAPS from zero at 2-6 modules (Figure 2).
    small_episodes: u64,
    /// Episodes per evaluation of a fixed controller.
    eval_episodes: usize,
    /// Largest robot of Figures 3 and 4.
    largest: usize,
    /// Episodes of each phase of the obstacle experiment.
    obstacle_episodes: u64,
}

const QUICK: Profile = Profile {
    name: "quick",
    seeds: 4,
    episodes: 5000,
    stage_budget: 3000,
    figure_seeds: 2,
    small_episodes: 3000,
    eval_episodes: 200,
    largest: 20,
    obstacle_episodes: 3000,
};

const FULL: Profile = Profile {
    name: "full",
    seeds: 20,
    episodes: 20_000,
    stage_budget: 10_000,
    figure_seeds: 20,
    small_episodes: 20_000,
    eval_episodes: 1000,
    largest: 20,
    obstacle_episodes: 20_000,
};

/// The obstacle course of section V.C: steps of height 1 and 2 on the ground.
const OBSTACLE_COURSE: &str = "\
// The obstacle course of section V.C: a field of low steps east of the robot.
modules = 9
observation = ternary
...............#.......#.......#.......#........#..........
.......#......##......##...#...##......##...#...##.....#...
";

struct Ctx {
    out: PathBuf,
    profile: &'static Profile,
    quiet: bool,
    step: usize,
    steps: usize,
    started: Instant,
    threads: usize,
}

/// One learner row's figures.
struct LearnerStats {
    seeds: usize,
    converged: usize,
    conv_mean: f64,
    conv_std: f64,
    reward_mean: f64,
    reward_std: f64,
}

fn learner_stats(runs: &[SeedRun]) -> LearnerStats {
    let conv: Vec<f64> = runs.iter().filter_map(|r| r.episodes_to_convergence).map(|e| e as f64).collect();
    let (cm, cs) = mean_std(&conv);
    let rewards: Vec<f64> = runs.iter().map(|r| r.final_mean_reward).collect();
    let (rm, rs) = mean_std(&rewards);
    LearnerStats {
        seeds: runs.len(),
        converged: conv.len(),
        conv_mean: cm,
        conv_std: cs,
        reward_mean: rm,
        reward_std: rs,
    }
}

fn fmt_num(x: f64, digits: usize) -> String {
    if x.is_finite() { format!("{x:.digits$}") } else { "–".to_string() }
}

/// A CSV text field, quoted.
fn csv_text(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

fn csv_num(x: f64) -> String {
    if x.is_finite() { format!("{x}") } else { String::new() }
}

impl Ctx {
    fn announce(&mut self, what: &str) {
        self.step += 1;
        self.steps = self.steps.max(self.step);
        if !self.quiet {
            eprintln!("[{}/{}] {what} ({:.0} s so far)", self.step, self.steps, self.started.elapsed().as_secs_f64());
        }
    }

    /// Trains `seeds` seeds of `learn` on `spec` for `episodes` episodes,
    /// writing the resolved config and the curve under `name`.
    fn train(
        &mut self,
        name: &str,
        spec: &WorldSpec,
        learn: &LearnConfig,
        seeds: u64,
        episodes: u64,
    ) -> Result<Vec<SeedRun>> {
        self.announce(&format!("{name}: {} × {seeds} seeds × up to {episodes} episodes", learn.algo));
        // The config says threads = 0 (all cores): the thread count never changes a result.
        let mut cfg = ResolvedTrain::of(spec, learn, (1..=seeds).collect(), episodes, 0)?;
        write_atomic(&self.out.join("configs").join(format!("{name}.toml")), toml::to_string(&cfg)?.as_bytes())?;
        cfg.run.threads = self.threads;
        let bar = progress_bar(episodes * seeds, self.quiet);
        let runs = train_seeds(&cfg, None, bar, None)?.context("interrupted")?;
        let all: Vec<&SeedRun> = runs.iter().collect();
        let block = cfg.learn.convergence.block;
        write_atomic(&self.out.join("curves").join(format!("{name}.csv")), curve_csv(&all, block).as_bytes())?;
        Ok(runs)
    }

    /// Evaluates a fixed controller: per-episode rewards over `episodes` episodes.
    fn evaluate<C: Controller + ?Sized>(
        &self,
        world: &mut World,
        ctrl: &mut C,
        seed: u64,
        episodes: usize,
    ) -> Vec<f64> {
        let mut rng = rng_from_seed(seed);
        (0..episodes).map(|_| world.run_episode(ctrl, &mut rng, &mut ()).reward).collect()
    }
}

/// Records the configuration of an evaluation of a fixed controller.
fn write_eval_config(ctx: &Ctx, name: &str, controller: &str, spec: &WorldSpec, seed: u64) -> Result<()> {
    #[derive(serde::Serialize)]
    struct Eval<'a> {
        controller: &'a str,
        episodes: usize,
        seed: u64,
        spec: &'a WorldSpec,
    }
    let e = Eval { controller, episodes: ctx.profile.eval_episodes, seed, spec };
    write_atomic(&ctx.out.join("configs").join(format!("{name}.toml")), toml::to_string(&e)?.as_bytes())
}

fn world_spec(motion: MotionModel, modules: usize, turns: u32) -> WorldSpec {
    crate::train::default_world(motion, modules, turns)
}

fn gait_rewards(ctx: &Ctx, gait: Gait, motion: MotionModel, modules: usize, turns: u32) -> Result<Vec<f64>> {
    let spec = world_spec(motion, modules, turns);
    write_eval_config(ctx, &format!("eval-{}-{}-{modules}", gait.name(), motion.name()), gait.name(), &spec, 1)?;
    let mut world = spec.build(None)?;
    let mut table = gait.table(motion, ObservationMode::Binary);
    Ok(ctx.evaluate(&mut world, &mut table, 1, ctx.profile.eval_episodes))
}

/// Figure 2 for one motion model: GAPS from θ = 0 at 2, 3, 4, 6 and 9 modules
/// against the IGAPS stage of that size; returns the sentence comparing them.
fn figure_two(ctx: &mut Ctx, table: &TableOne, seeds: u64) -> Result<String> {
    let tag = table.motion.name();
    let out = ctx.out.clone();
    let data = |name: &str| out.join("data").join(name);
    let plots = |name: &str| out.join("plots").join(name);
    let mut fig2 = String::from(
        "modules,gaps_converged,gaps_seeds,gaps_mean,gaps_std,incremental_converged,incremental_mean,incremental_std\n",
    );
    let mut zero = Vec::new();
    let mut incr = Vec::new();
    for n in [2usize, 3, 4, 6, 9] {
        let runs = if n == 9 {
            table.gaps.clone()
        } else {
            ctx.train(
                &format!("{tag}-gaps-{n}"),
                &world_spec(table.motion, n, 50),
                &LearnConfig::default(),
                seeds,
                ctx.profile.small_episodes,
            )?
        };
        let s = learner_stats(&runs);
        let (ic, im, is, _, _) = stage_stats(&table.igaps, n);
        let _ = writeln!(
            fig2,
            "{n},{},{},{},{},{ic},{},{}",
            s.converged,
            s.seeds,
            csv_num(s.conv_mean),
            csv_num(s.conv_std),
            csv_num(im),
            csv_num(is)
        );
        zero.push((n as f64, s.conv_mean, s.conv_std));
        incr.push((n as f64, im, is));
    }
    write_atomic(&data(&format!("fig2_convergence_vs_modules_{tag}.csv")), fig2.as_bytes())?;
    let note;
    {
        let both: Vec<(f64, f64, f64)> = zero
            .iter()
            .zip(&incr)
            .filter(|(z, i)| z.1.is_finite() && i.1.is_finite())
            .map(|(z, i)| (z.0, z.1, i.1))
            .collect();
        let faster = both.iter().filter(|b| b.2 < b.1).count();
        let ratio = mean_of(both.iter().map(|b| b.1 / b.2.max(1.0)));
        let missing: Vec<String> = zero.iter().filter(|z| !z.1.is_finite()).map(|z| format!("{}", z.0)).collect();
        note = format!(
            "Where both converged ({} of 5 sizes), the incremental stage needed fewer episodes than GAPS from zero at {} (on average {:.1}× fewer){}. {}",
            both.len(),
            faster,
            ratio,
            if missing.is_empty() {
                String::new()
            } else {
                format!(
                    "; GAPS from zero converged in no seed at {} modules (left out of the plot)",
                    missing.join(", ")
                )
            },
            if !both.is_empty() && faster == both.len() {
                "This agrees with the paper's claim."
            } else {
                "This does not fully agree with the paper's claim."
            }
        );
    }
    crate::plot::write(
        &Plot {
            title: &format!("Figure 2: episodes to convergence ({tag}, T = 50)"),
            x_label: "modules",
            y_label: "episodes to convergence",
            series: vec![
                Series { name: "GAPS from θ = 0".into(), points: zero },
                Series { name: "incremental (IGAPS stage)".into(), points: incr },
            ],
            log_y: true,
            legend: SeriesLabelPosition::UpperLeft,
        },
        &plots(&format!("fig2_convergence_vs_modules_{tag}")),
    )?;

    Ok(note)
}

/// Sentences comparing our figures with the paper's claims, computed from the data.
#[derive(Default)]
struct Notes {
    fig2: String,
    fig2_sliding: String,
    fig3: String,
    fig4: String,
    vc: String,
}

fn mean_of(xs: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = xs.filter(|x| x.is_finite()).collect();
    mean_std(&v).0
}

/// Everything Table I needs, for one motion model.
struct TableOne {
    motion: MotionModel,
    turns: u32,
    shape: Vec<f64>,
    fast: Vec<f64>,
    q: Vec<SeedRun>,
    gaps: Vec<SeedRun>,
    dgaps: Vec<SeedRun>,
    igaps: Vec<SeedRun>,
    /// `--preset best` GAPS and DGAPS (docs/learning.md), same seeds and episodes.
    gaps_best: Vec<SeedRun>,
    dgaps_best: Vec<SeedRun>,
}

fn table_one(ctx: &mut Ctx, motion: MotionModel, seeds: u64) -> Result<TableOne> {
    let turns = 50;
    let spec = world_spec(motion, 9, turns);
    let p = ctx.profile;
    let tag = motion.name();
    ctx.announce(&format!("{tag}: hand-designed gaits at 9 modules"));
    let shape = gait_rewards(ctx, Gait::HandShape, motion, 9, turns)?;
    let fast = gait_rewards(ctx, Gait::HandFast, motion, 9, turns)?;
    let base = LearnConfig::default();
    let q = ctx.train(
        &format!("{tag}-qlearn-9"),
        &spec,
        &LearnConfig { algo: Algo::QLearning, ..base.clone() },
        seeds,
        p.episodes,
    )?;
    let gaps = ctx.train(&format!("{tag}-gaps-9"), &spec, &base, seeds, p.episodes)?;
    let dgaps = ctx.train(
        &format!("{tag}-dgaps-9"),
        &spec,
        &LearnConfig { algo: Algo::Dgaps, ..base.clone() },
        seeds,
        p.episodes,
    )?;
    let igaps_cfg = LearnConfig {
        algo: Algo::Igaps,
        schedule: Some(vec![2, 3, 4, 6, 9]),
        stage_budget: p.stage_budget,
        ..base.clone()
    };
    let igaps = ctx.train(&format!("{tag}-igaps-2-3-4-6-9"), &spec, &igaps_cfg, seeds, p.stage_budget * 5)?;
    let best = |algo| modlearn_learn::LearnConfig::preset(modlearn_learn::Preset::Best, algo);
    let gaps_best = ctx.train(&format!("{tag}-gaps-best-9"), &spec, &best(Algo::Gaps), seeds, p.episodes)?;
    let dgaps_best = ctx.train(&format!("{tag}-dgaps-best-9"), &spec, &best(Algo::Dgaps), seeds, p.episodes)?;
    Ok(TableOne { motion, turns, shape, fast, q, gaps, dgaps, igaps, gaps_best, dgaps_best })
}

/// Per-stage statistics of IGAPS runs: `(modules, converged, conv mean, conv std, cumulative mean, cumulative std)`.
fn stage_stats(runs: &[SeedRun], modules: usize) -> (usize, f64, f64, f64, f64) {
    let stages: Vec<_> = runs.iter().filter_map(|r| r.stages.iter().find(|s| s.modules == modules)).collect();
    let conv: Vec<f64> = stages.iter().filter_map(|s| s.episodes_to_convergence).map(|e| e as f64).collect();
    let cum: Vec<f64> = stages.iter().filter_map(|s| s.cumulative_episodes_to_convergence).map(|e| e as f64).collect();
    let (cm, cs) = mean_std(&conv);
    let (um, us) = mean_std(&cum);
    (conv.len(), cm, cs, um, us)
}

/// The reward an IGAPS run reached at each stage: the mean of the stage's
/// last `K` blocks (or all of it, if shorter).
fn stage_reward(run: &SeedRun, modules: usize, window: usize) -> Option<f64> {
    let s = run.stages.iter().find(|s| s.modules == modules)?;
    let start = s.start_episode as usize;
    let end = (start + s.episodes as usize).min(run.rewards.len());
    let tail = &run.rewards[end.saturating_sub(window).max(start)..end];
    (!tail.is_empty()).then(|| tail.iter().sum::<f64>() / tail.len() as f64)
}

fn table_markdown(t: &TableOne, with_paper: bool) -> (String, String) {
    let pct = |x: f64| fmt_num(percent_of_t(x, t.turns), 0);
    let mut md = String::new();
    let mut csv = String::from(
        "policy,seeds,converged,episodes_to_convergence_mean,episodes_to_convergence_std,mean_reward,std_reward,percent_of_t\n",
    );
    if with_paper {
        md.push_str("| policy | paper: convergence | paper: std | paper: mean reward | ours: converged / seeds | ours: episodes to convergence | ours: std | ours: mean reward (± std) |\n|---|---|---|---|---|---|---|---|\n");
    } else {
        md.push_str("| policy | converged / seeds | episodes to convergence | std | mean reward (± std) |\n|---|---|---|---|---|\n");
    }
    let mut row = |name: &str,
                   paper: [&str; 3],
                   conv: String,
                   c_mean: f64,
                   c_std: f64,
                   r_mean: f64,
                   r_std: f64,
                   seeds: usize,
                   converged: Option<usize>| {
        let reward = format!("{} ± {} ({}%)", fmt_num(r_mean, 1), fmt_num(r_std, 1), pct(r_mean));
        let (cm, cs) = (fmt_num(c_mean, 0), fmt_num(c_std, 0));
        if with_paper {
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {} | {conv} | {cm} | {cs} | {reward} |",
                paper[0], paper[1], paper[2]
            );
        } else {
            let _ = writeln!(md, "| {name} | {conv} | {cm} | {cs} | {reward} |");
        }
        let _ = writeln!(
            csv,
            "{},{seeds},{},{},{},{},{},{}",
            csv_text(name),
            converged.map(|c| c.to_string()).unwrap_or_default(),
            csv_num(c_mean),
            csv_num(c_std),
            csv_num(r_mean),
            csv_num(r_std),
            csv_num(percent_of_t(r_mean, t.turns))
        );
    };
    let (sm, ss) = mean_std(&t.shape);
    row(
        "shape-keeping gait (hand-shape, for [2])",
        ["–", "–", "13.1 (33%)"],
        "–".into(),
        f64::NAN,
        f64::NAN,
        sm,
        ss,
        0,
        None,
    );
    let (fm, fs) = mean_std(&t.fast);
    row("best hand-designed (hand-fast)", ["–", "–", "37.3 (93%)"], "–".into(), f64::NAN, f64::NAN, fm, fs, 0, None);
    for (name, runs, paper) in [
        ("distributed Q-learning", &t.q, ["oscillates", "–", "*32.9 (82%)"]),
        ("GAPS", &t.gaps, ["10,000", "1,500", "37.7 (94%)"]),
        ("distributed GAPS", &t.dgaps, ["16,000", "2,200", "35.5 (89%)"]),
        ("GAPS (preset best)", &t.gaps_best, ["–", "–", "–"]),
        ("DGAPS (preset best)", &t.dgaps_best, ["–", "–", "–"]),
    ] {
        let s = learner_stats(runs);
        row(
            name,
            paper,
            format!("{}/{}", s.converged, s.seeds),
            s.conv_mean,
            s.conv_std,
            s.reward_mean,
            s.reward_std,
            s.seeds,
            Some(s.converged),
        );
    }
    let (c9, m9, s9, um, us) = stage_stats(&t.igaps, 9);
    let rewards: Vec<f64> = t.igaps.iter().map(|r| r.final_mean_reward).collect();
    let (rm, rs) = mean_std(&rewards);
    let n = t.igaps.len();
    row("IGAPS (6 → 9 stage)", ["90", "80", "37.6 (94%)"], format!("{c9}/{n}"), m9, s9, rm, rs, n, Some(c9));
    row(
        "IGAPS (cumulative, 2,3,4,6,9)",
        ["5,000", "1,100", "37.6 (94%)"],
        format!("{c9}/{n}"),
        um,
        us,
        rm,
        rs,
        n,
        Some(c9),
    );
    (md, csv)
}

/// The Q-learning oscillation figure: per seed, the spread of block means over the last 20% of the run.
fn q_spread(runs: &[SeedRun], block: usize) -> (f64, f64) {
    let spreads: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| {
            let blocks = modlearn_learn::block_means(&r.rewards, block);
            let tail = &blocks[blocks.len() - (blocks.len() / 5).max(2).min(blocks.len())..];
            let (_, sd) = mean_std(tail);
            let range = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - tail.iter().copied().fold(f64::INFINITY, f64::min);
            (sd, range)
        })
        .collect();
    let sd = spreads.iter().map(|s| s.0).sum::<f64>() / spreads.len().max(1) as f64;
    let range = spreads.iter().map(|s| s.1).sum::<f64>() / spreads.len().max(1) as f64;
    (sd, range)
}

fn best_run(runs: &[SeedRun]) -> Option<&SeedRun> {
    runs.iter().max_by(|a, b| a.final_mean_reward.total_cmp(&b.final_mean_reward))
}

fn learned_rules(policy: &PolicyFile, limit: usize) -> Result<String> {
    let mut rules = extract_rules(policy, 0)?;
    rules.retain(|r| r.action != Action::Nop);
    rules.truncate(limit);
    Ok(format_rules(&rules, policy.observation))
}

/// Runs IGAPS `2, 3, …, largest` and keeps, per seed, the policy at the end of the 10-module stage.
fn igaps_ladder(ctx: &mut Ctx, seeds: u64) -> Result<(Vec<SeedRun>, Vec<PolicyFile>)> {
    let p = ctx.profile;
    let largest = p.largest;
    let spec = world_spec(MotionModel::Free, largest, 50);
    let learn = LearnConfig {
        algo: Algo::Igaps,
        schedule: Some((2..=largest).collect()),
        stage_budget: p.stage_budget,
        ..LearnConfig::default()
    };
    let runs =
        ctx.train(&format!("free-igaps-2-to-{largest}"), &spec, &learn, seeds, p.stage_budget * largest as u64)?;
    // The 10-module policy: re-run each seed to the end of its 10-module stage
    // (the run is deterministic, so this is the same θ the ladder had there).
    ctx.announce("free: the 10-module IGAPS policies");
    let mut learn = learn;
    learn.convergence.epsilon = Some(learn.convergence.resolve(50).epsilon);
    let policies: Result<Vec<PolicyFile>> = runs
        .par_iter()
        .map(|run| {
            let mut t = Trainer::new(&spec, &learn, run.seed)?;
            let stop = run.stages.iter().find(|s| s.modules == 10).map(|s| s.start_episode + s.episodes).unwrap_or(0);
            t.run_until(stop, |_| {});
            Ok(t.policy())
        })
        .collect();
    Ok((runs, policies?))
}

/// Section V.C: with obstacles from zero, versus obstacle-free first.
struct ObstacleResult {
    from_zero: Vec<SeedRun>,
    pretrained: Vec<SeedRun>,
    warm: Vec<SeedRun>,
}

fn obstacles(ctx: &mut Ctx, seeds: u64) -> Result<ObstacleResult> {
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
    let from_zero = ctx.train("obstacles-from-zero", &with, &learn, seeds, p.obstacle_episodes)?;
    let pretrained = ctx.train("obstacles-pretrain-without", &without, &learn, seeds, p.obstacle_episodes)?;
    ctx.announce("obstacles: continuing the obstacle-free policies with obstacles");
    let mut learn_r = learn.clone();
    learn_r.convergence.epsilon = Some(learn_r.convergence.resolve(50).epsilon);
    {
        #[derive(serde::Serialize)]
        struct Warm<'a> {
            start: &'a str,
            episodes: u64,
            seeds: Vec<u64>,
            learn: &'a LearnConfig,
            spec: &'a WorldSpec,
        }
        let w = Warm {
            start: "θ of obstacles-pretrain-without (same seed) after its episodes",
            episodes: p.obstacle_episodes,
            seeds: pretrained.iter().map(|r| r.seed).collect(),
            learn: &learn_r,
            spec: &with,
        };
        write_atomic(&ctx.out.join("configs").join("obstacles-warm-start.toml"), toml::to_string(&w)?.as_bytes())?;
    }
    let warm: Result<Vec<SeedRun>> = pretrained
        .par_iter()
        .map(|pre| {
            let mut source = Trainer::new(&without, &learn_r, pre.seed)?;
            source.run_until(p.obstacle_episodes, |_| {});
            // Start a fresh trainer with obstacles, then give it the obstacle-free θ.
            let fresh = Trainer::new(&with, &learn_r, pre.seed)?;
            let mut ck = fresh.checkpoint();
            ck.table_bits = source.checkpoint().table_bits;
            let mut t = Trainer::resume(&with, &learn_r, ck)?;
            let started = Instant::now();
            t.run_until(p.obstacle_episodes, |_| {});
            Ok(SeedRun::of(&t, started.elapsed().as_secs_f64(), 0.0))
        })
        .collect();
    let warm = warm?;
    let all: Vec<&SeedRun> = warm.iter().collect();
    write_atomic(&ctx.out.join("curves").join("obstacles-warm-start.csv"), curve_csv(&all, 100).as_bytes())?;
    Ok(ObstacleResult { from_zero, pretrained, warm })
}

/// The commit of the source tree this binary was built from, with `-dirty`
/// if tracked files other than those under `out` (the report's own folder)
/// had uncommitted changes when the report was made; or `unknown`.
fn git_commit(out: &std::path::Path) -> String {
    let dir = env!("CARGO_MANIFEST_DIR");
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(dir)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let Some(hash) = git(&["rev-parse", "--short", "HEAD"]) else { return "unknown".to_string() };
    let top = git(&["rev-parse", "--show-toplevel"]).map(PathBuf::from);
    let inside = |line: &str| {
        let (Some(top), Ok(out)) = (&top, out.canonicalize()) else { return false };
        // `XY path` (or `R old -> new`): the path is the last word.
        let path = top.join(line.split_whitespace().last().unwrap_or(""));
        path.starts_with(&out)
    };
    let changes = git(&["status", "--porcelain", "--untracked-files=no"]).unwrap_or_default();
    if changes.lines().any(|l| !l.trim().is_empty() && !inside(l)) { format!("{hash}-dirty") } else { hash }
}

pub fn main(args: ReproduceArgs) -> Result<()> {
    let profile = match args.profile {
        ProfileName::Quick => &QUICK,
        ProfileName::Full => &FULL,
    };
    if args.out.join("REPORT.md").exists() && !args.out.join(".reproduce-complete").exists() {
        // A half-written earlier run: start it again.
        eprintln!("note: {} holds an unfinished run; it is overwritten", args.out.display());
    }
    crate::limits::check_threads(args.threads)?;
    rayon::ThreadPoolBuilder::new().num_threads(args.threads).build_global().ok();
    let mut ctx = Ctx {
        out: args.out.clone(),
        profile,
        quiet: args.quiet,
        step: 0,
        steps: 20,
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

fn run_all(ctx: &mut Ctx) -> Result<String> {
    let p = ctx.profile;
    let out = ctx.out.clone();
    let data = |name: &str| out.join("data").join(name);
    let plots = |name: &str| out.join("plots").join(name);

    // Table I, both models.
    let free = table_one(ctx, MotionModel::Free, p.seeds)?;
    let (t1_md, t1_csv) = table_markdown(&free, true);
    write_atomic(&data("table1_free.csv"), t1_csv.as_bytes())?;
    let sliding = table_one(ctx, MotionModel::Sliding, p.figure_seeds.max(2))?;
    let (ts_md, ts_csv) = table_markdown(&sliding, false);
    write_atomic(&data("table1_sliding.csv"), ts_csv.as_bytes())?;
    let (q_sd, q_range) = q_spread(&free.q, 100);

    // Figure 2: from zero vs incremental at 2, 3, 4, 6, 9, both models.
    let mut notes = Notes {
        fig2: figure_two(ctx, &free, p.seeds)?,
        fig2_sliding: figure_two(ctx, &sliding, p.figure_seeds.max(2))?,
        ..Notes::default()
    };

    // Figures 3 and 4: the IGAPS ladder.
    let (ladder, ten_policies) = igaps_ladder(ctx, p.figure_seeds)?;
    let mut fig3 =
        String::from("modules,converged,seeds,stage_episodes_mean,stage_episodes_std,cumulative_mean,cumulative_std\n");
    let mut f3 = Vec::new();
    for n in 2..=p.largest.max(16) {
        let (c, m, s, um, us) = stage_stats(&ladder, n);
        let _ =
            writeln!(fig3, "{n},{c},{},{},{},{},{}", ladder.len(), csv_num(m), csv_num(s), csv_num(um), csv_num(us));
        f3.push((n as f64, m, s));
    }
    write_atomic(&data("fig3_incremental_stages.csv"), fig3.as_bytes())?;
    {
        let small = mean_of(f3.iter().filter(|x| x.0 < 9.0).map(|x| x.1));
        let large = mean_of(f3.iter().filter(|x| x.0 >= 9.0).map(|x| x.1));
        let conv: usize = (2..=16).map(|n| stage_stats(&ladder, n).0).sum();
        let total = 15 * ladder.len();
        notes.fig3 = format!(
            "Stages of 2–8 modules took {} episodes on average, stages of 9–16 modules {} ({conv} of {total} stages ended on a plateau, the others at their budget). {}",
            fmt_num(small, 0),
            fmt_num(large, 0),
            if large <= small {
                "As in the paper, convergence stays low once the robot outgrows the neighbourhood."
            } else {
                "Unlike the paper, the stages do not get cheaper once the robot outgrows the neighbourhood."
            }
        );
    }
    let f3_plot = f3.clone();
    crate::plot::write(
        &Plot {
            title: "Figure 3: IGAPS episodes to convergence per stage (free)",
            x_label: "modules in the stage",
            y_label: "episodes to convergence (stage)",
            series: vec![Series { name: "IGAPS stage".into(), points: f3_plot }],
            log_y: false,
            legend: SeriesLabelPosition::UpperLeft,
        },
        &plots("fig3_incremental_stages"),
    )?;
    ctx.announce("Figure 4: rewards against robot size");
    let window = 1000;
    let mut fig4 =
        String::from("modules,igaps_mean,igaps_std,hand_fast_mean,hand_fast_std,policy10_mean,policy10_std\n");
    let (mut s_igaps, mut s_fast, mut s_ten) = (Vec::new(), Vec::new(), Vec::new());
    let sizes: Vec<usize> = (4..=p.largest).collect();
    let rows: Vec<Result<Fig4Row>> = sizes
        .par_iter()
        .map(|&n| {
            let ig: Vec<f64> = ladder.iter().filter_map(|r| stage_reward(r, n, window)).collect();
            let (im, is) = mean_std(&ig);
            let fast = gait_rewards(ctx, Gait::HandFast, MotionModel::Free, n, 50)?;
            let (fm, fs) = mean_std(&fast);
            let spec = world_spec(MotionModel::Free, n, 50);
            write_eval_config(
                ctx,
                &format!("eval-igaps-policy-of-10-free-{n}"),
                "policy: the IGAPS θ at the end of its 10-module stage",
                &spec,
                7,
            )?;
            let mut per_seed = Vec::new();
            for pol in &ten_policies {
                let mut world = spec.build(None)?;
                let mut c = pol.controller(&world, EvalMode::Stochastic)?;
                let r = ctx.evaluate(&mut world, &mut c, 7, p.eval_episodes);
                per_seed.push(mean_std(&r).0);
            }
            let (tm, ts) = mean_std(&per_seed);
            Ok((n, im, is, fm, fs, tm, ts))
        })
        .collect();
    for r in rows {
        let (n, im, is, fm, fs, tm, ts) = r?;
        let _ = writeln!(
            fig4,
            "{n},{},{},{},{},{},{}",
            csv_num(im),
            csv_num(is),
            csv_num(fm),
            csv_num(fs),
            csv_num(tm),
            csv_num(ts)
        );
        s_igaps.push((n as f64, im, is));
        s_fast.push((n as f64, fm, fs));
        s_ten.push((n as f64, tm, ts));
    }
    write_atomic(&data("fig4_reward_vs_modules.csv"), fig4.as_bytes())?;
    {
        let at = |v: &[(f64, f64, f64)], n: f64| v.iter().find(|x| x.0 == n).map(|x| x.1).unwrap_or(f64::NAN);
        let (first, last) = (4.0, p.largest as f64);
        let falls = at(&s_fast, last) < at(&s_fast, first);
        let ratio = at(&s_igaps, 9.0) / at(&s_fast, 9.0);
        notes.fig4 = format!(
            "From 4 to {} modules hand-fast's reward goes from {} to {} and IGAPS's from {} to {}; the 10-module policy reaches {} at 10 modules and {} at {}. {} At 9 modules IGAPS reaches {:.0}% of hand-fast's reward, {}.",
            p.largest,
            fmt_num(at(&s_fast, first), 1),
            fmt_num(at(&s_fast, last), 1),
            fmt_num(at(&s_igaps, first), 1),
            fmt_num(at(&s_igaps, last), 1),
            fmt_num(at(&s_ten, 10.0), 1),
            fmt_num(at(&s_ten, last), 1),
            p.largest,
            if falls {
                "As in the paper, reward falls as the robot grows."
            } else {
                "Unlike the paper, hand-fast's reward does not fall with size."
            },
            100.0 * ratio,
            if ratio >= 0.95 {
                "as in the paper, where the best hand-designed policy did only as well as the learned one"
            } else {
                "unlike the paper, where the best hand-designed policy did only as well as the learned one"
            }
        );
    }
    crate::plot::write(
        &Plot {
            title: "Figure 4: mean reward against robot size (free, T = 50)",
            x_label: "modules",
            y_label: "mean reward per episode",
            series: vec![
                Series { name: "IGAPS (each stage)".into(), points: s_igaps },
                Series { name: "hand-fast".into(), points: s_fast },
                Series { name: "IGAPS policy of 10 modules".into(), points: s_ten },
            ],
            log_y: false,
            legend: SeriesLabelPosition::UpperRight,
        },
        &plots("fig4_reward_vs_modules"),
    )?;

    // Section V.C.
    let obst = obstacles(ctx, p.figure_seeds.max(2))?;
    let mut vc = String::from(
        "condition,seeds,converged,episodes_to_convergence_mean,episodes_to_convergence_std,mean_reward,std_reward,percent_of_t\n",
    );
    let mut vc_md = String::from(
        "| condition | converged / seeds | episodes to convergence (± std) | final mean reward (± std) |\n|---|---|---|---|\n",
    );
    for (name, runs) in [
        ("with obstacles from θ = 0", &obst.from_zero),
        ("without obstacles (pre-training)", &obst.pretrained),
        ("with obstacles, from the obstacle-free θ", &obst.warm),
    ] {
        let s = learner_stats(runs);
        let _ = writeln!(
            vc,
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
            vc_md,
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
    write_atomic(&data("sectionVC_obstacles.csv"), vc.as_bytes())?;
    {
        let z = learner_stats(&obst.from_zero);
        let w = learner_stats(&obst.warm);
        let eps = 0.02 * 50.0;
        notes.vc = format!(
            "Starting from the obstacle-free θ ends at {} against {} from θ = 0 (difference {:+.1}; ε = {eps}). {}",
            fmt_num(w.reward_mean, 1),
            fmt_num(z.reward_mean, 1),
            w.reward_mean - z.reward_mean,
            if w.reward_mean < z.reward_mean - eps {
                "As in the paper, the naive incremental approach does not work well: it is worse than learning with obstacles from the start."
            } else if w.reward_mean > z.reward_mean + eps {
                "Unlike the paper, the obstacle-free start helps here."
            } else {
                "The two are within ε of each other: the obstacle-free start neither helps nor hurts here, where the paper found it did not work well."
            }
        );
    }
    let mut curves = Vec::new();
    for (name, runs) in [("from θ = 0", &obst.from_zero), ("from the obstacle-free θ", &obst.warm)] {
        curves.push(Series { name: name.into(), points: block_curve(runs, 200) });
    }
    crate::plot::write(
        &Plot {
            title: "Section V.C: learning on the obstacle course (ternary)",
            x_label: "episode",
            y_label: "mean reward (block of 200)",
            series: curves,
            log_y: false,
            legend: SeriesLabelPosition::LowerRight,
        },
        &plots("sectionVC_obstacles"),
    )?;

    // Learning curves of Table I.
    let mut series = Vec::new();
    for (name, runs) in [("GAPS", &free.gaps), ("DGAPS", &free.dgaps), ("Q-learning", &free.q)] {
        series.push(Series { name: name.into(), points: block_curve(runs, 200) });
    }
    crate::plot::write(
        &Plot {
            title: "Learning curves, 9 modules (free, T = 50)",
            x_label: "episode",
            y_label: "mean reward (block of 200)",
            series,
            log_y: false,
            legend: SeriesLabelPosition::LowerRight,
        },
        &plots("curves_free_9"),
    )?;

    // Tables II and III.
    let hand_rules = modlearn_gaits::draw_rules(&Gait::HandFast.rules(MotionModel::Free, ObservationMode::Binary), 6);
    let best = best_run(&free.gaps).context("no GAPS run")?;
    let learned = learned_rules(best.policy.as_ref().context("no policy")?, 12)?;
    write_atomic(&data("table2_hand_rules.txt"), hand_rules.as_bytes())?;
    write_atomic(&data("table3_learned_rules.txt"), learned.as_bytes())?;
    if let Some(pol) = &best.policy {
        write_atomic(&out.join("policies").join("best-gaps-free-9.json"), &serde_json::to_vec(pol)?)?;
    }
    Ok(report(ctx, &free, &sliding, &t1_md, &ts_md, (q_sd, q_range), &vc_md, &hand_rules, &learned, best.seed, &notes))
}

/// A row of Figure 4: size, then mean and std of IGAPS, hand-fast and the 10-module policy.
type Fig4Row = (usize, f64, f64, f64, f64, f64, f64);

/// Mean (± std over seeds) of each block of `block` episodes.
fn block_curve(runs: &[SeedRun], block: usize) -> Vec<(f64, f64, f64)> {
    let n = runs.iter().map(|r| r.rewards.len()).min().unwrap_or(0) / block;
    (0..n)
        .map(|b| {
            let per_seed: Vec<f64> =
                runs.iter().map(|r| r.rewards[b * block..(b + 1) * block].iter().sum::<f64>() / block as f64).collect();
            let (m, s) = mean_std(&per_seed);
            (((b + 1) * block) as f64, m, s)
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn report(
    ctx: &Ctx,
    free: &TableOne,
    sliding: &TableOne,
    t1: &str,
    ts: &str,
    q: (f64, f64),
    vc: &str,
    hand_rules: &str,
    learned: &str,
    best_seed: u64,
    notes: &Notes,
) -> String {
    let p = ctx.profile;
    let wall = ctx.started.elapsed().as_secs_f64();
    let threads = if ctx.threads == 0 { rayon::current_num_threads() } else { ctx.threads };
    let g = learner_stats(&free.gaps);
    let d = learner_stats(&free.dgaps);
    let (fast, _) = mean_std(&free.fast);
    let (shape, _) = mean_std(&free.shape);
    let igaps_stage = stage_stats(&free.igaps, 9).1;
    let mut r = String::new();
    let _ = writeln!(r, "# modlearn reproduction of Varshavskaya, Kaelbling & Rus (IROS 2004)\n");
    let _ = writeln!(
        r,
        "Made by `modlearn reproduce --profile {}` at commit `{}` in {:.0} s of wall time on this machine ({} thread{}). \
         Every number below except the paper's was computed in that run; a rerun with the same profile gives the same \
         numbers (only wall times differ). CSV files are in `data/` and `curves/`, plots in `plots/`, the resolved \
         configuration of every experiment in `configs/`.\n",
        p.name,
        git_commit(&ctx.out),
        wall,
        threads,
        if threads == 1 { "" } else { "s" }
    );
    let _ = writeln!(r, "## How our model stands in for the paper's\n");
    let _ = writeln!(
        r,
        "The paper does not state its episode length, learning rate, temperature or the exact motion rules. We use \
         SPEC v1: `T = 50` turns (the paper's rewards, 37.7 = 94%, imply an achievable reward of about 40, so its `T` was \
         probably 40), `α = {}` and `τ = {}` (the defaults, chosen by the sweep in `docs/learning-defaults.md`), random module order \
         every turn, sequential decision timing (a module observes just before it acts, as in the paper; every number \
         here uses it, none the `turn-start` timing of SPEC v2 section 6), and the `free` motion model (Moore-connected \"dots\" moving over their peers) as the headline, with \
         the `sliding`-squares model as its own section. Convergence is SPEC section 9's rule (blocks of 100 episodes, \
         a plateau of 10 blocks within ±2% of T); the paper's own rule is not stated. Percentages are of `T`.\n",
        LearnConfig::default().alpha,
        LearnConfig::default().tau
    );
    let _ = writeln!(
        r,
        "## Table I — 9 modules, `free` model ({} seeds for the learners, {} episodes each)\n",
        p.seeds, p.episodes
    );
    r.push_str(t1);
    let _ = writeln!(
        r,
        "\nQ-learning's oscillation: over the last 20% of each run the block means (100 episodes) spread with a standard \
         deviation of {:.2} and a range of {:.2} reward units on average per seed.\n",
        q.0, q.1
    );
    let _ = writeln!(
        r,
        "**Where we agree and differ.** {} The last IGAPS stage (6 → 9) converged after {} episodes on average against \
         {} for GAPS from θ = 0, {} (the paper: 90 against 10,000). Plain GAPS, the paper's algorithm, ends at {:.0}% of T \
         (the paper: 94%), {}; {}/{} seeds converged by SPEC's rule within {} episodes. DGAPS ends at {:.0}% ({}/{} \
         converged; the paper: 89%). The paper's `*` marks Q-learning's reward as not converged (it oscillated); ours \
         converged in {}/{} seeds by SPEC's rule, and the spread of its block means is given below.\n",
        if fast > shape {
            format!(
                "As in the paper, the fast hand-designed gait ({:.0}% of T) beats the shape-keeping one ({:.0}%; the paper's [2]: 33%).",
                percent_of_t(fast, 50),
                percent_of_t(shape, 50)
            )
        } else {
            format!(
                "Unlike the paper, the shape-keeping gait ({:.0}%) is not slower than the fast one ({:.0}%).",
                percent_of_t(shape, 50),
                percent_of_t(fast, 50)
            )
        },
        fmt_num(igaps_stage, 0),
        fmt_num(g.conv_mean, 0),
        if igaps_stage < g.conv_mean { "much faster, as in the paper" } else { "not faster, unlike the paper" },
        percent_of_t(g.reward_mean, 50),
        if g.reward_mean < 0.9 * fast {
            format!(
                "far below hand-fast's {:.0}%: with a constant `α` and no masking it settles on poorer gaits in our model",
                percent_of_t(fast, 50)
            )
        } else {
            "close to hand-fast, as in the paper".to_string()
        },
        g.converged,
        g.seeds,
        p.episodes,
        percent_of_t(d.reward_mean, 50),
        d.converged,
        d.seeds,
        learner_stats(&free.q).converged,
        free.q.len()
    );
    let best = learner_stats(&free.gaps_best);
    let dbest = learner_stats(&free.dgaps_best);
    let _ = writeln!(
        r,
        "With `--preset best` (reward baseline, action masking, a temperature schedule; `docs/learning.md`), GAPS ends at \
         {} ({:.0}% of hand-fast's {:.1}), {}/{} seeds converged after {} episodes on average, and DGAPS, still fully \
         distributed, at {} ({}/{} converged after {}).\n",
        fmt_num(best.reward_mean, 1),
        100.0 * best.reward_mean / fast,
        fast,
        best.converged,
        best.seeds,
        fmt_num(best.conv_mean, 0),
        fmt_num(dbest.reward_mean, 1),
        dbest.converged,
        dbest.seeds,
        fmt_num(dbest.conv_mean, 0)
    );
    let _ = writeln!(r, "![learning curves](plots/curves_free_9.png)\n");
    let _ = writeln!(r, "## Figure 2 — convergence time against robot size\n");
    let _ = writeln!(
        r,
        "Paper: \"a dramatic decrease in convergence time\" with incremental learning (its figure did not survive). \
         Ours: GAPS from θ = 0 at each size versus the IGAPS stage at that size (schedule 2, 3, 4, 6, 9); error bars are \
         one standard deviation over converged seeds. Data: `data/fig2_convergence_vs_modules_free.csv`.\n\n\
         ![Figure 2](plots/fig2_convergence_vs_modules_free.png)\n\n{}\n",
        notes.fig2
    );
    let _ = writeln!(r, "## Figure 3 — incremental convergence time per stage\n");
    let _ = writeln!(
        r,
        "Paper: once the robot is as large as the 8-cell neighbourhood, the incremental learner's convergence times \
         \"stay steadily low\". Ours: IGAPS with schedule 2, 3, …, {} ({} seeds, stage budget {}). \
         Data: `data/fig3_incremental_stages.csv`.\n\n![Figure 3](plots/fig3_incremental_stages.png)\n\n{}\n",
        p.largest, p.figure_seeds, p.stage_budget, notes.fig3
    );
    let _ = writeln!(r, "## Figure 4 — reward against robot size\n");
    let _ = writeln!(
        r,
        "Paper: rewards decrease with size because locomotion over a substrate of peers takes longer; the best \
         hand-designed policy does only as well as the learned one. Ours: the reward of each IGAPS stage (mean of its \
         last 1,000 episodes), hand-fast, and the IGAPS policy of the 10-module stage run unchanged at every size \
         ({} episodes each). Data: `data/fig4_reward_vs_modules.csv`.\n\n![Figure 4](plots/fig4_reward_vs_modules.png)\n\n{}\n",
        p.eval_episodes, notes.fig4
    );
    let _ = writeln!(r, "## Section V.C — obstacles\n");
    let _ = writeln!(
        r,
        "Paper: learning obstacle-free locomotion first and then adding obstacles \"does not work well\". Ours: the \
         course in `configs/obstacle-course.txt` (steps of height 1 and 2), ternary observations, GAPS, {} episodes per \
         phase, {} seeds.\n",
        p.obstacle_episodes,
        p.figure_seeds.max(2)
    );
    r.push_str(vc);
    let _ = writeln!(r, "\n{}\n\n![Section V.C](plots/sectionVC_obstacles.png)\n", notes.vc);
    let _ = writeln!(r, "## Table II — the best hand-designed rules (hand-fast, `free`)\n");
    let _ = writeln!(
        r,
        "Each rule: the acting module in the centre with its action's arrow; `x` occupied (module or ground), `.` empty, `?` either. First match wins; no match does NOP. See `docs/gaits.md`.\n\n```text\n{hand_rules}```\n"
    );
    let _ = writeln!(r, "## Table III — learned rules (best GAPS seed, {best_seed})\n");
    let _ = writeln!(
        r,
        "The 12 most visited observations whose most likely action is a move, with that action's probability and the observation's share of visits (`modlearn rules policies/best-gaps-free-9.json`).\n\n```text\n{learned}```\n"
    );
    let _ = writeln!(r, "## The `sliding` model ({} seeds)\n", sliding.gaps.len());
    r.push_str(ts);
    let _ = writeln!(
        r,
        "\nData: `data/table1_sliding.csv`.\n\n### Figure 2, `sliding`\n\n![Figure 2, sliding](plots/fig2_convergence_vs_modules_sliding.png)\n\n{}\n",
        notes.fig2_sliding
    );
    r
}
