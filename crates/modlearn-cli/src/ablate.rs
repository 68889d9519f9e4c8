//! `modlearn ablate`: what each ingredient of `--preset best` is worth. For
//! every ingredient, (a) the preset without it (or, for an ingredient the
//! preset leaves out, with it) and (b) the paper's GAPS with only it; every
//! configuration over the same seeds, for each motion model. Writes
//! `ablation.md` and `ablation.csv`.

use crate::output::{mean_std, write_atomic};
use crate::train::{ResolvedTrain, SeedRun, progress_bar, train_seeds};
use anyhow::{Context, Result};
use clap::Args;
use modlearn_gaits::Gait;
use modlearn_learn::{
    Algo, BEST_BASELINE, BEST_SHARE_PARAMS, BEST_SHARE_REWARD, BEST_TAU_EPISODES, BEST_TAU_START, LearnConfig, Mask,
    Normalize, Preset, WorldSpec, block_means,
};
use modlearn_sim::{MotionModel, ObservationMode, rng_from_seed};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Flags of `modlearn ablate`.
#[derive(Args, Debug)]
pub struct AblateArgs {
    /// Seeds per configuration (1..=S)
    #[arg(long, default_value_t = 10)]
    pub seeds: u64,
    /// Episodes per seed
    #[arg(long, short = 'k', default_value_t = 20_000)]
    pub episodes: u64,
    /// Robot size
    #[arg(long, default_value_t = 9)]
    pub modules: usize,
    /// Turns per episode T
    #[arg(long, default_value_t = 50)]
    pub turns: u32,
    /// Motion models to ablate, comma-separated
    #[arg(long, value_delimiter = ',', default_value = "free,sliding")]
    pub motion: Vec<MotionModel>,
    /// Also the DGAPS rows (its preset, without each communication ingredient)
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub dgaps: bool,
    /// Worker threads for the seeds (0 = one per core)
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Episodes of the hand-fast evaluation
    #[arg(long, default_value_t = 1000)]
    pub eval_episodes: usize,
    /// Output folder
    #[arg(long, default_value = "results/ablate")]
    pub out: PathBuf,
    /// No progress bars
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// One ingredient: how to switch it on (as the preset has it, or as
/// measured when the preset leaves it out) and off (the paper's value).
struct Ingredient {
    name: &'static str,
    on: fn(&mut LearnConfig),
    off: fn(&mut LearnConfig),
    is_on: fn(&LearnConfig) -> bool,
}

fn gaps_ingredients() -> Vec<Ingredient> {
    vec![
        Ingredient {
            name: "mask = illegal",
            on: |c| c.mask = Mask::Illegal,
            off: |c| c.mask = Mask::None,
            is_on: |c| c.mask == Mask::Illegal,
        },
        Ingredient {
            name: "baseline β = 0.01",
            on: |c| c.baseline = BEST_BASELINE,
            off: |c| c.baseline = 0.0,
            is_on: |c| c.baseline > 0.0,
        },
        Ingredient {
            name: "τ schedule 2 → 1 over 5,000",
            on: |c| {
                c.tau_start = BEST_TAU_START;
                c.tau_episodes = BEST_TAU_EPISODES;
            },
            off: |c| {
                c.tau_start = 0.0;
                c.tau_episodes = 0;
            },
            is_on: |c| c.tau_start > 0.0,
        },
        Ingredient {
            name: "α decay t0 = 5,000",
            on: |c| c.alpha_decay = 5000,
            off: |c| c.alpha_decay = 0,
            is_on: |c| c.alpha_decay > 0,
        },
        Ingredient {
            name: "normalize = row",
            on: |c| c.normalize = Normalize::Row,
            off: |c| c.normalize = Normalize::None,
            is_on: |c| c.normalize == Normalize::Row,
        },
    ]
}

fn dgaps_ingredients() -> Vec<Ingredient> {
    vec![
        Ingredient {
            name: "share_reward (gossip rounds)",
            on: |c| c.share_reward = BEST_SHARE_REWARD,
            off: |c| c.share_reward = 0,
            is_on: |c| c.share_reward > 0,
        },
        Ingredient {
            name: "share_params (mixing μ)",
            on: |c| c.share_params = BEST_SHARE_PARAMS,
            off: |c| c.share_params = 0.0,
            is_on: |c| c.share_params > 0.0,
        },
    ]
}

/// One row's figures.
struct Row {
    name: String,
    learn: LearnConfig,
    runs: Vec<SeedRun>,
    wall: f64,
}

fn world_spec(motion: MotionModel, modules: usize, turns: u32) -> WorldSpec {
    crate::train::default_world(motion, modules, turns)
}

/// The mean reward of `hand-fast` over `episodes` episodes (seed 1).
pub fn hand_fast_reward(motion: MotionModel, modules: usize, turns: u32, episodes: usize) -> Result<f64> {
    let mut world = world_spec(motion, modules, turns).build(None)?;
    let mut table = Gait::HandFast.table(motion, ObservationMode::Binary);
    let mut rng = rng_from_seed(1);
    let total: f64 = (0..episodes).map(|_| world.run_episode(&mut table, &mut rng, &mut ()).reward).sum();
    Ok(total / episodes.max(1) as f64)
}

/// The first episode count at which a block of `block` episodes has a mean
/// of at least `target` (the end of that block), if any.
pub fn first_reach(rewards: &[f64], block: usize, target: f64) -> Option<u64> {
    block_means(rewards, block).iter().position(|&b| b >= target).map(|i| ((i + 1) * block) as u64)
}

fn median(xs: &mut [f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 { xs[n / 2] } else { (xs[n / 2 - 1] + xs[n / 2]) / 2.0 }
}

fn fmt(x: f64, digits: usize) -> String {
    if x.is_finite() { format!("{x:.digits$}") } else { "–".to_string() }
}

fn train(
    args: &AblateArgs,
    spec: &WorldSpec,
    name: &str,
    learn: &LearnConfig,
    progress: (usize, usize),
    started: Instant,
) -> Result<Row> {
    if !args.quiet {
        eprintln!(
            "[{}/{}] {:>5.0}s {} {name}",
            progress.0,
            progress.1,
            started.elapsed().as_secs_f64(),
            spec.config.motion.name()
        );
    }
    let cfg = ResolvedTrain::of(spec, learn, (1..=args.seeds).collect(), args.episodes, args.threads)?;
    let learn = cfg.learn.clone();
    let t = Instant::now();
    let bar = progress_bar(args.episodes.saturating_mul(args.seeds), args.quiet);
    let mut runs = train_seeds(&cfg, None, bar, None)?.context("interrupted")?;
    for r in &mut runs {
        r.policy = None;
    }
    Ok(Row { name: name.to_string(), learn, runs, wall: t.elapsed().as_secs_f64() })
}

/// The rows of one motion model: `(label, config)`.
fn configurations(dgaps: bool) -> Vec<(String, LearnConfig)> {
    let plain = LearnConfig::default();
    let best = LearnConfig::preset(Preset::Best, Algo::Gaps);
    let mut out = vec![
        ("GAPS, paper (`--preset paper`)".to_string(), plain.clone()),
        ("GAPS, `--preset best`".to_string(), best.clone()),
    ];
    for ing in gaps_ingredients() {
        let mut a = best.clone();
        let label = if (ing.is_on)(&best) {
            (ing.off)(&mut a);
            format!("best − {}", ing.name)
        } else {
            (ing.on)(&mut a);
            format!("best + {}", ing.name)
        };
        out.push((label, a));
        let mut b = plain.clone();
        (ing.on)(&mut b);
        out.push((format!("paper + {} only", ing.name), b));
    }
    if dgaps {
        let dplain = LearnConfig { algo: Algo::Dgaps, ..LearnConfig::default() };
        let dbest = LearnConfig::preset(Preset::Best, Algo::Dgaps);
        out.push(("DGAPS, paper".to_string(), dplain));
        out.push(("DGAPS, `--preset best`".to_string(), dbest.clone()));
        for ing in dgaps_ingredients() {
            let mut a = dbest.clone();
            let label = if (ing.is_on)(&dbest) {
                (ing.off)(&mut a);
                format!("DGAPS best − {}", ing.name)
            } else {
                (ing.on)(&mut a);
                format!("DGAPS best + {}", ing.name)
            };
            out.push((label, a));
        }
    }
    out
}

pub fn main(args: AblateArgs) -> Result<()> {
    let started = Instant::now();
    crate::limits::check_seeds(args.seeds)?;
    crate::limits::check_threads(args.threads)?;
    anyhow::ensure!(args.seeds > 0 && args.episodes > 0, "--seeds and --episodes must be at least 1");
    crate::limits::check_items("hand-fast episodes' rewards", args.eval_episodes as u64, 8)?;
    for &motion in &args.motion {
        let world = modlearn_sim::WorldConfig { motion, turns: args.turns, ..Default::default() };
        crate::limits::check_default_world(&world, &[], args.modules, modlearn_sim::Pos::new(0, 0))?;
    }
    let configs = configurations(args.dgaps);
    let total = configs.len() * args.motion.len();
    let mut md = String::new();
    let mut csv = String::from(
        "motion,configuration,seeds,final_mean,final_std,percent_of_hand_fast,converged,conv_mean,conv_std,reached_95,first_95_median,wall_seconds\n",
    );
    let _ = writeln!(
        md,
        "# Ablation of `--preset best`\n\n{} modules, T = {}, {} episodes per seed, seeds 1–{}. \
         Final reward: SPEC section 9's `L` (mean of the last 10 blocks of 100 episodes), \
         mean ± sample std over the seeds. Episodes to convergence: mean ± std over the \
         converged seeds. \"95%\": seeds whose `L` ≥ 0.95 × hand-fast; \"first 95%\": median \
         over the seeds that got there of the first block of 100 episodes whose mean ≥ \
         0.95 × hand-fast (its last episode).\n",
        args.modules, args.turns, args.episodes, args.seeds
    );
    let mut k = 0;
    let mut per_seed = String::new();
    for &motion in &args.motion {
        let spec = world_spec(motion, args.modules, args.turns);
        let hand = hand_fast_reward(motion, args.modules, args.turns, args.eval_episodes)?;
        let target = 0.95 * hand;
        let _ = writeln!(
            md,
            "## `{}` model (hand-fast: {:.2}, 95% = {:.2})\n\n| configuration | final reward | % of hand-fast | converged | episodes to convergence | `L` ≥ 95% | first 95% (median) | wall s |\n|---|---|---|---|---|---|---|---|",
            motion.name(),
            hand,
            target
        );
        for (name, learn) in &configs {
            k += 1;
            let row = train(&args, &spec, name, learn, (k, total), started)?;
            let finals: Vec<f64> = row.runs.iter().map(|r| r.final_mean_reward).collect();
            let (fm, fs) = mean_std(&finals);
            let conv: Vec<f64> = row.runs.iter().filter_map(|r| r.episodes_to_convergence).map(|e| e as f64).collect();
            let (cm, cs) = mean_std(&conv);
            let reached = finals.iter().filter(|&&f| f >= target).count();
            let block = row.learn.convergence.block.max(1);
            let mut firsts: Vec<f64> =
                row.runs.iter().filter_map(|r| first_reach(&r.rewards, block, target)).map(|e| e as f64).collect();
            let got = firsts.len();
            let med = median(&mut firsts);
            let n = row.runs.len();
            let _ = writeln!(
                md,
                "| {} | {} ± {} | {}% | {}/{n} | {} ± {} | {reached}/{n} | {} ({got}/{n}) | {:.0} |",
                row.name,
                fmt(fm, 2),
                fmt(fs, 2),
                fmt(100.0 * fm / hand, 0),
                conv.len(),
                fmt(cm, 0),
                fmt(cs, 0),
                fmt(med, 0),
                row.wall
            );
            if row.name.contains("--preset best") {
                let _ = writeln!(
                    per_seed,
                    "\n`{}`, {}: per seed (seed: `L`, episodes to convergence, first 95%)\n",
                    motion.name(),
                    row.name
                );
                for r in &row.runs {
                    let conv = r.episodes_to_convergence.map_or("did not converge".to_string(), |e| e.to_string());
                    let first = first_reach(&r.rewards, block, target).map_or("never".to_string(), |e| e.to_string());
                    let _ = writeln!(per_seed, "- seed {}: {:.2}, {conv}, {first}", r.seed, r.final_mean_reward);
                }
            }
            let _ = writeln!(
                csv,
                "{},\"{}\",{n},{fm},{fs},{},{},{cm},{cs},{reached},{med},{}",
                motion.name(),
                row.name.replace('"', "\"\""),
                100.0 * fm / hand,
                conv.len(),
                row.wall
            );
        }
        md.push('\n');
    }
    if !per_seed.is_empty() {
        let _ = writeln!(md, "## The presets, seed by seed\n{per_seed}");
    }
    let _ = writeln!(md, "Total wall time: {:.0} s.", started.elapsed().as_secs_f64());
    write_atomic(&args.out.join("ablation.md"), md.as_bytes())?;
    write_atomic(&args.out.join("ablation.csv"), csv.as_bytes())?;
    print!("{md}");
    Ok(())
}
