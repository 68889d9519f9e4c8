//! Unit tests: the frame model against the simulator, parse errors, and the
//! renderers' size bounds.

use crate::*;
use modlearn_sim::{
    ActionEvent, EpisodeOutcome, GroundMode, ModuleId, ModuleOrder, MotionModel, Observation, ObservationMode,
    Observer, Pos, RandomController, Scenario, Sensors, TaskCells, TaskKind, TraceWriter, World, WorldConfig,
    default_shape, rng_from_seed,
};

/// Writes the trace and, independently, snapshots the simulator's positions
/// after every action: the differential test's two sides.
struct Recorder {
    writer: TraceWriter<Vec<u8>>,
    frames: Vec<Vec<Pos>>,
}

impl Observer for Recorder {
    fn episode_start(&mut self, world: &World) {
        self.writer.episode_start(world);
        self.frames.push(world.positions().to_vec());
    }
    fn action(&mut self, world: &World, e: &ActionEvent) {
        self.writer.action(world, e);
        self.frames.push(world.positions().to_vec());
    }
    fn episode_end(&mut self, world: &World, o: &EpisodeOutcome<'_>) {
        self.writer.episode_end(world, o);
    }
}

/// Runs a real episode; returns the trace text and the simulator's frames.
pub(crate) fn run(mut world: World, seed: u64) -> (String, Vec<Vec<Pos>>) {
    let mut rec = Recorder { writer: TraceWriter::new(Vec::new()), frames: Vec::new() };
    world.run_episode(&mut RandomController, &mut rng_from_seed(seed), &mut rec);
    (String::from_utf8(rec.writer.finish().unwrap()).unwrap(), rec.frames)
}

fn world(n: usize, turns: u32, motion: MotionModel, order: ModuleOrder) -> World {
    let config = WorldConfig { turns, motion, order, ..WorldConfig::default() };
    World::new(config, &[], &default_shape(n, Pos::new(0, 0))).unwrap()
}

/// Obstacles: a step to climb and a ledge to fall from, so falls happen.
fn world_with_obstacles(turns: u32, motion: MotionModel) -> World {
    let map = "\
.........
.ooo.....
.ooo...##
.ooo..###
#########
";
    let scenario = Scenario::parse("test", map).expect("scenario");
    let config = WorldConfig {
        turns,
        motion,
        observation: ObservationMode::Ternary,
        ground: GroundMode::Solid,
        order: ModuleOrder::Random,
        ..WorldConfig::default()
    };
    World::new(config, &scenario.obstacles, &scenario.modules).unwrap()
}

fn check_frames(text: &str, expected: &[Vec<Pos>]) -> Trace {
    let trace = Trace::parse(text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(trace.frame_count(), expected.len());
    let frames: Vec<Frame> = trace.frames().collect();
    assert_eq!(frames.len(), expected.len());
    for (f, want) in frames.iter().zip(expected) {
        assert_eq!(&f.positions, want, "frame {}", f.index);
        if f.index > 0 {
            let s = f.step.expect("a step");
            assert_eq!(s, trace.steps[f.index - 1]);
            assert_eq!(f.positions[s.module.index()], Pos::new(s.to.x, s.to.y - s.fall as i32));
        }
    }
    // The cursor, frame() and the owned iterator agree.
    let mut r = trace.replay();
    for (i, want) in expected.iter().enumerate() {
        assert_eq!(r.index(), i);
        assert_eq!(r.positions(), &want[..]);
        let (cx, cy) = r.center_of_mass();
        let n = want.len() as f64;
        assert!((cx - want.iter().map(|p| p.x as f64).sum::<f64>() / n).abs() < 1e-9);
        assert!((cy - want.iter().map(|p| p.y as f64).sum::<f64>() / n).abs() < 1e-9);
        r.advance();
    }
    assert!(!r.advance());
    let mid = expected.len() / 2;
    assert_eq!(trace.frame(mid).unwrap().positions, expected[mid]);
    trace
}

#[test]
fn frames_equal_the_simulator_on_real_episodes() {
    let mut falls = 0;
    for seed in 0..6 {
        for motion in [MotionModel::Free, MotionModel::Sliding] {
            let order = [ModuleOrder::Random, ModuleOrder::Fixed, ModuleOrder::PerEpisode][seed as usize % 3];
            let (text, frames) = run(world(9, 30, motion, order), seed);
            check_frames(&text, &frames);
            let (text, frames) = run(world_with_obstacles(40, motion), seed);
            let t = check_frames(&text, &frames);
            falls += t.steps.iter().filter(|s| s.fall > 0).count();
        }
    }
    let (text, frames) = run(world(30, 20, MotionModel::Free, ModuleOrder::Random), 99);
    let t = check_frames(&text, &frames);
    assert_eq!(t.turn_ends(), (0..=20).map(|k| k * 30).collect::<Vec<_>>());
    assert!(t.end.is_some());
    assert!(falls > 0, "the obstacle episodes should include falls");
}

const HEAD: &str = r#"{"trace":"modlearn-episode","version":1,"motion":"free","observation":"binary","ground":"solid","turns":3,"order":"fixed","obstacles":[[3,0]],"modules":[[0,0],[1,0],[1,1]]}"#;

fn p(x: i32, y: i32) -> Pos {
    Pos::new(x, y)
}

#[test]
fn a_hand_written_trace_with_a_fall() {
    // Module 0 stands on the obstacle (3,0) and holds the robot up. It steps
    // north to (3,2): nothing is supported, so the robot falls one row,
    // until module 1 reaches the ground at (4,0).
    let text = r#"{"trace":"modlearn-episode","version":1,"motion":"free","observation":"ternary","ground":"solid","turns":2,"order":"fixed","obstacles":[[3,0]],"modules":[[3,1],[4,1],[4,2]]}
{"turn":0,"module":0,"obs":5,"action":0,"moved":true,"from":[3,1],"to":[3,2],"fall":1}
{"turn":0,"module":1,"obs":5,"action":8,"moved":false,"from":[4,0],"to":[4,0],"fall":0}
{"turn":0,"module":2,"obs":5,"action":4,"moved":false,"from":[4,1],"to":[4,1],"fall":0}

{"turn":1,"module":2,"obs":5,"action":2,"moved":true,"from":[4,1],"to":[5,1],"fall":0}
{"end":true,"reward":0.3333333333333333,"local_rewards":[0,0,1]}
"#;
    let trace = Trace::parse(text).unwrap_or_else(|e| panic!("{e}"));
    let frames: Vec<Vec<Pos>> = trace.frames().map(|f| f.positions).collect();
    let after_fall = vec![p(3, 1), p(4, 0), p(4, 1)];
    assert_eq!(
        frames,
        vec![
            vec![p(3, 1), p(4, 1), p(4, 2)],
            after_fall.clone(),
            after_fall.clone(),
            after_fall,
            vec![p(3, 1), p(4, 0), p(5, 1)]
        ]
    );
    assert_eq!(trace.turn_ends(), vec![0, 3, 4]);
    assert_eq!(trace.turn_count(), 2);
    let f1 = trace.frame(1).unwrap();
    let s = f1.step.unwrap();
    assert_eq!((s.module, s.fall, s.moved, f1.turn()), (ModuleId(0), 1, true, 0));
    assert_eq!(trace.extent(), Extent { x_min: 3, x_max: 5, y_max: 2 });
    assert_eq!(trace.end.as_ref().unwrap().local_rewards, vec![0, 0, 1]);
    let mut r = trace.replay();
    r.advance();
    assert_eq!(r.center_of_mass(), (11.0 / 3.0, 2.0 / 3.0));

    // A `to` that does not follow from `from` and the action.
    let bad = text.replace(r#""to":[3,2],"fall":1"#, r#""to":[3,3],"fall":1"#);
    let e = Trace::parse(&bad).unwrap_err();
    assert_eq!(e.line, 2);
    assert!(matches!(e.problem, TraceProblem::To { .. }), "{e}");
    // A fall forgotten: the next line's `from` is where the module was before.
    let bad = text.replace(r#""fall":1"#, r#""fall":0"#);
    let e = Trace::parse(&bad).unwrap_err();
    assert_eq!(e.line, 3);
    assert!(e.to_string().contains("module 1 is at (4, 1), but the line says it moves from (4, 0)"), "{e}");
}

fn error(text: &str) -> TraceError {
    Trace::parse(text).expect_err("should not parse")
}

#[test]
fn malformed_traces_name_the_line_and_the_reason() {
    let step = |s: &str| format!("{HEAD}\n{s}\n");
    let cases: Vec<(String, usize, &str)> = vec![
        (String::new(), 1, "empty"),
        ("{\"trace\":\"other\"}".into(), 1, "the header line"),
        (HEAD.replace("modlearn-episode", "x"), 1, "not a modlearn episode trace"),
        (HEAD.replace("\"version\":1", "\"version\":2"), 1, "unsupported trace version 2"),
        (HEAD.replace("\"free\"", "\"teleport\""), 1, "unknown motion model `teleport`"),
        (HEAD.replace("[[0,0],[1,0],[1,1]]", "[[0,0],[0,0]]"), 1, "two modules at (0, 0)"),
        (HEAD.replace("[[0,0],[1,0],[1,1]]", "[]"), 1, "no modules"),
        (step("not json"), 2, "an action line"),
        (step(r#"{"turn":0,"module":0}"#), 2, "missing field"),
        (
            step(r#"{"turn":0,"module":7,"obs":0,"action":8,"moved":false,"from":[0,0],"to":[0,0],"fall":0}"#),
            2,
            "module 7 does not exist",
        ),
        (
            step(r#"{"turn":0,"module":0,"obs":0,"action":9,"moved":false,"from":[0,0],"to":[0,0],"fall":0}"#),
            2,
            "action 9",
        ),
        (
            step(r#"{"turn":0,"module":0,"obs":256,"action":8,"moved":false,"from":[0,0],"to":[0,0],"fall":0}"#),
            2,
            "obs 256 is out of range for binary",
        ),
        (
            step(r#"{"turn":3,"module":0,"obs":0,"action":8,"moved":false,"from":[0,0],"to":[0,0],"fall":0}"#),
            2,
            "turn 3",
        ),
        (
            step(r#"{"turn":0,"module":0,"obs":0,"action":8,"moved":false,"from":[5,5],"to":[5,5],"fall":0}"#),
            2,
            "module 0 is at (0, 0)",
        ),
        (
            step(r#"{"turn":0,"module":0,"obs":0,"action":2,"moved":true,"from":[0,0],"to":[1,0],"fall":0}"#),
            2,
            "which is another module",
        ),
        (
            step(r#"{"turn":0,"module":1,"obs":0,"action":4,"moved":true,"from":[1,0],"to":[1,-1],"fall":0}"#),
            2,
            "which is ground",
        ),
        (
            step(r#"{"turn":0,"module":0,"obs":0,"action":8,"moved":true,"from":[0,0],"to":[0,0],"fall":0}"#),
            2,
            "does not follow",
        ),
        (
            step(r#"{"turn":0,"module":0,"obs":0,"action":8,"moved":false,"from":[0,0],"to":[0,0],"fall":1}"#),
            2,
            "fall 1 after a move that was not executed",
        ),
        (
            step(r#"{"turn":0,"module":2,"obs":0,"action":0,"moved":true,"from":[1,1],"to":[1,2],"fall":1}"#),
            2,
            "below the ground",
        ),
        (step(r#"{"end":true,"reward":0,"local_rewards":[0]}"#), 2, "local_rewards has 1 entries for 3 modules"),
        (step(r#"{"end":true,"reward":0,"local_rewards":[0,1,0]}"#), 2, "local reward of module 1 is 1"),
        (step("{\"end\":true,\"reward\":0,\"local_rewards\":[0,0,0]}\n{\"end\":true}"), 3, "after the end line"),
        (step(r#"{"end":true,"reward":0}"#), 2, "the end line: missing field `local_rewards`"),
    ];
    for (text, line, needle) in cases {
        let e = error(&text);
        let msg = e.to_string();
        assert_eq!(e.line, line, "{msg}");
        assert!(msg.starts_with(&format!("trace line {line}: ")), "{msg}");
        assert!(msg.contains(needle), "{msg:?} should contain {needle:?}");
    }
    // A trace cut short parses, without an end.
    let t = Trace::parse(&step(
        r#"{"turn":0,"module":0,"obs":0,"action":8,"moved":false,"from":[0,0],"to":[0,0],"fall":0}"#,
    ))
    .unwrap();
    assert_eq!((t.frame_count(), t.end.is_none()), (2, true));
}

/// A synthetic worst case for the animations: `n` modules two cells apart,
/// every one moving every turn (east on even turns, west on odd ones).
pub(crate) fn busy_trace(n: usize, turns: u32) -> Trace {
    let modules: Vec<Pos> = (0..n as i32).map(|i| p(2 * (i % 100), 2 * (i / 100))).collect();
    let header = Header {
        motion: MotionModel::Free,
        observation: ObservationMode::Binary,
        ground: GroundMode::Solid,
        turns,
        order: ModuleOrder::Fixed,
        obstacles: vec![],
        modules: modules.clone(),
        task: TaskKind::Locomotion,
        sensors: Sensors::NONE,
        cells: TaskCells::none(),
    };
    let mut steps = Vec::with_capacity(n * turns as usize);
    let mut at = modules;
    for turn in 0..turns {
        let (action, dx) = if turn % 2 == 0 { (modlearn_sim::Action::E, 1) } else { (modlearn_sim::Action::W, -1) };
        for (m, q) in at.iter_mut().enumerate() {
            let from = *q;
            q.x += dx;
            steps.push(Step {
                turn,
                module: ModuleId(m as u32),
                obs: Observation(17),
                action,
                moved: true,
                from,
                to: *q,
                fall: 0,
            });
        }
    }
    Trace { header, steps, end: None }
}

const MIB: usize = 1 << 20;

#[test]
fn svg_stays_within_its_bound() {
    // 10,000 modules, every one moving every turn, default T = 50.
    let big = busy_trace(10_000, 50);
    let svg = render_svg(&big, &SvgOptions::default());
    assert!(svg.data.len() <= 4 * MIB, "{} bytes", svg.data.len());
    assert!(svg.turns_per_frame > 1, "had to sample coarser");
    // 1,000 turns of a real 9-module episode: one frame per turn fits.
    let (text, _) = run(world(9, 1000, MotionModel::Free, ModuleOrder::Random), 3);
    let long = Trace::parse(&text).unwrap();
    let svg = render_svg(&long, &SvgOptions::default());
    assert!(svg.data.len() <= 4 * MIB);
    assert_eq!((svg.frames, svg.turns_per_frame), (1001, 1));
    // 1,000 modules × 1,000 turns all moving, a tight budget: still within.
    let options = SvgOptions { max_bytes: MIB, ..SvgOptions::default() };
    let svg = render_svg(&busy_trace(1000, 1000), &options);
    assert!(svg.data.len() <= MIB, "{} bytes", svg.data.len());
}

#[test]
fn svg_animates_moves_falls_and_the_counter() {
    let (text, _) = run(world_with_obstacles(20, MotionModel::Free), 1);
    let trace = Trace::parse(&text).unwrap();
    let svg = render_svg(&trace, &SvgOptions::default()).data;
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(svg.trim_end().ends_with("</svg>"));
    let count = |s: &str| svg.matches(s).count();
    assert_eq!(count("<g>"), count("</g>"));
    assert_eq!(count("<text"), count("</text>"));
    assert_eq!(count("class=\"m\""), trace.module_count());
    assert_eq!(count("class=\"o\""), trace.header.obstacles.len());
    assert_eq!(count("class=\"c\""), 21, "a counter text per frame");
    assert!(svg.contains(">turn 20/20<"));
    assert!(svg.contains("stroke-dashoffset"), "the trail");
    assert!(!svg.contains("<script"));
    // Labels are optional.
    let bare = render_svg(&trace, &SvgOptions { labels: Labels::Never, ..SvgOptions::default() }).data;
    assert_eq!(bare.matches("class=\"l\"").count(), 0);
    assert_eq!(svg.matches("class=\"l\"").count(), trace.module_count());
}

#[test]
fn gif_decodes_and_stays_within_its_bound() {
    let (text, frames) = run(world(9, 30, MotionModel::Free, ModuleOrder::Random), 5);
    let trace = Trace::parse(&text).unwrap();
    let g = render_gif(&trace, &GifOptions::default()).unwrap();
    assert_eq!((g.frames, g.turns_per_frame), (31, 1));
    // Decode it and compare the last frame with the simulator's end.
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(&g.data[..]).unwrap();
    let (w, h) = (d.width() as usize, d.height() as usize);
    let mut canvas = vec![0u8; w * h];
    let mut n = 0;
    while let Some(f) = d.read_next_frame().unwrap() {
        for row in 0..f.height as usize {
            let dst = (f.top as usize + row) * w + f.left as usize;
            canvas[dst..dst + f.width as usize]
                .copy_from_slice(&f.buffer[row * f.width as usize..(row + 1) * f.width as usize]);
        }
        n += 1;
    }
    assert_eq!(n, 31);
    let e = trace.extent();
    let cell = 12usize;
    let at = |x: i32, y: i32, dx: usize, dy: usize| {
        let px = (x - e.x_min + 1) as usize * cell + dx;
        let py = 7 + (e.y_max + 1 - y) as usize * cell + dy;
        canvas[py * w + px]
    };
    let last = frames.last().unwrap();
    for x in e.x_min..=e.x_max {
        for y in 0..=e.y_max {
            let filled = at(x, y, 2, 2) == crate::raster::colour::MODULE
                || at(x, y, cell - 3, cell - 3) == crate::raster::colour::MODULE;
            assert_eq!(filled, last.contains(&p(x, y)), "cell ({x}, {y})");
        }
    }
    // The bound, on the 10,000-module worst case and on 1,000 turns.
    let big = render_gif(&busy_trace(10_000, 50), &GifOptions::default()).unwrap();
    assert!(big.data.len() <= 4 * MIB, "{} bytes", big.data.len());
    let long = render_gif(&busy_trace(100, 1000), &GifOptions::default()).unwrap();
    assert!(long.data.len() <= 4 * MIB && long.frames <= 500, "{} bytes, {} frames", long.data.len(), long.frames);
}

#[test]
fn html_embeds_the_trace_and_stays_within_its_bound() {
    let (text, _) = run(world_with_obstacles(20, MotionModel::Sliding), 2);
    let trace = Trace::parse(&text).unwrap();
    let html = render_html(&trace, &HtmlOptions::default());
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(
        !html.contains("src=") && !html.contains("href=") && !html.contains("http://") && !html.contains("https://"),
        "no network"
    );
    let start = html.find("<script type=\"application/json\" id=\"modlearn-trace\">").unwrap();
    let json = &html[start..];
    let json = &json[json.find('>').unwrap() + 1..json.find("</script>").unwrap()];
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    assert_eq!(v["steps"].as_array().unwrap().len(), 3 * trace.steps.len());
    assert_eq!(v["modules"].as_array().unwrap().len(), 2 * trace.module_count());
    assert_eq!(v["observation"], "ternary");
    for (i, s) in trace.steps.iter().enumerate() {
        let code = v["steps"][3 * i + 2].as_u64().unwrap();
        assert_eq!(code, s.action.index() as u64 + 9 * s.moved as u64 + 18 * s.fall as u64);
    }
    let bound = |t: &Trace| 48 * 1024 + 16 * t.steps.len() + 16 * (t.module_count() + t.header.obstacles.len());
    for t in [busy_trace(10_000, 50), busy_trace(9, 1000), trace] {
        let n = render_html(&t, &HtmlOptions::default()).len();
        assert!(n <= bound(&t), "{n} bytes > {}", bound(&t));
    }
}
