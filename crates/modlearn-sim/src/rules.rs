//! Precomputed move rules: for every ring (the 8 cells around a mover, as a
//! ternary code) and every direction, whether the move is impossible, certainly
//! possible, or needs a search of the whole robot to decide.
//!
//! Why a local test is enough most of the time: the robot is connected before
//! the move. Every path between two modules that went through the mover's old
//! cell `p` enters and leaves `p` through cells of `p`'s ring. If, after the
//! move, every module of the ring that was adjacent to `p` (under the model's
//! connectivity), together with the mover's new cell `q` (which is itself in
//! the ring), lies in one connected piece *using ring cells only*, then each
//! such path can be rerouted around `p` inside the ring, and the mover is
//! attached: the robot is still connected. When the ring splits into several
//! pieces the pieces may still meet far away (around a hole), so the move is
//! referred to an exact search ([`crate::world`]). The test is therefore sound
//! and, with the search, exact; `tests/it` checks it against a plain BFS.

use crate::config::MotionModel;
use std::sync::OnceLock;

/// Cell code: nothing.
pub(crate) const EMPTY: u8 = 0;
/// Cell code: a module.
pub(crate) const MODULE: u8 = 1;
/// Cell code: an obstacle or the ground.
pub(crate) const SOLID: u8 = 2;

/// Powers of three, the weights of the ternary ring code.
pub(crate) const POW3: [u16; 8] = [1, 3, 9, 27, 81, 243, 729, 2187];
/// The number of ternary ring codes.
pub(crate) const RING_CODES: usize = 6561;

/// The verdict of the local rule on one move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Verdict {
    Impossible = 0,
    Possible = 1,
    NeedsSearch = 2,
}

pub(crate) struct MoveTables {
    /// `[model][code]`: the verdicts on all eight moves of a ring.
    pub(crate) verdicts: [Box<VerdictTable>; 2],
    /// Ternary ring code to binary observation.
    pub(crate) to_binary: Box<[u8]>,
    /// Ternary ring code to the ring cells that hold a module (bit `d` = direction `d`).
    pub(crate) modules: Box<[u8]>,
    /// `[model][occupancy]`: the cells next to a mover that every piece of
    /// the robot without it must hold one of, grouped by ring piece.
    pub(crate) required_pieces: [Box<[RequiredPieces]>; 2],
    /// `[model][window cell][module bits of that cell's ring]`: the cells
    /// of the 5×5 window around a mover that the window cell's neighbours
    /// holding modules occupy, under the model's connectivity, plus
    /// [`WINDOW_ESCAPE`] if one of them lies outside the window.
    pub(crate) spread: [Box<[[u32; 256]; WINDOW_CELLS]>; 2],
}

/// The number of cells of the 5×5 window around a mover.
pub(crate) const WINDOW_CELLS: usize = 25;
/// The window bit set's flag for "and cells outside the window".
pub(crate) const WINDOW_ESCAPE: u32 = 1 << WINDOW_CELLS;

/// The index of the cell `(dx, dy)` (each in `-2..=2`, relative to a mover)
/// in the 5×5 window: its bit in a window bit set.
#[inline]
pub(crate) const fn window_index(dx: i32, dy: i32) -> usize {
    ((dy + 2) * 5 + (dx + 2)) as usize
}

fn spread_table(moore: bool) -> Box<[[u32; 256]; WINDOW_CELLS]> {
    let mut t = Box::new([[0u32; 256]; WINDOW_CELLS]);
    for (w, row) in t.iter_mut().enumerate() {
        let (ox, oy) = ((w % 5) as i32 - 2, (w / 5) as i32 - 2);
        for (bits, out) in row.iter_mut().enumerate() {
            for (k, &(kx, ky)) in crate::geometry::OFFSETS.iter().enumerate() {
                if bits & (1 << k) != 0 && (moore || k % 2 == 0) {
                    let (x, y) = (ox + kx, oy + ky);
                    *out |= if x.abs() <= 2 && y.abs() <= 2 { 1 << window_index(x, y) } else { WINDOW_ESCAPE };
                }
            }
        }
    }
    t
}

/// The cells next to a mover, by ring piece, that the robot without the
/// mover keeps (all ring modules with Moore connectivity, the edge-adjacent
/// ones for sliding): every piece of the robot without the mover holds one
/// of them, so when they lie in one ring piece, the robot without the mover
/// is connected.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct RequiredPieces {
    /// How many ring pieces hold required cells (at most 4), smaller
    /// pieces (fewer cells) first.
    pub(crate) count: u8,
    /// Each such piece's required cells, as direction bits.
    pub(crate) cells: [u8; 4],
    /// Each such piece's cells, required or not.
    pub(crate) all_cells: [u8; 4],
}

impl std::fmt::Debug for MoveTables {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("MoveTables")
    }
}

/// The verdicts of the local rule on all eight moves of one ring, as two
/// bit masks over directions (bit `d` = the move towards direction `d`):
/// the moves that are certainly possible and those that need a search of
/// the robot; every other move is impossible. One lookup answers a whole
/// legality query when no move needs a search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct RingVerdicts {
    /// Moves the ring proves possible.
    pub(crate) possible: u8,
    /// Moves the ring cannot decide (the robot-wide test decides them).
    pub(crate) search: u8,
}

/// One model's verdicts, by ring code.
pub(crate) type VerdictTable = [RingVerdicts; RING_CODES];

/// The verdict on moving towards `dir` (`0..8`) with ring `code`.
#[inline]
pub(crate) fn verdict_of(table: &VerdictTable, code: u16, dir: usize) -> Verdict {
    let v = table[code as usize];
    if v.possible & (1 << dir) != 0 {
        Verdict::Possible
    } else if v.search & (1 << dir) != 0 {
        Verdict::NeedsSearch
    } else {
        Verdict::Impossible
    }
}

pub(crate) fn tables() -> &'static MoveTables {
    static TABLES: OnceLock<MoveTables> = OnceLock::new();
    TABLES.get_or_init(build)
}

/// The ring digits of a ternary code.
pub(crate) fn digits(code: u16) -> [u8; 8] {
    let mut d = [0u8; 8];
    let mut c = code;
    for slot in &mut d {
        *slot = (c % 3) as u8;
        c /= 3;
    }
    d
}

fn build() -> MoveTables {
    let mut free: Box<VerdictTable> =
        vec![RingVerdicts::default(); RING_CODES].into_boxed_slice().try_into().expect("size");
    let mut sliding = free.clone();
    let mut to_binary = vec![0u8; RING_CODES].into_boxed_slice();
    for code in 0..RING_CODES as u16 {
        let d = digits(code);
        to_binary[code as usize] = (0..8).fold(0u8, |acc, i| acc | (u8::from(d[i] != EMPTY) << i));
        for dir in 0..8 {
            for (table, model) in [(&mut free, MotionModel::Free), (&mut sliding, MotionModel::Sliding)] {
                let v = &mut table[code as usize];
                match verdict(model, &d, dir) {
                    Verdict::Impossible => {}
                    Verdict::Possible => v.possible |= 1 << dir,
                    Verdict::NeedsSearch => v.search |= 1 << dir,
                }
            }
        }
    }
    let modules = (0..RING_CODES as u16)
        .map(|code| digits(code).iter().enumerate().fold(0u8, |acc, (i, &d)| acc | (u8::from(d == MODULE) << i)))
        .collect();
    let pieces: [Box<[[u8; 8]]>; 2] =
        [true, false].map(|moore| (0..=255u8).map(|occ| ring_pieces(occ, moore)).collect());
    let required_pieces = [MotionModel::Free, MotionModel::Sliding].map(|model| {
        (0..=255u8)
            .map(|occ| required_pieces(&pieces[model as usize][occ as usize], required_cells(model, occ, 0)))
            .collect()
    });
    let spread = [spread_table(true), spread_table(false)];
    MoveTables { verdicts: [free, sliding], to_binary, modules, required_pieces, spread }
}

/// The required ring cells of a move (see the module docs): all ring modules
/// for Moore connectivity, the edge-adjacent ones for sliding; plus `q`.
#[inline]
pub(crate) fn required_cells(model: MotionModel, after: u8, q: u8) -> u8 {
    match model {
        MotionModel::Free => after,
        MotionModel::Sliding => (after & EDGE_CELLS) | q,
    }
}

/// Groups the `required` ring cells by their ring piece (`labels` as from [`ring_pieces`]).
fn required_pieces(labels: &[u8; 8], required: u8) -> RequiredPieces {
    let mut out = RequiredPieces::default();
    let mut slot = [u8::MAX; 8];
    for (k, &label) in labels.iter().enumerate() {
        if required & (1 << k) == 0 {
            continue;
        }
        let l = label as usize;
        if slot[l] == u8::MAX {
            slot[l] = out.count;
            out.count += 1;
        }
        out.cells[slot[l] as usize] |= 1 << k;
    }
    for (k, &label) in labels.iter().enumerate() {
        if label != 255 && slot[label as usize] != u8::MAX {
            out.all_cells[slot[label as usize] as usize] |= 1 << k;
        }
    }
    // Smaller pieces first (see `Window::pieces`).
    let n = out.count as usize;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (out.all_cells[i].count_ones(), i));
    let (cells, all) = (out.cells, out.all_cells);
    for (slot, &i) in order.iter().enumerate() {
        out.cells[slot] = cells[i];
        out.all_cells[slot] = all[i];
    }
    out
}

/// Labels the connected pieces of the occupied ring cells, using the same
/// ring adjacencies as [`ring_connected`]; 255 marks an empty cell.
fn ring_pieces(occupied: u8, moore: bool) -> [u8; 8] {
    let mut label = [255u8; 8];
    let mut next = 0;
    for start in 0..8 {
        if occupied & (1 << start) == 0 || label[start] != 255 {
            continue;
        }
        let reached = reach(occupied, start, moore);
        for (i, l) in label.iter_mut().enumerate() {
            if reached & (1 << i) != 0 {
                *l = next;
            }
        }
        next += 1;
    }
    label
}

/// Bits 0, 2, 4, 6: the ring cells that share an edge with the centre.
const EDGE_CELLS: u8 = 0b0101_0101;

pub(crate) fn verdict(model: MotionModel, d: &[u8; 8], dir: usize) -> Verdict {
    if d[dir] != EMPTY {
        return Verdict::Impossible;
    }
    let before: u8 = (0..8).fold(0, |acc, i| acc | (u8::from(d[i] == MODULE) << i));
    let q = 1u8 << dir;
    let after = before | q;
    let required = match model {
        MotionModel::Free => {
            if before == 0 {
                // The mover would touch nobody (a robot of one module).
                return Verdict::Impossible;
            }
            after
        }
        MotionModel::Sliding => {
            if dir.is_multiple_of(2) {
                // A straight move slides along two modules on one side.
                let left = (dir + 6) % 8;
                let right = (dir + 2) % 8;
                let left_corner = (dir + 7) % 8;
                let right_corner = (dir + 1) % 8;
                let slides = (d[left] == MODULE && d[left_corner] == MODULE)
                    || (d[right] == MODULE && d[right_corner] == MODULE);
                if !slides {
                    return Verdict::Impossible;
                }
            } else {
                // A diagonal move pivots around exactly one of the two cells
                // edge-adjacent to both ends; the other must be truly empty.
                let a = d[(dir + 7) % 8];
                let b = d[(dir + 1) % 8];
                let pivots = (a == MODULE && b == EMPTY) || (a == EMPTY && b == MODULE);
                if !pivots {
                    return Verdict::Impossible;
                }
            }
            required_cells(model, after, q)
        }
    };
    if ring_connected(after, required, model == MotionModel::Free) { Verdict::Possible } else { Verdict::NeedsSearch }
}

/// Whether all cells of `required` lie in one connected piece of the ring
/// cells in `occupied`, using adjacencies between ring cells only. Consecutive
/// ring cells share an edge; with Moore connectivity the edge cells N, E, S, W
/// also touch their neighbours two steps round the ring at a corner.
fn ring_connected(occupied: u8, required: u8, moore: bool) -> bool {
    if required == 0 {
        return true;
    }
    required & !reach(occupied, required.trailing_zeros() as usize, moore) == 0
}

/// The occupied ring cells reachable from `start` through ring adjacencies.
fn reach(occupied: u8, start: usize, moore: bool) -> u8 {
    let mut reached = 1u8 << start;
    let mut stack = [0usize; 8];
    let mut top = 1;
    stack[0] = start;
    while top > 0 {
        top -= 1;
        let i = stack[top];
        let mut next = [(i + 1) % 8, (i + 7) % 8, 8, 8];
        if moore && i % 2 == 0 {
            next[2] = (i + 2) % 8;
            next[3] = (i + 6) % 8;
        }
        for &j in &next {
            if j < 8 && occupied & (1 << j) != 0 && reached & (1 << j) == 0 {
                reached |= 1 << j;
                stack[top] = j;
                top += 1;
            }
        }
    }
    reached
}

#[cfg(test)]
mod tests {
    use super::*;

    fn code(d: [u8; 8]) -> [u8; 8] {
        d
    }

    #[test]
    fn single_module_cannot_move() {
        let d = code([0; 8]);
        for dir in 0..8 {
            assert_eq!(verdict(MotionModel::Free, &d, dir), Verdict::Impossible);
            assert_eq!(verdict(MotionModel::Sliding, &d, dir), Verdict::Impossible);
        }
    }

    #[test]
    fn moore_ring_chords() {
        // N and E touch at a corner even with NE empty.
        assert!(ring_connected(0b101, 0b101, true));
        assert!(!ring_connected(0b101, 0b101, false));
        // NE and SE never touch directly.
        assert!(!ring_connected(0b1010, 0b1010, true));
    }
}
