//! ASCII pictures of the lattice, the format of scenario files and test snapshots.

use crate::geometry::Pos;
use std::collections::HashSet;

/// Draws modules `o` and obstacles `#` on `.`, one row a line from the top,
/// with one empty cell of border and a ground line `=` below `y = 0`.
pub fn draw(modules: impl IntoIterator<Item = Pos>, obstacles: &[Pos]) -> String {
    let modules: HashSet<Pos> = modules.into_iter().collect();
    let obstacles: HashSet<Pos> = obstacles.iter().copied().collect();
    let all = || modules.iter().chain(obstacles.iter());
    let xmin = all().map(|p| p.x).min().unwrap_or(0) - 1;
    let xmax = all().map(|p| p.x).max().unwrap_or(0) + 1;
    let ymax = all().map(|p| p.y).max().unwrap_or(0) + 1;
    let mut out = String::new();
    for y in (0..=ymax).rev() {
        for x in xmin..=xmax {
            let p = Pos::new(x, y);
            out.push(if modules.contains(&p) {
                'o'
            } else if obstacles.contains(&p) {
                '#'
            } else {
                '.'
            });
        }
        out.push('\n');
    }
    out.extend(std::iter::repeat_n('=', (xmax - xmin + 1) as usize));
    out.push('\n');
    out
}
