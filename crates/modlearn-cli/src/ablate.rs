//! `modlearn ablate`: what each ingredient of `--preset best` is worth. For
//! every ingredient, (a) the preset without it (or, for an ingredient the
//! preset leaves out, with it) and (b) the paper's GAPS with only it; every
//! configuration over the same seeds, for each motion model. The DGAPS and
//! IGAPS rows take their own preset's communication and stage ingredients out
//! one at a time. Writes `ablation.md` and `ablation.csv`.

use crate::output::{mean_std, write_atomic};
use crate::train::{progress_bar, train_seeds};
use anyhow::{Context, Result};
use clap::Args;
use modlearn_gaits::Gait;
use modlearn_learn::SeedRun;
use modlearn_learn::stats;
use modlearn_learn::{
    Algo, BEST_BASELINE, BEST_IGAPS_BASELINE, BEST_SHARE_PARAMS, BEST_SHARE_REWARD, BEST_STAGE_SOFTEN, BEST_TAU_END,
    BEST_TAU_END_EPISODES, BEST_TAU_END_START, BEST_TAU_EPISODES, BEST_TAU_START, BaselinePer, Credit, Init, LastStage,
    LearnConfig, Mask, Normalize, Preset, StageEnd, StageRestart, WorldSpec, block_means,
};
use modlearn_run::ResolvedTrain;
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
    /// Also the IGAPS rows (its preset, without each of its own ingredients: stage options, offsets, β)
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub igaps: bool,
    /// IGAPS: robot sizes, strictly increasing, ending at --modules [default: 2,3,...,N]
    #[arg(long, value_delimiter = ',')]
    pub schedule: Option<Vec<usize>>,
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
    name: String,
    on: fn(&mut LearnConfig),
    off: fn(&mut LearnConfig),
    is_on: fn(&LearnConfig) -> bool,
}

/// The warm start's strength in the ablation: the one measured in
/// `docs/learning.md` (issue 11).
const WARM_STRENGTH: f64 = 2.0;

/// `12345` as `12,345`.
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Per-observation offsets on the run's baseline (`baseline_per =
/// observation-offset`; the pure per-observation baseline is far worse with
/// reward-to-go credit, `docs/learning.md`). They need a rate: the paper's
/// GAPS gets GAPS best's β (0.01); the presets keep their own.
fn observation_offsets() -> Ingredient {
    Ingredient {
        name: "baseline_per = observation-offset".into(),
        on: |c| {
            c.baseline_per = BaselinePer::ObservationOffset;
            if c.baseline == 0.0 {
                c.baseline = BEST_BASELINE;
            }
        },
        off: |c| c.baseline_per = BaselinePer::Run,
        is_on: |c| c.baseline_per == BaselinePer::ObservationOffset,
    }
}

fn gaps_ingredients() -> Vec<Ingredient> {
    vec![
        Ingredient {
            name: "mask = illegal".into(),
            on: |c| c.mask = Mask::Illegal,
            off: |c| c.mask = Mask::None,
            is_on: |c| c.mask == Mask::Illegal,
        },
        Ingredient {
            name: format!("baseline β = {BEST_BASELINE}"),
            on: |c| c.baseline = BEST_BASELINE,
            off: |c| c.baseline = 0.0,
            is_on: |c| c.baseline > 0.0,
        },
        observation_offsets(),
        Ingredient {
            name: "credit = to-go".into(),
            on: |c| c.credit = Credit::ToGo,
            off: |c| c.credit = Credit::Episode,
            is_on: |c| c.credit == Credit::ToGo,
        },
        Ingredient {
            name: format!("τ schedule {BEST_TAU_START} → 1 over {}", thousands(BEST_TAU_EPISODES)),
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
            name: format!(
                "late sharpening to τ = {BEST_TAU_END} (episodes {}–{})",
                thousands(BEST_TAU_END_START),
                thousands(BEST_TAU_END_START + BEST_TAU_END_EPISODES)
            ),
            on: |c| {
                c.tau_end = BEST_TAU_END;
                c.tau_end_start = BEST_TAU_END_START;
                c.tau_end_episodes = BEST_TAU_END_EPISODES;
            },
            off: |c| {
                c.tau_end = 0.0;
                c.tau_end_start = 0;
                c.tau_end_episodes = 0;
            },
            is_on: |c| c.tau_end > 0.0,
        },
        Ingredient {
            name: "α decay t0 = 5,000".into(),
            on: |c| c.alpha_decay = 5000,
            off: |c| c.alpha_decay = 0,
            is_on: |c| c.alpha_decay > 0,
        },
        Ingredient {
            name: "normalize = row".into(),
            on: |c| c.normalize = Normalize::Row,
            off: |c| c.normalize = Normalize::None,
            is_on: |c| c.normalize == Normalize::Row,
        },
        Ingredient {
            name: format!("warm start hand-fast × {WARM_STRENGTH}"),
            on: |c| {
                c.init = Init::HandFast;
                c.init_strength = WARM_STRENGTH;
            },
            off: |c| c.init = Init::Zero,
            is_on: |c| c.init != Init::Zero,
        },
    ]
}

fn dgaps_ingredients() -> Vec<Ingredient> {
    vec![
        Ingredient {
            name: "share_reward (gossip rounds)".into(),
            on: |c| c.share_reward = BEST_SHARE_REWARD,
            off: |c| c.share_reward = 0,
            is_on: |c| c.share_reward > 0,
        },
        Ingredient {
            name: "share_params (mixing μ)".into(),
            on: |c| c.share_params = BEST_SHARE_PARAMS,
            off: |c| c.share_params = 0.0,
            is_on: |c| c.share_params > 0.0,
        },
    ]
}

/// The ingredients of IGAPS's preset beyond GAPS best's (its stage options
/// and its baseline: offsets, β), whose GAPS ingredients are the GAPS rows'.
fn igaps_ingredients() -> Vec<Ingredient> {
    vec![
        Ingredient {
            name: "normalize = episode".into(),
            on: |c| c.normalize = Normalize::Episode,
            off: |c| c.normalize = Normalize::None,
            is_on: |c| c.normalize == Normalize::Episode,
        },
        Ingredient {
            name: "stage_end = learned".into(),
            on: |c| c.stage_end = StageEnd::Learned,
            off: |c| c.stage_end = StageEnd::Plateau,
            is_on: |c| c.stage_end == StageEnd::Learned,
        },
        Ingredient {
            name: "last_stage = run-on".into(),
            on: |c| c.last_stage = LastStage::RunOn,
            off: |c| c.last_stage = LastStage::Stop,
            is_on: |c| c.last_stage == LastStage::RunOn,
        },
        Ingredient {
            name: format!("stage_soften = {BEST_STAGE_SOFTEN}"),
            on: |c| c.stage_soften = BEST_STAGE_SOFTEN,
            off: |c| c.stage_soften = 1.0,
            is_on: |c| c.stage_soften < 1.0,
        },
        observation_offsets(),
        Ingredient {
            name: format!("baseline β = {BEST_IGAPS_BASELINE} (GAPS best: {BEST_BASELINE})"),
            on: |c| c.baseline = BEST_IGAPS_BASELINE,
            off: |c| c.baseline = BEST_BASELINE,
            is_on: |c| c.baseline == BEST_IGAPS_BASELINE,
        },
        Ingredient {
            name: "stage_restart = schedules".into(),
            on: |c| c.stage_restart = StageRestart::Schedules,
            off: |c| c.stage_restart = StageRestart::None,
            is_on: |c| c.stage_restart == StageRestart::Schedules,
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
    modlearn_run::default_world(motion, modules, turns)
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

/// [`first_reach`] of one run, counted from its first episode; for IGAPS
/// only the last stage's episodes count (a smaller robot's reward is not
/// this robot's), and only if that stage is the full robot's.
fn first_reach_run(run: &SeedRun, modules: usize, block: usize, target: f64) -> Option<u64> {
    let start = match run.stages.last() {
        None => 0,
        Some(s) if s.modules == modules => s.start_episode,
        Some(_) => return None,
    };
    let from = (start as usize).min(run.rewards.len());
    first_reach(&run.rewards[from..], block, target).map(|e| e + start)
}

fn median(xs: &[f64]) -> f64 {
    stats::median(xs).unwrap_or(f64::NAN)
}

/// The IQM of the seeds' final rewards with its 95% bootstrap interval (the
/// report's statistics, `docs/statistics.md`).
fn iqm_ci(finals: &[f64]) -> (f64, f64, f64) {
    let point = stats::iqm(finals).unwrap_or(f64::NAN);
    let iqm = |x: &[f64]| stats::iqm(x).unwrap_or(f64::NAN);
    let (lo, hi) = stats::stratified_bootstrap_ci(
        &[finals],
        iqm,
        stats::DEFAULT_BOOTSTRAP_REPS,
        stats::DEFAULT_CONFIDENCE,
        stats::DEFAULT_BOOTSTRAP_SEED,
    )
    .unwrap_or((f64::NAN, f64::NAN));
    (point, lo, hi)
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

/// `preset` with each ingredient switched the other way (`prefix − name`
/// or `prefix + name`), and, with `alone`, `alone` plus only it.
fn ingredient_rows(
    out: &mut Vec<(String, LearnConfig)>,
    prefix: &str,
    preset: &LearnConfig,
    alone: Option<&LearnConfig>,
    ingredients: &[Ingredient],
) {
    for ing in ingredients {
        let mut a = preset.clone();
        let label = if (ing.is_on)(preset) {
            (ing.off)(&mut a);
            format!("{prefix} − {}", ing.name)
        } else {
            (ing.on)(&mut a);
            format!("{prefix} + {}", ing.name)
        };
        out.push((label, a));
        if let Some(plain) = alone {
            let mut b = plain.clone();
            (ing.on)(&mut b);
            out.push((format!("paper + {} only", ing.name), b));
        }
    }
}

/// The rows of one motion model: `(label, config)`.
fn configurations(dgaps: bool, igaps: Option<&[usize]>) -> Vec<(String, LearnConfig)> {
    let plain = LearnConfig::default();
    let best = LearnConfig::preset(Preset::Best, Algo::Gaps);
    let mut out = vec![
        ("GAPS, paper (`--preset paper`)".to_string(), plain.clone()),
        ("GAPS, `--preset best`".to_string(), best.clone()),
    ];
    ingredient_rows(&mut out, "best", &best, Some(&plain), &gaps_ingredients());
    if dgaps {
        let dplain = LearnConfig { algo: Algo::Dgaps, ..LearnConfig::default() };
        let dbest = LearnConfig::preset(Preset::Best, Algo::Dgaps);
        out.push(("DGAPS, paper".to_string(), dplain));
        out.push(("DGAPS, `--preset best`".to_string(), dbest.clone()));
        ingredient_rows(&mut out, "DGAPS best", &dbest, None, &dgaps_ingredients());
    }
    if let Some(schedule) = igaps {
        let schedule = Some(schedule.to_vec());
        let iplain = LearnConfig { algo: Algo::Igaps, schedule: schedule.clone(), ..LearnConfig::default() };
        let ibest = LearnConfig { schedule, ..LearnConfig::preset(Preset::Best, Algo::Igaps) };
        out.push(("IGAPS, paper".to_string(), iplain));
        out.push(("IGAPS, `--preset best`".to_string(), ibest.clone()));
        ingredient_rows(&mut out, "IGAPS best", &ibest, None, &igaps_ingredients());
    }
    out
}

/// The median, over the seeds whose last IGAPS stage converged, of that
/// convergence counted from the run's first episode, and how many did.
fn last_stage_convergence(runs: &[SeedRun]) -> Option<(f64, usize)> {
    if runs.iter().all(|r| r.stages.is_empty()) {
        return None;
    }
    let cum: Vec<f64> = runs
        .iter()
        .filter_map(|r| r.stages.last().and_then(|s| s.cumulative_episodes_to_convergence))
        .map(|e| e as f64)
        .collect();
    let got = cum.len();
    Some((median(&cum), got))
}

/// One row's Markdown and CSV lines, and its seed-by-seed list if it is a preset.
fn row_lines(row: &Row, motion: MotionModel, modules: usize, hand: f64) -> (String, String, String) {
    let target = 0.95 * hand;
    let finals: Vec<f64> = row.runs.iter().map(|r| r.final_mean_reward).collect();
    let (fm, fs) = mean_std(&finals);
    let conv: Vec<f64> = row.runs.iter().filter_map(|r| r.episodes_to_convergence).map(|e| e as f64).collect();
    let (cm, cs) = mean_std(&conv);
    let reached = finals.iter().filter(|&&f| f >= target).count();
    let beat = finals.iter().filter(|&&f| f >= hand).count();
    let block = row.learn.convergence.block.max(1);
    let firsts: Vec<f64> =
        row.runs.iter().filter_map(|r| first_reach_run(r, modules, block, target)).map(|e| e as f64).collect();
    let got = firsts.len();
    let med = median(&firsts);
    let (iqm, iqm_lo, iqm_hi) = iqm_ci(&finals);
    let n = row.runs.len();
    let stage = last_stage_convergence(&row.runs);
    let stage_md = stage.map_or("–".to_string(), |(m, k)| format!("{} ({k}/{n})", fmt(m, 0)));
    let md = format!(
        "| {} | {} ± {} | {} [{}, {}] | {}% | {beat}/{n} | {}/{n} | {} ± {} | {stage_md} | {reached}/{n} | {} ({got}/{n}) | {:.0} |\n",
        row.name,
        fmt(fm, 2),
        fmt(fs, 2),
        fmt(iqm, 2),
        fmt(iqm_lo, 2),
        fmt(iqm_hi, 2),
        fmt(100.0 * fm / hand, 0),
        conv.len(),
        fmt(cm, 0),
        fmt(cs, 0),
        fmt(med, 0),
        row.wall
    );
    let csv = format!(
        "{},\"{}\",{n},{fm},{fs},{},{beat},{},{cm},{cs},{},{reached},{med},{},{iqm},{iqm_lo},{iqm_hi}\n",
        motion.name(),
        row.name.replace('"', "\"\""),
        100.0 * fm / hand,
        conv.len(),
        stage.map_or(String::new(), |(m, _)| m.to_string()),
        row.wall
    );
    let mut per_seed = String::new();
    if row.name.contains("--preset best") {
        let _ = writeln!(
            per_seed,
            "\n`{}`, {}: per seed (seed: `L`, episodes to convergence, first 95%)\n",
            motion.name(),
            row.name
        );
        for r in &row.runs {
            let conv = r.episodes_to_convergence.map_or("did not converge".to_string(), |e| e.to_string());
            let first = first_reach_run(r, modules, block, target).map_or("never".to_string(), |e| e.to_string());
            let _ = writeln!(per_seed, "- seed {}: {:.2}, {conv}, {first}", r.seed, r.final_mean_reward);
        }
    }
    (md, csv, per_seed)
}

pub fn main(args: AblateArgs) -> Result<()> {
    let started = Instant::now();
    modlearn_run::check_seeds(args.seeds)?;
    modlearn_run::check_threads(args.threads)?;
    anyhow::ensure!(args.seeds > 0 && args.episodes > 0, "--seeds and --episodes must be at least 1");
    modlearn_run::check_items("hand-fast episodes' rewards", args.eval_episodes as u64, 8)?;
    for &motion in &args.motion {
        let world = modlearn_sim::WorldConfig { motion, turns: args.turns, ..Default::default() };
        modlearn_run::check_default_world(&world, &[], args.modules, modlearn_sim::Pos::new(0, 0))?;
    }
    let schedule =
        args.igaps.then(|| args.schedule.clone().unwrap_or_else(|| LearnConfig::default().schedule_for(args.modules)));
    if let Some(s) = &schedule {
        // Refused before hours of GAPS rows, not after.
        let igaps = LearnConfig { algo: Algo::Igaps, schedule: Some(s.clone()), ..LearnConfig::default() };
        igaps.validate(args.modules, args.turns).context("--schedule")?;
    }
    let configs = configurations(args.dgaps, schedule.as_deref());
    let total = configs.len() * args.motion.len();
    let mut md = String::new();
    let mut csv = String::from(
        "motion,configuration,seeds,final_mean,final_std,percent_of_hand_fast,seeds_at_hand_fast,converged,conv_mean,conv_std,igaps_last_stage_cumulative_median,reached_95,first_95_median,wall_seconds,final_iqm,final_iqm_ci_low,final_iqm_ci_high\n",
    );
    let quick = if args.seeds < 10 {
        format!(" **A quick look: {} seed(s), fewer than the 10 a learning claim needs.**", args.seeds)
    } else {
        String::new()
    };
    let igaps_note = schedule.as_ref().map_or(String::new(), |s| {
        let sizes: Vec<String> = s.iter().map(|n| n.to_string()).collect();
        format!(
            " IGAPS rows: schedule {}; \"last stage\" is the median, over the seeds whose last stage \
             converged (online rule), of that convergence counted from the run's first episode.",
            sizes.join(",")
        )
    });
    let _ = writeln!(
        md,
        "# Ablation of `--preset best`\n\n{} modules, T = {}, {} episodes per seed, seeds 1–{}.{quick} \
         Final reward: SPEC section 9's `L` (mean of the last 10 blocks of 100 episodes), \
         mean ± sample std over the seeds, and its interquartile mean with a 95% bootstrap interval \
         (`docs/statistics.md`). \"≥ hand-fast\": seeds whose `L` ≥ hand-fast's mean. \
         Episodes to convergence: mean ± std over the \
         converged seeds. \"95%\": seeds whose `L` ≥ 0.95 × hand-fast; \"first 95%\": median \
         over the seeds that got there of the first block of 100 episodes whose mean ≥ \
         0.95 × hand-fast (its last episode; IGAPS: in its last stage, counted from the run's first episode).{igaps_note}\n",
        args.modules, args.turns, args.episodes, args.seeds
    );
    let mut k = 0;
    let mut per_seed = String::new();
    for &motion in &args.motion {
        let spec = world_spec(motion, args.modules, args.turns);
        let hand = hand_fast_reward(motion, args.modules, args.turns, args.eval_episodes)?;
        let _ = writeln!(
            md,
            "## `{}` model (hand-fast: {:.2}, 95% = {:.2})\n\n| configuration | final reward | IQM [95% CI] | % of hand-fast | ≥ hand-fast | converged | episodes to convergence | last stage | `L` ≥ 95% | first 95% (median) | wall s |\n|---|---|---|---|---|---|---|---|---|---|---|",
            motion.name(),
            hand,
            0.95 * hand
        );
        for (name, learn) in &configs {
            k += 1;
            let row = train(&args, &spec, name, learn, (k, total), started)?;
            let (m, c, p) = row_lines(&row, motion, args.modules, hand);
            md.push_str(&m);
            csv.push_str(&c);
            per_seed.push_str(&p);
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
