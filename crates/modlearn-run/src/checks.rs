//! Every check a front end makes on user numbers before it allocates
//! (`docs/limits.md`): the simulator's caps, seeds, threads, and the memory
//! of worlds, traces, runs, copies and pictures, against [`crate::budget`].

use anyhow::{Result, bail};
use modlearn_learn::limits::Footprint;
use modlearn_sim::limits as sim_limits;
use modlearn_sim::{Pos, SetupError, World, WorldConfig};

use crate::budget::check;

/// The most seeds one run takes (each keeps its reward history and policy).
pub const MAX_SEEDS: usize = 1_000_000;
/// The most worker threads a front end starts.
pub const MAX_THREADS: usize = 1024;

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
/// `show`, a recording environment) past the memory limit: its text, and
/// its parsed steps for `show`.
pub fn check_trace(world: &World) -> Result<()> {
    let c = world.config();
    let bytes = sim_limits::trace_bytes(world.len(), world.obstacles().len(), c.turns);
    let mut f = Footprint::default();
    f.add(format!("the trace of {} module-actions", (world.len() as u64).saturating_mul(c.turns as u64)), bytes);
    f.add("its parsed steps and frames", bytes / 2);
    check("the episode's trace", &f)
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

/// The worker threads a thread count of 0 (one per core) or `t` means.
pub fn workers(threads: usize) -> usize {
    match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        t => t,
    }
}

/// Refuses `count` items of `bytes_each` (e.g. the rewards of `--episodes`) past the budget.
pub fn check_items(what: &str, count: u64, bytes_each: u64) -> Result<()> {
    let mut f = Footprint::default();
    f.add(format!("{count} {what}"), count.saturating_mul(bytes_each));
    check(&format!("{count} {what}"), &f)
}

/// Refuses `count` copies of `world` (a vector of environments) past the memory limit.
pub fn check_copies(world: &World, count: usize) -> Result<()> {
    let one = sim_limits::world_bytes(world.config(), world.obstacles(), world.start_cells());
    let mut f = Footprint::default();
    f.add(format!("{count} worlds of {} modules", world.len()), one.saturating_mul(count as u64));
    check(&format!("num_envs = {count}"), &f)
}

/// Refuses an RGB picture of `world` at `scale` pixels a cell past the limit.
pub fn check_image(world: &World, scale: usize) -> Result<()> {
    let all = || world.positions().iter().chain(world.obstacles());
    let xmin = all().map(|p| p.x as i64).min().unwrap_or(0);
    let xmax = all().map(|p| p.x as i64).max().unwrap_or(0);
    let ymax = all().map(|p| p.y as i64).max().unwrap_or(0);
    let (cols, rows) = ((xmax - xmin + 3) as u64, (ymax + 3) as u64);
    let px = cols.saturating_mul(rows).saturating_mul((scale as u64).pow(2));
    check_items("pixels of the picture (3 bytes each)", px, 3)
}
