//! Start shapes (SPEC section 2).

use crate::geometry::{OFFSETS, Pos};
use crate::motion::MotionModel;

/// The SPEC default start shape for `n` modules: height `h = floor(sqrt(n))`,
/// width `w = ceil(n / h)`, filled row by row from the bottom, left to right,
/// the last row partial and left-aligned; bottom-left cell at `origin`.
///
/// ```
/// use modlearn_sim::{Pos, default_shape};
/// // 10 modules: a 4×3 block whose top row holds 2.
/// let cells = default_shape(10, Pos::new(0, 0));
/// assert_eq!(cells.len(), 10);
/// assert_eq!(cells[9], Pos::new(1, 2));
/// ```
pub fn default_shape(n: usize, origin: Pos) -> Vec<Pos> {
    if n == 0 {
        return Vec::new();
    }
    let (w, _) = default_dimensions(n);
    (0..n).map(|i| Pos::new(origin.x + (i % w) as i32, origin.y + (i / w) as i32)).collect()
}

/// `(width, height)` of the default start shape for `n > 0` modules.
pub fn default_dimensions(n: usize) -> (usize, usize) {
    let h = n.isqrt().max(1);
    (n.div_ceil(h), h)
}

/// The connected pieces of a set of cells under `motion`'s connectivity
/// (8-neighbour for `free`, 4-neighbour for `sliding`), for checking what a
/// user gives (start shapes, scenario maps). Each piece's cells are sorted;
/// the pieces come largest first, pieces of one size in the order of their
/// smallest cells. A union of sorted indices, so that checking a large robot
/// stays `O(N log N)`.
pub(crate) fn pieces(cells: &[Pos], motion: MotionModel) -> Vec<Vec<Pos>> {
    let mut sorted = cells.to_vec();
    sorted.sort();
    sorted.dedup();
    let mut parent: Vec<usize> = (0..sorted.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let step = if motion == MotionModel::Sliding { 2 } else { 1 };
    for (i, &p) in sorted.iter().enumerate() {
        for &(dx, dy) in OFFSETS.iter().step_by(step) {
            if let Ok(j) = sorted.binary_search(&Pos::new(p.x + dx, p.y + dy)) {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                // The smaller index is the root, so a piece's root is its smallest cell.
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut slot = vec![usize::MAX; sorted.len()];
    let mut out: Vec<Vec<Pos>> = Vec::new();
    for (i, &p) in sorted.iter().enumerate() {
        let r = root(&mut parent, i);
        if slot[r] == usize::MAX {
            slot[r] = out.len();
            out.push(Vec::new());
        }
        out[slot[r]].push(p);
    }
    out.sort_by_key(|piece| std::cmp::Reverse(piece.len()));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_are_the_reference_components() {
        let mut rng = crate::rng_from_seed(11);
        for _ in 0..2000 {
            let n = 1 + crate::below(&mut rng, 14) as usize;
            let cells: Vec<Pos> =
                (0..n).map(|_| Pos::new(crate::below(&mut rng, 6) as i32, crate::below(&mut rng, 5) as i32)).collect();
            let mut cells = cells;
            cells.sort();
            cells.dedup();
            for motion in [MotionModel::Free, MotionModel::Sliding] {
                assert_eq!(
                    pieces(&cells, motion),
                    crate::reference::components(&cells, motion),
                    "{cells:?} {motion:?}"
                );
            }
        }
    }

    #[test]
    fn spec_examples() {
        for (n, w, h) in [(2, 2, 1), (3, 3, 1), (4, 2, 2), (6, 3, 2), (9, 3, 3), (10, 4, 3)] {
            assert_eq!(default_dimensions(n), (w, h), "n = {n}");
            let cells = default_shape(n, Pos::new(0, 0));
            assert!(cells.iter().all(|p| (p.x as usize) < w && (p.y as usize) < h));
        }
    }
}
