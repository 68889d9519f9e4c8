//! Property tests over thousands of random episodes: random start shapes,
//! random obstacle fields, every module order, observation and ground mode,
//! both motion models. Every single action is replayed on the reference
//! model of [`crate::support`] (observation, whether the move was possible,
//! where the module went, how far the robot fell) and the world invariants
//! are checked after it; every decision's `legal_actions` is compared with
//! the reference; every episode's rewards are checked against the positions.

use crate::support::{Chaos, Checker, Stats, grow_shape};
use modlearn_sim::{
    Action, GroundMode, ModuleOrder, MotionModel, ObservationMode, Pos, World, WorldConfig, default_shape,
    rng_from_seed,
};
use proptest::prelude::*;
use proptest::sample::select;
use proptest::strategy::ValueTree;
use std::collections::HashSet;

/// One random test case: a world and how to drive it.
#[derive(Clone, Debug)]
struct Case {
    config: WorldConfig,
    obstacles: Vec<Pos>,
    shape: Vec<Pos>,
    episodes: usize,
    p_legal: f64,
    seed: u64,
}

/// Cases for `motion`, with a random obstacle field when `obstacles`.
fn cases(motion: MotionModel, obstacles: bool) -> impl Strategy<Value = Case> {
    let field =
        if obstacles { prop::collection::vec((-6i32..14, 0i32..7), 0..20).boxed() } else { Just(vec![]).boxed() };
    (
        select(ModuleOrder::ALL),
        select(ObservationMode::ALL),
        select(GroundMode::ALL),
        1u32..24,
        field,
        1usize..14,
        (0i32..4, 0i32..5),
        any::<bool>(),
        1usize..5,
        prop_oneof![Just(0.0), Just(0.5), Just(0.9)],
        any::<u64>(),
    )
        .prop_map(
            move |(order, observation, ground, turns, field, n, (x0, y0), default, episodes, p_legal, seed)| {
                let obstacles: HashSet<Pos> = field.into_iter().map(|(x, y)| Pos::new(x, y)).collect();
                let mut rng = rng_from_seed(seed ^ 0x5eed);
                // Half the cases use the SPEC's default start shape (lifted to
                // `y0`, so that it falls); the others a random connected blob.
                let shape = if default {
                    default_shape(n, Pos::new(x0, y0))
                } else {
                    grow_shape(&mut rng, n, Pos::new(x0, y0), motion, &obstacles)
                };
                let obstacles = obstacles.into_iter().filter(|o| !shape.contains(o)).collect();
                Case {
                    config: WorldConfig { motion, order, observation, ground, turns, ..WorldConfig::default() },
                    obstacles,
                    shape,
                    episodes,
                    p_legal,
                    seed,
                }
            },
        )
}

/// Runs a case's episodes under the checker; the first failure, or the stats.
fn run(case: &Case) -> Result<Stats, String> {
    let mut world = World::new(case.config, &case.obstacles, &case.shape).map_err(|e| e.to_string())?;
    let mut checker = Checker::new(&world);
    let mut controller = Chaos::new(&world, case.p_legal, 0.0);
    let mut rng = rng_from_seed(case.seed);
    for _ in 0..case.episodes {
        world.run_episode(&mut controller, &mut rng, &mut checker);
        if let Some(f) = checker.fail.take().or(controller.fail.take()) {
            return Err(f);
        }
        if world.local_rewards() != checker.last_local.as_slice() {
            return Err(format!(
                "World::local_rewards() = {:?}, x changes {:?}",
                world.local_rewards(),
                checker.last_local
            ));
        }
    }
    Ok(checker.stats)
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn free_without_obstacles(case in cases(MotionModel::Free, false)) {
        run(&case).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn free_with_obstacles(case in cases(MotionModel::Free, true)) {
        run(&case).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn sliding_without_obstacles(case in cases(MotionModel::Sliding, false)) {
        run(&case).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn sliding_with_obstacles(case in cases(MotionModel::Sliding, true)) {
        run(&case).map_err(TestCaseError::fail)?;
    }
}

/// The properties above, on fixed seeds, with a check that the episodes
/// really moved modules, refused moves and dropped robots (so a generator
/// bug cannot make them vacuous).
#[test]
fn random_episodes_exercise_moves_refusals_and_falls() {
    for motion in MotionModel::ALL.iter().copied() {
        let mut total = Stats::default();
        let mut runner = proptest::test_runner::TestRunner::deterministic();
        for _ in 0..100 {
            let case = cases(motion, true).new_tree(&mut runner).unwrap().current();
            let s = run(&case).unwrap_or_else(|e| panic!("{e}\n{case:?}"));
            total.episodes += s.episodes;
            total.actions += s.actions;
            total.moved += s.moved;
            total.refused += s.refused;
            total.falls += s.falls;
        }
        assert!(total.episodes >= 200, "{motion}: {total:?}");
        assert!(total.moved > 1000 && total.refused > 1000 && total.falls > 20, "{motion}: {total:?}");
    }
}

/// A robot driven east (or west) for many short episodes in a row
/// (`run_from_current` does not reset) travels far past the lattice window
/// it started in, so the window grows, several times, under the same checks.
#[test]
fn long_journeys_grow_the_window_without_changing_results() {
    for motion in MotionModel::ALL.iter().copied() {
        for seed in 0..4u64 {
            let west = seed % 2 == 1;
            let obstacles: Vec<Pos> =
                (0..4).map(|i| Pos::new(if west { -6 - 7 * i } else { 6 + 7 * i }, i % 3)).collect();
            let config = WorldConfig { motion, turns: 10, ..WorldConfig::default() };
            let shape = default_shape(6, Pos::new(0, 0));
            let mut world = World::new(config, &obstacles, &shape).unwrap();
            let mut rng = rng_from_seed(seed);
            world.reset(&mut rng);
            let mut checker = Checker::new(&world);
            let mut controller = Chaos::new(&world, 0.3, 0.6);
            if west {
                controller.drift = [Action::W, Action::NW, Action::SW];
            }
            let x0 = world.center_of_mass_x();
            for _ in 0..60 {
                world.run_from_current(&mut controller, &mut rng, &mut checker);
                if let Some(f) = checker.fail.take().or(controller.fail.take()) {
                    panic!("{f}");
                }
            }
            // The first window ends about 16 columns past the last obstacle (|x| = 27).
            let travelled = (world.center_of_mass_x() - x0).abs();
            assert!(travelled > 45.0, "{motion} seed {seed}: only {travelled} columns\n{}", world.picture());
        }
    }
}
