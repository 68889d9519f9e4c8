//! The masked GAPS update is `α R` times the gradient of the masked policy's
//! log-likelihood of the episode (checked by finite differences).

use modlearn_learn::{BoltzmannTable, Gaps, Mask};
use modlearn_sim::{
    Action, ActionSet, Controller, Decision, EpisodeOutcome, ModuleOrder, Pos, SimRng, World, WorldConfig,
    default_shape, rng_from_seed, unit,
};

/// Wraps a learner and records `(o, legal, a)` of every decision.
struct Logged<C> {
    inner: C,
    log: Vec<(usize, ActionSet, Action)>,
}

impl<C: Controller> Controller for Logged<C> {
    fn act(&mut self, d: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let legal = d.legal_actions();
        let a = self.inner.act(d, rng);
        self.log.push((d.observation().index(), legal, a));
        a
    }
    fn end_episode(&mut self, outcome: &EpisodeOutcome<'_>) {
        self.inner.end_episode(outcome);
    }
}

fn log_likelihood(theta: &[[f64; 9]], log: &[(usize, ActionSet, Action)]) -> f64 {
    log.iter()
        .map(|&(o, legal, a)| {
            let z: f64 = legal.iter().map(|b| theta[o][b.index()].exp()).sum();
            theta[o][a.index()] - z.ln()
        })
        .sum()
}

#[test]
fn masked_update_is_the_masked_log_likelihood_gradient() {
    let config = WorldConfig { order: ModuleOrder::Random, turns: 6, ..WorldConfig::default() };
    let alpha = 0.01;
    let mut checked = 0;
    for seed in 0..40 {
        let mut world = World::new(config, &[], &default_shape(4, Pos::new(0, 0))).unwrap();
        let mut init_rng = rng_from_seed(1000 + seed);
        let theta0: Vec<[f64; 9]> =
            (0..256).map(|_| std::array::from_fn(|_| 2.0 * unit(&mut init_rng) - 1.0)).collect();
        let gaps = Gaps::with_table(BoltzmannTable::from_theta(theta0.clone(), 1.0), alpha, Mask::Illegal);
        let mut logged = Logged { inner: gaps, log: Vec::new() };
        let summary = world.run_episode(&mut logged, &mut rng_from_seed(seed), &mut ());
        if summary.reward == 0.0 {
            continue;
        }
        // Every chosen action was legal.
        assert!(logged.log.iter().all(|(_, legal, a)| legal.contains(*a)));
        let theta1 = logged.inner.table().theta().to_vec();
        let step = alpha * summary.reward;
        let h = 1e-6;
        let mut visited: Vec<usize> = logged.log.iter().map(|e| e.0).collect();
        visited.sort();
        visited.dedup();
        for &o in &visited {
            for a in 0..9 {
                let mut plus = theta0.clone();
                let mut minus = theta0.clone();
                plus[o][a] += h;
                minus[o][a] -= h;
                let grad = (log_likelihood(&plus, &logged.log) - log_likelihood(&minus, &logged.log)) / (2.0 * h);
                let update = (theta1[o][a] - theta0[o][a]) / step;
                assert!((grad - update).abs() < 1e-6, "seed {seed} θ[{o}][{a}]: gradient {grad}, update {update}");
            }
        }
        // Unvisited rows are untouched.
        for o in 0..256 {
            if !visited.contains(&o) {
                assert_eq!(theta1[o], theta0[o]);
            }
        }
        checked += 1;
    }
    assert!(checked >= 5, "too few episodes with a nonzero reward: {checked}");
}

#[test]
fn masked_policies_never_try_illegal_moves() {
    let mut world = World::new(WorldConfig::default(), &[], &default_shape(9, Pos::new(0, 0))).unwrap();
    let gaps = Gaps::new(256, 0.003, 1.0, Mask::Illegal);
    let mut logged = Logged { inner: gaps, log: Vec::new() };
    let mut rng = rng_from_seed(5);
    for _ in 0..20 {
        world.run_episode(&mut logged, &mut rng, &mut ());
    }
    assert!(logged.log.iter().all(|(_, legal, a)| legal.contains(*a)));
}
