//! The training driver: determinism, resume, IGAPS stages, policies, bad input.

use modlearn_learn::{
    Algo, BaselinePer, Checkpoint, Convergence, EvalMode, Exploration, LearnConfig, LearnError, Mask, Normalize,
    PolicyFile, Preset, ShapeSpec, StageRestart, Trainer, WorldSpec, extract_rules, rules_to_table,
};
use modlearn_sim::{ObservationMode, Pos, WorldConfig, rng_from_seed};

fn spec(n: usize) -> WorldSpec {
    WorldSpec::default_with(WorldConfig { turns: 20, ..WorldConfig::default() }, n)
}

fn config(algo: Algo) -> LearnConfig {
    LearnConfig { algo, alpha: 0.01, ..LearnConfig::default() }
}

fn igaps_config() -> LearnConfig {
    let mut c = config(Algo::Igaps);
    c.schedule = Some(vec![2, 3, 4]);
    c.stage_budget = 300;
    c.convergence.block = 20;
    c.convergence.plateau_blocks = 5;
    c
}

fn all_configs() -> Vec<LearnConfig> {
    let mut masked = config(Algo::Gaps);
    masked.mask = Mask::Illegal;
    let mut qb = config(Algo::QLearning);
    qb.q.exploration = Exploration::Boltzmann;
    vec![config(Algo::Gaps), masked, config(Algo::Dgaps), config(Algo::QLearning), qb, igaps_config()]
        .into_iter()
        .chain(ingredient_configs())
        .collect()
}

/// Every ingredient on: the presets, with the temperature schedule ending
/// inside the run, plus the ingredients the presets leave out.
fn ingredient_configs() -> Vec<LearnConfig> {
    let mut out = Vec::new();
    for algo in [Algo::Gaps, Algo::Dgaps, Algo::Igaps] {
        let mut c = LearnConfig::preset(Preset::Best, algo);
        c.tau_episodes = 400;
        c.alpha_decay = 200;
        c.normalize = Normalize::Row;
        if algo == Algo::Igaps {
            let i = igaps_config();
            c.schedule = i.schedule;
            c.stage_budget = i.stage_budget;
            c.convergence = i.convergence;
        }
        out.push(c);
    }
    let mut d = LearnConfig::preset(Preset::Best, Algo::Dgaps);
    d.mask = Mask::None;
    d.normalize = Normalize::Episode;
    d.share_reward = 0;
    out.push(d);
    // Per-observation baselines: GAPS (to-go, masked), DGAPS (episode credit,
    // gossip), IGAPS with stages that restart them.
    let per_obs: Vec<LearnConfig> = out[..3]
        .iter()
        .map(|c| {
            let mut c = c.clone();
            c.baseline_per = BaselinePer::Observation;
            if c.algo == Algo::Igaps {
                c.stage_restart = StageRestart::Schedules;
            }
            c
        })
        .collect();
    out.extend(per_obs);
    out
}

/// Stop after `cut` episodes, round-trip the checkpoint through JSON, resume,
/// finish: identical to an uninterrupted run.
#[test]
fn resume_equals_an_uninterrupted_run() {
    let s = spec(4);
    for c in all_configs() {
        let total = 700;
        let mut straight = Trainer::new(&s, &c, 42).unwrap();
        straight.run_until(total, |_| {});
        for cut in [0, 1, 333] {
            let mut first = Trainer::new(&s, &c, 42).unwrap();
            first.run_until(cut, |_| {});
            let json = serde_json::to_string(&first.checkpoint()).unwrap();
            let ckpt: Checkpoint = serde_json::from_str(&json).unwrap();
            let mut resumed = Trainer::builder(&s, &c).resume(ckpt).unwrap();
            resumed.run_until(total, |_| {});
            assert_eq!(straight.rewards(), resumed.rewards(), "{:?} cut {cut}", c.algo);
            assert_eq!(straight.checkpoint(), resumed.checkpoint(), "{:?} cut {cut}", c.algo);
            assert_eq!(straight.policy(), resumed.policy());
            assert_eq!(straight.stages(), resumed.stages());
        }
    }
}

#[test]
fn runs_are_deterministic_and_seeds_differ() {
    let s = spec(4);
    let c = config(Algo::Gaps);
    let run = |seed| {
        let mut t = Trainer::new(&s, &c, seed).unwrap();
        t.run(300, |_| {});
        t.rewards().to_vec()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
}

#[test]
fn progress_and_counters() {
    let s = spec(3);
    let mut t = Trainer::new(&s, &config(Algo::Dgaps), 1).unwrap();
    let mut seen = Vec::new();
    assert_eq!(t.run(10, |p| seen.push(p.episode)), 10);
    assert_eq!(seen, (1..=10).collect::<Vec<u64>>());
    assert_eq!(t.actions(), 10 * 3 * 20);
    assert_eq!(t.rewards().len(), 10);
    let p = t.policy();
    assert_eq!(p.tables.len(), 3);
    assert_eq!(p.tables.iter().map(|t| t.visits.iter().sum::<u64>()).sum::<u64>(), 600);
}

#[test]
fn igaps_runs_its_stages_in_order() {
    let s = spec(4);
    let c = igaps_config();
    let mut t = Trainer::new(&s, &c, 3).unwrap();
    let mut sizes = Vec::new();
    t.run(100_000, |p| sizes.push(p.modules));
    assert!(t.is_finished());
    let stages = t.stages().to_vec();
    assert_eq!(stages.iter().map(|s| s.modules).collect::<Vec<_>>(), [2, 3, 4]);
    let mut start = 0;
    for st in &stages {
        assert!(st.ended);
        assert_eq!(st.start_episode, start);
        assert!(st.episodes <= 300);
        assert_eq!(st.converged, st.episodes_to_convergence.is_some());
        if let Some(e) = st.episodes_to_convergence {
            assert_eq!(e + 5 * 20, st.episodes);
            assert_eq!(st.cumulative_episodes_to_convergence, Some(start + e));
        } else {
            assert_eq!(st.episodes, 300);
        }
        assert!(sizes[start as usize..(start + st.episodes) as usize].iter().all(|&m| m == st.modules));
        start += st.episodes;
    }
    assert_eq!(t.episodes_done(), start);
    assert_eq!(t.run(10, |_| {}), 0);
    assert_eq!(t.policy().modules, 4);
    let last = stages.last().unwrap();
    assert_eq!(t.convergence().convergence.is_converged(), last.converged);
}

#[test]
fn policies_evaluate_and_yield_rules() {
    let s = spec(4);
    for c in all_configs() {
        let mut t = Trainer::new(&s, &c, 9).unwrap();
        t.run(200, |_| {});
        let policy = t.policy();
        let json = serde_json::to_string(&policy).unwrap();
        let back: PolicyFile = serde_json::from_str(&json).unwrap();
        back.validate().unwrap();
        let mut world = s.build(None).unwrap();
        for mode in [EvalMode::Greedy, EvalMode::Stochastic] {
            let mut controller = back.controller(&world, mode).unwrap();
            let summary = world.run_episode(&mut controller, &mut rng_from_seed(1), &mut ());
            assert!(summary.reward.abs() <= 20.0);
        }
        let rules = extract_rules(&back, 0).unwrap();
        assert!(!rules.is_empty());
        assert!(rules.windows(2).all(|w| w[0].visits >= w[1].visits));
        let share: f64 = rules.iter().map(|r| r.visit_share).sum();
        assert!((share - 1.0).abs() < 1e-9);
        assert!(rules.iter().all(|r| r.probability > 0.0 && r.probability <= 1.0));
        let table = rules_to_table(&back, &rules);
        assert_eq!(table.len(), rules.len());
        assert!(extract_rules(&back, back.tables.len()).is_err());
    }
}

#[test]
fn learning_improves_the_reward() {
    // A small robot learns to move east within a few thousand episodes.
    let s = WorldSpec::default_with(WorldConfig { turns: 20, ..WorldConfig::default() }, 3);
    let mut c = config(Algo::Gaps);
    c.alpha = 0.02;
    let mut t = Trainer::new(&s, &c, 5).unwrap();
    t.run(3000, |_| {});
    let r = t.rewards();
    let first: f64 = r[..200].iter().sum::<f64>() / 200.0;
    let last: f64 = r[r.len() - 200..].iter().sum::<f64>() / 200.0;
    assert!(last > first + 3.0, "first {first} last {last}");
    assert!(matches!(t.convergence().convergence, Convergence::Converged { .. } | Convergence::DidNotConverge));
}

#[test]
fn bad_configurations_are_errors() {
    let s = spec(4);
    let with = |f: &dyn Fn(&mut LearnConfig)| {
        let mut c = LearnConfig::default();
        f(&mut c);
        Trainer::new(&s, &c, 0).err()
    };
    assert!(matches!(with(&|c| c.alpha = 0.0), Some(LearnError::BadParameter { name: "alpha", .. })));
    assert!(matches!(with(&|c| c.alpha = -1.0), Some(LearnError::BadParameter { name: "alpha", .. })));
    assert!(matches!(with(&|c| c.alpha = f64::NAN), Some(LearnError::BadParameter { name: "alpha", .. })));
    assert!(matches!(with(&|c| c.tau = 0.0), Some(LearnError::BadParameter { name: "tau", .. })));
    let igaps = |schedule: Vec<usize>| {
        with(&|c| {
            c.algo = Algo::Igaps;
            c.schedule = Some(schedule.clone());
        })
    };
    for schedule in [vec![], vec![2, 2, 4], vec![3, 2, 4], vec![2, 3], vec![0, 4], vec![2, 3, 4, 5]] {
        assert!(matches!(igaps(schedule.clone()), Some(LearnError::BadSchedule { .. })), "{schedule:?}");
    }
    assert!(igaps(vec![4]).is_none());
    assert!(
        with(&|c| {
            c.algo = Algo::QLearning;
            c.q.gamma = 1.5;
        })
        .is_some()
    );
    assert!(with(&|c| c.convergence.block = 0).is_some());
    let e: LearnError = "sarsa".parse::<Algo>().unwrap_err().into();
    assert!(e.to_string().contains("unknown algorithm `sarsa`"), "{e}");
    assert_eq!("qlearn".parse::<Algo>().unwrap(), Algo::QLearning);
    // A robot that cannot be built.
    let broken = WorldSpec {
        config: WorldConfig::default(),
        obstacles: vec![],
        shape: ShapeSpec::Cells(vec![Pos::new(0, 0), Pos::new(5, 0)]),
        task_cells: Default::default(),
    };
    assert!(matches!(Trainer::new(&broken, &LearnConfig::default(), 0), Err(LearnError::World(_))));
    // IGAPS whose intermediate robot would overlap an obstacle.
    let blocked = WorldSpec {
        config: WorldConfig { observation: ObservationMode::Ternary, ..WorldConfig::default() },
        obstacles: vec![Pos::new(1, 0)],
        shape: ShapeSpec::Cells(vec![Pos::new(0, 0), Pos::new(0, 1), Pos::new(1, 1)]),
        task_cells: Default::default(),
    };
    let mut c = LearnConfig { algo: Algo::Igaps, ..LearnConfig::default() };
    assert!(matches!(Trainer::new(&blocked, &c, 0), Err(LearnError::World(_))));
    c.schedule = Some(vec![3]);
    assert!(Trainer::new(&blocked, &c, 0).is_ok());
}

#[test]
fn bad_policies_and_checkpoints_are_errors() {
    let s = spec(4);
    let mut t = Trainer::new(&s, &config(Algo::Dgaps), 0).unwrap();
    t.run(5, |_| {});
    let policy = t.policy();
    // Another observation space.
    let ternary =
        WorldSpec::default_with(WorldConfig { observation: ObservationMode::Ternary, ..WorldConfig::default() }, 4);
    let e = policy.controller(&ternary.build(None).unwrap(), EvalMode::Greedy).unwrap_err();
    assert!(e.to_string().contains("binary"), "{e}");
    // Another robot size for a per-module policy.
    assert!(policy.controller(&spec(5).build(None).unwrap(), EvalMode::Greedy).is_err());
    // Corrupt files.
    let mut p = policy.clone();
    p.tables[1].theta.pop();
    assert!(p.validate().is_err());
    let mut p = policy.clone();
    p.obs_size = 6561;
    assert!(p.validate().is_err());
    let mut p = policy.clone();
    p.tables.pop();
    assert!(p.validate().is_err());
    let mut p = policy.clone();
    p.tau = -1.0;
    assert!(p.validate().is_err());
    assert!(serde_json::from_str::<PolicyFile>("{\"format\":\"modlearn-policy\"}").is_err());

    // Checkpoints of another world or configuration, or corrupt.
    let ckpt = t.checkpoint();
    assert!(Trainer::builder(&spec(5), &config(Algo::Dgaps)).resume(ckpt.clone()).is_err());
    assert!(Trainer::builder(&s, &config(Algo::Gaps)).resume(ckpt.clone()).is_err());
    let mut bad = ckpt.clone();
    bad.reward_bits.pop();
    assert!(matches!(Trainer::builder(&s, &config(Algo::Dgaps)).resume(bad), Err(LearnError::BadCheckpoint(_))));
    let mut bad = ckpt.clone();
    bad.table_bits[0].pop();
    assert!(Trainer::builder(&s, &config(Algo::Dgaps)).resume(bad).is_err());
    let mut bad = ckpt.clone();
    bad.table_bits[0][3][0] = f64::NAN.to_bits();
    assert!(Trainer::builder(&s, &config(Algo::Dgaps)).resume(bad).is_err());
    // The same config after a text round trip is accepted.
    let mut c = config(Algo::Dgaps);
    c.alpha = 0.01 * (1.0 + 1e-15);
    assert!(Trainer::builder(&s, &c).resume(ckpt.clone()).is_ok());
    assert!(Trainer::from_checkpoint(ckpt).is_ok());
}

#[test]
fn configs_round_trip_and_fill_defaults() {
    let c: LearnConfig = serde_json::from_str(r#"{"algo":"dgaps","q":{"gamma":0.5}}"#).unwrap();
    assert_eq!(c.algo, Algo::Dgaps);
    assert_eq!(c.alpha, modlearn_learn::DEFAULT_ALPHA);
    assert_eq!(c.q.gamma, 0.5);
    assert_eq!(c.q.alpha, 0.1);
    let mut full = igaps_config();
    full.mask = Mask::Illegal;
    let back: LearnConfig = serde_json::from_str(&serde_json::to_string(&full).unwrap()).unwrap();
    assert_eq!(back, full);
    assert!(serde_json::from_str::<LearnConfig>(r#"{"algo":"sarsa"}"#).is_err());
    let s = spec(4);
    let back: WorldSpec = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
    assert_eq!(back, s);
}

/// Seeds run in parallel threads: trainers and policies must be `Send`.
#[test]
fn trainers_can_move_between_threads() {
    fn is_send<T: Send>() {}
    is_send::<Trainer>();
    is_send::<Checkpoint>();
    is_send::<PolicyFile>();
    is_send::<modlearn_learn::PolicyController>();
}
