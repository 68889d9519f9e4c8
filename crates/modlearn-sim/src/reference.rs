//! Plain, obviously-correct versions of the world's rules, kept for
//! validation of user input and as the other side of differential tests and
//! of the fuzz target of the simulator (`fuzz/`): connectivity, the motion
//! rules of SPEC section 4, gravity (section 5), observations (section 3) and
//! the invariants every action keeps. Written for obviousness, not speed:
//! hash sets of cells and a plain breadth-first search; they share no code
//! with the simulator's ring tables, search or lattice window.

use crate::config::{GroundMode, MotionModel, ObservationMode};
use crate::geometry::{Action, ActionSet, Direction, OFFSETS, Pos};
use crate::lattice::Cell;
use crate::world::World;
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

/// What the cell `c` holds, given the robot's cells and the obstacles.
pub fn cell_of(c: Pos, modules: &HashSet<Pos>, obstacles: &HashSet<Pos>) -> Cell {
    if c.y < 0 {
        Cell::Ground
    } else if obstacles.contains(&c) {
        Cell::Obstacle
    } else if modules.contains(&c) {
        Cell::Module
    } else {
        Cell::Empty
    }
}

fn at(p: Pos, (dx, dy): (i32, i32)) -> Pos {
    Pos::new(p.x + dx, p.y + dy)
}

/// SPEC section 4, literally: whether the module at `positions[m]` can move
/// towards `dir`. Both models: the target is empty. `free`: the mover touches
/// another module afterwards (8-neighbourhood). `sliding`: a straight move has
/// two modules on one perpendicular side (at the mover's cell and the
/// target's); a diagonal move has exactly one module among the two cells
/// edge-adjacent to both ends and the other truly empty. Then the robot after
/// the move is connected under the model (plain BFS).
pub fn possible(motion: MotionModel, obstacles: &HashSet<Pos>, positions: &[Pos], m: usize, dir: Direction) -> bool {
    let modules: HashSet<Pos> = positions.iter().copied().collect();
    is_possible(motion, obstacles, &modules, positions, m, dir)
}

/// [`possible`] with the set of the robot's cells already built.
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
    let cell = |c: Pos| cell_of(c, modules, obstacles);
    if cell(q) != Cell::Empty {
        return false;
    }
    let (dx, dy) = dir.offset();
    let local = match motion {
        MotionModel::Free => OFFSETS.iter().map(|&o| at(q, o)).any(|r| r != p && modules.contains(&r)),
        MotionModel::Sliding if dx == 0 || dy == 0 => {
            let sides = if dx == 0 { [(1, 0), (-1, 0)] } else { [(0, 1), (0, -1)] };
            sides.iter().any(|&s| cell(at(p, s)) == Cell::Module && cell(at(q, s)) == Cell::Module)
        }
        MotionModel::Sliding => {
            let a = cell(Pos::new(p.x + dx, p.y));
            let b = cell(Pos::new(p.x, p.y + dy));
            (a == Cell::Module && b == Cell::Empty) || (a == Cell::Empty && b == Cell::Module)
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
/// decided on its own by [`is_possible`], and `Nop`, which always can.
pub fn legal_actions(motion: MotionModel, obstacles: &HashSet<Pos>, positions: &[Pos], m: usize) -> ActionSet {
    let modules: HashSet<Pos> = positions.iter().copied().collect();
    Direction::ALL
        .into_iter()
        .filter(|&d| is_possible(motion, obstacles, &modules, positions, m, d))
        .fold(ActionSet::EMPTY.with(Action::Nop), |set, d| set.with(Action::from(d)))
}

/// Whether some module has ground or an obstacle directly below it.
pub fn supported(positions: &[Pos], obstacles: &HashSet<Pos>) -> bool {
    positions.iter().any(|p| p.y == 0 || obstacles.contains(&Pos::new(p.x, p.y - 1)))
}

/// SPEC section 5: the rigid robot falls one row at a time until supported;
/// returns the rows fallen. Every robot lands: the ground is below it.
pub fn fall(positions: &mut [Pos], obstacles: &HashSet<Pos>) -> u32 {
    let mut rows = 0;
    while !positions.is_empty() && !supported(positions, obstacles) {
        for p in positions.iter_mut() {
            p.y -= 1;
        }
        rows += 1;
    }
    rows
}

/// What the module at `positions[m]` does when it tries `a`:
/// `(moved, to, fall)`, and every module's cell after the move and the fall.
pub fn step(
    motion: MotionModel,
    obstacles: &HashSet<Pos>,
    positions: &[Pos],
    m: usize,
    a: Action,
) -> ((bool, Pos, u32), Vec<Pos>) {
    let p = positions[m];
    let mut after = positions.to_vec();
    match a.direction() {
        Some(dir) if possible(motion, obstacles, positions, m, dir) => {
            after[m] = p.step(dir);
            let rows = fall(&mut after, obstacles);
            ((true, p.step(dir), rows), after)
        }
        _ => ((false, p, 0), after),
    }
}

/// SPEC section 3, literally: `o = Σ c_i · base^i` over N, NE, …, NW.
pub fn observe(
    positions: &[Pos],
    obstacles: &HashSet<Pos>,
    m: usize,
    mode: ObservationMode,
    ground: GroundMode,
) -> u32 {
    let modules: HashSet<Pos> = positions.iter().copied().collect();
    let base: u32 = match mode {
        ObservationMode::Binary => 2,
        ObservationMode::Ternary => 3,
    };
    let mut o = 0;
    for (i, &off) in OFFSETS.iter().enumerate() {
        let c = match (cell_of(at(positions[m], off), &modules, obstacles), mode) {
            (Cell::Empty, _) => 0,
            (Cell::Module, _) => 1,
            (Cell::Ground, _) if ground == GroundMode::Hidden => 0,
            (Cell::Obstacle | Cell::Ground, ObservationMode::Binary) => 1,
            (Cell::Obstacle | Cell::Ground, ObservationMode::Ternary) => 2,
        };
        o += c * base.pow(i as u32);
    }
    o
}

/// The world invariants of SPEC sections 1, 2, 4 and 5 that must hold after
/// every action, checked from the positions alone: `n` modules, no two in one
/// cell, none inside the ground or an obstacle, one piece under the model's
/// connectivity, gravity settled, and the lattice agreeing with the positions.
pub fn check_invariants(world: &World, n: usize, obstacles: &HashSet<Pos>) -> Result<(), String> {
    let pos = world.positions();
    let mut problems = Vec::new();
    if world.len() != n || pos.len() != n {
        problems.push(format!("module count changed: {} -> {}", n, pos.len()));
    }
    let distinct: HashSet<Pos> = pos.iter().copied().collect();
    if distinct.len() != pos.len() {
        problems.push("two modules share a cell".to_string());
    }
    if let Some(p) = pos.iter().find(|p| p.y < 0) {
        problems.push(format!("a module is inside the ground at {p}"));
    }
    if let Some(p) = pos.iter().find(|p| obstacles.contains(p)) {
        problems.push(format!("a module is inside an obstacle at {p}"));
    }
    let motion = world.config().motion;
    if !is_connected(pos, motion) {
        let pieces = components(pos, motion).len();
        problems.push(format!("the robot is in {pieces} pieces under the {motion} model"));
    }
    if !supported(pos, obstacles) {
        problems.push("gravity has not settled: no module rests on ground or an obstacle".to_string());
    }
    if !world.is_settled() {
        problems.push("World::is_settled() is false".to_string());
    }
    for (i, &p) in pos.iter().enumerate() {
        let want = if obstacles.contains(&p) { Cell::Obstacle } else { Cell::Module };
        if world.lattice().cell(p) != want {
            problems.push(format!("the lattice does not hold module {i} at {p}"));
        }
    }
    if problems.is_empty() { Ok(()) } else { Err(format!("{}\n{}", problems.join("\n"), world.picture())) }
}
