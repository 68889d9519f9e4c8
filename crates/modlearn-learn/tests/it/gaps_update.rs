//! The GAPS update against a hand-computed example.

use modlearn_learn::{Gaps, Mask};
use modlearn_sim::{Action, ModuleOrder, Pos, World, WorldConfig, default_shape, rng_from_seed};

use crate::Recorder;

/// Two modules side by side on the ground, two turns, fixed order, θ = 0.
///
/// ```text
///  t0: module 0 at (1,0) sees 120 (W module, ground below) and tries SW: fails
///      module 1 at (0,0) sees 60 (E module, ground below) and tries NW: fails
///  t1: module 0 sees 120 and moves NW to (0,1), on top of module 1
///      module 1 sees 57 (N module, ground below) and tries SW: fails
/// ```
///
/// `R = X(T) − X(0) = (0 + 0)/2 − (1 + 0)/2 = −0.5`. With `α = 0.1`, `π = 1/9`:
/// `θ[o][a] = α R (C[o][a] − N[o]/9)`, so
/// - `o = 120` (N = 2): SW and NW `−0.05 · (1 − 2/9)`, the others `−0.05 · (0 − 2/9)`;
/// - `o = 60` (N = 1): NW `−0.05 · (1 − 1/9)`, the others `+0.05/9`;
/// - `o = 57` (N = 1): SW `−0.05 · (1 − 1/9)`, the others `+0.05/9`;
/// - every other row stays 0.
#[test]
fn gaps_update_matches_a_hand_computed_episode() {
    let config = WorldConfig { order: ModuleOrder::Fixed, turns: 2, ..WorldConfig::default() };
    let mut world = World::new(config, &[], &default_shape(2, Pos::new(0, 0))).unwrap();
    let mut gaps = Gaps::new(256, 0.1, 1.0, Mask::None);
    let mut rec = Recorder::default();
    let summary = world.run_episode(&mut gaps, &mut rng_from_seed(3), &mut rec);

    let seen: Vec<(u32, u32, Action, bool)> =
        rec.0.iter().map(|e| (e.module.0, e.observation.0, e.action, e.outcome.moved)).collect();
    assert_eq!(
        seen,
        [
            (0, 120, Action::SW, false),
            (1, 60, Action::NW, false),
            (0, 120, Action::NW, true),
            (1, 57, Action::SW, false)
        ],
        "the simulator's draws changed; recompute this example by hand"
    );
    assert_eq!(summary.reward, -0.5);

    let step = 0.1 * -0.5;
    let mut expected = vec![[0.0f64; 9]; 256];
    for a in 0..9 {
        expected[120][a] = step * (0.0 - 2.0 / 9.0);
        expected[60][a] = step * (0.0 - 1.0 / 9.0);
        expected[57][a] = step * (0.0 - 1.0 / 9.0);
    }
    expected[120][Action::SW.index()] = step * (1.0 - 2.0 / 9.0);
    expected[120][Action::NW.index()] = step * (1.0 - 2.0 / 9.0);
    expected[60][Action::NW.index()] = step * (1.0 - 1.0 / 9.0);
    expected[57][Action::SW.index()] = step * (1.0 - 1.0 / 9.0);

    for (o, (got, want)) in gaps.table().theta().iter().zip(&expected).enumerate() {
        for a in 0..9 {
            assert!((got[a] - want[a]).abs() < 1e-15, "θ[{o}][{a}] = {} expected {}", got[a], want[a]);
        }
    }
    assert_eq!(gaps.visits()[120], 2);
    assert_eq!(gaps.visits()[60], 1);
    assert_eq!(gaps.visits().iter().sum::<u64>(), 4);
}

/// A zero reward changes nothing.
#[test]
fn zero_reward_leaves_parameters_alone() {
    let config = WorldConfig { order: ModuleOrder::Fixed, turns: 2, ..WorldConfig::default() };
    let mut world = World::new(config, &[], &default_shape(2, Pos::new(0, 0))).unwrap();
    let mut gaps = Gaps::new(256, 0.1, 1.0, Mask::None);
    let summary = world.run_episode(&mut gaps, &mut rng_from_seed(0), &mut ());
    assert_eq!(summary.reward, 0.0);
    assert!(gaps.table().theta().iter().flatten().all(|&x| x == 0.0));
}
