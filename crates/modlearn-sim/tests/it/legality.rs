//! Differential test of the legality query: [`World::legal_actions`] (one
//! ring lookup, the window round the mover, then one robot-wide analysis
//! for all eight moves) against the plain per-direction check of
//! [`modlearn_sim::reference::legal_actions`] (one BFS of the robot per
//! move), over thousands of random states: small and large robots (past
//! the 32-module bit board), rings, spirals, holed grids, snakes and blobs,
//! with and without obstacles, under both models. Random walks of executed
//! legal moves (with gravity) carry the comparison into states no generator
//! draws. Each way the query can be decided must be exercised, or this test
//! would say nothing about it.

use crate::differential::{holed_grid, ring, snake, spiral, sprinkle};
use crate::support::grow_shape;
use modlearn_sim::{
    Action, ActionSet, Direction, LegalityStats, ModuleId, MotionModel, Pos, SimRng, World, WorldConfig, below,
    reference, rng_from_seed,
};
use std::collections::HashSet;

/// One state's comparison for module `m`: the query, each direction's
/// single-move check, and the reference.
fn compare(world: &mut World, obstacles: &HashSet<Pos>, m: usize, what: &str) -> ActionSet {
    let motion = world.config().motion;
    let got = world.legal_actions(ModuleId(m as u32));
    let want = reference::legal_actions(motion, obstacles, world.positions(), m);
    if got != want {
        let diff: Vec<&str> = Direction::ALL
            .iter()
            .filter(|&&d| got.contains(Action::from(d)) != want.contains(Action::from(d)))
            .map(|d| d.name())
            .collect();
        panic!(
            "{what} ({motion}, {} modules): legal_actions of module {m} at {} disagrees with the reference on {diff:?}{}",
            world.len(),
            world.position(ModuleId(m as u32)),
            if world.len() < 300 { format!("\n{}", world.picture()) } else { String::new() }
        );
    }
    for d in Direction::ALL {
        let single = world.is_possible(ModuleId(m as u32), Action::from(d));
        assert_eq!(single, got.contains(Action::from(d)), "{what}: is_possible of module {m} towards {}", d.name());
    }
    got
}

/// Compares modules of `world` (all of a small robot, a sample of a large
/// one), then walks: a random module executes a random legal move, and the
/// mover and the modules round it are compared again. `budget` bounds the
/// reference's work (cells it searches).
fn run(world: &mut World, rng: &mut SimRng, steps: usize, what: &str) -> usize {
    let obstacles: HashSet<Pos> = world.obstacles().iter().copied().collect();
    world.reset(rng);
    let n = world.len();
    let mut budget = 2_000_000 / (8 * n) as i64;
    let mut states = 0;
    for _ in 0..n.min(40) {
        let m = below(rng, n as u32) as usize;
        compare(world, &obstacles, m, what);
        states += 1;
        budget -= 1;
    }
    for _ in 0..steps {
        if budget <= 0 {
            break;
        }
        let m = below(rng, n as u32) as usize;
        let legal = compare(world, &obstacles, m, what);
        states += 1;
        budget -= 1;
        let moves: Vec<Action> = legal.iter().filter(|&a| a != Action::Nop).collect();
        if moves.is_empty() {
            continue;
        }
        let a = moves[below(rng, moves.len() as u32) as usize];
        let out = world.try_move(ModuleId(m as u32), a);
        assert!(out.moved, "{what}: a legal move of module {m} ({a}) was not executed");
        // The modules round the old and new cells see the change first.
        let near: Vec<usize> = (0..n)
            .filter(|&i| {
                let p = world.positions()[i];
                [out.from, out.to].iter().any(|c| (p.x - c.x).abs() <= 2 && (p.y - c.y).abs() <= 2)
            })
            .take(6)
            .collect();
        for i in near {
            compare(world, &obstacles, i, what);
            states += 1;
            budget -= 1;
        }
    }
    states
}

fn legal_actions_equal_the_reference(motion: MotionModel) -> (usize, LegalityStats) {
    let mut rng = rng_from_seed(2010);
    let config = WorldConfig { motion, ..WorldConfig::default() };
    let mut configs: Vec<(String, Vec<Pos>, Vec<Pos>, usize)> = Vec::new();
    for (w, h) in [(3, 3), (4, 4), (6, 5), (12, 9), (30, 20)] {
        configs.push((format!("ring {w}x{h}"), ring(w, h), vec![], 300));
    }
    for len in [6, 15, 40] {
        configs.push((format!("spiral {len}"), spiral(len), vec![], 300));
    }
    for (w, h, p) in [(4, 3, 0.3), (5, 4, 0.3), (10, 8, 0.25), (20, 15, 0.2), (60, 40, 0.15)] {
        configs.push((format!("grid {w}x{h} with holes"), holed_grid(&mut rng, w, h, p), vec![], 300));
    }
    for len in [5, 9, 20, 33, 100, 600] {
        configs.push((format!("snake {len}"), snake(&mut rng, len, false), vec![], 400));
        if motion == MotionModel::Free {
            configs.push((format!("diagonal snake {len}"), snake(&mut rng, len, true), vec![], 400));
        }
    }
    for i in 0..40 {
        let n = 2 + below(&mut rng, 60) as usize;
        let blob = grow_shape(&mut rng, n, Pos::new(0, 0), motion, &HashSet::new());
        configs.push((format!("blob {i} ({n} modules)"), blob, vec![], 200));
    }
    for n in [200, 1000] {
        let blob = grow_shape(&mut rng, n, Pos::new(0, 0), motion, &HashSet::new());
        configs.push((format!("blob of {n}"), blob, vec![], 300));
    }
    for (name, shape) in [
        ("ring 12x9", ring(12, 9)),
        ("spiral 15", spiral(15)),
        ("grid 20x15 with holes", holed_grid(&mut rng, 20, 15, 0.2)),
        ("snake 20", snake(&mut rng, 20, false)),
        ("snake 100", snake(&mut rng, 100, false)),
        ("blob 60", grow_shape(&mut rng, 60, Pos::new(0, 0), motion, &HashSet::new())),
    ] {
        let obstacles = sprinkle(&mut rng, &shape, 0.15);
        configs.push((format!("{name} among obstacles"), shape, obstacles, 300));
    }
    let mut states = 0;
    let mut stats = LegalityStats::default();
    for (what, shape, obstacles, steps) in &configs {
        let mut world = World::new(config, obstacles, shape).unwrap_or_else(|e| panic!("{what}: {e}"));
        states += run(&mut world, &mut rng, *steps, what);
        let s = world.legality_stats();
        stats.open_moves += s.open_moves;
        stats.cuts += s.cuts;
        stats.analyses += s.analyses;
        stats.board += s.board;
        stats.window9 += s.window9;
    }
    eprintln!("legality, {motion}: {states} states, {stats:?}");
    (states, stats)
}

fn assert_exercised(motion: MotionModel) {
    let (states, s) = legal_actions_equal_the_reference(motion);
    assert!(states >= 5_000, "{motion}: only {states} states compared");
    let lattice = s.analyses - s.board - s.window9;
    assert!(s.cuts >= 500, "{motion}: the window path was hardly used: {s:?}");
    assert!(s.analyses >= 100 && s.board >= 30 && s.window9 >= 30 && lattice >= 30, "{motion}: {s:?}");
}

#[test]
fn legal_actions_equal_the_reference_free() {
    assert_exercised(MotionModel::Free);
}

#[test]
fn legal_actions_equal_the_reference_sliding() {
    assert_exercised(MotionModel::Sliding);
}
