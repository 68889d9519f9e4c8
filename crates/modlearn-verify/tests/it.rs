//! The exact analysis against the simulator: expected rewards against long
//! Monte Carlo runs of the same controller, hand-built rule sets with a known
//! stall and a known worst case, and witnesses replayed step by step.

use modlearn_gaits::{Rule, expand, hand_fast, hand_shape};
use modlearn_learn::{Algo, EvalMode, LearnConfig, Mask, Trainer, WorldSpec};
use modlearn_sim::{
    Action, GroundMode, ModuleOrder, MotionModel, ObservationMode, Pos, RuleTable, World, WorldConfig, default_shape,
    rng_from_seed,
};
use modlearn_verify::{Analysis, Deterministic, Options, Problem, VerifyError, WitnessKind, verify};

fn analyse(config: WorldConfig, n: usize, controller: &Deterministic) -> Analysis {
    let start = default_shape(n, Pos::new(0, 0));
    let problem = Problem { config, obstacles: &[], start: &start, controller };
    verify(&problem, &Options::default(), &mut |_| {}).expect("the analysis runs")
}

/// Mean reward and its standard error over `episodes` simulator episodes.
fn monte_carlo(config: WorldConfig, n: usize, controller: &Deterministic, episodes: usize, seed: u64) -> (f64, f64) {
    let mut world = World::new(config, &[], &default_shape(n, Pos::new(0, 0))).unwrap();
    let mut c = controller.clone();
    let mut rng = rng_from_seed(seed);
    let (mut sum, mut sq) = (0.0, 0.0);
    for _ in 0..episodes {
        let r = world.run_episode(&mut c, &mut rng, &mut ()).reward;
        sum += r;
        sq += r * r;
    }
    let k = episodes as f64;
    let mean = sum / k;
    let var = (sq / k - mean * mean).max(0.0) * k / (k - 1.0);
    (mean, (var / k).sqrt())
}

fn assert_agrees(what: &str, config: WorldConfig, n: usize, controller: &Deterministic, episodes: usize) {
    let a = analyse(config, n, controller);
    let (mean, se) = monte_carlo(config, n, controller, episodes, 17 + n as u64);
    let gap = (a.expected_reward - mean).abs();
    assert!(
        gap <= 4.0 * se + 1e-9,
        "{what}: exact {:.5}, sampled {mean:.5} ± {se:.5} ({:.1} standard errors)",
        a.expected_reward,
        gap / se.max(1e-300)
    );
    assert!((a.percent_of_t - 100.0 * a.expected_reward / config.turns as f64).abs() < 1e-9);
}

fn config(motion: MotionModel, order: ModuleOrder, turns: u32) -> WorldConfig {
    WorldConfig { motion, order, turns, ..WorldConfig::default() }
}

#[test]
fn exact_reward_agrees_with_sampling_for_the_gaits_in_every_order_and_model() {
    for motion in [MotionModel::Free, MotionModel::Sliding] {
        for order in ModuleOrder::ALL {
            for (name, table) in [
                ("hand-fast", hand_fast(motion, ObservationMode::Binary)),
                ("hand-shape", hand_shape(motion, ObservationMode::Binary)),
            ] {
                let c = Deterministic::shared(table);
                for n in [4, 5] {
                    let what = format!("{name}, {motion}, {order}, N = {n}");
                    assert_agrees(&what, config(motion, *order, 20), n, &c, 3000);
                }
            }
        }
    }
}

#[test]
fn exact_reward_agrees_with_sampling_in_ternary_mode_and_with_hidden_ground() {
    for ground in [GroundMode::Solid, GroundMode::Hidden] {
        let cfg = WorldConfig { observation: ObservationMode::Ternary, ground, turns: 15, ..WorldConfig::default() };
        let c = Deterministic::shared(hand_shape(MotionModel::Free, ObservationMode::Ternary));
        assert_agrees(&format!("hand-shape, ternary, ground {ground}"), cfg, 5, &c, 3000);
    }
}

#[test]
fn per_module_tables_agree_with_sampling_in_every_order() {
    // Module 0 runs hand-fast, the others hand-shape: identities matter.
    let motion = MotionModel::Free;
    let mut tables = vec![hand_fast(motion, ObservationMode::Binary)];
    tables.extend((1..4).map(|_| hand_shape(motion, ObservationMode::Binary)));
    let c = Deterministic::per_module(tables).unwrap();
    for order in ModuleOrder::ALL {
        assert_agrees(&format!("per-module, {order}"), config(motion, *order, 12), 4, &c, 3000);
    }
}

#[test]
fn a_greedy_policy_is_analysed_as_eval_greedy_runs_it() {
    let spec = WorldSpec::default_with(WorldConfig { turns: 20, ..WorldConfig::default() }, 4);
    for (algo, mask) in [(Algo::Gaps, Mask::None), (Algo::Dgaps, Mask::None), (Algo::Gaps, Mask::Illegal)] {
        let learn = LearnConfig { algo, mask, ..LearnConfig::default() };
        let mut trainer = Trainer::new(&spec, &learn, 3).unwrap();
        trainer.run(150, |_| {});
        let policy = trainer.policy();
        let c = Deterministic::from_policy(&policy).unwrap();
        assert_eq!(c.is_per_module(), algo == Algo::Dgaps);
        // The same episodes as the policy's own greedy controller.
        let mut world = spec.build(None).unwrap();
        let mut greedy = policy.controller(&world, EvalMode::Greedy).unwrap();
        let mut ours = c.clone();
        for seed in 0..20 {
            let a = world.run_episode(&mut greedy, &mut rng_from_seed(seed), &mut ()).reward;
            let b = world.run_episode(&mut ours, &mut rng_from_seed(seed), &mut ()).reward;
            assert_eq!(a, b, "{algo}, mask {mask}, seed {seed}");
        }
        assert_agrees(
            &format!("greedy {algo}, mask {mask}"),
            WorldConfig { turns: 20, ..WorldConfig::default() },
            4,
            &c,
            3000,
        );
    }
}

/// Two modules side by side: the back one steps up (N) and the top one steps
/// back down (S): the robot rocks in place forever.
fn rocking() -> Deterministic {
    let rules = vec![
        Rule::new("... / .@x / xxx", Action::N, "back of a pair: up"),
        Rule::new("... / .@. / ..x", Action::S, "above and behind: down"),
    ];
    Deterministic::shared(expand(&rules, ObservationMode::Binary))
}

/// Two modules leapfrog: the back one of a pair climbs NE onto the front
/// one, the top of a column drops SE in front. Per turn the robot gains 1/2
/// column, or 1 when a column's top acts before its bottom.
fn leapfrog() -> Deterministic {
    let rules = vec![
        Rule::new("... / .@x / xxx", Action::NE, "back of a pair: climb"),
        Rule::new("... / .@. / .x.", Action::SE, "top of a column: drop in front"),
    ];
    Deterministic::shared(expand(&rules, ObservationMode::Binary))
}

#[test]
fn a_known_stall_is_found_with_its_witness() {
    for order in ModuleOrder::ALL {
        let cfg = config(MotionModel::Free, *order, 30);
        let a = analyse(cfg, 2, &rocking());
        assert_eq!(a.expected_reward, 0.0, "{order}");
        assert!(a.stall, "{order}");
        assert_eq!(a.stall_probability, 1.0, "{order}");
        assert_eq!(a.asymptotic_speed, 0.0, "{order}");
        assert_eq!(a.worst_case.unwrap().speed, 0.0, "{order}");
        let w = a.witness.as_ref().expect("a stall has a witness");
        assert_eq!(w.kind, WitnessKind::Stall);
        assert_eq!((w.prefix_turns, w.cycle_turns), (0, 2), "{order}: up, then down");
        replay_witness(cfg, &rocking(), w);
    }
}

#[test]
fn a_stall_of_per_module_tables_has_a_witness_with_the_right_ids() {
    // Module 0 rocks, module 1 does nothing: whichever module starts at the
    // back decides whether the robot rocks (stall with no net displacement)
    // or stands still.
    let rock = rocking().rule_table(0).unwrap().clone();
    let c = Deterministic::per_module(vec![rock, RuleTable::new(ObservationMode::Binary)]).unwrap();
    for order in ModuleOrder::ALL {
        let cfg = config(MotionModel::Free, *order, 10);
        let a = analyse(cfg, 2, &c);
        assert!(a.stall && a.per_module, "{order}");
        assert_eq!(a.starts, if *order == ModuleOrder::PerEpisode { 4 } else { 2 }, "{order}");
        let w = a.witness.as_ref().unwrap();
        replay_witness(cfg, &c, w);
    }
}

#[test]
fn a_known_worst_case_is_found() {
    let cfg = config(MotionModel::Free, ModuleOrder::Random, 40);
    let a = analyse(cfg, 2, &leapfrog());
    // States: S (side by side) and C (a column). S → C, +1/2; C → C, +1 with
    // probability 1/2; C → S, +1/2 with probability 1/2.
    let (mut ps, mut pc, mut expected) = (1.0f64, 0.0f64, 0.0f64);
    for _ in 0..cfg.turns {
        expected += ps * 0.5 + pc * (0.5 * 1.0 + 0.5 * 0.5);
        (ps, pc) = (0.5 * pc, ps + 0.5 * pc);
    }
    assert!((a.expected_reward - expected).abs() < 1e-9, "{} vs {expected}", a.expected_reward);
    assert_eq!(a.states, 2);
    assert_eq!(a.speeds.len(), 1);
    assert!((a.speeds[0].speed - 2.0 / 3.0).abs() < 1e-12, "stationary (1/3, 2/3): {}", a.speeds[0].speed);
    assert!(!a.stall);
    let worst = a.worst_case.unwrap();
    assert_eq!((worst.speed, worst.cycle_turns), (0.5, 2), "the adversary always moves a column's bottom first");
    let w = a.witness.as_ref().unwrap();
    assert_eq!(w.kind, WitnessKind::WorstCase);
    assert_eq!(w.cycle_displacement, 1.0);
    replay_witness(cfg, &leapfrog(), w);
    // Under fixed order the robot always moves; its speed is exact.
    let fixed = analyse(config(MotionModel::Free, ModuleOrder::Fixed, 40), 2, &leapfrog());
    assert!(fixed.speeds.iter().all(|s| s.speed >= 0.5 && s.speed <= 1.0));
}

#[test]
fn stalls_of_a_learned_rule_set_replay_exactly() {
    // Short GAPS runs leave rule sets that often stall; every stall found must
    // come with a witness that the simulator replays into a closed cycle.
    let mut stalls = 0;
    for seed in 1..=6 {
        let spec = WorldSpec::default_with(WorldConfig { turns: 20, ..WorldConfig::default() }, 4);
        let mut trainer = Trainer::new(&spec, &LearnConfig::default(), seed).unwrap();
        trainer.run(100, |_| {});
        let c = Deterministic::from_policy(&trainer.policy()).unwrap();
        for order in ModuleOrder::ALL {
            let cfg = config(MotionModel::Free, *order, 20);
            let a = analyse(cfg, 4, &c);
            if a.stall {
                stalls += 1;
                let w = a.witness.as_ref().expect("every stall has a witness");
                assert_eq!(w.kind, WitnessKind::Stall);
                replay_witness(cfg, &c, w);
            } else if let Some(w) = &a.witness {
                replay_witness(cfg, &c, w);
            }
            assert!(a.stall_probability <= 1.0 && a.stall_probability >= 0.0);
            if let Some(wc) = a.worst_case {
                for s in &a.speeds {
                    assert!(wc.speed <= s.speed + 1e-9, "the worst case is no faster than any class");
                }
            }
        }
    }
    assert!(stalls > 0, "short runs were expected to leave some stalls to check");
}

/// Replays a witness trace step by step through a fresh simulator and checks
/// every line, then that it ends its cycle as the analysis says.
fn replay_witness(config: WorldConfig, controller: &Deterministic, w: &modlearn_verify::Witness) {
    let trace = modlearn_show::Trace::parse(&w.trace).expect("the witness is a valid SPEC section-11 trace");
    assert_eq!(trace.header.modules, w.start);
    assert_eq!(trace.turn_count() as usize, w.prefix_turns + w.cycle_turns);
    let mut world = World::new(config, &[], &w.start).unwrap();
    world.reset_to(&w.start).unwrap();
    let n = w.start.len();
    let mut at_turn = vec![world.positions().to_vec()];
    for (i, step) in trace.steps.iter().enumerate() {
        let m = step.module;
        assert_eq!(world.observe(m), step.obs, "step {i}");
        assert_eq!(controller.decide(&mut world, m, controller.table_of(m)), step.action, "step {i}");
        let out = world.try_move(m, step.action);
        assert_eq!((out.moved, out.from, out.to, out.fall), (step.moved, step.from, step.to, step.fall), "step {i}");
        if (i + 1) % n == 0 {
            at_turn.push(world.positions().to_vec());
        }
    }
    let begin = &at_turn[w.prefix_turns];
    let end = at_turn.last().unwrap();
    let sum = |c: &[Pos]| c.iter().map(|p| p.x as i64).sum::<i64>();
    assert_eq!((sum(end) - sum(begin)) as f64 / n as f64, w.cycle_displacement);
    if w.kind == WitnessKind::Stall {
        let (mut a, mut b) = (begin.clone(), end.clone());
        a.sort();
        b.sort();
        assert_eq!(a, b, "a stall witness ends where its cycle began: no net displacement");
    }
}

#[test]
fn impossible_problems_are_refused_with_the_reason() {
    let c = Deterministic::shared(hand_fast(MotionModel::Free, ObservationMode::Binary));
    let start = default_shape(4, Pos::new(0, 0));
    let obstacles = [Pos::new(5, 0)];
    let cfg = WorldConfig::default();
    let p = Problem { config: cfg, obstacles: &obstacles, start: &start, controller: &c };
    assert!(matches!(verify(&p, &Options::default(), &mut |_| {}), Err(VerifyError::Obstacles(1))));
    let ternary = WorldConfig { observation: ObservationMode::Ternary, ..cfg };
    let p = Problem { config: ternary, obstacles: &[], start: &start, controller: &c };
    assert!(matches!(verify(&p, &Options::default(), &mut |_| {}), Err(VerifyError::Controller(_))));
    let p = Problem { config: cfg, obstacles: &[], start: &start, controller: &c };
    let tight = Options { max_states: 5, ..Options::default() };
    let e = verify(&p, &tight, &mut |_| {}).unwrap_err();
    assert!(matches!(e, VerifyError::TooManyStates { limit: 5, .. }), "{e}");
    assert!(e.to_string().contains("--max-states"));
    let per = Deterministic::per_module(vec![RuleTable::new(ObservationMode::Binary); 3]).unwrap();
    let p = Problem { config: cfg, obstacles: &[], start: &start, controller: &per };
    assert!(matches!(verify(&p, &Options::default(), &mut |_| {}), Err(VerifyError::Controller(_))));
}

/// The analysis in a pool of `threads` workers, as text (every number, the witness trace).
fn analysed_with(threads: usize, config: WorldConfig, n: usize, controller: &Deterministic) -> String {
    let start = default_shape(n, Pos::new(0, 0));
    let problem = Problem { config, obstacles: &[], start: &start, controller };
    let options = Options { witness: true, ..Options::default() };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let a = pool.install(|| verify(&problem, &options, &mut |_| {})).expect("the analysis runs");
    format!("{a:?}")
}

#[test]
fn the_analysis_is_the_same_at_any_thread_count() {
    let free = config(MotionModel::Free, ModuleOrder::Random, 50);
    let sliding = config(MotionModel::Sliding, ModuleOrder::Random, 50);
    // 7 modules: 10,754 turn-boundary states, several parallel chunks, turns
    // that wait for shapes to be expanded.
    let fast = Deterministic::shared(hand_fast(MotionModel::Free, ObservationMode::Binary));
    let shape = Deterministic::shared(hand_shape(MotionModel::Sliding, ObservationMode::Binary));
    let per_module = Deterministic::per_module(vec![
        hand_fast(MotionModel::Free, ObservationMode::Binary),
        expand(&[Rule::new("... / .@x / xxx", Action::N, "up")], ObservationMode::Binary),
        hand_shape(MotionModel::Free, ObservationMode::Binary),
        hand_fast(MotionModel::Free, ObservationMode::Binary),
    ])
    .unwrap();
    for (what, cfg, n, c) in
        [("hand-fast", free, 7, &fast), ("hand-shape", sliding, 8, &shape), ("per-module", free, 4, &per_module)]
    {
        let one = analysed_with(1, cfg, n, c);
        assert!(one.contains("expected_reward"), "{what}");
        for threads in [2, 3] {
            assert_eq!(analysed_with(threads, cfg, n, c), one, "{what}: {threads} threads against 1");
        }
    }
}
