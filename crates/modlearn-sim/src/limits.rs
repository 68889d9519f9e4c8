//! The simulator's limits: the largest robot, episode and coordinates it
//! accepts ([`check_world`], called by [`crate::World::new`]), and what a
//! world and a trace cost in memory at most ([`world_bytes`],
//! [`trace_bytes`]), so that a front end can refuse a world that cannot fit
//! before it allocates anything. The numbers are documented in
//! `docs/limits.md`.
//!
//! The caps keep every coordinate and counter of an episode far from the
//! edges of their integer types: a module moves at most one cell per turn, so
//! in an episode of `T ≤ MAX_TURNS` turns no module leaves the box of
//! `±(MAX_COORD + MAX_TURNS)`, well inside `i32`, and the lattice window
//! around it stays below `2^31` cells a side.

use crate::SetupError;
use crate::config::WorldConfig;
use crate::geometry::Pos;

/// The largest robot: 2^24 = 16,777,216 modules (module ids, turn orders and
/// support counts are `u32`; a robot this large already needs gigabytes).
pub const MAX_MODULES: usize = 1 << 24;

/// The longest episode: 2^26 = 67,108,864 turns.
pub const MAX_TURNS: u32 = 1 << 26;

/// The largest coordinate of a start cell or an obstacle: `|x| ≤ 2^27` and
/// `y ≤ 2^27` (134,217,728).
pub const MAX_COORD: i32 = 1 << 27;

/// Checks a world against the caps above; [`crate::World::new`] calls it
/// before it allocates anything.
pub fn check_world(config: &WorldConfig, obstacles: &[Pos], shape: &[Pos]) -> Result<(), SetupError> {
    if shape.len() > MAX_MODULES {
        return Err(SetupError::TooManyModules { modules: shape.len(), max: MAX_MODULES });
    }
    if config.turns > MAX_TURNS {
        return Err(SetupError::TooManyTurns { turns: config.turns, max: MAX_TURNS });
    }
    let far = |p: &&Pos| p.x.unsigned_abs() > MAX_COORD as u32 || p.y.unsigned_abs() > MAX_COORD as u32;
    if let Some(&p) = shape.iter().chain(obstacles).find(far) {
        return Err(SetupError::TooFar { cell: p, max: MAX_COORD });
    }
    Ok(())
}

/// Bytes per module: positions, start cells, the episode's buffers, and the
/// hash sets of the start shape's validation.
const BYTES_PER_MODULE: u64 = 128;
/// Bytes per obstacle: its cell and its validation's hash set.
const BYTES_PER_OBSTACLE: u64 = 32;
/// Bytes per lattice window cell of the connectivity search's marks, for a
/// robot too large for the bit board to always hold (more than 9 modules).
const SEARCH_BYTES_PER_CELL: u64 = 4;

/// The box a start shape fills, and its size: what [`world_bytes_in`] needs
/// to know of a robot (so that a front end can estimate a default shape of
/// any size without building it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RobotBox {
    /// The number of modules.
    pub modules: usize,
    /// The smallest `x` of a cell.
    pub x_min: i64,
    /// The largest `x` of a cell.
    pub x_max: i64,
    /// The largest `y` of a cell.
    pub y_max: i64,
}

impl RobotBox {
    /// The box of the given cells.
    pub fn of(cells: &[Pos]) -> RobotBox {
        let (mut x_min, mut x_max, mut y_max) = (i64::MAX, i64::MIN, 0i64);
        for p in cells {
            x_min = x_min.min(p.x as i64);
            x_max = x_max.max(p.x as i64);
            y_max = y_max.max(p.y as i64);
        }
        if x_min > x_max {
            (x_min, x_max) = (0, 0);
        }
        RobotBox { modules: cells.len(), x_min, x_max, y_max }
    }

    /// The box of the SPEC default shape of `n` modules with its bottom-left
    /// cell at `origin` ([`crate::default_shape`]), without building it.
    pub fn of_default_shape(n: usize, origin: Pos) -> RobotBox {
        let (w, h) = if n == 0 { (1, 1) } else { crate::default_dimensions(n) };
        RobotBox {
            modules: n,
            x_min: origin.x as i64,
            x_max: origin.x as i64 + w as i64 - 1,
            y_max: origin.y as i64 + h as i64 - 1,
        }
    }
}

/// An upper bound on the memory, in bytes, of a world of these settings,
/// obstacles and start shape, over any number of episodes: see [`world_bytes_in`].
pub fn world_bytes(config: &WorldConfig, obstacles: &[Pos], shape: &[Pos]) -> u64 {
    world_bytes_in(config, obstacles, RobotBox::of(shape))
}

/// An upper bound on the memory, in bytes, of a world of these settings and
/// obstacles and a robot filling `robot`, over any number of episodes: its
/// modules and obstacles, and its lattice window at the largest it grows to.
/// The window grows by doubling as modules come near its edges, but never
/// past the cells an episode can reach (no module moves more than one cell
/// an action: `T` columns either side of the start, and no higher than `T`
/// rows above it or the tallest tower of `N` modules), plus its margins, so
/// that its largest size is known: [`window_cells`] cells of 3 bytes (7 for
/// robots of more than 9 modules, which may need the connectivity search's
/// marks). Within a factor of about 2 of the window an episode walking `T`
/// columns one way fills. Saturates instead of overflowing.
pub fn world_bytes_in(config: &WorldConfig, obstacles: &[Pos], robot: RobotBox) -> u64 {
    let n = robot.modules as u64;
    let per_cell = crate::lattice::BYTES_PER_CELL
        + if crate::board::always_fits(robot.modules) { 0 } else { SEARCH_BYTES_PER_CELL };
    window_cells(config, obstacles, robot)
        .saturating_mul(per_cell)
        .saturating_add(n.saturating_mul(BYTES_PER_MODULE))
        .saturating_add((obstacles.len() as u64).saturating_mul(BYTES_PER_OBSTACLE))
}

/// The most cells the lattice window of a world of these settings and
/// obstacles and a robot filling `robot` holds over any number of episodes
/// (see [`world_bytes_in`]). Saturates instead of overflowing.
pub fn window_cells(config: &WorldConfig, obstacles: &[Pos], robot: RobotBox) -> u64 {
    let mut all = robot;
    let mut obstacle_top: Option<i64> = None;
    for p in obstacles {
        all.x_min = all.x_min.min(p.x as i64);
        all.x_max = all.x_max.max(p.x as i64);
        all.y_max = all.y_max.max(p.y as i64);
        obstacle_top = Some(obstacle_top.map_or(p.y as i64, |y| y.max(p.y as i64)));
    }
    let (x0, x1, y1) = first_window(all.x_min, all.x_max, all.y_max, config.turns, robot.modules);
    let reach = crate::lattice::Reach::of_episodes(
        robot.modules,
        robot.x_min,
        robot.x_max,
        robot.y_max,
        obstacle_top,
        config.turns,
    );
    crate::lattice::max_window_cells(x0, x1, y1, reach)
}

/// Bytes of one line of a trace (SPEC section 11) for one module action, at
/// most: `{"turn":…,"module":…,"obs":…,"action":…,"moved":false,"from":[…],"to":[…],"fall":…}`
/// with every number at its widest.
pub const TRACE_BYTES_PER_ACTION: u64 = 160;

/// An upper bound on the size, in bytes, of the trace of one episode of
/// `modules` modules, `obstacles` obstacles and `turns` turns.
pub fn trace_bytes(modules: usize, obstacles: usize, turns: u32) -> u64 {
    let cells = (modules as u64).saturating_add(obstacles as u64);
    let actions = (modules as u64).saturating_mul(turns as u64);
    // The header and end lines: 26 bytes per cell, 12 per local reward.
    actions.saturating_mul(TRACE_BYTES_PER_ACTION).saturating_add(cells.saturating_mul(38)).saturating_add(512)
}

/// The box `(xmin, xmax, ymax)` the first lattice window of a world covers,
/// given the box of its start shape and obstacles: room for a typical
/// episode's travel (the window grows if it is not enough).
pub(crate) fn first_window(xmin: i64, xmax: i64, ymax: i64, turns: u32, modules: usize) -> (i64, i64, i64) {
    let t = turns as i64;
    let n = modules.min(64) as i64;
    (xmin.saturating_sub(t.min(64)), xmax.saturating_add(t.min(256)), ymax.saturating_add(n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{World, default_shape};

    #[test]
    fn the_caps_are_errors() {
        let shape = default_shape(4, Pos::new(0, 0));
        let config = WorldConfig { turns: MAX_TURNS + 1, ..WorldConfig::default() };
        assert_eq!(
            World::new(config, &[], &shape).unwrap_err(),
            SetupError::TooManyTurns { turns: MAX_TURNS + 1, max: MAX_TURNS }
        );
        let far = [Pos::new(MAX_COORD + 1, 0)];
        assert!(matches!(World::new(WorldConfig::default(), &[], &far), Err(SetupError::TooFar { .. })));
        let low = [Pos::new(0, 0), Pos::new(1, 0)];
        let deep = [Pos::new(3, -(MAX_COORD + 1))];
        assert!(matches!(World::new(WorldConfig::default(), &deep, &low), Err(SetupError::TooFar { .. })));
        assert!(World::new(WorldConfig { turns: MAX_TURNS, ..WorldConfig::default() }, &[], &shape).is_ok());
    }

    /// Two modules leapfrogging `towards` (1 east, -1 west), one move each
    /// a turn, the fastest a robot can travel, for `turns` turns.
    fn leapfrog(world: &mut World, towards: i32, turns: u32) {
        use crate::{Action, ModuleId};
        let (ahead, up) = if towards > 0 { (Action::NE, Action::E) } else { (Action::NW, Action::W) };
        for _ in 0..turns {
            for m in 0..2u32 {
                let (me, other) = (world.position(ModuleId(m)), world.position(ModuleId(1 - m)));
                let a = match ((other.x - me.x) * towards, other.y - me.y) {
                    (1, 0) => ahead,
                    (0, 1) | (1, -1) => up,
                    _ => Action::Nop,
                };
                assert!(world.try_move(ModuleId(m), a).moved);
            }
        }
    }

    #[test]
    fn the_estimate_bounds_long_walks_and_is_tight() {
        let config = WorldConfig { turns: 3_000, ..WorldConfig::default() };
        let shape = [Pos::new(0, 0), Pos::new(1, 0)];
        let mut world = World::new(config, &[], &shape).unwrap();
        let estimate = window_cells(&config, &[], RobotBox::of(&shape));
        assert_eq!(world_bytes(&config, &[], &shape), estimate * 3 + 2 * BYTES_PER_MODULE);
        // One episode walks east as far as it can: the window grows by
        // doubling up to the reach and stays within the estimate, which is
        // at most 3 times (here about 2 times) what it fills.
        leapfrog(&mut world, 1, config.turns);
        assert!(world.positions().iter().any(|p| p.x == 3_001), "{:?}", world.positions());
        let east = world.lattice().len() as u64;
        assert!(
            east <= estimate && estimate <= 3 * east,
            "window {east} cells after walking east, estimate {estimate}"
        );
        // The next walks west: the window then fills the estimate.
        world.reset_to(&[shape[1], shape[0]]).unwrap();
        leapfrog(&mut world, -1, config.turns);
        assert!(world.positions().iter().any(|p| p.x == -3_000), "{:?}", world.positions());
        let both = world.lattice().len() as u64;
        assert!(
            both <= estimate && estimate * 10 <= both * 11,
            "window {both} cells after both walks, estimate {estimate}"
        );
        // A module moved by hand past the reach still gets its window (by doubling).
        leapfrog(&mut world, -1, 100);
        assert!(world.lattice().len() as u64 > estimate);
    }

    #[test]
    fn search_marks_are_counted_for_large_robots_only() {
        let config = WorldConfig { turns: 10_000_000, ..WorldConfig::default() };
        for (n, per_cell) in [(9, 3), (10, 7)] {
            let robot = RobotBox::of_default_shape(n, Pos::new(0, 0));
            let cells = window_cells(&config, &[], robot);
            assert_eq!(world_bytes_in(&config, &[], robot), cells * per_cell + n as u64 * BYTES_PER_MODULE);
        }
        // The paper's robot walking 10^7 turns: its window is 2·10^7 + 11
        // columns by 24 rows at most (an episode of hand-fast fills half).
        let nine = RobotBox::of_default_shape(9, Pos::new(0, 0));
        assert_eq!(window_cells(&config, &[], nine), (20_000_000 + 11) * 24);
    }

    #[test]
    fn estimates_saturate() {
        let config = WorldConfig { turns: u32::MAX, ..WorldConfig::default() };
        let shape = [Pos::new(i32::MIN, 0), Pos::new(i32::MAX, i32::MAX)];
        assert_eq!(world_bytes(&config, &shape, &shape), u64::MAX);
        let huge = RobotBox::of_default_shape(usize::MAX, Pos::new(0, 0));
        assert_eq!(world_bytes_in(&config, &[], huge), u64::MAX);
        assert_eq!(RobotBox::of_default_shape(10, Pos::new(2, 0)), RobotBox::of(&default_shape(10, Pos::new(2, 0))));
        assert!(trace_bytes(usize::MAX, usize::MAX, u32::MAX) == u64::MAX);
    }
}
