//! Start shapes (SPEC section 2).

use crate::geometry::Pos;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_examples() {
        for (n, w, h) in [(2, 2, 1), (3, 3, 1), (4, 2, 2), (6, 3, 2), (9, 3, 3), (10, 4, 3)] {
            assert_eq!(default_dimensions(n), (w, h), "n = {n}");
            let cells = default_shape(n, Pos::new(0, 0));
            assert!(cells.iter().all(|p| (p.x as usize) < w && (p.y as usize) < h));
        }
    }
}
