//! World families (SPEC v2 section 8): draws, determinism, resume, per-module
//! tables, per-world baselines, IGAPS, refusals; and policy conversion.

use modlearn_learn::{
    Algo, BaselineScope, Checkpoint, EvalMode, FamilyWorld, LearnConfig, LearnError, Preset, ShapeSpec, Trainer,
    WorldFamily, WorldSpec, convert_policy,
};
use modlearn_sim::{ObservationMode, Pos, WorldConfig, rng_from_seed};

fn config(turns: u32, observation: ObservationMode) -> WorldConfig {
    WorldConfig { turns, observation, ..WorldConfig::default() }
}

fn flat(n: usize) -> FamilyWorld {
    FamilyWorld { scenario: None, spec: WorldSpec::default_with(config(20, ObservationMode::Ternary), n) }
}

fn course(name: &str, n: usize, obstacles: &[(i32, i32)]) -> FamilyWorld {
    FamilyWorld {
        scenario: Some(name.to_string()),
        spec: WorldSpec {
            config: config(20, ObservationMode::Ternary),
            obstacles: obstacles.iter().map(|&(x, y)| Pos::new(x, y)).collect(),
            shape: ShapeSpec::Default { modules: n, origin: Pos::new(0, 0) },
            task_cells: Default::default(),
        },
    }
}

fn sizes(ns: &[usize]) -> WorldFamily {
    WorldFamily::new(ns.iter().map(|&n| flat(n)).collect()).unwrap()
}

fn terrain() -> WorldFamily {
    WorldFamily::new(vec![flat(6), course("a", 6, &[(5, 0)]), course("b", 6, &[(4, 0), (4, 1), (7, 0)])]).unwrap()
}

fn best(algo: Algo) -> LearnConfig {
    let mut c = LearnConfig::preset(Preset::Best, algo);
    c.tau_episodes = 200;
    c.convergence.block = 20;
    c
}

#[test]
fn a_family_of_one_world_is_that_world() {
    let one = WorldFamily::single(flat(5).spec);
    for algo in [Algo::Gaps, Algo::Dgaps, Algo::QLearning] {
        let c = best(algo);
        let mut a = Trainer::builder(&one, &c).start(3).unwrap();
        let mut b = Trainer::new(&one.worlds()[0].spec, &c, 3).unwrap();
        a.run(200, |_| {});
        b.run(200, |_| {});
        assert_eq!(a.rewards(), b.rewards(), "{algo}");
        assert!(a.family().is_none() && a.checkpoint().family.is_none());
    }
}

#[test]
fn every_world_is_drawn_uniformly() {
    let f = sizes(&[3, 4, 5, 6]);
    let mut t = Trainer::builder(&f, &best(Algo::Gaps)).start(1).unwrap();
    let mut counts = [0u32; 7];
    t.run(4000, |p| counts[p.modules] += 1);
    for n in 3..=6 {
        // 1000 expected; 4 standard deviations is about 110.
        assert!((890..=1110).contains(&counts[n]), "{counts:?}");
    }
}

#[test]
fn a_family_run_is_deterministic_and_resumes_exactly() {
    let igaps = {
        let mut c = best(Algo::Igaps);
        c.schedule = Some(vec![2, 4, 6]);
        c.stage_budget = 100;
        c
    };
    let runs = [
        (terrain(), best(Algo::Gaps)),
        (terrain(), LearnConfig { baseline_scope: BaselineScope::Run, ..best(Algo::Gaps) }),
        (sizes(&[3, 5, 6]), best(Algo::Dgaps)),
        (sizes(&[3, 5, 6]), LearnConfig { algo: Algo::QLearning, ..LearnConfig::default() }),
        (terrain(), igaps),
    ];
    for (family, c) in runs {
        let mut straight = Trainer::builder(&family, &c).start(42).unwrap();
        straight.run(400, |_| {});
        let mut again = Trainer::builder(&family, &c).start(42).unwrap();
        again.run(400, |_| {});
        assert_eq!(straight.rewards(), again.rewards(), "{:?}", c.algo);
        let mut first = Trainer::builder(&family, &c).start(42).unwrap();
        first.run(170, |_| {});
        let json = serde_json::to_string(&first.checkpoint()).unwrap();
        let ck: Checkpoint = serde_json::from_str(&json).unwrap();
        assert!(ck.family.is_some());
        let mut resumed = Trainer::builder(&family, &c).resume(ck.clone()).unwrap();
        resumed.run(230, |_| {});
        assert_eq!(straight.rewards(), resumed.rewards(), "{:?}", c.algo);
        assert_eq!(straight.policy(), resumed.policy(), "{:?}", c.algo);
        let mut from = Trainer::from_checkpoint(ck.clone()).unwrap();
        from.run(230, |_| {});
        assert_eq!(straight.rewards(), from.rewards());
        // A family checkpoint is not one world's, nor another family's.
        assert!(Trainer::builder(straight.spec(), &c).resume(ck.clone()).is_err());
        assert!(Trainer::builder(&sizes(&[2, 3]), &c).resume(ck).is_err());
    }
}

#[test]
fn per_module_learners_keep_the_largest_robots_tables() {
    let f = sizes(&[3, 6, 4]);
    for algo in [Algo::Dgaps, Algo::QLearning] {
        let c = if algo == Algo::Dgaps { best(algo) } else { LearnConfig { algo, ..LearnConfig::default() } };
        let mut t = Trainer::builder(&f, &c).start(5).unwrap();
        let mut seen = Vec::new();
        t.run(300, |p| seen.push(p.modules));
        assert!(seen.contains(&3) && seen.contains(&4) && seen.contains(&6));
        let p = t.policy();
        assert_eq!((p.modules, p.tables.len()), (6, 6), "{algo}");
        // Every table learned, the sixth only from 6-module episodes.
        assert!(p.tables.iter().all(|t| t.visits.iter().sum::<u64>() > 0));
        assert!(p.tables[5].visits.iter().sum::<u64>() < p.tables[0].visits.iter().sum::<u64>());
        // The policy runs any robot of at most its size, with the first N tables.
        let mut small = f.worlds()[0].spec.build(None).unwrap();
        let mut ctrl = p.controller(&small, EvalMode::Greedy).unwrap();
        small.run_episode(&mut ctrl, &mut rng_from_seed(1), &mut ());
        let big = sizes(&[7]).worlds()[0].spec.build(None).unwrap();
        assert!(matches!(p.controller(&big, EvalMode::Greedy), Err(LearnError::BadPolicy(_))));
    }
}

#[test]
fn per_world_baselines_change_a_family_run_and_nothing_else() {
    let run = |family: &WorldFamily, scope| {
        let c = LearnConfig { baseline_scope: scope, ..best(Algo::Gaps) };
        let mut t = Trainer::builder(family, &c).start(9).unwrap();
        t.run(300, |_| {});
        t.rewards().to_vec()
    };
    assert_ne!(run(&terrain(), BaselineScope::World), run(&terrain(), BaselineScope::Run));
    let one = WorldFamily::single(flat(6).spec);
    assert_eq!(run(&one, BaselineScope::World), run(&one, BaselineScope::Run));
}

#[test]
fn igaps_takes_scenarios_but_not_sizes() {
    let mut c = best(Algo::Igaps);
    c.schedule = Some(vec![2, 6]);
    c.stage_budget = 50;
    let err = Trainer::builder(&sizes(&[4, 6]), &c).start(0).expect_err("refused");
    assert!(err.to_string().contains("IGAPS"), "{err}");
    let mut t = Trainer::builder(&terrain(), &c).start(0).unwrap();
    let mut sizes_seen = Vec::new();
    t.run(100, |p| sizes_seen.push(p.modules));
    assert_eq!(sizes_seen[0], 2);
    assert_eq!(*sizes_seen.last().unwrap(), 6);
    assert_eq!(t.stages().len(), 2);
}

#[test]
fn worlds_with_other_settings_are_refused() {
    let mut other = flat(4);
    other.spec.config.turns = 30;
    let err = WorldFamily::new(vec![flat(4), other]).unwrap_err();
    assert!(err.to_string().contains("turns = 20") && err.to_string().contains("turns = 30"), "{err}");
    let mut binary = flat(4);
    binary.spec.config.observation = ObservationMode::Binary;
    assert!(WorldFamily::new(vec![flat(4), binary]).is_err());
    assert!(WorldFamily::new(Vec::new()).is_err());
    // A bad world fails before training.
    let blocked = course("blocked", 4, &[(0, 0)]);
    assert!(Trainer::builder(&WorldFamily::new(vec![flat(4), blocked]).unwrap(), &best(Algo::Gaps)).start(0).is_err());
}

/// A binary policy converted to ternary acts exactly as the binary one, in
/// worlds with obstacles too: the same generator gives the same episodes.
#[test]
fn a_converted_policy_acts_as_the_binary_one() {
    let flat_binary = WorldSpec::default_with(config(30, ObservationMode::Binary), 6);
    for algo in [Algo::Gaps, Algo::Dgaps] {
        let mut t = Trainer::new(&flat_binary, &best(algo), 4).unwrap();
        t.run(300, |_| {});
        let binary = t.policy();
        let ternary = convert_policy(&binary, ObservationMode::Ternary).unwrap();
        assert_eq!((ternary.observation, ternary.obs_size), (ObservationMode::Ternary, 6561));
        assert_eq!(convert_policy(&ternary, ObservationMode::Ternary).unwrap(), ternary);
        assert!(convert_policy(&ternary, ObservationMode::Binary).is_err());
        let obstacles = [Pos::new(4, 0), Pos::new(7, 0), Pos::new(7, 1), Pos::new(10, 2)];
        for (obs, mode) in [
            (&[][..], EvalMode::Stochastic),
            (&obstacles[..], EvalMode::Stochastic),
            (&obstacles[..], EvalMode::Greedy),
        ] {
            let world_in = |observation| WorldSpec {
                config: config(30, observation),
                obstacles: obs.to_vec(),
                shape: ShapeSpec::Default { modules: 6, origin: Pos::new(0, 0) },
                task_cells: Default::default(),
            };
            let mut wb = world_in(ObservationMode::Binary).build(None).unwrap();
            let mut wt = world_in(ObservationMode::Ternary).build(None).unwrap();
            let mut cb = binary.controller(&wb, mode).unwrap();
            let mut ct = ternary.controller(&wt, mode).unwrap();
            let (mut rb, mut rt) = (rng_from_seed(8), rng_from_seed(8));
            for _ in 0..40 {
                let a = wb.run_episode(&mut cb, &mut rb, &mut ());
                let b = wt.run_episode(&mut ct, &mut rt, &mut ());
                assert_eq!(a.reward, b.reward);
                assert_eq!(wb.positions(), wt.positions());
            }
        }
    }
}
