//! Limits, not crashes (`docs/limits.md`): the memory a command may use
//! (`--max-memory`, else `MODLEARN_MAX_MEMORY`, else the machine's available
//! memory), the checks every command makes on user numbers before it
//! allocates, input files read within the limit, and file-size signals
//! turned into errors.

use anyhow::{Context, Result, bail};
use modlearn_learn::limits::{Footprint, MemoryBudget, check_budget, format_bytes};
use modlearn_sim::limits as sim_limits;
use modlearn_sim::{Pos, SetupError, WorldConfig};
use std::io::Read;
use std::path::Path;
use std::sync::OnceLock;

/// The most seeds one run takes (each keeps its reward history and policy).
pub const MAX_SEEDS: usize = 1_000_000;
/// The most worker threads a command starts.
pub const MAX_THREADS: usize = 1024;
/// The limit when neither `--max-memory`, `MODLEARN_MAX_MEMORY` nor
/// `/proc/meminfo` says one.
pub const FALLBACK_MEMORY: u64 = 8 << 30;

static MAX_MEMORY: OnceLock<Option<u64>> = OnceLock::new();

/// Records `--max-memory` (once, at start-up).
pub fn set_max_memory(bytes: Option<u64>) {
    let _ = MAX_MEMORY.set(bytes);
}

/// Makes a write past the file-size limit (`ulimit -f`) fail with an error
/// (EFBIG) instead of killing the process with SIGXFSZ, so that the command
/// says which file it could not write and the previous files stay.
pub fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_IGN at start-up, before
    // any thread exists, has no other effect.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// Parses a size: `8G`, `512MiB`, `1.5GB`, `100000` (bytes); K, M, G, T
/// are powers of 1024 with or without `i`/`B`.
pub fn parse_size(s: &str) -> Result<u64, String> {
    modlearn_learn::limits::parse_size(s)
        .ok_or_else(|| format!("`{s}` is not a size (write e.g. 8G, 512M, 1.5GiB or a number of bytes)"))
}

/// `MemAvailable` of `/proc/meminfo`, in bytes.
fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The memory this command may use, and where the number came from.
pub fn budget() -> MemoryBudget {
    if let Some(Some(bytes)) = MAX_MEMORY.get() {
        return MemoryBudget { bytes: *bytes, source: "--max-memory".into() };
    }
    if let Ok(v) = std::env::var("MODLEARN_MAX_MEMORY")
        && let Ok(bytes) = parse_size(&v)
    {
        return MemoryBudget { bytes, source: "MODLEARN_MAX_MEMORY".into() };
    }
    match mem_available() {
        Some(bytes) => MemoryBudget { bytes, source: "the available memory, MemAvailable in /proc/meminfo".into() },
        None => {
            MemoryBudget { bytes: FALLBACK_MEMORY, source: "the default limit; /proc/meminfo is unreadable".into() }
        }
    }
}

/// Refuses `footprint` (of `what`, e.g. "this run") if it exceeds the budget.
pub fn check(what: &str, footprint: &Footprint) -> Result<()> {
    check_budget(footprint, &budget()).map_err(|e| {
        anyhow::anyhow!(
            "{what}: {e}; make it smaller, or raise the limit with --max-memory SIZE (e.g. --max-memory 64G)"
        )
    })
}

/// Refuses a world of the SPEC default shape of `n` modules at `origin`
/// that is past the simulator's caps or the memory limit, before the shape
/// is built.
pub fn check_default_world(config: &WorldConfig, obstacles: &[Pos], n: usize, origin: Pos) -> Result<()> {
    sim_limits::check_world(config, obstacles, &[])?;
    if n > sim_limits::MAX_MODULES {
        bail!(SetupError::TooManyModules { modules: n, max: sim_limits::MAX_MODULES });
    }
    let bytes = sim_limits::world_bytes_in(config, obstacles, sim_limits::RobotBox::of_default_shape(n, origin));
    check_world_bytes(config, n, bytes)
}

/// Refuses a world past the simulator's caps or the memory limit.
pub fn check_world(config: &WorldConfig, obstacles: &[Pos], shape: &[Pos]) -> Result<()> {
    sim_limits::check_world(config, obstacles, shape)?;
    check_world_bytes(config, shape.len(), sim_limits::world_bytes(config, obstacles, shape))
}

fn check_world_bytes(config: &WorldConfig, n: usize, bytes: u64) -> Result<()> {
    let mut f = Footprint::default();
    f.add(format!("a world of {n} modules and T = {} turns, at most", config.turns), bytes);
    check("the world", &f)
}

/// Refuses to record the trace of an episode of `world` (`run --trace`,
/// `show`) past the memory limit: its text, and its parsed steps for `show`.
pub fn check_trace(world: &modlearn_sim::World) -> Result<()> {
    let c = world.config();
    let bytes = sim_limits::trace_bytes(world.len(), world.obstacles().len(), c.turns);
    let mut f = Footprint::default();
    f.add(format!("the trace of {} module-actions", (world.len() as u64).saturating_mul(c.turns as u64)), bytes);
    f.add("its parsed steps and frames", bytes / 2);
    check("the episode's trace", &f)
}

/// Refuses a training run whose threads, seeds or memory are past the limits.
pub fn check_run(cfg: &crate::train::ResolvedTrain) -> Result<()> {
    check_threads(cfg.run.threads)?;
    check_seeds(cfg.run.seeds.len() as u64)?;
    let workers = match cfg.run.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        t => t,
    };
    let seeds = cfg.run.seeds.len();
    let f = modlearn_learn::limits::run_footprint(&cfg.spec, &cfg.learn, cfg.run.episodes, seeds, workers);
    check(&format!("training {seeds} seed(s) of {} episodes", cfg.run.episodes), &f)
}

/// Refuses a count of seeds past [`MAX_SEEDS`].
pub fn check_seeds(count: u64) -> Result<()> {
    if count > MAX_SEEDS as u64 {
        bail!("{count} seeds is more than the limit of {MAX_SEEDS} seeds per run (each keeps its rewards and policy)");
    }
    Ok(())
}

/// Refuses a thread count past [`MAX_THREADS`].
pub fn check_threads(threads: usize) -> Result<()> {
    if threads > MAX_THREADS {
        bail!("--threads {threads} is more than the limit of {MAX_THREADS} worker threads");
    }
    Ok(())
}

/// Refuses `count` items of `bytes_each` (e.g. the rewards of `--episodes`) past the budget.
pub fn check_items(what: &str, count: u64, bytes_each: u64) -> Result<()> {
    let mut f = Footprint::default();
    f.add(format!("{count} {what}"), count.saturating_mul(bytes_each));
    check(&format!("{count} {what}"), &f)
}

/// The most a command reads from a file that is not a regular file (a pipe,
/// a device), whose size cannot be known before reading.
pub const MAX_STREAM_BYTES: u64 = 64 << 20;

/// Reads a text file of `what` (a scenario, a policy, a trace, a config),
/// refusing one larger than a quarter of the memory budget (its text and
/// what it parses into must fit; a pipe or a device, at most
/// [`MAX_STREAM_BYTES`]) and naming the file in every error.
pub fn read_text(path: &Path, what: &str) -> Result<String> {
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {what} {}", path.display()))?;
    let regular = file.metadata().map(|m| m.is_file()).unwrap_or(false);
    let limit = if regular { budget().bytes / 4 } else { (budget().bytes / 4).min(MAX_STREAM_BYTES) };
    if regular && file.metadata().is_ok_and(|m| m.len() > limit) {
        bail!(
            "{what} {} is larger than {}, a quarter of the memory limit ({}); raise it with --max-memory SIZE",
            path.display(),
            format_bytes(limit),
            format_bytes(budget().bytes)
        );
    }
    let mut text = String::new();
    file.take(limit.saturating_add(1))
        .read_to_string(&mut text)
        .with_context(|| format!("cannot read {what} {}", path.display()))?;
    if text.len() as u64 > limit {
        bail!(
            "{what} {} holds more than {} (not a regular file, or growing); a file of it would be read up to a quarter of the memory limit ({})",
            path.display(),
            format_bytes(limit),
            format_bytes(budget().bytes)
        );
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("8G"), Ok(8 << 30));
        assert_eq!(parse_size("512MiB"), Ok(512 << 20));
        assert_eq!(parse_size("1.5gb"), Ok(3 << 29));
        assert_eq!(parse_size("1000"), Ok(1000));
        assert!(parse_size("-1G").is_err() && parse_size("lots").is_err() && parse_size("0").is_err());
        assert!(parse_size("1e30").is_err() && parse_size("99999999999P").is_err());
    }
}
