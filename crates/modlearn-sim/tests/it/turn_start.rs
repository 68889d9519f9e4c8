//! Decision timing `turn-start` (SPEC v2 section 6): every module observes and
//! chooses at the turn's start, then the moves execute in the turn's order.
//! Its traces replay on the reference model (observations taken at the
//! turn's start, moves applied one by one), the outside-driven
//! `Stepper::step_turn` gives the episode loop's bytes, and the default stays
//! sequential with its SPEC v1 trace.

use crate::support::{Chaos, ref_observe, ref_step};
use modlearn_sim::{
    Action, Controller, Decision, DecisionTiming, EpisodeOutcome, GroundMode, ModuleOrder, MotionModel,
    ObservationMode, Observer, Pos, RandomController, Scenario, SimRng, Stepper, TraceWriter, World, WorldConfig,
    default_shape, rng_from_seed,
};
use serde_json::Value;
use std::collections::HashSet;

fn worlds(timing: DecisionTiming) -> Vec<World> {
    let mut out = Vec::new();
    for motion in [MotionModel::Free, MotionModel::Sliding] {
        for &order in ModuleOrder::ALL {
            for ground in [GroundMode::Solid, GroundMode::Hidden] {
                let config = WorldConfig { motion, order, ground, turns: 15, timing, ..WorldConfig::default() };
                out.push(World::new(config, &[], &default_shape(9, Pos::new(0, 0))).unwrap());
                let obstacles = [Pos::new(4, 0), Pos::new(5, 0), Pos::new(5, 1)];
                let config = WorldConfig { observation: ObservationMode::Ternary, ..config };
                out.push(World::new(config, &obstacles, &default_shape(6, Pos::new(0, 0))).unwrap());
            }
        }
    }
    out
}

fn trace_of<C: Controller>(world: &mut World, seed: u64, c: &mut C) -> String {
    let mut tw = TraceWriter::new(Vec::new());
    world.run_episode(c, &mut rng_from_seed(seed), &mut tw);
    String::from_utf8(tw.finish().unwrap()).unwrap()
}

fn cells(v: &Value) -> Vec<Pos> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|c| Pos::new(c[0].as_i64().unwrap() as i32, c[1].as_i64().unwrap() as i32))
        .collect()
}

/// Replays a turn-start trace on the reference model: every line's `obs` is
/// the module's observation at its turn's start, and its outcome is the
/// reference outcome of its action on the cells left by the lines before it.
fn replay_turn_start(trace: &str, world: &World) -> Result<u64, String> {
    let c = world.config();
    let obstacles: HashSet<Pos> = world.obstacles().iter().copied().collect();
    let mut lines = trace.lines();
    let header: Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    if header["timing"] != "turn-start" {
        return Err(format!("the header does not name the timing: {header}"));
    }
    let mut positions = cells(&header["modules"]);
    let mut turn_start = positions.clone();
    let mut turn = 0;
    let mut moved = 0;
    for line in lines {
        let v: Value = serde_json::from_str(line).unwrap();
        if v.get("end").is_some() {
            break;
        }
        if v["turn"].as_u64().unwrap() != turn {
            turn = v["turn"].as_u64().unwrap();
            turn_start.clone_from(&positions);
        }
        let m = v["module"].as_u64().unwrap() as usize;
        let seen = ref_observe(&turn_start, &obstacles, m, c.observation, c.ground);
        if v["obs"].as_u64().unwrap() != seen as u64 {
            return Err(format!("turn {turn}, module {m}: obs {} but it saw {seen} at the turn's start", v["obs"]));
        }
        let action = Action::ALL[v["action"].as_u64().unwrap() as usize];
        let ((ok, to, fall), after) = ref_step(c.motion, &obstacles, &positions, m, action);
        let got = (
            v["moved"].as_bool().unwrap(),
            cells(&Value::Array(vec![v["to"].clone()]))[0],
            v["fall"].as_u64().unwrap(),
        );
        if got != (ok, to, fall as u64) {
            return Err(format!(
                "turn {turn}, module {m}, {action:?}: trace says {got:?}, reference {:?}",
                (ok, to, fall)
            ));
        }
        moved += u64::from(ok);
        positions = after;
    }
    Ok(moved)
}

#[test]
fn turn_start_traces_replay_on_the_reference_model() {
    let mut moved = 0;
    for (i, mut world) in worlds(DecisionTiming::TurnStart).into_iter().enumerate() {
        for seed in 0..3 {
            // Chaos also checks, at each decision, the legal actions against the
            // reference and that the decision's observation is the module's now.
            let mut chaos = Chaos::new(&world, 0.5, 0.4);
            let trace = trace_of(&mut world, seed, &mut chaos);
            assert_eq!(chaos.fail, None, "world {i}, seed {seed}");
            moved += replay_turn_start(&trace, &world).unwrap_or_else(|e| panic!("world {i}, seed {seed}: {e}"));
        }
    }
    assert!(moved > 500, "the episodes hardly moved ({moved} moves)");
}

/// Records, per turn, the cells every decision saw.
struct SeenCells(Vec<(u32, Vec<Pos>)>);

impl Controller for SeenCells {
    fn act(&mut self, d: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        self.0.push((d.turn(), d.world().positions().to_vec()));
        RandomController.act(d, rng)
    }
}

#[test]
fn every_decision_of_a_turn_sees_the_turn_start_and_masks_by_it() {
    for timing in DecisionTiming::ALL {
        let mut world = worlds(*timing).remove(0);
        let mut seen = SeenCells(Vec::new());
        world.run_episode(&mut seen, &mut rng_from_seed(4), &mut ());
        let changed_within_a_turn = seen.0.windows(2).filter(|w| w[0].0 == w[1].0 && w[0].1 != w[1].1).count();
        match timing {
            DecisionTiming::TurnStart => assert_eq!(changed_within_a_turn, 0),
            DecisionTiming::Sequential => assert!(changed_within_a_turn > 10, "sequential decisions see earlier moves"),
        }
    }
}

/// The action of module `m` in `turn`, a fixed function (draws nothing).
fn scripted(turn: u32, m: usize, salt: u64) -> Action {
    let h = (turn as u64 * 31 + m as u64 * 7 + salt).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 59;
    [Action::E, Action::NE, Action::SE, Action::N, Action::E, Action::Nop, Action::S, Action::W][(h % 8) as usize]
}

struct Scripted(u64);

impl Controller for Scripted {
    fn act(&mut self, d: &mut Decision<'_>, _rng: &mut SimRng) -> Action {
        scripted(d.turn(), d.module().index(), self.0)
    }
}

#[test]
fn stepper_step_turn_gives_the_episode_loop_bytes() {
    for (i, world) in worlds(DecisionTiming::TurnStart).into_iter().enumerate() {
        for seed in 0..3u64 {
            let salt = seed + 100 * i as u64;
            let expected = trace_of(&mut world.clone(), seed, &mut Scripted(salt));
            let mut rng = rng_from_seed(seed);
            let mut st = Stepper::new(world.clone());
            let mut tw = TraceWriter::new(Vec::new());
            st.reset(&mut rng);
            tw.episode_start(st.world());
            let n = st.world().len();
            while !st.is_done() {
                let acts: Vec<Action> = (0..n).map(|m| scripted(st.turn(), m, salt)).collect();
                assert!(st.step_turn(&acts, &mut rng, |w, e| tw.action(w, e)));
            }
            let local = st.local_rewards().to_vec();
            let outcome = EpisodeOutcome {
                reward: st.reward(),
                local_rewards: &local,
                turns: st.world().config().turns,
                success: None,
                success_turn: None,
            };
            tw.episode_end(st.world(), &outcome);
            let got = String::from_utf8(tw.finish().unwrap()).unwrap();
            assert_eq!(got, expected, "world {i}, seed {seed}");
        }
    }
}

#[test]
fn step_turn_refuses_a_turn_under_way_and_a_wrong_count() {
    let world = worlds(DecisionTiming::TurnStart).remove(0);
    let mut rng = rng_from_seed(1);
    let mut st = Stepper::new(world);
    assert!(!st.step_turn(&[Action::Nop; 9], &mut rng, |_, _| {}), "before reset the episode is over");
    st.reset(&mut rng);
    assert!(!st.step_turn(&[Action::Nop; 8], &mut rng, |_, _| {}));
    st.step(Action::Nop, &mut rng);
    assert!(!st.step_turn(&[Action::Nop; 9], &mut rng, |_, _| {}));
    assert_eq!(st.slot(), 1);
}

#[test]
fn sequential_is_the_default_and_keeps_the_spec_v1_header() {
    assert_eq!(WorldConfig::default().timing, DecisionTiming::Sequential);
    let mut world = worlds(DecisionTiming::Sequential).remove(0);
    let trace = trace_of(&mut world, 1, &mut RandomController);
    assert!(!trace.lines().next().unwrap().contains("timing"));
    let mut world = worlds(DecisionTiming::TurnStart).remove(0);
    let trace = trace_of(&mut world, 1, &mut RandomController);
    assert!(trace.starts_with(r#"{"trace":"modlearn-episode","version":1,"motion":"free","observation":"binary","ground":"solid","turns":15,"order":"random","timing":"turn-start","obstacles":[],"#));
}

#[test]
fn timing_names_parse_and_scenarios_take_the_key() {
    for t in DecisionTiming::ALL {
        assert_eq!(t.name().parse::<DecisionTiming>().unwrap(), *t);
    }
    let err = "simultaneous".parse::<DecisionTiming>().unwrap_err().to_string();
    assert!(err.contains("sequential, turn-start"), "{err}");
    let sc = Scenario::parse("t", "timing = turn-start\nooo\n").unwrap();
    assert_eq!(sc.timing, Some(DecisionTiming::TurnStart));
    let err = Scenario::parse("t", "timing = later\nooo\n").unwrap_err().to_string();
    assert!(err.contains("t:1:") && err.contains("decision timing"), "{err}");
}

#[test]
fn an_observation_independent_controller_runs_the_same_episode_under_both_timings() {
    // The random controller's draws do not depend on what it sees, and the
    // moves execute in the same order: the timings differ only in what is seen.
    for (s, t) in worlds(DecisionTiming::Sequential).into_iter().zip(worlds(DecisionTiming::TurnStart)) {
        let (mut s, mut t) = (s, t);
        let a = s.run_episode(&mut RandomController, &mut rng_from_seed(9), &mut ());
        let b = t.run_episode(&mut RandomController, &mut rng_from_seed(9), &mut ());
        assert_eq!(a, b);
        assert_eq!(s.positions(), t.positions());
    }
}
