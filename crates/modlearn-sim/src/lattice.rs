//! The cell store: a finite window of the unbounded lattice that grows when a
//! module comes near its edge, so that it never changes results (SPEC section 1).

use crate::geometry::{OFFSETS, Pos};
use crate::rules::{EMPTY, MODULE, POW3, SOLID};

/// World `y` of the window's first row: four rows of ground are stored so
/// that the 9×9 neighbourhood of any module (the largest a move check reads,
/// see `world/window.rs`) is always inside the window.
const Y0: i32 = -4;
/// How close to the window's edge a module may come before the window grows
/// (again so that its 9×9 neighbourhood is inside).
const MARGIN: i32 = 4;
/// Bytes the window holds per cell: the cell code (`u8`) and its ring code
/// (`u16`). The connectivity search's marks (`u32` a cell,
/// `world/legality.rs`) come on top for robots the bit board cannot always hold.
pub(crate) const BYTES_PER_CELL: u64 = 3;

/// Where the modules of an episode can be: no module moves more than one
/// cell an action and each acts once a turn, so in an episode of `T` turns
/// every cell lies within `T` columns of the start shape, and no higher than
/// `T` rows above it or one row above the tallest tower the robot can build
/// (`N` modules on the ground or on the highest obstacle). The window grows
/// by doubling but never past this box (plus its margins) for a module
/// inside it, so its size over any number of episodes is known in advance
/// ([`max_window_cells`]); a module outside it (moved more than `T` times
/// by hand) grows the window by doubling as before.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Reach {
    pub x_lo: i64,
    pub x_hi: i64,
    pub y_hi: i64,
}

impl Reach {
    /// The reach of episodes of `turns` turns from a start shape of
    /// `modules` modules in the box `x_min..=x_max`, `y ≤ y_max`, with the
    /// highest obstacle cell at `obstacle_top` (if any).
    pub(crate) fn of_episodes(
        modules: usize,
        x_min: i64,
        x_max: i64,
        y_max: i64,
        obstacle_top: Option<i64>,
        turns: u32,
    ) -> Reach {
        let t = turns as i64;
        // Before a move the robot stands on the ground or on an obstacle and
        // spans at most N rows; the mover ends at most one row higher.
        let support = obstacle_top.map_or(0, |y| y.saturating_add(1).max(0));
        let tower = support.saturating_add(modules.min(i64::MAX as usize) as i64);
        Reach {
            x_lo: x_min.saturating_sub(t),
            x_hi: x_max.saturating_add(t),
            y_hi: y_max.max(0).saturating_add(t).min(tower),
        }
    }
}

/// The most cells a window first built by `Lattice::new(xmin, xmax, ymax, …)`
/// with this reach ever holds while its modules stay inside the reach: the
/// first window and the reach with its margins, whichever is larger on each
/// side (see [`Lattice::grow`]). Saturates instead of overflowing.
pub(crate) fn max_window_cells(xmin: i64, xmax: i64, ymax: i64, reach: Reach) -> u64 {
    let (m, y0) = (MARGIN as i128, Y0 as i128);
    let left = (xmin as i128 - 2 * m).min(reach.x_lo as i128 - m);
    let right = (xmax as i128 + 2 * m + 1).max(reach.x_hi as i128 + m + 1);
    let height = (ymax as i128 - y0 + 2 * m + 1).max(reach.y_hi as i128 + m - y0 + 1);
    let cells = (right - left).max(0).saturating_mul(height.max(0));
    u64::try_from(cells).unwrap_or(u64::MAX)
}

/// What a cell holds (SPEC section 1), with ground reported as its own kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cell {
    /// Nothing.
    Empty,
    /// A module.
    Module,
    /// A static obstacle.
    Obstacle,
    /// Ground (`y < 0`).
    Ground,
}

/// The lattice: ground, obstacles and module occupancy, stored as one byte a
/// cell in a row-major window. Modules' identities live in [`crate::World`].
#[derive(Clone, Debug)]
pub struct Lattice {
    cells: Vec<u8>,
    /// `rings[i]`: the ternary code of the 8 cells around cell `i` (SPEC
    /// section 3 order, `Σ code · 3^k`), kept up to date as modules come and
    /// go, so that an observation or a move check reads one number instead of
    /// eight cells. Valid for every cell that is not on the window's outer
    /// border (border cells have no full ring; they are never asked, since
    /// modules stay `MARGIN` cells inside the window).
    rings: Vec<u16>,
    width: usize,
    height: usize,
    x0: i32,
    /// Where the modules of an episode can be: the window does not grow past it.
    reach: Reach,
    ring: [isize; 8],
    /// The offsets of the 5×5 window's cells (row by row from the bottom
    /// left, as [`crate::rules::window_index`] numbers them).
    window: [isize; 25],
}

impl Lattice {
    /// A window covering `[xmin, xmax] × [0, ymax]` (plus margins), with the
    /// given obstacles, no modules, that grows up to `reach` (plus margins)
    /// as modules come near its edges.
    pub(crate) fn new(xmin: i32, xmax: i32, ymax: i32, obstacles: &[Pos], reach: Reach) -> Lattice {
        let x0 = xmin - 2 * MARGIN;
        let width = (xmax - x0 + 2 * MARGIN + 1) as usize;
        let height = (ymax - Y0 + 2 * MARGIN + 1) as usize;
        let mut lattice = Lattice {
            cells: vec![EMPTY; width * height],
            rings: Vec::new(),
            width,
            height,
            x0,
            reach,
            ring: [0; 8],
            window: [0; 25],
        };
        lattice.fill_ground();
        for &o in obstacles {
            let i = lattice.index(o);
            lattice.cells[i] = SOLID;
        }
        lattice.ring = ring_offsets(width);
        lattice.window = window_offsets(width);
        lattice.recompute_rings();
        lattice
    }

    fn fill_ground(&mut self) {
        let ground_rows = (-Y0) as usize * self.width;
        self.cells[..ground_rows].fill(SOLID);
    }

    /// The window's cell index of `p`, which must lie inside the window.
    #[inline]
    pub(crate) fn index(&self, p: Pos) -> usize {
        debug_assert!(self.in_window(p), "{p} outside the window");
        (p.y - Y0) as usize * self.width + (p.x - self.x0) as usize
    }

    /// The window's cell index of `p`, if it lies inside the window.
    pub(crate) fn try_index(&self, p: Pos) -> Option<usize> {
        self.in_window(p).then(|| self.index(p))
    }

    /// The index of the window cell nearest `p` that is not on the window's
    /// outer border (so that its ring is inside the window).
    pub(crate) fn clamp_index(&self, p: Pos) -> usize {
        let col = (p.x - self.x0).clamp(1, self.width as i32 - 2) as usize;
        let row = (p.y - Y0).clamp(1, self.height as i32 - 2) as usize;
        row * self.width + col
    }

    fn in_window(&self, p: Pos) -> bool {
        p.y >= Y0 && p.x >= self.x0 && ((p.x - self.x0) as usize) < self.width && ((p.y - Y0) as usize) < self.height
    }

    /// The raw code of the cell at window index `i`.
    #[inline]
    pub(crate) fn code(&self, i: usize) -> u8 {
        self.cells[i]
    }

    /// Puts a module on the empty cell `i`, `MARGIN` cells or more inside
    /// the window (or one step from such a cell), and updates the ring codes
    /// around it.
    #[inline]
    pub(crate) fn place_module(&mut self, i: usize) {
        debug_assert_eq!(self.cells[i], EMPTY);
        self.cells[i] = MODULE;
        self.update_rings_around(i, u16::wrapping_add);
    }

    /// Takes the module off cell `i` and updates the ring codes around it.
    #[inline]
    pub(crate) fn remove_module(&mut self, i: usize) {
        debug_assert_eq!(self.cells[i], MODULE);
        self.cells[i] = EMPTY;
        self.update_rings_around(i, u16::wrapping_sub);
    }

    /// Applies `op(ring, weight)` to the ring code of each of the 8 cells
    /// around cell `i`, where `weight` is `3^k` for the direction `k` in
    /// which that cell sees `i` (a module's digit is 1). The cells are read
    /// as three rows of three, so three bounds checks cover all eight.
    /// Adding and then subtracting the same weights restores every code, so
    /// the wrapping operations never leave a code out of `0..6561`.
    #[inline]
    fn update_rings_around(&mut self, i: usize, op: fn(u16, u16) -> u16) {
        // Row above `i`: its cells see `i` to their SE, S, SW.
        // Row of `i`: the west cell sees it to the E, the east cell to the W.
        // Row below: NE, N, NW.
        const WEIGHTS: [[u16; 3]; 3] =
            [[POW3[3], POW3[4], POW3[5]], [POW3[2], 0, POW3[6]], [POW3[1], POW3[0], POW3[7]]];
        let w = self.width;
        for (row, weights) in [i + w - 1, i - 1, i - w - 1].into_iter().zip(WEIGHTS) {
            let cells: &mut [u16; 3] = (&mut self.rings[row..row + 3]).try_into().expect("three cells");
            for (code, weight) in cells.iter_mut().zip(weights) {
                *code = op(*code, weight);
            }
        }
    }

    /// The ternary code of the ring around cell `i` (see [`Lattice::rings`]).
    #[inline]
    pub(crate) fn ring_code(&self, i: usize) -> u16 {
        debug_assert_eq!(self.rings[i], self.ring_code_from_cells(i), "stale ring code at cell {i}");
        self.rings[i]
    }

    /// The ring code of cell `i` read from its 8 neighbours' cells.
    fn ring_code_from_cells(&self, i: usize) -> u16 {
        self.ring.iter().zip(POW3).map(|(&off, w)| self.cells[i.wrapping_add_signed(off)] as u16 * w).sum()
    }

    /// Recomputes every ring code from the cells (after the window is built or grown).
    fn recompute_rings(&mut self) {
        self.rings = vec![0; self.cells.len()];
        for r in 1..self.height - 1 {
            for col in 1..self.width - 1 {
                let i = r * self.width + col;
                self.rings[i] = self.ring_code_from_cells(i);
            }
        }
    }

    /// The cells' codes, row by row.
    #[inline]
    pub(crate) fn codes(&self) -> &[u8] {
        &self.cells
    }

    /// The distance in cell indices between two rows.
    #[inline]
    pub(crate) fn row_stride(&self) -> usize {
        self.width
    }

    /// The window offsets of the 5×5 cells around a cell.
    #[inline]
    pub(crate) fn window(&self) -> &[isize; 25] {
        &self.window
    }

    /// The window offsets of the 8 ring cells, in observation order.
    #[inline]
    pub(crate) fn ring(&self) -> &[isize; 8] {
        &self.ring
    }

    /// The number of cells in the window.
    pub(crate) fn len(&self) -> usize {
        self.cells.len()
    }

    /// What the cell `p` holds. Cells outside the window are empty (or ground).
    pub fn cell(&self, p: Pos) -> Cell {
        if p.is_ground() {
            return Cell::Ground;
        }
        if !self.in_window(p) {
            return Cell::Empty;
        }
        match self.cells[self.index(p)] {
            EMPTY => Cell::Empty,
            MODULE => Cell::Module,
            _ => Cell::Obstacle,
        }
    }

    /// Whether the cell below `p` is ground or an obstacle.
    #[inline]
    pub(crate) fn solid_below(&self, i: usize) -> bool {
        self.cells[i - self.width] == SOLID
    }

    /// How many rows a module at `p` could fall before landing on something solid.
    pub(crate) fn drop_below(&self, p: Pos) -> i32 {
        let mut i = self.index(p);
        let mut d = 0;
        loop {
            i -= self.width;
            if self.cells[i] == SOLID {
                return d;
            }
            d += 1;
        }
    }

    /// Grows the window, if needed, so that `p` is at least `MARGIN` cells from
    /// every edge. Returns whether it grew (cell indices then changed).
    #[inline]
    pub(crate) fn ensure(&mut self, p: Pos) -> bool {
        let col = p.x - self.x0;
        let row = p.y - Y0;
        if col >= MARGIN && col < self.width as i32 - MARGIN && row < self.height as i32 - MARGIN {
            return false;
        }
        self.grow(p);
        true
    }

    /// Grows the window so that `p` is `MARGIN` cells inside it: each side
    /// that is too close grows by the window's size (doubling, so a long walk
    /// costs few copies), but not past the reach plus `MARGIN` when `p` is
    /// inside the reach. The old ring codes are dropped before the new cells
    /// are allocated, so that at most the new window's cells, codes and the
    /// old cells are held at once (no more than the new window's cells and
    /// codes).
    #[cold]
    fn grow(&mut self, p: Pos) {
        let (m, y0) = (MARGIN as i64, Y0 as i64);
        let (x0, w, h) = (self.x0 as i64, self.width as i64, self.height as i64);
        let (col, row) = (p.x as i64 - x0, p.y as i64 - y0);
        let r = self.reach;
        // `room`: how far the side may grow before passing the reach's margin.
        let grow_by =
            |step: i64, room: i64, inside: bool, needed: i64| if inside { step.min(room) } else { step }.max(needed);
        let step_w = w.max(16);
        let add_left = if col < m { grow_by(step_w, x0 - (r.x_lo - m), p.x as i64 >= r.x_lo, m - col) } else { 0 };
        let add_right = if col >= w - m {
            grow_by(step_w, r.x_hi + m + 1 - (x0 + w), p.x as i64 <= r.x_hi, col - (w - m) + 1)
        } else {
            0
        };
        let add_top = if row >= h - m {
            grow_by(h.max(16), r.y_hi + m - y0 + 1 - h, p.y as i64 <= r.y_hi, row - (h - m) + 1)
        } else {
            0
        };
        let (add_left, add_right, add_top) = (add_left as usize, add_right as usize, add_top as usize);
        let width = self.width + add_left + add_right;
        let height = self.height + add_top;
        self.rings = Vec::new();
        let mut cells = vec![EMPTY; width * height];
        for r in 0..self.height {
            let src = &self.cells[r * self.width..(r + 1) * self.width];
            let start = r * width + add_left;
            cells[start..start + self.width].copy_from_slice(src);
        }
        self.cells = cells;
        self.width = width;
        self.height = height;
        self.x0 -= add_left as i32;
        self.fill_ground();
        self.ring = ring_offsets(width);
        self.window = window_offsets(width);
        self.recompute_rings();
    }
}

fn window_offsets(width: usize) -> [isize; 25] {
    std::array::from_fn(|w| ((w / 5) as isize - 2) * width as isize + (w % 5) as isize - 2)
}

fn ring_offsets(width: usize) -> [isize; 8] {
    let mut ring = [0isize; 8];
    for (slot, &(dx, dy)) in ring.iter_mut().zip(OFFSETS.iter()) {
        *slot = dy as isize * width as isize + dx as isize;
    }
    ring
}
