//! Plain, obviously-correct versions of the world's rules, kept for
//! validation of user input and as the other side of differential tests.

use crate::config::MotionModel;
use crate::geometry::{OFFSETS, Pos};
use std::collections::{HashSet, VecDeque};

/// Whether two cells are adjacent under the model's connectivity.
pub fn adjacent(a: Pos, b: Pos, motion: MotionModel) -> bool {
    let (dx, dy) = ((a.x - b.x).abs(), (a.y - b.y).abs());
    match motion {
        MotionModel::Free => dx <= 1 && dy <= 1 && (dx, dy) != (0, 0),
        MotionModel::Sliding => dx + dy == 1,
    }
}

/// The connected pieces of a set of cells under the model's connectivity,
/// largest first, each sorted; found by breadth-first search.
pub fn components(cells: &[Pos], motion: MotionModel) -> Vec<Vec<Pos>> {
    let all: HashSet<Pos> = cells.iter().copied().collect();
    let mut seen = HashSet::with_capacity(all.len());
    let mut pieces = Vec::new();
    let mut sorted = cells.to_vec();
    sorted.sort();
    for &start in &sorted {
        if !seen.insert(start) {
            continue;
        }
        let mut piece = vec![start];
        let mut queue = VecDeque::from([start]);
        while let Some(p) = queue.pop_front() {
            for (k, &(dx, dy)) in OFFSETS.iter().enumerate() {
                if motion == MotionModel::Sliding && k % 2 == 1 {
                    continue;
                }
                let q = Pos::new(p.x + dx, p.y + dy);
                if all.contains(&q) && seen.insert(q) {
                    piece.push(q);
                    queue.push_back(q);
                }
            }
        }
        piece.sort();
        pieces.push(piece);
    }
    pieces.sort_by_key(|p| std::cmp::Reverse(p.len()));
    pieces
}

/// Whether a set of cells is one connected piece.
pub fn is_connected(cells: &[Pos], motion: MotionModel) -> bool {
    components(cells, motion).len() <= 1
}
