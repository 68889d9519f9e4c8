//! `modlearn train`: learn a controller over one or many seeds, in parallel,
//! with checkpoints, resume, and results written atomically into `--out DIR`.
//! The flags are parsed here ([`args`]); what they mean is resolved, and
//! the seeds are run, by `modlearn-run`; the files are written here
//! ([`results`], `crate::checkpoint`).

mod args;
mod results;

pub use args::{Seeds, TrainArgs, parse_seeds};
pub use results::{curve_csv, write_results};

use crate::checkpoint::RunFolder;
use crate::output::write_atomic;
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use modlearn_learn::SeedRun;
use modlearn_run::{ResolvedTrain, SeedLoop, SeedWatcher, load_toml, relative_to, summary_json};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C: every seed writes a checkpoint at its next block and stops.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// A progress bar of episodes over all seeds (hidden when quiet or when
/// stderr is not a terminal).
pub fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::new(total);
    if quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {human_pos}/{human_len} episodes (eta {eta}) {msg}")
            .expect("template")
            .progress_chars("=> "),
    );
    bar
}

/// The progress bar as the seed loop's watcher; where the bar is hidden
/// because stderr is not a terminal (a log, a batch job) and the run is not
/// quiet, a line every [`LOG_EVERY`] instead.
struct Bar<'a> {
    bar: &'a ProgressBar,
    /// When the last line was written, if lines are written.
    lines: Option<std::sync::Mutex<std::time::Instant>>,
}

/// How often a run logs its progress when stderr is not a terminal.
const LOG_EVERY: std::time::Duration = std::time::Duration::from_secs(10);

impl SeedWatcher for Bar<'_> {
    fn advanced(&self, seed: u64, episodes: u64, mean: Option<f64>) {
        self.bar.inc(episodes);
        if let Some(m) = mean {
            self.bar.set_message(format!("seed {seed}: block mean reward {m:.2}"));
        }
        if let (Some(last), Some(m)) = (&self.lines, mean) {
            let mut last = last.lock().unwrap_or_else(|e| e.into_inner());
            if last.elapsed() >= LOG_EVERY {
                *last = std::time::Instant::now();
                let (done, total) = (self.bar.position(), self.bar.length().unwrap_or(0).max(1));
                eprintln!(
                    "{done}/{total} episodes ({:.0}%), seed {seed}: block mean reward {m:.2}",
                    100.0 * done as f64 / total as f64
                );
            }
        }
    }
}

/// Runs every seed (in parallel), resuming from checkpoints in `dir` where they
/// exist and writing new ones there (no checkpoints without a `dir`).
pub fn train_seeds(
    cfg: &ResolvedTrain,
    dir: Option<&Path>,
    bar: ProgressBar,
    stop_after: Option<u64>,
) -> Result<Option<Vec<SeedRun>>> {
    train_seeds_logged(cfg, dir, bar, stop_after, false)
}

/// [`train_seeds`]; `log`: a progress line every [`LOG_EVERY`] where the bar is hidden.
fn train_seeds_logged(
    cfg: &ResolvedTrain,
    dir: Option<&Path>,
    bar: ProgressBar,
    stop_after: Option<u64>,
    log: bool,
) -> Result<Option<Vec<SeedRun>>> {
    let folder = dir.map(RunFolder::new);
    let lines = (log && bar.is_hidden()).then(|| std::sync::Mutex::new(std::time::Instant::now()));
    let seeds = SeedLoop {
        store: folder.as_ref().map(|f| f as &dyn modlearn_run::CheckpointStore),
        watcher: &Bar { bar: &bar, lines },
        stop: &STOP,
        stop_after,
    };
    let runs = seeds.run(cfg);
    bar.finish_and_clear();
    runs
}

pub fn main(args: TrainArgs) -> Result<()> {
    let (cfg, dir) = match &args.resume {
        Some(dir) => {
            let given = args.settings_given();
            if !given.is_empty() {
                bail!(
                    "--resume continues the run exactly as it was configured; it takes no {} (only --threads and --quiet)",
                    given.join(", ")
                );
            }
            let mut cfg: ResolvedTrain = load_toml(&dir.join("config.toml"))
                .with_context(|| format!("{} holds no run to resume", dir.display()))?;
            if let Some(t) = args.threads {
                // The thread count never changes results.
                cfg.run.threads = t;
            }
            (cfg, dir.clone())
        }
        None => {
            let mut cfg = args.request().resolve()?;
            let dir = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("results/train-{}", cfg.learn.algo)));
            // config.toml names its scenarios relative to its own folder.
            cfg.world.scenario = cfg.world.scenario.iter().map(|p| relative_to(p, &dir)).collect();
            if dir.join("config.toml").exists() {
                bail!(
                    "{} already holds a run: continue it with `modlearn train --resume {}`, or choose another --out",
                    dir.display(),
                    dir.display()
                );
            }
            modlearn_run::check_run(&cfg)?;
            // A start policy that does not fit is refused before anything is written.
            cfg.start_policy()?;
            write_atomic(&dir.join("config.toml"), toml::to_string(&cfg)?.as_bytes())?;
            (cfg, dir)
        }
    };
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: writing checkpoints (Ctrl-C again to quit at once)");
    });
    let runs = train_seeds_logged(
        &cfg,
        Some(&dir),
        progress_bar(cfg.run.episodes.saturating_mul(cfg.run.seeds.len() as u64), args.quiet),
        args.stop_after,
        !args.quiet,
    )?;
    let Some(runs) = runs else {
        eprintln!("stopped; continue with `modlearn train --resume {}`", dir.display());
        std::process::exit(130);
    };
    write_results(&cfg, &dir, &runs)?;
    let summary = summary_json(&cfg, &runs);
    let agg = &summary["aggregate"];
    let (mean, percent) =
        (agg["final_mean_reward"].as_f64().unwrap_or_default(), agg["percent_of_t"].as_f64().unwrap_or_default());
    let reward = match agg["final_std_reward"].as_f64() {
        Some(s) => format!("{mean:.2} ± {s:.2} ({percent:.1}% of T)"),
        None => format!("{mean:.2} ({percent:.1}% of T; one seed, so no spread)"),
    };
    println!(
        "{} {} seed(s), {} timing: {}/{} converged; final reward {reward}; results in {}",
        cfg.learn.algo,
        runs.len(),
        cfg.spec.config.timing,
        agg["converged"],
        runs.len(),
        dir.display()
    );
    Ok(())
}
