//! Exact connectivity of a small robot on one machine word.
//!
//! When the ring table and the window around a mover cannot decide its moves
//! (`world/legality.rs`), the pieces of the robot without the mover have to be
//! found in the whole robot. For a small robot whose bounding box fits in 64
//! or 128 bits, the robot is drawn as a bit board (one bit per cell of its
//! bounding box, row-major, each row followed by one always-zero pad bit) and
//! flood-filled from each piece with a handful of shifts and masks per step.
//! This is the plain breadth-first search of [`crate::reference`] done on a
//! whole frontier at once, so it is exact; `tests/it/legality.rs` checks it
//! against the reference.
//!
//! Why the pad bit makes the shifts safe: with `stride = width + 1`, shifting
//! the board by one bit moves a row's last cell into the pad bit and a row's
//! first cell into the previous row's pad bit, never into a cell of another
//! row. Pad bits are never set in the occupancy, and every step is masked by
//! the occupancy, so nothing leaks between rows. Shifting by `stride` moves
//! to the row above or below; bits shifted out of the word are cells outside
//! the bounding box, which hold no module.

use crate::geometry::{OFFSETS, Pos, ring_sets};
use std::ops::{BitAnd, BitOr, BitXor, Not, Shl, Shr};

/// Robots of at most this many modules are decided on a bit board when
/// their bounding box fits (above it, the per-move cost of drawing the whole
/// robot would exceed that of the lattice search, whose cost is about the
/// smallest piece's size).
pub(crate) const BOARD_MAX_MODULES: usize = 32;

/// Whether every legality analysis of a robot of `n` modules is decided on
/// the bit board, so that the lattice search (and its marks, one `u32` a
/// window cell) is never needed. A connected robot of `n` modules spans at
/// most `n` columns and `n` rows; the mover's neighbours widen its box by at
/// most one column and one row (the mover cannot be on both edges of a box
/// at least two wide, and a box one wide becomes three), so the board needs
/// at most `(n + 2) · (n + 1)` bits with its spare column: 110 for 9 modules.
pub(crate) fn always_fits(n: usize) -> bool {
    n <= BOARD_MAX_MODULES && (n as u64 + 2) * (n as u64 + 1) <= u128::BITS as u64
}

/// A machine word used as a bit board.
trait Board:
    Copy
    + Eq
    + BitOr<Output = Self>
    + BitAnd<Output = Self>
    + BitXor<Output = Self>
    + Not<Output = Self>
    + Shl<u32, Output = Self>
    + Shr<u32, Output = Self>
{
    const ZERO: Self;
    const ONE: Self;
    /// The board whose low bits are `bits`.
    fn from_low(bits: u16) -> Self;
    /// The board's low 16 bits.
    fn low(self) -> u16;
}

impl Board for u64 {
    const ZERO: u64 = 0;
    const ONE: u64 = 1;
    fn from_low(bits: u16) -> u64 {
        u64::from(bits)
    }
    fn low(self) -> u16 {
        self as u16
    }
}

impl Board for u128 {
    const ZERO: u128 = 0;
    const ONE: u128 = 1;
    fn from_low(bits: u16) -> u128 {
        u128::from(bits)
    }
    fn low(self) -> u16 {
        self as u16
    }
}

/// The 3×3 block round a cell as nine bits, `3 · row + column` with row 0
/// the row below the cell and column 0 the column west of it: the bit of
/// the ring cell in each direction.
const BLOCK_BIT: [u32; 8] = {
    let mut bits = [0u32; 8];
    let mut d = 0;
    while d < 8 {
        let (dx, dy) = OFFSETS[d];
        bits[d] = 1 << ((dy + 1) * 3 + dx + 1);
        d += 1;
    }
    bits
};

/// The block bits of each set of ring directions.
const RING_TO_BLOCK: [u32; 256] = ring_sets(BLOCK_BIT);

/// The ring directions of each set of block bits (the centre ignored).
const BLOCK_TO_RING: [u8; 512] = {
    let mut table = [0u8; 512];
    let mut block = 0;
    while block < 512 {
        let mut d = 0;
        while d < 8 {
            if block & BLOCK_BIT[d] as usize != 0 {
                table[block] |= 1 << d;
            }
            d += 1;
        }
        block += 1;
    }
    table
};

/// A box of cells `[xmin, xmax] × [ymin, ymax]` that holds every module.
/// Any such box gives the same answer; a loose one only costs board bits
/// (the world draws the tight one when a board needs it).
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

/// Which of the moves of the module at `from` towards the directions in
/// `targets` (bit `d` = direction `d`; the target cells must be empty) keep
/// the robot on `cells` one connected piece, as a mask of the same kind.
/// `groups` are the mover's ring pieces that hold its required cells (every
/// piece of the robot without the mover holds one of those), as direction
/// bits, at least two ([`crate::rules::RequiredPieces`]).
/// `bounds` must hold every cell of `cells`; `None` if the box around them
/// and `from`'s neighbours does not fit in 128 bits.
///
/// All moves are decided by one analysis of the robot without the mover: a
/// flood grows from each group in turn; two that meet are one piece; one that
/// stops growing is a whole piece; once at most one still grows, the cells
/// no finished flood holds are the last piece. A move to `q` is legal iff
/// `q` touches every piece (then the mover joins them all; a piece it does
/// not touch would be cut off). With two groups (nearly every query) both
/// floods grow in one loop whose only branch is its end, and the targets
/// that touch a piece are read from the mover's 3×3 block of the piece's
/// grown set by one table lookup, not tested one by one.
#[inline]
pub(crate) fn legal_targets(
    cells: &[Pos],
    bounds: Bounds,
    from: Pos,
    groups: &[u8],
    targets: u8,
    moore: bool,
) -> Option<u8> {
    let b = bounds.with(Pos::new(from.x - 1, from.y - 1)).with(Pos::new(from.x + 1, from.y + 1));
    let stride = (b.xmax - b.xmin + 2) as u32;
    let bits = stride * (b.ymax - b.ymin + 1) as u32;
    if bits <= u64::BITS && stride < u64::BITS {
        Some(legal_targets_on::<u64>(cells, b, from, groups, targets, moore, stride))
    } else if bits <= u128::BITS && stride < u128::BITS {
        Some(legal_targets_on::<u128>(cells, b, from, groups, targets, moore, stride))
    } else {
        None
    }
}

#[inline]
fn legal_targets_on<B: Board>(
    cells: &[Pos],
    b: Bounds,
    from: Pos,
    groups: &[u8],
    targets: u8,
    moore: bool,
    stride: u32,
) -> u8 {
    let index = |p: Pos| (p.y - b.ymin) as u32 * stride + (p.x - b.xmin) as u32;
    let mut occ = B::ZERO;
    for &p in cells {
        occ = occ | (B::ONE << index(p));
    }
    occ = occ ^ (B::ONE << index(from));
    // The mover's 3×3 block lies inside the board (its box holds the
    // mover's neighbours), so its bits are three runs of three, `stride`
    // apart, from `corner`.
    let corner = index(from) - stride - 1;
    let ring = |dirs: u8| {
        let block = B::from_low(RING_TO_BLOCK[dirs as usize] as u16);
        ((block & B::from_low(0o7))
            | ((block & B::from_low(0o70)) << (stride - 3))
            | ((block & B::from_low(0o700)) << (2 * stride - 6)))
            << corner
    };
    // The ring directions whose cell is next to a cell of `piece`.
    let touching = |piece: B| {
        let near = neighbours(piece, stride, moore) >> corner;
        let block =
            (near.low() & 0o7) | ((near >> stride).low() & 0o7) << 3 | ((near >> (2 * stride)).low() & 0o7) << 6;
        BLOCK_TO_RING[block as usize]
    };
    let n = groups.len();
    debug_assert!((2..=4).contains(&n));
    if n == 2 {
        // Both floods grow a step at a time until they meet (the robot
        // without the mover is one piece) or one stops (it is a whole piece,
        // and the other holds every other module): one exit test per step.
        let (mut a, mut c) = (ring(groups[0]), ring(groups[1]));
        loop {
            let (grown_a, grown_c) = (neighbours(a, stride, moore) & occ, neighbours(c, stride, moore) & occ);
            let met = grown_a & grown_c != B::ZERO;
            if met | (grown_a == a) | (grown_c == c) {
                if met {
                    return targets;
                }
                let whole = if grown_a == a { a } else { c };
                return targets & touching(whole) & touching(occ & !whole);
            }
            (a, c) = (grown_a, grown_c);
        }
    }
    let mut fronts = [B::ZERO; 4];
    for (front, &g) in fronts.iter_mut().zip(groups) {
        *front = ring(g);
    }
    // Bits of the fronts that stopped growing (whole pieces) and of those
    // merged into another.
    let (mut finished, mut merged) = (0u8, 0u8);
    let mut growing = n;
    'grow: while growing > 1 {
        for i in 0..n {
            if (finished | merged) & (1 << i) != 0 {
                continue;
            }
            let mut grown = neighbours(fronts[i], stride, moore) & occ;
            if grown == fronts[i] {
                finished |= 1 << i;
                growing -= 1;
                if growing <= 1 {
                    break 'grow;
                }
                continue;
            }
            for (j, &front) in fronts[..n].iter().enumerate() {
                if j != i && merged & (1 << j) == 0 && grown & front != B::ZERO {
                    debug_assert!(finished & (1 << j) == 0, "a whole piece met another flood");
                    grown = grown | front;
                    merged |= 1 << j;
                    growing -= 1;
                }
            }
            fronts[i] = grown;
            if growing <= 1 {
                break 'grow;
            }
        }
    }
    let mut legal = targets;
    let mut rest = occ;
    for (i, &front) in fronts[..n].iter().enumerate() {
        if finished & (1 << i) != 0 {
            legal &= touching(front);
            rest = rest & !front;
        }
    }
    // The flood still growing holds the rest, so `rest` is never empty.
    legal & touching(rest)
}

/// The cells next to the cells of `cells` (8-neighbourhood with `moore`,
/// else 4-neighbourhood), and the cells themselves.
#[inline]
fn neighbours<B: Board>(cells: B, stride: u32, moore: bool) -> B {
    let h = cells | (cells << 1) | (cells >> 1);
    if moore { h | (h << stride) | (h >> stride) } else { h | (cells << stride) | (cells >> stride) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nine_modules_always_fit_the_board() {
        assert!(always_fits(9) && !always_fits(10));
        // The widest box of n connected modules: a diagonal, the mover at a corner.
        for n in [9, 10] {
            let cells: Vec<Pos> = (0..n).map(|i| Pos::new(i, i)).collect();
            for from in [cells[0], cells[n as usize - 1], cells[4]] {
                let got = legal_targets(&cells, Bounds::of(&cells), from, &[0b1, 0b1_0000], 0, true);
                assert_eq!(got.is_some(), n == 9 || from == cells[4], "{n} modules, mover at {from}");
            }
        }
    }
}
