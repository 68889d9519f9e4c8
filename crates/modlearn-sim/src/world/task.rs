//! The task's state inside a world (SPEC v3 section 13), kept up to date
//! as modules move so that its score, its end and the sensors are lookups:
//!
//! - `tower`: how many modules stand in each row, and the highest row;
//! - `reach`: the goal's distance field, static for a world (one
//!   breadth-first search when the world is built or its window grows),
//!   how many modules stand at each distance, and the nearest;
//! - `shape`: which cells are targets, how many hold a module, and (with a
//!   gradient sensor) the distance to the nearest empty target, searched
//!   again only in a box around the targets, the obstacles and the robot
//!   when a target fills or empties;
//! - sensors: `gradient8`/`gradient4` of `locomotion` and `tower` from a
//!   table of ring codes (their fields are `−x` and `−y`), of `reach` from a
//!   table of cells, of `shape` from its field; `target` from a table of cells.
//!
//! Nothing here runs for `locomotion` without sensors: the world asks
//! [`TaskState::tracks_moves`] and [`TaskState::senses`] first.

use crate::config::{MotionModel, WorldConfig};
use crate::geometry::{OFFSETS, Pos};
use crate::lattice::Lattice;
use crate::rules::{POW3, SOLID};
use crate::task::{EDGE_DIRECTIONS, HERE4, HERE8, SensorKind, TaskCells, TaskKind};

/// A distance no path reaches (a cell walled off from the goal), and the
/// value of cells that have none (obstacles, ground).
pub(crate) const FAR: u16 = u16::MAX;

/// The task's state; see the module docs.
#[derive(Clone, Debug, Default)]
pub(crate) struct TaskState {
    kind: TaskKind,
    motion: MotionModel,
    cells: TaskCells,
    /// Whether moves update the task's measures (any task but locomotion, or a gradient sensor of shape).
    tracks: bool,
    /// Whether observations carry sensors.
    senses: bool,
    sensors: [Option<SensorKind>; 3],
    /// Per lattice cell: bit `i` if ring neighbour `i` is a target, bit 8 if the cell is.
    target_mask: Vec<u16>,
    /// Per lattice cell: the goal's distance (`reach`), or the nearest empty
    /// target's (`shape`, inside `shape_box` only).
    field: Vec<u16>,
    /// `reach`: each cell's `gradient8` and `gradient4` values.
    grad8: Vec<u8>,
    grad4: Vec<u8>,
    /// `tower`: modules per row (`y`); `reach`: modules per distance.
    counts: Vec<u32>,
    /// `reach`: the largest finite distance of the field + 2 (the histogram's length).
    reach_buckets: usize,
    /// The tables of the analytic fields' gradients.
    rings: Option<&'static RingGradients>,
    /// `tower`: the highest row holding a module; `reach`: the nearest distance.
    extreme: i64,
    /// `shape`: modules on target cells.
    filled: u32,
    /// `shape` with a gradient sensor: the box (x0, y0, x1, y1) its field covers.
    shape_box: (i32, i32, i32, i32),
    /// Whether the episode's success happened (`reach`, `shape`).
    succeeded: bool,
    modules: u32,
    /// The obstacles' box `(x0, x1, y1)`, if any (the shape field's box covers it).
    obstacle_box: Option<(i32, i32, i32)>,
    queue: Vec<usize>,
    sources: Vec<usize>,
    /// Whether the per-cell tables are built (the world calls `rebuild` once it is placed).
    ready: bool,
    /// `tracks && ready`, in one byte for the move's hot path.
    live: bool,
    /// Moves executed since the episode began (counted for tracked tasks).
    pub(crate) moves: u64,
}

/// The sensor tables of the fields `−x` (locomotion) and `−y` (tower) by
/// ring code: `[gradient8, gradient4]` of each of the 6561 codes.
#[derive(Debug)]
struct RingGradients {
    locomotion: Box<[[u8; 2]]>,
    tower: Box<[[u8; 2]]>,
}

fn ring_gradients() -> &'static RingGradients {
    static TABLES: std::sync::OnceLock<RingGradients> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let make = |field: fn(i32, i32) -> i32| -> Box<[[u8; 2]]> {
            (0..6561u32)
                .map(|code| {
                    let solid = |d: usize| (code / POW3[d] as u32) % 3 == SOLID as u32;
                    let value = |d: usize| (!solid(d)).then(|| field(OFFSETS[d].0, OFFSETS[d].1));
                    let best = |dirs: &[usize], here: u32| {
                        let mut best = (field(0, 0), here);
                        for &d in dirs {
                            if let Some(v) = value(d)
                                && v < best.0
                            {
                                best = (v, d as u32);
                            }
                        }
                        best.1 as u8
                    };
                    [best(&[0, 1, 2, 3, 4, 5, 6, 7], HERE8), best(&EDGE_DIRECTIONS, HERE4)]
                })
                .collect()
        };
        RingGradients { locomotion: make(|dx, _| -dx), tower: make(|_, dy| -dy) }
    })
}

impl TaskState {
    /// The state of `config`'s task with `cells`, for `modules` modules.
    pub(crate) fn new(config: &WorldConfig, cells: &TaskCells, modules: usize) -> TaskState {
        let sensors = {
            let mut s = [None; 3];
            for (slot, k) in s.iter_mut().zip(config.sensors.iter()) {
                *slot = Some(k);
            }
            s
        };
        let gradient = config.sensors.contains(SensorKind::Gradient8) || config.sensors.contains(SensorKind::Gradient4);
        TaskState {
            kind: config.task,
            motion: config.motion,
            cells: cells.clone(),
            tracks: config.task != TaskKind::Locomotion,
            senses: !config.sensors.is_empty(),
            sensors,
            modules: modules as u32,
            shape_box: if gradient { (0, 0, -1, -1) } else { (0, 0, 0, 0) },
            ..TaskState::default()
        }
    }

    /// Whether moves must be told ([`TaskState::moved`]): a task other than
    /// locomotion, once its tables are built.
    #[inline]
    pub(crate) fn tracks_moves(&self) -> bool {
        self.live
    }

    /// Whether the task needs tables at all.
    pub(crate) fn has_tables(&self) -> bool {
        self.tracks || self.senses
    }

    /// Whether observations carry sensor values.
    #[inline]
    pub(crate) fn senses(&self) -> bool {
        self.senses
    }

    /// Whether the episode's success has happened.
    #[inline]
    pub(crate) fn succeeded(&self) -> bool {
        self.succeeded
    }

    pub(crate) fn cells(&self) -> &TaskCells {
        &self.cells
    }

    fn wants_shape_field(&self) -> bool {
        self.kind == TaskKind::Shape
            && self.sensors.iter().flatten().any(|k| matches!(k, SensorKind::Gradient8 | SensorKind::Gradient4))
    }

    /// Rebuilds every per-cell table for the lattice as it is now (the
    /// world was built, or its window grew and every cell index changed),
    /// then the measures of the robot at `positions`.
    pub(crate) fn rebuild(&mut self, lattice: &Lattice, obstacles: &[Pos], positions: &[Pos]) {
        let n = lattice.len();
        self.obstacle_box = obstacles.iter().fold(None, |b, p| {
            let (x0, x1, y1) = b.unwrap_or((p.x, p.x, p.y));
            Some((x0.min(p.x), x1.max(p.x), y1.max(p.y)))
        });
        let wants_targets =
            self.kind == TaskKind::Shape || self.sensors.iter().flatten().any(|&k| k == SensorKind::Target);
        if wants_targets {
            self.target_mask = vec![0; n];
            for &t in &self.cells.targets {
                if let Some(c) = lattice.try_index(t) {
                    self.target_mask[c] |= 1 << 8;
                    for (d, &off) in lattice.ring().iter().enumerate() {
                        // The cell at `c - off` sees `c` in direction `d`.
                        if let Some(i) = c.checked_add_signed(-off).filter(|&i| i < n) {
                            self.target_mask[i] |= 1 << d;
                        }
                    }
                }
            }
        }
        if self.kind == TaskKind::Reach {
            self.field = vec![FAR; n];
            if let Some(g) = self.cells.goal.and_then(|g| lattice.try_index(g)) {
                self.search(lattice, &[g], None);
            }
            self.reach_buckets = self.field.iter().filter(|&&d| d != FAR).max().copied().unwrap_or(0) as usize + 2;
            self.grad8 = vec![HERE8 as u8; n];
            self.grad4 = vec![HERE4 as u8; n];
            for c in 0..n {
                if let (Some(g8), Some(g4)) = (self.gradient_at(lattice, c, 0), self.gradient_at(lattice, c, 1)) {
                    self.grad8[c] = g8;
                    self.grad4[c] = g4;
                }
            }
        }
        if self.wants_shape_field() {
            self.field = vec![FAR; n];
            self.shape_box = (0, 0, -1, -1);
        }
        self.ready = true;
        self.live = self.tracks;
        self.rings = Some(ring_gradients());
        self.reset_measures(lattice, positions);
    }

    /// Recounts the measures from the robot's cells (a new episode, a fall).
    pub(crate) fn reset_measures(&mut self, lattice: &Lattice, positions: &[Pos]) {
        self.succeeded = false;
        match self.kind {
            TaskKind::Locomotion => {}
            TaskKind::Tower => {
                let top = positions.iter().map(|p| p.y).max().unwrap_or(0).max(0) as usize;
                self.counts.clear();
                self.counts.resize(top + 2, 0);
                for p in positions {
                    self.counts[p.y as usize] += 1;
                }
                self.extreme = top as i64;
            }
            TaskKind::Reach => {
                let far = self.reach_buckets;
                self.counts.clear();
                self.counts.resize(far, 0);
                let mut nearest = far - 1;
                for &p in positions {
                    let d = self.distance_bucket(lattice.index(p));
                    self.counts[d] += 1;
                    nearest = nearest.min(d);
                }
                self.extreme = nearest as i64;
                self.succeeded = nearest == 0;
            }
            TaskKind::Shape => {
                self.filled = positions.iter().filter(|&&p| self.is_target(lattice.index(p))).count() as u32;
                self.succeeded = self.filled == self.modules;
                if self.wants_shape_field() {
                    self.search_shape(lattice, positions);
                }
            }
        }
    }

    /// `reach`: the histogram bucket of cell `c`'s distance (walled-off cells in the last).
    #[inline]
    fn distance_bucket(&self, c: usize) -> usize {
        let d = self.field[c];
        if d == FAR { self.counts.len() - 1 } else { d as usize }
    }

    /// Whether cell `c` is a target cell.
    #[inline]
    pub(crate) fn is_target(&self, c: usize) -> bool {
        self.target_mask.get(c).is_some_and(|m| m & (1 << 8) != 0)
    }

    /// A module moved from cell `from` (at `p`) to cell `to` (at `q`),
    /// before any fall; `positions` and `lattice` are the world after it.
    /// Out of line, so that the locomotion path of a move stays as small as it was.
    #[inline(never)]
    pub(crate) fn moved(&mut self, lattice: &Lattice, positions: &[Pos], from: usize, to: usize, p: Pos, q: Pos) {
        self.moves += 1;
        match self.kind {
            TaskKind::Locomotion => {}
            TaskKind::Tower => {
                self.counts[p.y as usize] -= 1;
                let y = q.y as usize;
                if y >= self.counts.len() {
                    self.counts.resize(y + 2, 0);
                }
                self.counts[y] += 1;
                if q.y as i64 > self.extreme {
                    self.extreme = q.y as i64;
                }
                while self.extreme > 0 && self.counts[self.extreme as usize] == 0 {
                    self.extreme -= 1;
                }
            }
            TaskKind::Reach => {
                let (a, b) = (self.distance_bucket(from), self.distance_bucket(to));
                self.counts[a] -= 1;
                self.counts[b] += 1;
                let mut e = (self.extreme as usize).min(b);
                while self.counts[e] == 0 {
                    e += 1;
                }
                self.extreme = e as i64;
                self.succeeded |= b == 0;
            }
            TaskKind::Shape => {
                let (was, is) = (self.is_target(from), self.is_target(to));
                self.filled = self.filled - u32::from(was) + u32::from(is);
                self.succeeded |= self.filled == self.modules;
                if self.wants_shape_field() && (was || is || !self.in_shape_box(q)) {
                    self.search_shape(lattice, positions);
                }
            }
        }
    }

    /// The task's running score `Φ`, whose change over an episode is `R`
    /// (but `R`'s success bonus): `Σ x` (locomotion, divided by `N`), `H`
    /// (tower), `−d` (reach), `F` (shape).
    #[inline]
    pub(crate) fn score(&self, sum_x: i64) -> i64 {
        match self.kind {
            TaskKind::Locomotion => sum_x,
            TaskKind::Tower => self.extreme + 1,
            TaskKind::Reach => -self.reach_distance(),
            TaskKind::Shape => self.filled as i64,
        }
    }

    /// `reach`: the distance from the goal to the nearest module (walled-off: the largest finite distance + 1).
    fn reach_distance(&self) -> i64 {
        self.extreme
    }

    /// A module's own running score at cell `c` (at `p`): `x`, `y`, `−d_m`, or whether it is on a target.
    #[inline]
    pub(crate) fn module_score(&self, c: usize, p: Pos) -> i64 {
        match self.kind {
            TaskKind::Locomotion => p.x as i64,
            TaskKind::Tower => p.y as i64,
            TaskKind::Reach => -(self.distance_bucket(c) as i64),
            TaskKind::Shape => i64::from(self.is_target(c)),
        }
    }

    /// The sensors' value `v_1 + k_1 (v_2 + k_2 v_3)` of a module at cell
    /// `c` (at `p`) whose physical ring code is `code`.
    #[inline]
    pub(crate) fn sense(&self, lattice: &Lattice, c: usize, code: u16) -> u32 {
        let one = |k: SensorKind| match k {
            SensorKind::Target => (self.target_mask.get(c).copied().unwrap_or(0) & 0x1FF) as u32,
            SensorKind::Gradient8 => self.gradient(lattice, c, code, 0),
            SensorKind::Gradient4 => self.gradient(lattice, c, code, 1),
        };
        // One sensor (the common case) without the fold.
        let [Some(first), rest @ ..] = self.sensors else { return 0 };
        let mut value = one(first);
        let mut scale = first.values();
        for k in rest.into_iter().flatten() {
            value += scale * one(k);
            scale *= k.values();
        }
        value
    }

    /// `gradient8` (`which = 0`) or `gradient4` (`1`) at cell `c`.
    #[inline]
    fn gradient(&self, lattice: &Lattice, c: usize, code: u16, which: usize) -> u32 {
        let here = if which == 0 { HERE8 } else { HERE4 };
        match self.kind {
            TaskKind::Locomotion => self.rings.map_or(here, |r| r.locomotion[code as usize][which] as u32),
            TaskKind::Tower => self.rings.map_or(here, |r| r.tower[code as usize][which] as u32),
            TaskKind::Reach => (if which == 0 { self.grad8[c] } else { self.grad4[c] }) as u32,
            TaskKind::Shape => {
                if self.is_target(c) {
                    return here;
                }
                self.gradient_at(lattice, c, which).map_or(here, u32::from)
            }
        }
    }

    /// `gradient8` (`which = 0`) or `gradient4` (`1`) at cell `c` from the
    /// field (`None` for a cell without a field value or on the window's border).
    #[inline]
    fn gradient_at(&self, lattice: &Lattice, c: usize, which: usize) -> Option<u8> {
        let n = self.field.len();
        let w = lattice.row_stride();
        if c < w || c + w >= n || c.is_multiple_of(w) || c % w == w - 1 || lattice.code(c) == SOLID {
            return None;
        }
        let (dirs, here): (&[usize], u32) =
            if which == 0 { (&[0, 1, 2, 3, 4, 5, 6, 7], HERE8) } else { (&EDGE_DIRECTIONS, HERE4) };
        let ring = lattice.ring();
        let mut best = (self.field[c], here);
        for &d in dirs {
            let i = c.wrapping_add_signed(ring[d]);
            let v = self.field[i];
            if v < best.0 && lattice.code(i) != SOLID {
                best = (v, d as u32);
            }
        }
        Some(best.1 as u8)
    }

    /// Breadth-first distances from `sources` over cells that are not
    /// obstacle or ground (8-connected for `free`, 4-connected otherwise),
    /// inside `bounds` (cell columns and rows, inclusive) if given.
    fn search(&mut self, lattice: &Lattice, sources: &[usize], bounds: Option<(usize, usize, usize, usize)>) {
        let w = lattice.row_stride();
        let n = lattice.len();
        let (c0, r0, c1, r1) = bounds.unwrap_or((1, 1, w - 2, n / w - 2));
        let step = if self.motion == MotionModel::Free { 1 } else { 2 };
        self.queue.clear();
        for &s in sources {
            self.field[s] = 0;
            self.queue.push(s);
        }
        let mut head = 0;
        while head < self.queue.len() {
            let c = self.queue[head];
            head += 1;
            let d = self.field[c] + 1;
            for &off in lattice.ring().iter().step_by(step) {
                let i = c.wrapping_add_signed(off);
                let (col, row) = (i % w, i / w);
                if col < c0 || col > c1 || row < r0 || row > r1 {
                    continue;
                }
                if self.field[i] > d && lattice.code(i) != SOLID {
                    self.field[i] = d;
                    self.queue.push(i);
                }
            }
        }
    }

    /// Whether `p`'s ring lies inside the shape field's box.
    #[inline]
    fn in_shape_box(&self, p: Pos) -> bool {
        let (x0, y0, x1, y1) = self.shape_box;
        p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1
    }

    /// The shape field again: distances to the empty targets inside a box
    /// around the targets, the obstacles and the robot (six columns wider on
    /// each side, four rows higher). Inside that box the distances are exact: no obstacle
    /// lies outside it, so a shortest path that leaves it can be pushed
    /// back onto its border ring (clamping a path's cells into the box keeps
    /// every step a step, and the ring is free) without getting longer.
    fn search_shape(&mut self, lattice: &Lattice, positions: &[Pos]) {
        let all = positions.iter().chain(&self.cells.targets);
        let (mut x0, mut y0, mut x1, mut y1) = (i32::MAX, 0, i32::MIN, 0);
        for p in all {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y1 = y1.max(p.y);
        }
        if let Some((ox0, ox1, oy1)) = self.obstacle_box {
            x0 = x0.min(ox0);
            x1 = x1.max(ox1);
            y1 = y1.max(oy1);
        }
        // A wider box than exactness needs, so that a robot wandering about
        // leaves it (and has it searched again) seldom.
        let (x0, x1, y1) = (x0 - 6, x1 + 6, y1 + 4);
        y0 = y0.min(0);
        self.shape_box = (x0, y0 - 1, x1, y1);
        let lo = lattice.clamp_index(Pos::new(x0, y0));
        let hi = lattice.clamp_index(Pos::new(x1, y1));
        let w = lattice.row_stride();
        let bounds = (lo % w, lo / w, hi % w, hi / w);
        for r in bounds.1..=bounds.3 {
            self.field[r * w + bounds.0..=r * w + bounds.2].fill(FAR);
        }
        let mut sources = std::mem::take(&mut self.sources);
        sources.clear();
        sources.extend(
            self.cells
                .targets
                .iter()
                .filter_map(|&t| lattice.try_index(t))
                .filter(|&c| lattice.code(c) != crate::rules::MODULE),
        );
        self.search(lattice, &sources, Some(bounds));
        self.sources = sources;
    }
}
