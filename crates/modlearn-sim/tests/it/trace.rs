//! The episode trace of SPEC section 11: byte-exact lines, valid JSON on
//! every line, and traces that replay action by action on the reference
//! model (so that other tools can rely on them).

use crate::support::{ref_observe, ref_step, world_from_picture};
use modlearn_sim::{
    Action, ActionEvent, GroundMode, ModuleId, ModuleOrder, MotionModel, MoveOutcome, Observation, ObservationMode,
    Observer, Pos, RandomController, TraceWriter, World, WorldConfig, default_shape, header_line, rng_from_seed,
};
use serde_json::Value;
use std::collections::HashSet;

/// The two example lines of SPEC section 11, verbatim.
const SPEC_HEADER: &str = r#"{"trace":"modlearn-episode","version":1,"motion":"free","observation":"binary","ground":"solid","turns":50,"order":"random","obstacles":[[4,0],[5,0]],"modules":[[0,0],[1,0],[2,0],[0,1],[1,1],[2,1],[0,2],[1,2],[2,2]]}"#;
const SPEC_ACTION: &str = r#"{"turn":0,"module":4,"obs":27,"action":2,"moved":true,"from":[1,1],"to":[2,1],"fall":0}"#;

#[test]
fn header_and_action_lines_are_the_spec_example_byte_for_byte() {
    let shape = default_shape(9, Pos::new(0, 0));
    let mut world = World::new(WorldConfig::default(), &[Pos::new(4, 0), Pos::new(5, 0)], &shape).unwrap();
    world.reset_to(&shape).unwrap();
    assert_eq!(header_line(&world), SPEC_HEADER);

    let mut writer = TraceWriter::new(Vec::new());
    writer.episode_start(&world);
    let outcome = MoveOutcome { moved: true, from: Pos::new(1, 1), to: Pos::new(2, 1), fall: 0 };
    let event = ActionEvent { turn: 0, module: ModuleId(4), observation: Observation(27), action: Action::E, outcome };
    writer.action(&world, &event);
    let bytes = writer.finish().unwrap();
    assert_eq!(String::from_utf8(bytes).unwrap(), format!("{SPEC_HEADER}\n{SPEC_ACTION}\n"));
}

#[test]
fn header_names_every_setting_by_its_spec_name() {
    let config = WorldConfig {
        motion: MotionModel::Sliding,
        observation: ObservationMode::Ternary,
        ground: GroundMode::Hidden,
        order: ModuleOrder::PerEpisode,
        turns: 7,
        ..WorldConfig::default()
    };
    let world = World::new(config, &[], &default_shape(2, Pos::new(-3, 0))).unwrap();
    assert_eq!(
        header_line(&world),
        r#"{"trace":"modlearn-episode","version":1,"motion":"sliding","observation":"ternary","ground":"hidden","turns":7,"order":"per-episode","obstacles":[],"modules":[[-3,0],[-2,0]]}"#
    );
}

/// The trace of one random episode of `world`, as text.
pub fn trace_of(world: &mut World, seed: u64) -> String {
    let mut writer = TraceWriter::new(Vec::new());
    world.run_episode(&mut RandomController, &mut rng_from_seed(seed), &mut writer);
    String::from_utf8(writer.finish().unwrap()).unwrap()
}

fn cells(v: &Value) -> Vec<Pos> {
    v.as_array().unwrap().iter().map(cell).collect()
}

fn cell(v: &Value) -> Pos {
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), 2);
    Pos::new(a[0].as_i64().unwrap() as i32, a[1].as_i64().unwrap() as i32)
}

/// Parses a trace and replays it on the reference model, checking every
/// line: its keys in SPEC order, one action per module per turn, the
/// observation, the outcome, the fall, and the end line's rewards.
fn replay(text: &str, config: &WorldConfig) {
    let lines: Vec<&str> = text.split_terminator('\n').collect();
    assert!(text.ends_with('\n'));
    let json: Vec<Value> =
        lines.iter().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}"))).collect();
    let header = &json[0];
    assert!(lines[0].starts_with(r#"{"trace":"modlearn-episode","version":1,"motion":""#), "{}", lines[0]);
    assert_eq!(header["motion"], config.motion.name());
    assert_eq!(header["observation"], config.observation.name());
    assert_eq!(header["ground"], config.ground.name());
    assert_eq!(header["order"], config.order.name());
    assert_eq!(header["turns"], config.turns);
    let obstacles: HashSet<Pos> = cells(&header["obstacles"]).into_iter().collect();
    let mut positions = cells(&header["modules"]);
    let start = positions.clone();
    let n = positions.len();
    assert_eq!(lines.len(), 2 + n * config.turns as usize, "one line per module action");
    let action_keys = [
        "\"turn\":",
        ",\"module\":",
        ",\"obs\":",
        ",\"action\":",
        ",\"moved\":",
        ",\"from\":",
        ",\"to\":",
        ",\"fall\":",
    ];
    for (k, (line, v)) in lines[1..lines.len() - 1].iter().zip(&json[1..]).enumerate() {
        let mut at = 0;
        for key in action_keys {
            at += line[at..].find(key).unwrap_or_else(|| panic!("{key} missing or out of order: {line}"));
        }
        let turn = v["turn"].as_u64().unwrap() as usize;
        assert_eq!(turn, k / n, "{line}");
        let m = v["module"].as_u64().unwrap() as usize;
        let a = Action::from_index(v["action"].as_u64().unwrap() as usize).unwrap();
        let obs = ref_observe(&positions, &obstacles, m, config.observation, config.ground);
        assert_eq!(v["obs"], obs, "{line}");
        let ((moved, to, fall), after) = ref_step(config.motion, &obstacles, &positions, m, a);
        assert_eq!(v["moved"], moved, "{line}");
        assert_eq!(cell(&v["from"]), positions[m], "{line}");
        assert_eq!(cell(&v["to"]), to, "{line}");
        assert_eq!(v["fall"], fall, "{line}");
        positions = after;
    }
    for t in 0..config.turns as usize {
        let mut acted: Vec<u64> =
            json[1 + t * n..1 + (t + 1) * n].iter().map(|v| v["module"].as_u64().unwrap()).collect();
        acted.sort();
        assert_eq!(acted, (0..n as u64).collect::<Vec<_>>(), "turn {t}: every module acts exactly once");
    }
    let end = lines.last().unwrap();
    assert!(end.starts_with(r#"{"end":true,"reward":"#) && end.contains(r#","local_rewards":["#), "{end}");
    let end = json.last().unwrap();
    let local: Vec<i64> = positions.iter().zip(&start).map(|(a, b)| (a.x - b.x) as i64).collect();
    assert_eq!(end["local_rewards"], serde_json::json!(local));
    let reward = local.iter().sum::<i64>() as f64 / n as f64;
    assert!((end["reward"].as_f64().unwrap() - reward).abs() < 1e-12, "{end}");
}

#[test]
fn traces_are_json_lines_that_replay_on_the_reference_model() {
    let obstacles = [Pos::new(4, 0), Pos::new(5, 0), Pos::new(5, 1), Pos::new(-2, 0)];
    for motion in MotionModel::ALL.iter().copied() {
        for order in ModuleOrder::ALL.iter().copied() {
            for (ground, observation) in
                [(GroundMode::Solid, ObservationMode::Binary), (GroundMode::Hidden, ObservationMode::Ternary)]
            {
                let config = WorldConfig { motion, order, ground, observation, turns: 30, ..WorldConfig::default() };
                let mut world = World::new(config, &obstacles, &default_shape(9, Pos::new(0, 0))).unwrap();
                for seed in 0..3 {
                    replay(&trace_of(&mut world, seed), &config);
                }
            }
        }
    }
}

#[test]
fn trace_header_shows_the_start_cells_after_the_initial_fall() {
    let mut world = world_from_picture(
        "
        turns = 2
        oo
        oo
        ..
        ..
        ",
    );
    let text = trace_of(&mut world, 1);
    let header: Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    let mut start = cells(&header["modules"]);
    start.sort();
    assert_eq!(start, vec![Pos::new(0, 0), Pos::new(0, 1), Pos::new(1, 0), Pos::new(1, 1)]);
    replay(&text, world.config());
}
