//! The paper's equivalence: DGAPS with every module given the same (global)
//! reward and the tables kept equal makes exactly GAPS's updates — the sum of
//! the modules' updates is GAPS's update of the shared table, and the
//! trajectories are the same.

use modlearn_learn::{BoltzmannTable, Dgaps, DgapsReward, Gaps, Mask};
use modlearn_sim::{Pos, World, WorldConfig, default_shape, rng_from_seed};

use crate::Recorder;

fn check(mask: Mask) {
    let n = 4;
    let alpha = 0.01;
    let mut world_g = World::new(WorldConfig::default(), &[], &default_shape(n, Pos::new(0, 0))).unwrap();
    let mut world_d = world_g.clone();
    let mut gaps = Gaps::new(256, alpha, 1.0, mask);
    let mut rng = rng_from_seed(11);
    let mut nonzero = 0;
    for episode in 0..300 {
        // Keep the tables equal: every module starts each episode from GAPS's table.
        let before: BoltzmannTable = gaps.table().clone();
        let mut dgaps = Dgaps::with_tables(vec![before.clone(); n], alpha, mask).with_reward(DgapsReward::Global);
        let mut rng_d = rng.clone();
        let (mut rec_g, mut rec_d) = (Recorder::default(), Recorder::default());
        let rg = world_g.run_episode(&mut gaps, &mut rng, &mut rec_g);
        let rd = world_d.run_episode(&mut dgaps, &mut rng_d, &mut rec_d);
        assert_eq!(rg, rd, "episode {episode}");
        assert_eq!(rec_g.0, rec_d.0, "episode {episode}: trajectories differ");
        assert_eq!(rng, rng_d);
        nonzero += usize::from(rg.reward != 0.0);
        for o in 0..256 {
            for a in 0..9 {
                let dg = gaps.table().row(o)[a] - before.row(o)[a];
                let dd: f64 = dgaps.tables().iter().map(|t| t.row(o)[a] - before.row(o)[a]).sum();
                let scale = dg.abs().max(1.0);
                assert!((dg - dd).abs() <= 1e-12 * scale, "episode {episode} θ[{o}][{a}]: GAPS {dg} DGAPS {dd}");
            }
        }
    }
    assert!(nonzero > 50, "{nonzero}");
}

#[test]
fn dgaps_with_a_global_reward_makes_gaps_updates() {
    check(Mask::None);
}

#[test]
fn masked_dgaps_with_a_global_reward_makes_masked_gaps_updates() {
    check(Mask::Illegal);
}
