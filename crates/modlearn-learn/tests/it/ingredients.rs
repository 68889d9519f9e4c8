//! The ingredients beyond the paper (baseline, schedules, normalisation,
//! presets) against hand-computed values.

use modlearn_learn::{
    Algo, Baseline, BaselinePer, Gaps, GapsOptions, LearnConfig, LearnerState, Mask, Normalize, Preset, Trainer,
    WorldSpec,
};
use modlearn_sim::{Action, ModuleOrder, Pos, World, WorldConfig, default_shape, rng_from_seed};

/// The episode of `gaps_update.rs` (seed 3, two modules, two turns, fixed
/// order): `R = −0.5`; visits `120: SW, NW`, `60: NW`, `57: SW`.
fn hand_episode(gaps: &mut Gaps) {
    let config = WorldConfig { order: ModuleOrder::Fixed, turns: 2, ..WorldConfig::default() };
    let mut world = World::new(config, &[], &default_shape(2, Pos::new(0, 0))).unwrap();
    let summary = world.run_episode(gaps, &mut rng_from_seed(3), &mut ());
    assert_eq!(summary.reward, -0.5, "the simulator's draws changed; recompute by hand");
}

/// θ after the hand episode for a given step per row visit count (`n` = N[o]).
fn expected(step_for: impl Fn(f64) -> f64) -> Vec<[f64; 9]> {
    let mut e = vec![[0.0f64; 9]; 256];
    for (o, n, taken) in
        [(120usize, 2.0, &[Action::SW, Action::NW][..]), (60, 1.0, &[Action::NW]), (57, 1.0, &[Action::SW])]
    {
        let step = step_for(n);
        for a in 0..9 {
            let c = if taken.iter().any(|t| t.index() == a) { 1.0 } else { 0.0 };
            e[o][a] = step * (c - n / 9.0);
        }
    }
    e
}

fn assert_theta(gaps: &Gaps, want: &[[f64; 9]]) {
    for (o, (got, want)) in gaps.table().theta().iter().zip(want).enumerate() {
        for a in 0..9 {
            assert!((got[a] - want[a]).abs() < 1e-15, "θ[{o}][{a}] = {} expected {}", got[a], want[a]);
        }
    }
}

/// With a baseline `b = 1.5` (one past reward), the step is `α (R − b) = 0.1 · (−0.5 − 1.5) = −0.2`,
/// and `b` becomes `1.5 + max(β, 1/2) (−0.5 − 1.5) = 0.5` for `β = 0.25`.
#[test]
fn baseline_update_matches_a_hand_computed_episode() {
    let options = GapsOptions { baseline: 0.25, ..GapsOptions::default() };
    let mut gaps = Gaps::new(256, 0.1, 1.0, Mask::None).with_options(options);
    gaps.set_state(LearnerState { episodes: 1, baseline: Baseline { mean: 1.5, count: 1 } });
    hand_episode(&mut gaps);
    assert_theta(&gaps, &expected(|_| 0.1 * (-0.5 - 1.5)));
    assert_eq!(gaps.state(), LearnerState { episodes: 2, baseline: Baseline { mean: 0.5, count: 2 } });
}

/// Per-observation baselines start at 0: the hand episode steps by `α R`
/// (as without a baseline), and each visited observation's `b_o` becomes
/// `R` (its first episode); the others stay unvisited. The next episode's
/// step would use those `b_o` (the rule is tested by hand in the crate).
#[test]
fn per_observation_baselines_learn_from_their_own_visits() {
    let options = GapsOptions { baseline: 0.25, baseline_per: BaselinePer::Observation, ..GapsOptions::default() };
    let mut gaps = Gaps::new(256, 0.1, 1.0, Mask::None).with_options(options);
    hand_episode(&mut gaps);
    assert_theta(&gaps, &expected(|_| 0.1 * -0.5));
    let b = gaps.observation_baselines().expect("per-observation baselines");
    for (o, row) in b.iter().enumerate() {
        let want = if [120, 60, 57].contains(&o) { Baseline { mean: -0.5, count: 1 } } else { Baseline::default() };
        assert_eq!(*row, want, "b_{o}");
    }
    // Off (the default), there are none.
    assert!(Gaps::new(256, 0.1, 1.0, Mask::None).observation_baselines().is_none());
}

/// Row normalisation divides each row's step by its visits.
#[test]
fn row_normalisation_matches_a_hand_computed_episode() {
    let options = GapsOptions { normalize: Normalize::Row, ..GapsOptions::default() };
    let mut gaps = Gaps::new(256, 0.1, 1.0, Mask::None).with_options(options);
    hand_episode(&mut gaps);
    assert_theta(&gaps, &expected(|n| 0.1 * -0.5 / n));
    // Episode normalisation: 4 visits, so the step is scaled by 450 / 4.
    let options = GapsOptions { normalize: Normalize::Episode, ..GapsOptions::default() };
    let mut gaps = Gaps::new(256, 0.1, 1.0, Mask::None).with_options(options);
    hand_episode(&mut gaps);
    assert_theta(&gaps, &expected(|_| 0.1 * -0.5 * 450.0 / 4.0));
}

/// The baseline is the exact mean for the first `1/β` rewards, then exponential.
#[test]
fn baseline_and_step_sequence() {
    let o = GapsOptions { baseline: 0.5, ..GapsOptions::default() };
    let mut s = LearnerState::default();
    let steps: Vec<f64> = [2.0, 4.0, 1.0].iter().map(|&r| s.step(&o, 0.1, r)).collect();
    // b: 0 → 2 (rate 1) → 3 (rate 1/2) → 2 (rate max(1/2, 1/3)).
    assert_eq!(steps, [0.1 * 2.0, 0.1 * 2.0, 0.1 * -2.0]);
    assert_eq!(s.baseline, Baseline { mean: 2.0, count: 3 });
    assert_eq!(s.episodes, 3);
    // Baseline off: the raw reward, and the state's baseline is untouched.
    let mut s = LearnerState::default();
    assert_eq!(s.step(&GapsOptions::default(), 0.1, 3.0), 0.1 * 3.0);
    assert_eq!(s.baseline, Baseline::default());
}

#[test]
fn schedules() {
    let o = GapsOptions { alpha_decay: 100, tau_start: 4.0, tau_episodes: 1000, ..GapsOptions::default() };
    assert_eq!(o.alpha_at(0.2, 0), 0.2);
    assert_eq!(o.alpha_at(0.2, 100), 0.1);
    assert_eq!(o.alpha_at(0.2, 300), 0.05);
    assert_eq!(o.tau_at(1.0, 0), 4.0);
    // Halfway, 1/τ is halfway between 1/4 and 1: τ = 1/0.625 = 1.6.
    assert!((o.tau_at(1.0, 500) - 1.6).abs() < 1e-15);
    assert_eq!(o.tau_at(1.0, 1000), 1.0);
    assert_eq!(o.tau_at(1.0, 5000), 1.0);
    let off = GapsOptions::default();
    assert_eq!(off.alpha_at(0.2, 12345), 0.2);
    assert_eq!(off.tau_at(0.7, 0), 0.7);
}

/// The default is the paper's algorithm; `best` sets only its ingredients,
/// and is valid for every algorithm; the temperature schedule is applied.
#[test]
fn presets() {
    let paper = LearnConfig::default();
    assert_eq!(LearnConfig::preset(Preset::Paper, Algo::Gaps), paper);
    assert_eq!(paper.baseline, 0.0);
    assert_eq!(paper.mask, Mask::None);
    assert_eq!((paper.tau_start, paper.alpha_decay, paper.share_reward, paper.share_params), (0.0, 0, 0, 0.0));
    for algo in Algo::ALL {
        let best = LearnConfig::preset(Preset::Best, algo);
        assert_eq!(best.algo, algo);
        best.validate(9, 50).unwrap();
        assert_eq!(best.q, paper.q);
        assert_eq!(best.convergence, paper.convergence);
    }
    let g = LearnConfig::preset(Preset::Best, Algo::Gaps);
    assert_eq!((g.share_reward, g.share_params), (0, 0.0), "communication is DGAPS's alone");
    let d = LearnConfig::preset(Preset::Best, Algo::Dgaps);
    assert!(d.share_reward > 0 && d.share_params > 0.0);

    let spec = WorldSpec::default_with(WorldConfig { turns: 20, ..WorldConfig::default() }, 4);
    let c = LearnConfig { tau_start: 3.0, tau_episodes: 10, ..LearnConfig::default() };
    let mut t = Trainer::new(&spec, &c, 1).unwrap();
    assert_eq!(t.policy().tau, 3.0);
    t.run(20, |_| {});
    assert_eq!(t.policy().tau, 1.0);
}

#[test]
fn bad_ingredients_are_refused() {
    let bad = [
        LearnConfig { baseline: 1.5, ..LearnConfig::default() },
        LearnConfig { baseline: -0.1, ..LearnConfig::default() },
        LearnConfig { share_params: 2.0, ..LearnConfig::default() },
        LearnConfig { tau_start: -1.0, tau_episodes: 10, ..LearnConfig::default() },
        LearnConfig { tau_start: 2.0, tau_episodes: 0, ..LearnConfig::default() },
    ];
    let spec = WorldSpec::default_with(WorldConfig::default(), 4);
    for c in bad {
        assert!(Trainer::new(&spec, &c, 1).is_err(), "{c:?}");
    }
}
