//! Limits, not crashes, as the `modlearn` command has them
//! (crates/modlearn-cli/src/limits.rs, docs/limits.md): sizes past the
//! simulator's caps or estimated to need more memory than the limit are
//! refused with `ValueError` before anything is allocated. The limit is the
//! `MODLEARN_MAX_MEMORY` environment variable (e.g. `8G`), else the machine's
//! available memory (`MemAvailable` in /proc/meminfo), else 8 GiB.

use modlearn_learn::limits::{Footprint, MemoryBudget, check_budget, parse_size};
use modlearn_sim::limits as sim_limits;
use modlearn_sim::{Pos, World, WorldConfig};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The most seeds one `train` call takes (as the CLI).
pub const MAX_SEEDS: usize = 1_000_000;
/// The most worker threads (as the CLI).
pub const MAX_THREADS: usize = 1024;

/// The memory limit, and where it came from.
pub fn budget() -> MemoryBudget {
    if let Ok(v) = std::env::var("MODLEARN_MAX_MEMORY")
        && let Some(bytes) = parse_size(&v)
    {
        return MemoryBudget { bytes, source: "MODLEARN_MAX_MEMORY".into() };
    }
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        let line = t.lines().find(|l| l.starts_with("MemAvailable:"))?.to_string();
        line.split_whitespace().nth(1)?.parse::<u64>().ok()?.checked_mul(1024)
    });
    match available {
        Some(bytes) => MemoryBudget { bytes, source: "the available memory, MemAvailable in /proc/meminfo".into() },
        None => MemoryBudget { bytes: 8 << 30, source: "the default limit; /proc/meminfo is unreadable".into() },
    }
}

/// Refuses `footprint` (of `what`) past the limit, with `ValueError`.
pub fn check(what: &str, footprint: &Footprint) -> PyResult<()> {
    check_budget(footprint, &budget()).map_err(|e| {
        PyValueError::new_err(format!(
            "{what}: {e}; make it smaller, or raise the limit with the MODLEARN_MAX_MEMORY environment variable (e.g. 64G)"
        ))
    })
}

fn world_bytes(config: &WorldConfig, n: usize, bytes: u64) -> PyResult<()> {
    let mut f = Footprint::default();
    f.add(format!("a world of {n} modules and T = {} turns, at most", config.turns), bytes);
    check("the world", &f)
}

/// Refuses a world of the default shape of `n` modules before it is built.
pub fn check_default_world(config: &WorldConfig, obstacles: &[Pos], n: usize, origin: Pos) -> PyResult<()> {
    let err = |e: modlearn_sim::SetupError| PyValueError::new_err(e.to_string());
    sim_limits::check_world(config, obstacles, &[]).map_err(err)?;
    if n > sim_limits::MAX_MODULES {
        return Err(err(modlearn_sim::SetupError::TooManyModules { modules: n, max: sim_limits::MAX_MODULES }));
    }
    let bytes = sim_limits::world_bytes_in(config, obstacles, sim_limits::RobotBox::of_default_shape(n, origin));
    world_bytes(config, n, bytes)
}

/// Refuses a world past the caps or the memory limit.
pub fn check_world(config: &WorldConfig, obstacles: &[Pos], shape: &[Pos]) -> PyResult<()> {
    sim_limits::check_world(config, obstacles, shape).map_err(|e| PyValueError::new_err(e.to_string()))?;
    world_bytes(config, shape.len(), sim_limits::world_bytes(config, obstacles, shape))
}

/// Refuses `count` copies of `world` (a `VecEnv`) past the memory limit.
pub fn check_copies(world: &World, count: usize) -> PyResult<()> {
    let one = sim_limits::world_bytes(world.config(), world.obstacles(), world.start_cells());
    let mut f = Footprint::default();
    f.add(format!("{count} worlds of {} modules", world.len()), one.saturating_mul(count as u64));
    check(&format!("num_envs = {count}"), &f)
}

/// Refuses `count` items of `bytes_each` (rewards of `episodes`, ...) past the limit.
pub fn check_items(what: &str, count: u64, bytes_each: u64) -> PyResult<()> {
    let mut f = Footprint::default();
    f.add(format!("{count} {what}"), count.saturating_mul(bytes_each));
    check(&format!("{count} {what}"), &f)
}

/// Refuses an RGB picture of `world` at `scale` pixels a cell past the limit.
pub fn check_image(world: &World, scale: usize) -> PyResult<()> {
    let all = || world.positions().iter().chain(world.obstacles());
    let xmin = all().map(|p| p.x as i64).min().unwrap_or(0);
    let xmax = all().map(|p| p.x as i64).max().unwrap_or(0);
    let ymax = all().map(|p| p.y as i64).max().unwrap_or(0);
    let (cols, rows) = ((xmax - xmin + 3) as u64, (ymax + 3) as u64);
    let px = cols.saturating_mul(rows).saturating_mul((scale as u64).pow(2));
    check_items("pixels of the picture (3 bytes each)", px, 3)
}

/// Refuses a training call past the seed, thread or memory limits.
pub fn check_train(
    spec: &modlearn_learn::WorldSpec,
    learn: &modlearn_learn::LearnConfig,
    episodes: u64,
    seeds: usize,
    threads: usize,
) -> PyResult<()> {
    if seeds > MAX_SEEDS {
        return Err(PyValueError::new_err(format!("{seeds} seeds is more than the limit of {MAX_SEEDS} seeds")));
    }
    if threads > MAX_THREADS {
        return Err(PyValueError::new_err(format!(
            "threads = {threads} is more than the limit of {MAX_THREADS} worker threads"
        )));
    }
    let workers = match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        t => t,
    };
    let f = modlearn_learn::limits::run_footprint(spec, learn, episodes, seeds, workers);
    check(&format!("training {seeds} seed(s) of {episodes} episodes"), &f)
}
