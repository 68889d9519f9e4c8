//! Deciding the moves the ring table leaves open, all of a module's at once.
//!
//! With `G` the robot without the mover (on cell `p`), a move to the empty
//! cell `q` keeps the robot connected iff `q` touches every connected piece
//! of `G`. Every piece of `G` holds one of the mover's *required* ring
//! cells (its ring modules under Moore connectivity, its edge neighbours for
//! sliding), because the robot was connected. The pieces are the same for
//! all eight targets, so one analysis answers a whole legality query:
//!
//! 1. When the required cells lie in one ring piece, `G` is connected (every
//!    path through `p` can be rerouted round the ring): a move is legal iff
//!    its target touches some module besides the mover. The mover's 5×5
//!    window is read once (the mover's and the four diagonal cells' cached
//!    ring codes), and a lookup per byte of it answers all eight targets.
//! 2. Otherwise (the mover may be a cut cell) each ring piece is flooded
//!    inside the 5×5 window round the mover, through the window cells'
//!    cached ring codes, smaller pieces first. A flood that never reaches a
//!    module outside the window is a whole piece of `G`; once all ring
//!    pieces but one are whole pieces, or all but one window part reach past
//!    the window, the last holds every other module, and the window decides
//!    every move.
//! 3. Failing that, the robot-wide analysis: on the bit board of a small
//!    robot ([`board::legal_targets`]); for a larger one, the same floods on
//!    a 9×9 bit board ([`super::window`]); and only then one search of the
//!    lattice from all pieces that grows the one with the fewest cells
//!    waiting first, merges searches that meet and stops once at most one
//!    still grows (so its cost is about the size of all pieces but the
//!    largest).
//!
//! The BFS of [`crate::reference`] is the other side of the differential
//! tests in `tests/it/legality.rs` and `tests/it/differential.rs`.

use super::search::Around;
use super::window::{self, bits};
use super::{RingRead, World};
use crate::board::{self, BOARD_MAX_MODULES};
use crate::config::MotionModel;
use crate::geometry::{Action, ActionSet, OFFSETS, Pos, ring_sets};
use crate::rules::{RequiredPieces, WINDOW_CELLS, WINDOW_ESCAPE, window_index};
use crate::world::ModuleId;

/// Ring bits of the four edge neighbours N, E, S, W.
const EDGE_CELLS: u8 = 0b0101_0101;

/// The 5×5 window index of each ring cell, in direction order.
const RING_WINDOW: [usize; 8] = [
    window_index(0, 1),
    window_index(1, 1),
    window_index(1, 0),
    window_index(1, -1),
    window_index(0, -1),
    window_index(-1, -1),
    window_index(-1, 0),
    window_index(-1, 1),
];

/// The mover's own 5×5 window bit.
const CENTRE: u32 = 1 << window_index(0, 0);

/// Ring cells (direction bits) to their 5×5 window bits.
const RING_TO_WINDOW: [u32; 256] = ring_sets({
    let mut bit = [0u32; 8];
    let mut d = 0;
    while d < 8 {
        bit[d] = 1 << RING_WINDOW[d];
        d += 1;
    }
    bit
});

/// The 5×5 window's western and eastern columns, and its border.
const WEST_COLUMN: u32 = 0b00001_00001_00001_00001_00001;
const EAST_COLUMN: u32 = WEST_COLUMN << 4;
const WINDOW_BORDER: u32 = WEST_COLUMN | EAST_COLUMN | 0b11111 | 0b11111 << 20;

/// The window cells next to some cell of `cells` under the model's
/// connectivity (all eight neighbours, or the four edge ones), and `cells`.
#[inline]
fn dilate(cells: u32, moore: bool) -> u32 {
    const ALL: u32 = (1 << WINDOW_CELLS) - 1;
    let row = (cells | (cells << 1 & !WEST_COLUMN) | (cells >> 1 & !EAST_COLUMN)) & ALL;
    let column = if moore { row } else { cells };
    (row | column << 5 | column >> 5) & ALL
}

/// The diagonal ring directions NE, SE, SW, NW.
const DIAGONALS: [usize; 4] = [1, 3, 5, 7];

/// `[k][module bits]`: the 5×5 window cells that the modules around the
/// diagonal ring cell `DIAGONALS[k]` occupy (its ring lies in the window).
const DIAGONAL_SPREAD: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut k = 0;
    while k < 4 {
        let (cx, cy) = OFFSETS[DIAGONALS[k]];
        let mut bits = 0;
        while bits < 256 {
            let mut j = 0;
            while j < 8 {
                if bits & (1 << j) != 0 {
                    let (jx, jy) = OFFSETS[j];
                    t[k][bits] |= 1 << window_index(cx + jx, cy + jy);
                }
                j += 1;
            }
            bits += 1;
        }
        k += 1;
    }
    t
};

/// `[model][chunk][bits]`: the ring cells (direction bits) connected, under
/// the model's connectivity (all eight neighbours, or the four edge ones),
/// to some cell of the 5×5 window set `bits << 8 * chunk`, the mover's
/// cell left out. A window set is read a byte at a time
/// ([`touched_ring_cells`]), so one lookup per byte answers all eight
/// directions.
const TOUCHED: [[[u8; 256]; 4]; 2] = {
    let mut t = [[[0u8; 256]; 4]; 2];
    let mut model = 0;
    while model < 2 {
        let mut w = 0;
        while w < 25 {
            let (wx, wy) = ((w % 5) as i32 - 2, (w / 5) as i32 - 2);
            let mut d = 0;
            while d < 8 {
                let (dx, dy) = OFFSETS[d];
                let (ex, ey) = (wx - dx, wy - dy);
                let adjacent = ex.abs() <= 1 && ey.abs() <= 1 && (ex != 0 || ey != 0);
                let connects = model == MotionModel::Free as usize || ex == 0 || ey == 0;
                if adjacent && connects && w != window_index(0, 0) {
                    let mut bits = 0;
                    while bits < 256 {
                        if bits & (1 << (w % 8)) != 0 {
                            t[model][w / 8][bits] |= 1 << d;
                        }
                        bits += 1;
                    }
                }
                d += 1;
            }
            w += 1;
        }
        model += 1;
    }
    t
};

/// The ring cells connected to some cell of the 5×5 window set `cells`
/// (see [`TOUCHED`]).
#[inline]
fn touched_ring_cells(touched: &[[u8; 256]; 4], cells: u32) -> u8 {
    touched[0][(cells & 0xFF) as usize]
        | touched[1][(cells >> 8 & 0xFF) as usize]
        | touched[2][(cells >> 16 & 0xFF) as usize]
        | touched[3][(cells >> 24 & 0xFF) as usize]
}

/// How the moves the ring table left open were decided so far (for tests
/// and benchmarks).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LegalityStats {
    /// Open moves (each counted once per query that asked for it).
    pub open_moves: u64,
    /// Queries whose open moves touching some module had the mover's
    /// required cells in several ring pieces (the mover may be a cut cell).
    pub cuts: u64,
    /// Of those, the queries the 5×5 window could not decide: they needed
    /// a robot-wide analysis.
    pub analyses: u64,
    /// Of those, the ones decided on a small robot's bit board.
    pub board: u64,
    /// Of those, the ones a large robot's 9×9 window decided (the rest
    /// needed a search of the lattice).
    pub window9: u64,
}

impl World {
    /// The actions module `m` could execute now (always including `Nop`),
    /// each exactly as [`World::try_move`] would decide it: one ring lookup
    /// when the ring decides every move, and otherwise at most one analysis
    /// of the robot for all eight. Leaves every cell as it found it.
    pub fn legal_actions(&mut self, m: ModuleId) -> ActionSet {
        let cell = self.lattice.index(self.positions[m.index()]);
        let ring = RingRead { cell, code: self.ring_code(cell) };
        self.legal_actions_with_code(m, ring)
    }

    /// [`World::legal_actions`] with the mover's ring already read (see
    /// [`World::try_move_with_code`]).
    #[inline]
    pub(crate) fn legal_actions_with_code(&mut self, m: ModuleId, ring: RingRead) -> ActionSet {
        debug_assert_eq!(ring.code, self.ring_code(ring.cell), "stale ring code for module {}", m.0);
        let v = self.verdicts[ring.code as usize];
        let mut moves = v.possible;
        if v.search != 0 {
            moves |= self.decide_open(self.positions[m.index()], ring, v.search);
        }
        ActionSet::from_bits(u16::from(moves) | (1 << Action::Nop.index()))
    }

    /// How the open moves were decided so far.
    pub fn legality_stats(&self) -> LegalityStats {
        let s = &self.search;
        LegalityStats {
            open_moves: s.open_moves,
            cuts: s.cuts,
            analyses: s.analyses,
            board: s.board_analyses,
            window9: s.window9,
        }
    }

    /// The legal moves among `targets` (direction bits) of the module at
    /// `p`, all of which the ring table (`ring`) left open.
    #[inline]
    pub(super) fn decide_open(&mut self, p: Pos, ring: RingRead, targets: u8) -> u8 {
        self.search.open_moves += u64::from(targets.count_ones());
        let offsets = self.lattice.ring();
        // The modules of the 5×5 window, from the mover's ring and the four
        // diagonal ring cells' cached codes (their rings cover the rest),
        // then every target's touch by one table lookup per byte of it:
        // four reads instead of one per target, and no loop over the target
        // bits, whose exit most queries mispredicted.
        let occupied = self.tables.modules[ring.code as usize];
        let mut window = RING_TO_WINDOW[occupied as usize];
        for (k, &d) in DIAGONALS.iter().enumerate() {
            let code = self.lattice.ring_code(ring.cell.wrapping_add_signed(offsets[d]));
            window |= DIAGONAL_SPREAD[k][self.tables.modules[code as usize] as usize];
        }
        let touched = &TOUCHED[self.config.motion as usize];
        let touching = touched_ring_cells(touched, window) & targets;
        if touching == 0 {
            return 0;
        }
        let required = &self.tables.required_pieces[self.config.motion as usize][occupied as usize];
        if required.count <= 1 {
            // The robot without the mover is one piece: any target touching it joins it.
            return touching;
        }
        self.decide_cut(p, ring.cell, touching, window, required)
    }

    /// [`World::decide_open`] when the required cells lie in several ring
    /// pieces: `targets` are the open moves whose target touches some
    /// module, `around` the modules of the 5×5 window (step 2 of the module docs). Inlined:
    /// a call of its own cost its callers more (the arguments through the
    /// stack) than its code costs the plain move's path.
    #[inline]
    fn decide_cut(&mut self, p: Pos, c: usize, targets: u8, around: u32, required: &RequiredPieces) -> u8 {
        self.search.cuts += 1;
        let lattice = &self.lattice;
        let (modules, spread, window) = (&self.tables.modules, self.spread, lattice.window());
        // The window cells next to window cell `w` that hold a module, plus
        // `WINDOW_ESCAPE` if a module next to it lies outside the window.
        let reach = |w: usize| {
            let code = lattice.ring_code(c.wrapping_add_signed(window[w]));
            spread[w][modules[code as usize] as usize]
        };
        let count = required.count as usize;
        let touched = &TOUCHED[self.config.motion as usize];
        let moore = self.config.motion == MotionModel::Free;
        let inside = around & !CENTRE;
        // The targets touching every whole piece found so far, and those pieces' cells.
        let mut touch_closed = 0xFFu8;
        let mut closed_cells = 0u32;
        let mut open_cells = 0u32;
        let mut open = false;
        for rank in 0..count {
            let seed = RING_TO_WINDOW[required.all_cells[rank] as usize];
            if seed & (closed_cells | open_cells) != 0 {
                // Already flooded from another ring piece it is joined to.
                continue;
            }
            if rank + 1 == count && !open {
                open = true;
                break;
            }
            // The window modules joined to the seed, a shift of the whole
            // set per step (the loop's only branch is its end), then its
            // border cells' rings for a module outside the window.
            let mut piece = seed;
            loop {
                let grown = dilate(piece, moore) & inside;
                if grown == piece {
                    break;
                }
                piece = grown;
            }
            let mut border = piece & WINDOW_BORDER;
            let mut reached = 0u32;
            while border != 0 {
                reached |= reach(border.trailing_zeros() as usize);
                border &= border - 1;
            }
            if reached & WINDOW_ESCAPE == 0 {
                touch_closed &= touched_ring_cells(touched, piece);
                closed_cells |= piece;
            } else if open {
                return self.decide_by_analysis(p, c, targets, required);
            } else {
                open = true;
                open_cells = piece;
            }
        }
        // A target is legal when it touches every whole piece, and the part
        // outside them if one is open.
        let legal =
            if open { touch_closed & touched_ring_cells(touched, around & !closed_cells) } else { touch_closed };
        legal & targets
    }

    /// The moves `targets` of the module at `p` (cell `c`) that keep the
    /// robot connected, by one robot-wide analysis (step 3 of the module docs).
    #[cold]
    #[inline(never)]
    fn decide_by_analysis(&mut self, p: Pos, c: usize, targets: u8, required: &RequiredPieces) -> u8 {
        let moore = self.config.motion == MotionModel::Free;
        self.search.analyses += 1;
        if let Some(legal) = self.board_legal(p, required, targets, moore) {
            self.search.board_analyses += 1;
            return legal;
        }
        let occ = window::occupancy(self.lattice.codes(), self.lattice.row_stride(), c);
        if let Some(legal) = window::legal_moves(occ, required, targets, moore) {
            self.search.window9 += 1;
            return legal;
        }
        self.lattice_legal(c, required, targets, moore)
    }

    /// The analysis on a small robot's bit board, if the robot is small and
    /// its box fits.
    #[inline]
    fn board_legal(&mut self, p: Pos, required: &RequiredPieces, targets: u8, moore: bool) -> Option<u8> {
        if self.positions.len() > BOARD_MAX_MODULES {
            return None;
        }
        let groups = &required.all_cells[..required.count as usize];
        // A tight box keeps the board in one `u64` for most small robots;
        // drawing it again costs less than floods on a loose `u128`.
        if !self.bounds_tight {
            self.bounds = board::Bounds::of(&self.positions);
            self.bounds_tight = true;
        }
        board::legal_targets(&self.positions, self.bounds, p, groups, targets, moore)
    }

    /// The analysis by one search of the robot without the mover (on cell
    /// `c`), seeded with each ring piece's required cells.
    fn lattice_legal(&mut self, c: usize, required: &RequiredPieces, targets: u8, moore: bool) -> u8 {
        let ring = *self.lattice.ring();
        let groups = required.count as usize;
        let mut seeds = [(0u8, 0usize); 8];
        let mut n = 0;
        for (g, &cells) in required.cells[..groups].iter().enumerate() {
            for d in bits(cells) {
                seeds[n] = (g as u8, c.wrapping_add_signed(ring[d]));
                n += 1;
            }
        }
        let around = Around {
            lattice: &self.lattice,
            modules: &self.tables.modules,
            mask: if moore { 0xFF } else { EDGE_CELLS },
            mover: c,
            modules_count: self.positions.len(),
        };
        let pieces = self.search.pieces(&around, &seeds[..n], groups);
        let mut legal = 0;
        for d in bits(targets) {
            let target = c.wrapping_add_signed(ring[d]);
            let mut touched = 0u8;
            for nb in around.next_to(target) {
                let piece = 1 << self.search.piece_of(nb, &pieces);
                touched |= if nb == c { 0 } else { piece };
            }
            legal |= u8::from(touched == pieces.all) << d;
        }
        legal
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::tables;

    /// The per-byte tables say, for every single window cell, what the
    /// model's spread table says of each ring cell's neighbours: the ring
    /// cell `d` touches window cell `w` iff `w` is among the cells the
    /// spread of `d`'s full ring reaches, the mover's cell left out.
    #[test]
    fn touched_tables_agree_with_the_spread_tables() {
        for model in [MotionModel::Free, MotionModel::Sliding] {
            let spread = &tables().spread[model as usize];
            let touched = &TOUCHED[model as usize];
            for w in 0..WINDOW_CELLS {
                let cell = 1u32 << w;
                let expected = (0..8).fold(0u8, |acc, d| {
                    let reach = spread[RING_WINDOW[d]][0xFF] & !CENTRE & !WINDOW_ESCAPE;
                    acc | (u8::from(reach & cell != 0) << d)
                });
                assert_eq!(touched_ring_cells(touched, cell), expected, "{model:?}, window cell {w}");
            }
        }
    }

    /// The mover's ring and the four diagonal rings cover the whole window,
    /// and each diagonal table is the free model's spread row of its cell
    /// (a compile-time copy, so the hot path needs no second table reference).
    #[test]
    fn the_diagonal_rings_and_the_ring_cover_the_window() {
        let covered = DIAGONAL_SPREAD.iter().fold(RING_TO_WINDOW[0xFF], |acc, t| acc | t[0xFF]);
        assert_eq!(covered, (1u32 << WINDOW_CELLS) - 1);
        let moore = &tables().spread[MotionModel::Free as usize];
        for (k, &d) in DIAGONALS.iter().enumerate() {
            assert_eq!(DIAGONAL_SPREAD[k], moore[RING_WINDOW[d]], "diagonal {d}");
        }
    }
}
