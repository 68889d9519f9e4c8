//! Plain, obviously-correct versions of the world's rules, kept for
//! validation of user input and as the other side of differential tests.

use crate::config::MotionModel;
use crate::geometry::{Action, ActionSet, Direction, OFFSETS, Pos};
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

/// Whether the cell `c` holds nothing, given the robot's cells and the
/// obstacles (ground is `y < 0`).
fn is_empty(c: Pos, modules: &HashSet<Pos>, obstacles: &HashSet<Pos>) -> bool {
    c.y >= 0 && !obstacles.contains(&c) && !modules.contains(&c)
}

/// SPEC section 4, literally, one direction at a time: whether module `m`
/// of the robot on `positions` (whose cells are `modules`) can move towards
/// `dir`. Both models: the target is empty. `free`: the mover touches
/// another module afterwards. `sliding`: a straight move has two modules on
/// one perpendicular side (beside the mover and beside the target); a
/// diagonal move has exactly one module among the two cells edge-adjacent to
/// both ends and the other truly empty. Then the robot after the move is
/// one piece under the model (a plain BFS of the whole robot).
pub fn is_possible(
    motion: MotionModel,
    obstacles: &HashSet<Pos>,
    modules: &HashSet<Pos>,
    positions: &[Pos],
    m: usize,
    dir: Direction,
) -> bool {
    let p = positions[m];
    let q = p.step(dir);
    if !is_empty(q, modules, obstacles) {
        return false;
    }
    let (dx, dy) = dir.offset();
    let module = |c: Pos| modules.contains(&c);
    let local = match motion {
        MotionModel::Free => OFFSETS.iter().any(|&(ox, oy)| {
            let r = Pos::new(q.x + ox, q.y + oy);
            r != p && module(r)
        }),
        MotionModel::Sliding if dx == 0 || dy == 0 => {
            let sides = if dx == 0 { [(1, 0), (-1, 0)] } else { [(0, 1), (0, -1)] };
            sides.iter().any(|&(sx, sy)| module(Pos::new(p.x + sx, p.y + sy)) && module(Pos::new(q.x + sx, q.y + sy)))
        }
        MotionModel::Sliding => {
            let (a, b) = (Pos::new(p.x + dx, p.y), Pos::new(p.x, p.y + dy));
            (module(a) && is_empty(b, modules, obstacles)) || (is_empty(a, modules, obstacles) && module(b))
        }
    };
    if !local {
        return false;
    }
    let mut after = positions.to_vec();
    after[m] = q;
    is_connected(&after, motion)
}

/// The actions module `m` can execute (SPEC section 4): each direction
/// decided by [`is_possible`], and `Nop`, which always can.
pub fn legal_actions(motion: MotionModel, obstacles: &HashSet<Pos>, positions: &[Pos], m: usize) -> ActionSet {
    let modules: HashSet<Pos> = positions.iter().copied().collect();
    Direction::ALL
        .into_iter()
        .filter(|&d| is_possible(motion, obstacles, &modules, positions, m, d))
        .fold(ActionSet::EMPTY.with(Action::Nop), |set, d| set.with(Action::from(d)))
}
