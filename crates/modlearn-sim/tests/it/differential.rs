//! Differential test: the simulator's fast move decision (ring table, then
//! the local checks around the mover, then the whole-robot search as the
//! last fallback) against the plain BFS decision of
//! [`crate::support::ref_possible`], on random configurations from a dozen
//! modules to a few thousand: rings, spirals, grids with holes, snakes,
//! blobs, with and without obstacles, under both models. Besides fixed
//! configurations, random walks of executed moves (with gravity) carry the
//! comparison into configurations no generator draws.

use crate::support::{grow_shape, ref_possible, ref_possible_in, ref_step};
use modlearn_sim::{
    Action, Cell, Direction, ModuleId, MotionModel, OFFSETS, Pos, SimRng, World, WorldConfig, below, rng_from_seed,
    unit,
};
use std::collections::HashSet;

/// How the fast decisions were reached, and what they were: `local` by the
/// ring table, the isolated-mover check or the 5×5 window test (no search
/// counted), `board_*` by the bit board of a small robot
/// ([`World::board_search_calls`]), `search_*` by the lattice search (the
/// rest of [`World::search_calls`]).
#[derive(Debug, Default)]
struct Tally {
    queries: u64,
    local: u64,
    board_true: u64,
    board_false: u64,
    search_true: u64,
    search_false: u64,
}

/// A rectangle's outline: one big hole.
pub(crate) fn ring(w: i32, h: i32) -> Vec<Pos> {
    let mut cells = Vec::new();
    for x in 0..w {
        for y in 0..h {
            if x == 0 || y == 0 || x == w - 1 || y == h - 1 {
                cells.push(Pos::new(x, y));
            }
        }
    }
    cells
}

/// A square spiral path with one empty cell between its arms: a long path
/// whose ends are far apart along it and close in the plane.
pub(crate) fn spiral(len: i32) -> Vec<Pos> {
    let mut arms = vec![len, len, len];
    let mut l = len - 2;
    while l > 0 {
        arms.extend([l, l]);
        l -= 2;
    }
    let dirs = [(1, 0), (0, 1), (-1, 0), (0, -1)];
    let mut p = Pos::new(0, 0);
    let mut cells = vec![p];
    for (i, &arm) in arms.iter().enumerate() {
        let (dx, dy) = dirs[i % 4];
        for _ in 0..arm {
            p = Pos::new(p.x + dx, p.y + dy);
            cells.push(p);
        }
    }
    cells
}

/// A filled rectangle with random holes; the largest edge-connected piece.
pub(crate) fn holed_grid(rng: &mut SimRng, w: i32, h: i32, p_hole: f64) -> Vec<Pos> {
    let mut cells = Vec::new();
    for x in 0..w {
        for y in 0..h {
            let border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
            if border || unit(rng) >= p_hole {
                cells.push(Pos::new(x, y));
            }
        }
    }
    modlearn_sim::reference::components(&cells, MotionModel::Sliding).swap_remove(0)
}

/// A self-avoiding random walk that prefers to keep its direction (and
/// branches off an earlier cell when trapped); with
/// `diagonal`, it also steps diagonally (8-connected only: `free`).
pub(crate) fn snake(rng: &mut SimRng, len: usize, diagonal: bool) -> Vec<Pos> {
    let mut p = Pos::new(0, 0);
    let mut cells = vec![p];
    let mut seen: HashSet<Pos> = cells.iter().copied().collect();
    let mut k = 2;
    let mut stuck = 0;
    while cells.len() < len {
        if stuck > 8 {
            // Trapped: branch off from a random cell (the snake becomes a tree).
            p = cells[below(rng, cells.len() as u32) as usize];
            stuck = 0;
        }
        if unit(rng) < 0.3 {
            k = below(rng, 8) as usize;
        }
        let k2 = if diagonal { k } else { k & !1 };
        let q = Pos::new(p.x + OFFSETS[k2].0, p.y + OFFSETS[k2].1);
        if q.y >= 0 && !seen.contains(&q) {
            seen.insert(q);
            cells.push(q);
            p = q;
            stuck = 0;
        } else {
            k = below(rng, 8) as usize;
            stuck += 1;
        }
    }
    cells
}

/// Random obstacles in and around the shape's bounding box, off the shape.
pub(crate) fn sprinkle(rng: &mut SimRng, shape: &[Pos], density: f64) -> Vec<Pos> {
    let cells: HashSet<Pos> = shape.iter().copied().collect();
    let (x0, x1) = (shape.iter().map(|p| p.x).min().unwrap() - 2, shape.iter().map(|p| p.x).max().unwrap() + 2);
    let y1 = shape.iter().map(|p| p.y).max().unwrap() + 2;
    let mut out = Vec::new();
    for x in x0..=x1 {
        for y in 0..=y1 {
            let p = Pos::new(x, y);
            if !cells.contains(&p) && unit(rng) < density {
                out.push(p);
            }
        }
    }
    out
}

/// Compares `is_possible` with the reference for every direction of
/// `modules`, tallying which path the fast decision took. Returns how many
/// queries had an empty target (the ones that cost the reference a BFS).
fn compare(world: &mut World, obstacles: &HashSet<Pos>, modules: &[usize], tally: &mut Tally, what: &str) -> i64 {
    let motion = world.config().motion;
    let mut costly = 0;
    let cells: HashSet<Pos> = world.positions().iter().copied().collect();
    for &m in modules {
        for dir in Direction::ALL {
            let (calls, board_calls) = (world.search_calls(), world.board_search_calls());
            let got = world.is_possible(ModuleId(m as u32), Action::from(dir));
            let on_board = world.board_search_calls() > board_calls;
            let searched = world.search_calls() > calls && !on_board;
            let want = ref_possible_in(motion, obstacles, &cells, world.positions(), m, dir);
            assert_eq!(
                got,
                want,
                "{what} ({motion}, {} modules): module {m} at {} towards {}: fast {got}, BFS {want}{}",
                world.len(),
                world.position(ModuleId(m as u32)),
                dir.name(),
                if world.len() < 200 { format!("\n{}", world.picture()) } else { String::new() }
            );
            tally.queries += 1;
            match (on_board, searched, got) {
                (true, _, true) => tally.board_true += 1,
                (true, _, false) => tally.board_false += 1,
                (false, false, _) => tally.local += 1,
                (false, true, true) => tally.search_true += 1,
                (false, true, false) => tally.search_false += 1,
            }
            let target = world.position(ModuleId(m as u32)).step(dir);
            costly += i64::from(world.lattice().cell(target) == Cell::Empty);
        }
    }
    costly
}

/// The whole comparison on one configuration: modules in random order (all
/// of a small robot; as many of a large one as a fixed amount of reference
/// BFS work allows), some `legal_actions`, then a random walk of up to
/// `steps` executed attempts, each checked against the reference (outcome,
/// cells, fall) and followed by a comparison for the mover and the modules
/// around its old and new cells, until the work budget is spent.
fn run(world: &mut World, rng: &mut SimRng, steps: usize, tally: &mut Tally, what: &str) {
    let obstacles: HashSet<Pos> = world.obstacles().iter().copied().collect();
    let motion = world.config().motion;
    world.reset(rng);
    let n = world.len();
    // Queries with an empty target cost the reference one BFS of `n` cells.
    let mut budget = (80_000 / n as i64).max(64);
    let half = budget / 2;
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, below(rng, i as u32 + 1) as usize);
    }
    for &m in &order {
        if budget <= half {
            break;
        }
        budget -= compare(world, &obstacles, &[m], tally, what);
    }
    for &m in order.iter().take(10) {
        let legal = world.legal_actions(ModuleId(m as u32));
        for dir in Direction::ALL {
            let want = ref_possible(motion, &obstacles, world.positions(), m, dir);
            assert_eq!(legal.contains(Action::from(dir)), want, "{what}: legal_actions of module {m}, {}", dir.name());
        }
        assert!(legal.contains(Action::Nop));
    }
    for _ in 0..steps {
        if budget <= 0 {
            break;
        }
        let m = below(rng, n as u32) as usize;
        let a = Action::ALL[below(rng, 8) as usize];
        let before = world.positions().to_vec();
        let ((moved, to, fall), after) = ref_step(motion, &obstacles, &before, m, a);
        budget -= 1;
        let out = world.try_move(ModuleId(m as u32), a);
        assert_eq!((out.moved, out.to, out.fall), (moved, to, fall), "{what}: module {m} at {} tried {a}", before[m]);
        assert_eq!(world.positions(), after.as_slice(), "{what}: cells after module {m} tried {a}");
        if moved {
            let near: HashSet<Pos> = [before[m], to]
                .iter()
                .flat_map(|c| OFFSETS.iter().map(move |&(dx, dy)| Pos::new(c.x + dx, c.y + dy)))
                .collect();
            let mut around: Vec<usize> = (0..n).filter(|&i| i == m || near.contains(&before[i])).collect();
            around.truncate(6);
            budget -= compare(world, &obstacles, &around, tally, what);
        }
    }
}

#[test]
fn fast_move_decision_equals_plain_bfs_free() {
    fast_move_decision_equals_plain_bfs(MotionModel::Free);
}

#[test]
fn fast_move_decision_equals_plain_bfs_sliding() {
    fast_move_decision_equals_plain_bfs(MotionModel::Sliding);
}

fn fast_move_decision_equals_plain_bfs(motion: MotionModel) {
    let mut rng = rng_from_seed(2004);
    {
        let config = WorldConfig { motion, ..WorldConfig::default() };
        let mut tally = Tally::default();
        let mut configs: Vec<(String, Vec<Pos>, Vec<Pos>, usize)> = Vec::new();
        for (w, h) in [(3, 3), (4, 3), (6, 5), (12, 9), (30, 20)] {
            configs.push((format!("ring {w}x{h}"), ring(w, h), vec![], 200));
        }
        configs.push(("ring 400x400".into(), ring(400, 400), vec![], 40));
        for len in [6, 15, 40] {
            configs.push((format!("spiral {len}"), spiral(len), vec![], 200));
        }
        for (w, h, p) in [(5, 4, 0.3), (10, 8, 0.25), (20, 15, 0.2), (60, 40, 0.15)] {
            configs.push((format!("grid {w}x{h} with holes"), holed_grid(&mut rng, w, h, p), vec![], 300));
        }
        configs.push(("grid 60x50 with holes".into(), holed_grid(&mut rng, 60, 50, 0.3), vec![], 60));
        for len in [10, 50, 300, 1500] {
            configs.push((format!("snake {len}"), snake(&mut rng, len, false), vec![], 300));
            if motion == MotionModel::Free {
                configs.push((format!("diagonal snake {len}"), snake(&mut rng, len, true), vec![], 300));
            }
        }
        for n in [9, 40, 200, 1000] {
            let blob = grow_shape(&mut rng, n, Pos::new(0, 0), MotionModel::Sliding, &HashSet::new());
            configs.push((format!("blob {n}"), blob, vec![], 300));
        }
        // The same families among obstacles (solid cells in the rings).
        for (name, shape) in [
            ("ring 12x9", ring(12, 9)),
            ("spiral 15", spiral(15)),
            ("grid 20x15 with holes", holed_grid(&mut rng, 20, 15, 0.2)),
            ("snake 100", snake(&mut rng, 100, false)),
            ("blob 60", grow_shape(&mut rng, 60, Pos::new(0, 0), MotionModel::Sliding, &HashSet::new())),
        ] {
            let obstacles = sprinkle(&mut rng, &shape, 0.15);
            configs.push((format!("{name} among obstacles"), shape, obstacles, 300));
        }
        for (what, shape, obstacles, steps) in &configs {
            let mut world = World::new(config, obstacles, shape).unwrap_or_else(|e| panic!("{what}: {e}"));
            run(&mut world, &mut rng, *steps, &mut tally, what);
        }
        eprintln!("differential, {motion}: {tally:?}");
        // The fallback must really have been exercised, both ways, or this
        // test would say nothing about it.
        assert!(tally.search_true >= 50 && tally.search_false >= 50, "{motion}: {tally:?}");
        assert!(tally.board_true >= 50 && tally.board_false >= 50, "{motion}: {tally:?}");
        assert!(tally.local > tally.search_true + tally.search_false, "{motion}: {tally:?}");
    }
}

#[test]
fn board_decision_equals_plain_bfs_free() {
    board_decision_equals_plain_bfs(MotionModel::Free);
}

#[test]
fn board_decision_equals_plain_bfs_sliding() {
    board_decision_equals_plain_bfs(MotionModel::Sliding);
}

/// The bit-board decision of small robots (up to 32 modules, boxes of up
/// to 128 bits, and larger boxes that must fall back to the lattice search)
/// against the plain BFS: many small random shapes, with holes and among
/// obstacles, each followed by a random walk of executed moves (which also
/// widens the world's cached bounding box, exercising its tightening).
fn board_decision_equals_plain_bfs(motion: MotionModel) {
    let mut rng = rng_from_seed(2005);
    let config = WorldConfig { motion, ..WorldConfig::default() };
    let mut tally = Tally::default();
    let mut configs: Vec<(String, Vec<Pos>, Vec<Pos>)> = Vec::new();
    for (w, h) in [(3, 3), (4, 4), (5, 3), (6, 5), (9, 2), (7, 7)] {
        configs.push((format!("ring {w}x{h}"), ring(w, h), vec![]));
    }
    configs.push(("spiral 6".into(), spiral(6), vec![]));
    for i in 0..60 {
        let n = 2 + below(&mut rng, 31) as usize;
        let shape = match i % 3 {
            0 => snake(&mut rng, n, motion == MotionModel::Free),
            1 => grow_shape(&mut rng, n, Pos::new(0, 0), MotionModel::Sliding, &HashSet::new()),
            _ => {
                let (w, h) = (2 + below(&mut rng, 6) as i32, 2 + below(&mut rng, 5) as i32);
                holed_grid(&mut rng, w, h, 0.3)
            }
        };
        let obstacles = if i % 4 == 3 { sprinkle(&mut rng, &shape, 0.15) } else { vec![] };
        configs.push((format!("small shape {i} ({} modules)", shape.len()), shape, obstacles));
    }
    for (what, shape, obstacles) in &configs {
        let mut world = World::new(config, obstacles, shape).unwrap_or_else(|e| panic!("{what}: {e}"));
        run(&mut world, &mut rng, 400, &mut tally, what);
    }
    eprintln!("board differential, {motion}: {tally:?}");
    assert!(tally.board_true >= 200 && tally.board_false >= 200, "{motion}: {tally:?}");
}
