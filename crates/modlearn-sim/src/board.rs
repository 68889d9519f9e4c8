//! Exact connectivity of a small robot on one machine word.
//!
//! When the ring test and the local window test around a mover cannot decide
//! a move, the robot's connectivity after the move has to be decided from the
//! whole robot. For a small robot whose bounding box fits in 64 or 128 bits,
//! the robot is drawn as a bit board (one bit per cell of its bounding box,
//! row-major, each row followed by one always-zero pad bit) and flood-filled
//! from the mover's new cell with a handful of shifts and masks per step. The
//! robot is one piece iff the fill reaches every module. This is the plain
//! breadth-first search of [`crate::reference::is_connected`] done on a whole
//! frontier at once, so it is exact; `tests/it/differential.rs` checks it
//! against the reference.
//!
//! Why the pad bit makes the shifts safe: with `stride = width + 1`, shifting
//! the board by one bit moves a row's last cell into the pad bit and a row's
//! first cell into the previous row's pad bit, never into a cell of another
//! row. Pad bits are never set in the occupancy, and every step is masked by
//! the occupancy, so nothing leaks between rows. Shifting by `stride` moves
//! to the row above or below; bits shifted out of the word are cells outside
//! the bounding box, which hold no module.

use crate::geometry::Pos;
use std::ops::{BitAnd, BitOr, BitXor, Shl, Shr};

/// Robots of at most this many modules are decided on a bit board when
/// their bounding box fits (above it, the per-move cost of drawing the whole
/// robot would exceed that of the lattice search, whose cost is about the
/// smallest piece's size).
pub(crate) const BOARD_MAX_MODULES: usize = 32;

/// A machine word used as a bit board.
trait Board:
    Copy
    + Eq
    + BitOr<Output = Self>
    + BitAnd<Output = Self>
    + BitXor<Output = Self>
    + Shl<u32, Output = Self>
    + Shr<u32, Output = Self>
{
    const ZERO: Self;
    const ONE: Self;
    const BITS: u32;
}

impl Board for u64 {
    const ZERO: u64 = 0;
    const ONE: u64 = 1;
    const BITS: u32 = u64::BITS;
}

impl Board for u128 {
    const ZERO: u128 = 0;
    const ONE: u128 = 1;
    const BITS: u32 = u128::BITS;
}

/// A box of cells `[xmin, xmax] × [ymin, ymax]` that holds every module: the
/// world keeps one up to date cheaply (widened by each move, made tight again
/// only when a board does not fit), since any box holding the robot gives
/// the same answer; a loose one only costs board bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Bounds {
    pub(crate) xmin: i32,
    pub(crate) xmax: i32,
    pub(crate) ymin: i32,
    pub(crate) ymax: i32,
}

impl Bounds {
    /// The tight box of `cells` (an empty box for no cells).
    pub(crate) fn of(cells: &[Pos]) -> Bounds {
        let mut b = Bounds { xmin: i32::MAX, xmax: i32::MIN, ymin: i32::MAX, ymax: i32::MIN };
        for &p in cells {
            b = b.with(p);
        }
        b
    }

    /// The box widened to hold `p`.
    #[inline]
    pub(crate) fn with(self, p: Pos) -> Bounds {
        Bounds {
            xmin: self.xmin.min(p.x),
            xmax: self.xmax.max(p.x),
            ymin: self.ymin.min(p.y),
            ymax: self.ymax.max(p.y),
        }
    }
}

/// Whether the robot on `cells`, after the module at `from` moved to the empty
/// cell `to`, is one connected piece (8-neighbourhood with `moore`, else
/// 4-neighbourhood). `bounds` must hold every cell of `cells`. `None` if
/// `bounds` (widened to hold `to`) does not fit in 128 bits (the caller then
/// tightens the bounds or searches the lattice).
#[inline]
pub(crate) fn connected_after_move(cells: &[Pos], bounds: Bounds, from: Pos, to: Pos, moore: bool) -> Option<bool> {
    let Bounds { xmin, xmax, ymin, ymax } = bounds.with(to);
    debug_assert!(cells.iter().all(|p| (xmin..=xmax).contains(&p.x) && (ymin..=ymax).contains(&p.y)));
    let stride = (xmax - xmin + 2) as u32;
    let bits = stride * (ymax - ymin + 1) as u32;
    // `stride < BITS` as well keeps every shift amount below the word size.
    if bits <= u64::BITS && stride < u64::BITS {
        Some(connected_on::<u64>(cells, from, to, moore, xmin, ymin, stride))
    } else if bits <= u128::BITS && stride < u128::BITS {
        Some(connected_on::<u128>(cells, from, to, moore, xmin, ymin, stride))
    } else {
        None
    }
}

#[inline]
fn connected_on<B: Board>(cells: &[Pos], from: Pos, to: Pos, moore: bool, xmin: i32, ymin: i32, stride: u32) -> bool {
    let bit = |p: Pos| B::ONE << ((p.y - ymin) as u32 * stride + (p.x - xmin) as u32);
    debug_assert!(stride < B::BITS);
    let mut occ = B::ZERO;
    for &p in cells {
        occ = occ | bit(p);
    }
    // The mover leaves `from` (a module cell, so its bit is set: xor clears
    // it) for `to` (an empty cell).
    let seed = bit(to);
    occ = (occ ^ bit(from)) | seed;
    flood(occ, seed, stride, moore) == occ
}

/// The cells of `occ` reachable from `seed` through `occ`.
#[inline]
fn flood<B: Board>(occ: B, seed: B, stride: u32, moore: bool) -> B {
    let mut fill = seed;
    loop {
        let h = fill | (fill << 1) | (fill >> 1);
        let grown =
            if moore { h | (h << stride) | (h >> stride) } else { h | (fill << stride) | (fill >> stride) } & occ;
        if grown == fill {
            return fill;
        }
        fill = grown;
    }
}
