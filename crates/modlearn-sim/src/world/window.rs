//! The 9×9 window around a mover as one bit board, for cut moves of a
//! large robot that the 5×5 window of ring codes could not settle.
//!
//! The window's rows are 10 bits apart (9 cells and an always-zero pad bit,
//! so that shifting by one never wraps into the next row; see
//! [`crate::board`] for why the pad makes shifts safe), bottom row first, in
//! a `u128`. The robot without the mover is flood-filled from each of the
//! mover's required ring pieces: a flood that never touches the window's
//! border cells is a whole piece; when at most one flood (those that meet
//! are one) touches the border, it holds every other module, and the window
//! decides every move.

use crate::rules::RequiredPieces;

/// The set bits of a mask, as indices.
#[inline]
pub(super) fn bits(mut mask: u8) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let d = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            d
        })
    })
}

/// Bits between two rows.
const STRIDE: u32 = 10;
/// Every cell bit of the window (no pad bits).
const CELLS: u128 = {
    let mut m = 0u128;
    let mut r = 0;
    while r < 9 {
        m |= 0x1FF << (r * STRIDE);
        r += 1;
    }
    m
};
/// The cells of the window's outer ring.
const BORDER: u128 = {
    let mut m = 0u128;
    let mut r = 0;
    while r < 9 {
        m |= if r == 0 || r == 8 { 0x1FF } else { 0x101 } << (r * STRIDE);
        r += 1;
    }
    m
};

/// The bit of the cell `(dx, dy)` relative to the mover (each in `-4..=4`).
const fn cell(dx: i32, dy: i32) -> u128 {
    1 << ((dy + 4) as u32 * STRIDE + (dx + 4) as u32)
}

const CENTRE: u128 = cell(0, 0);

/// The ring cells of the mover, in direction order.
const RING: [u128; 8] =
    [cell(0, 1), cell(1, 1), cell(1, 0), cell(1, -1), cell(0, -1), cell(-1, -1), cell(-1, 0), cell(-1, 1)];

/// The window cells next to `cells` (8- or 4-neighbourhood), and `cells`.
#[inline]
fn neighbours(cells: u128, moore: bool) -> u128 {
    let h = cells | (cells << 1) | (cells >> 1);
    let grown = if moore { h | (h << STRIDE) | (h >> STRIDE) } else { h | (cells << STRIDE) | (cells >> STRIDE) };
    grown & CELLS
}

/// The module cells of the 9×9 window centred on lattice cell `c` of the
/// cell codes `cells` (rows `width` apart), the centre cleared. The lattice
/// keeps every module four cells or more inside it, so the window is too.
#[inline]
pub(super) fn occupancy(cells: &[u8], width: usize, c: usize) -> u128 {
    let mut occ = 0u128;
    let bottom_left = c - 4 * width - 4;
    for r in 0..9 {
        let row: &[u8; 9] = cells[bottom_left + r * width..][..9].try_into().expect("nine cells");
        // Cell codes are 0 empty, 1 module, 2 solid: bit 0 is the module
        // bit. The multiplication gathers the eight bytes' bit 0 into the
        // top byte (each lands on its own bit; no carries).
        let eight = u64::from_le_bytes(row[..8].try_into().expect("eight cells")) & 0x0101_0101_0101_0101;
        let bits = (eight.wrapping_mul(0x0102_0408_1020_4080) >> 56) | (u64::from(row[8] & 1) << 8);
        occ |= u128::from(bits) << (r as u32 * STRIDE);
    }
    occ & !CENTRE
}

/// The legal moves among `targets` (direction bits) of the mover, from the
/// window occupancy `occ` (the mover excluded) and its `required` ring
/// pieces; `None` if two floods that did not meet both touch the border
/// (they may meet outside the window).
pub(super) fn legal_moves(occ: u128, required: &RequiredPieces, targets: u8, moore: bool) -> Option<u8> {
    let mut closed = [0u128; 4];
    let mut closed_count = 0;
    let mut closed_cells = 0u128;
    let mut open_cells = 0u128;
    let mut open = false;
    let count = required.count as usize;
    for (rank, &ring_cells) in required.all_cells[..count].iter().enumerate() {
        let seed = bits(ring_cells).fold(0u128, |acc, d| acc | RING[d]);
        if seed & (closed_cells | open_cells) != 0 {
            continue;
        }
        if rank + 1 == count && !open {
            // All others are whole pieces: this one holds the rest.
            open = true;
            break;
        }
        let mut piece = seed;
        loop {
            let grown = neighbours(piece, moore) & occ;
            if grown == piece {
                break;
            }
            piece = grown;
        }
        if piece & BORDER == 0 {
            closed[closed_count] = piece;
            closed_count += 1;
            closed_cells |= piece;
        } else if open {
            return None;
        } else {
            open = true;
            open_cells = piece;
        }
    }
    let mut legal = 0;
    for d in bits(targets) {
        let near = neighbours(RING[d], moore) & occ;
        let mut ok = !open || near & !closed_cells != 0;
        for &piece in &closed[..closed_count] {
            ok &= near & piece != 0;
        }
        legal |= u8::from(ok) << d;
    }
    Some(legal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occupancy_reads_each_row() {
        let width = 12;
        let mut cells = vec![0u8; width * 12];
        let c = 5 * width + 5;
        // Modules at (-4, -4), (4, 4), (1, 0), a solid cell at (2, 0), the mover at the centre.
        cells[c - 4 * width - 4] = 1;
        cells[c + 4 * width + 4] = 1;
        cells[c + 1] = 1;
        cells[c + 2] = 2;
        cells[c] = 1;
        assert_eq!(occupancy(&cells, width, c), cell(-4, -4) | cell(4, 4) | cell(1, 0));
    }
}
