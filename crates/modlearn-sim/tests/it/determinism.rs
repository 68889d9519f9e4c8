//! SPEC section 10: a run is a pure function of its configuration and seed.

use crate::trace::trace_of;
use modlearn_sim::{
    ModuleOrder, MotionModel, Pos, RandomController, TraceWriter, World, WorldConfig, default_shape, rng_from_seed,
};

fn worlds() -> Vec<World> {
    let obstacles = [Pos::new(5, 0), Pos::new(6, 1), Pos::new(-3, 0)];
    let mut out = Vec::new();
    for motion in MotionModel::ALL.iter().copied() {
        for order in ModuleOrder::ALL.iter().copied() {
            let config = WorldConfig { motion, order, turns: 40, ..WorldConfig::default() };
            out.push(World::new(config, &[], &default_shape(9, Pos::new(0, 0))).unwrap());
            out.push(World::new(config, &obstacles, &default_shape(12, Pos::new(0, 2))).unwrap());
        }
    }
    out
}

/// The traces of three consecutive episodes from one seed.
fn traces(world: &World, seed: u64) -> Vec<u8> {
    let mut world = world.clone();
    let mut rng = rng_from_seed(seed);
    let mut writer = TraceWriter::new(Vec::new());
    for _ in 0..3 {
        world.run_episode(&mut RandomController, &mut rng, &mut writer);
    }
    writer.finish().unwrap()
}

#[test]
fn same_config_and_seed_give_identical_bytes() {
    for world in worlds() {
        for seed in [0, 1, u64::MAX] {
            let a = traces(&world, seed);
            let b = traces(&world, seed);
            assert!(a == b, "{:?} seed {seed}: traces differ", world.config());
            // And from a world built afresh rather than cloned.
            let fresh = World::new(*world.config(), world.obstacles(), world.start_cells()).unwrap();
            assert!(traces(&fresh, seed) == a, "{:?} seed {seed}: a fresh world differs", world.config());
        }
    }
}

#[test]
fn different_seeds_give_different_traces() {
    for world in worlds() {
        let a = traces(&world, 11);
        let b = traces(&world, 12);
        assert!(a != b, "{:?}: seeds 11 and 12 gave the same trace", world.config());
    }
}

#[test]
fn a_restored_snapshot_reruns_to_the_same_bytes() {
    for world in worlds() {
        let mut world = world.clone();
        let mut rng = rng_from_seed(5);
        world.run_episode(&mut RandomController, &mut rng, &mut ());
        // Snapshot mid-run: world and generator.
        let (saved_world, saved_rng) = (world.clone(), rng.clone());
        let mut w1 = TraceWriter::new(Vec::new());
        world.run_episode(&mut RandomController, &mut rng, &mut w1);
        let (mut world2, mut rng2) = (saved_world, saved_rng);
        let mut w2 = TraceWriter::new(Vec::new());
        world2.run_episode(&mut RandomController, &mut rng2, &mut w2);
        assert!(w1.finish().unwrap() == w2.finish().unwrap(), "{:?}", world.config());
    }
}

#[test]
fn threads_do_not_change_results() {
    let world = &worlds()[1];
    let here = trace_of(&mut world.clone(), 77);
    let there: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2).map(|_| s.spawn(|| trace_of(&mut world.clone(), 77))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(there.iter().all(|t| *t == here));
}
