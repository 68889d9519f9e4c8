//! The hot loop allocates nothing per action. Reusable buffers (the search's
//! queues, the lattice window) are sized by a warm-up and may still grow, by
//! doubling, a handful of times when a robot wanders into a larger shape than
//! before; so the test asserts zero allocations for small robots and at most a
//! few, in hundreds of thousands of actions, for larger ones.
//!
//! A separate test binary, because it installs a counting global allocator.
//! It counts only the allocations of the thread that runs the episodes: the
//! test harness's own thread allocates now and then while the first
//! measurement runs (4 allocations in about one run in five), and the
//! simulator starts no threads.

use modlearn_sim::{MotionModel, Pos, RandomController, Scenario, World, WorldConfig, default_shape, rng_from_seed};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations are counted (a const-initialised
    /// `Cell`, so reading it allocates nothing).
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

fn count_allocation() {
    if COUNTED.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_allocation();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_allocation();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in_episodes(mut world: World, episodes: usize) -> usize {
    let mut rng = rng_from_seed(11);
    for _ in 0..50 {
        world.run_episode(&mut RandomController, &mut rng, &mut ());
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTED.with(|c| c.set(true));
    for _ in 0..episodes {
        world.run_episode(&mut RandomController, &mut rng, &mut ());
    }
    COUNTED.with(|c| c.set(false));
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn episodes_allocate_nothing() {
    for motion in [MotionModel::Free, MotionModel::Sliding] {
        for n in [9, 30, 100] {
            let config = WorldConfig { motion, ..WorldConfig::default() };
            let world = World::new(config, &[], &default_shape(n, Pos::new(0, 0))).unwrap();
            let episodes = if n > 30 { 50 } else { 500 };
            let allocations = allocations_in_episodes(world, episodes);
            let actions = episodes * n * 50;
            if n <= 9 {
                assert_eq!(allocations, 0, "{motion} {n} modules");
            } else {
                assert!(allocations <= 8, "{motion} {n} modules: {allocations} allocations in {actions} actions");
            }
        }
        let sc = Scenario::parse("course", "modules = 9\n.....#....#...#\n....##...##..##\n").unwrap();
        let config =
            WorldConfig { motion, observation: modlearn_sim::ObservationMode::Ternary, ..WorldConfig::default() };
        let world = World::new(config, &sc.obstacles, &sc.modules).unwrap();
        assert_eq!(allocations_in_episodes(world, 500), 0, "{motion} with obstacles");
    }
}
