//! Unit tests of the task pictures: locomotion output kept byte for byte,
//! task traces read, measured and drawn.

use crate::*;

/// 64-bit FNV-1a, to compare outputs with the ones main's code wrote.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

const FIXTURES: [(&str, &str); 3] = [
    ("loco-flat.jsonl", include_str!("../tests/fixtures/loco-flat.jsonl")),
    ("loco-falls.jsonl", include_str!("../tests/fixtures/loco-falls.jsonl")),
    ("loco-course.jsonl", include_str!("../tests/fixtures/loco-course.jsonl")),
];

/// The sizes and hashes of `modlearn show --trace NAME --svg --gif --html`
/// (default options, the title NAME) as main wrote them before tasks were
/// drawn (commit 45d0ba5).
const BEFORE_TASKS: [(&str, &str, usize, u64); 9] = [
    ("loco-flat", "svg", 12467, 0xb3e1564fcd34651a),
    ("loco-flat", "gif", 8442, 0xdab00e7e9eeecfb2),
    ("loco-flat", "html", 19270, 0x32d932a2956c2fb8),
    ("loco-falls", "svg", 15118, 0xf87cdcfb5facddac),
    ("loco-falls", "gif", 7989, 0x6ff9ab015fb8fc86),
    ("loco-falls", "html", 20351, 0x46671d947213245c),
    ("loco-course", "svg", 18856, 0x5f714614bab3324a),
    ("loco-course", "gif", 10326, 0xcaeef32874c6cf1e),
    ("loco-course", "html", 21067, 0x3abcbabb9b06992e),
];

#[test]
fn locomotion_pictures_keep_their_bytes() {
    for (name, text) in FIXTURES {
        let trace = Trace::parse(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let svg = render_svg(&trace, &SvgOptions::default()).data.into_bytes();
        let gif = render_gif(&trace, &GifOptions::default()).unwrap().data;
        let html = render_html(&trace, &HtmlOptions { title: Some(name.to_string()) }).into_bytes();
        let stem = name.trim_end_matches(".jsonl");
        for (ext, bytes) in [("svg", svg), ("gif", gif), ("html", html)] {
            let &(_, _, len, hash) = BEFORE_TASKS.iter().find(|r| r.0 == stem && r.1 == ext).unwrap();
            if (bytes.len(), fnv(&bytes)) != (len, hash) {
                let out = std::env::temp_dir().join(format!("modlearn-show-{stem}.{ext}"));
                std::fs::write(&out, &bytes).unwrap();
                panic!(
                    "{stem}.{ext} changed: {} bytes, hash {:#018x}; main's was {len} bytes, {hash:#018x} (written to {})",
                    bytes.len(),
                    fnv(&bytes),
                    out.display()
                );
            }
        }
    }
}

use modlearn_sim::{
    ActionEvent, EpisodeOutcome, MotionModel, Observer, Pos, RandomController, Scenario, TaskCells, TaskKind,
    TraceWriter, World, WorldConfig, rng_from_seed,
};

/// The trace and, independently, the simulator's positions and its own
/// task measure (goal distance, height, modules on targets) after every action.
struct Recorder {
    writer: TraceWriter<Vec<u8>>,
    frames: Vec<(Vec<Pos>, Measure)>,
}

fn sim_measure(world: &World) -> Measure {
    match world.config().task {
        TaskKind::Locomotion => unreachable!("the task tests run tasks"),
        TaskKind::Tower => Measure::Height(world.height()),
        // The simulator counts a walled-off robot one step past its lattice's farthest cell.
        TaskKind::Reach => Measure::GoalDistance(world.goal_distance().map(|d| d as u32)),
        TaskKind::Shape => Measure::OnTargets { filled: world.on_targets(), of: world.task_cells().targets.len() },
    }
}

impl Observer for Recorder {
    fn episode_start(&mut self, world: &World) {
        self.writer.episode_start(world);
        self.frames.push((world.positions().to_vec(), sim_measure(world)));
    }
    fn action(&mut self, world: &World, e: &ActionEvent) {
        self.writer.action(world, e);
        self.frames.push((world.positions().to_vec(), sim_measure(world)));
    }
    fn episode_end(&mut self, world: &World, o: &EpisodeOutcome<'_>) {
        self.writer.episode_end(world, o);
    }
}

/// A world of `map` (a scenario) with `task`, `sensors` and `motion`.
pub(crate) fn task_world(map: &str, task: TaskKind, sensors: &str, motion: MotionModel, turns: u32) -> World {
    let sc = Scenario::parse("test", map).unwrap_or_else(|e| panic!("{e}"));
    let config = WorldConfig {
        turns,
        motion,
        observation: sc.observation.unwrap_or_default(),
        task,
        sensors: sensors.parse().unwrap(),
        ..WorldConfig::default()
    };
    let cells = TaskCells { goal: sc.goal, targets: sc.targets.clone() };
    World::with_task(config, &sc.obstacles, &cells, &sc.modules).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs an episode of random actions; the trace and the simulator's frames.
pub(crate) fn run_task(mut world: World, seed: u64) -> (String, Vec<(Vec<Pos>, Measure)>) {
    let mut rec = Recorder { writer: TraceWriter::new(Vec::new()), frames: Vec::new() };
    world.run_episode(&mut RandomController, &mut rng_from_seed(seed), &mut rec);
    (String::from_utf8(rec.writer.finish().unwrap()).unwrap(), rec.frames)
}

/// A goal behind a wall two high, next to a step: reached by random moves
/// in some episodes (it is two cells from the robot), not in others.
pub(crate) const REACH_MAP: &str = "\
observation = ternary
..........
.....#....
ooo..#*...
ooo..###..
ooo..###..
";

const SHAPE_MAP: &str = "\
observation = ternary
..........
.o@@+.....
.o@@+.....
.o@@+.##..
";

#[test]
fn task_traces_parse_and_their_measures_equal_the_simulator() {
    let (mut successes, mut sensed) = ([0, 0], 0);
    for seed in 0..8 {
        for motion in [MotionModel::Free, MotionModel::Sliding] {
            let cases = [
                (REACH_MAP, TaskKind::Reach, "none"),
                (REACH_MAP, TaskKind::Reach, "gradient8"),
                (".....\n...*.\nooo..\nooo.#\nooo.#\n", TaskKind::Reach, "none"),
                ("ooo..\nooo..\nooo.#\n", TaskKind::Tower, "gradient4"),
                (SHAPE_MAP, TaskKind::Shape, "target,gradient8"),
            ];
            for (map, task, sensors) in cases {
                let (text, frames) = run_task(task_world(map, task, sensors, motion, 60), seed);
                let trace = Trace::parse(&text).unwrap_or_else(|e| panic!("{task} {sensors} {motion}: {e}\n{text}"));
                assert_eq!((trace.header.task, trace.header.sensors.to_string()), (task, sensors.to_string()));
                let measure = trace.task_measure();
                assert_eq!(trace.frame_count(), frames.len());
                for (f, (want, m)) in trace.frames().zip(&frames) {
                    assert_eq!(&f.positions, want, "frame {}", f.index);
                    assert_eq!(measure.at(&f.positions), *m, "{task} {motion} seed {seed} frame {}", f.index);
                }
                let end = trace.end.as_ref().unwrap();
                let last = &frames.last().unwrap().0;
                assert_eq!(end.success, measure.succeeded(last));
                if let Some(true) = end.success {
                    successes[(task == TaskKind::Shape) as usize] += 1;
                    assert!(trace.turn_count() < 60, "a success ends the episode early");
                }
                let size = trace.header.observation.size() as u32;
                sensed += trace.steps.iter().filter(|s| s.obs.0 >= size).count();
            }
        }
    }
    assert!(successes[0] > 0, "some random episodes reach the goal");
    assert!(sensed > 0, "the sensors are in the obs");
}

#[test]
fn task_trace_errors_name_the_line() {
    let (text, _) = run_task(task_world(REACH_MAP, TaskKind::Reach, "gradient8", MotionModel::Free, 30), 1);
    Trace::parse(&text).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len();
    let with_end = |end: &str| format!("{}\n{end}\n", lines[..n - 1].join("\n"));
    let end = lines[n - 1];
    let cases = [
        (text.replacen("\"gradient8\"", "\"smell\"", 1), 1, "unknown sensor `smell`"),
        (text.replacen("\"task\":\"reach\"", "\"task\":\"dance\"", 1), 1, "unknown task `dance`"),
        (
            text.replacen("\"goal\":[6,2]", "\"goal\":[5,2]", 1),
            1,
            "the task's cells: the goal (5, 2) is inside an obstacle",
        ),
        (text.replacen(",\"goal\":[6,2]", "", 1), 1, "needs a goal cell"),
        (
            with_end(&end.replace("\"success\":false", "\"success\":true")),
            n,
            "success is true, but the replay ends with no module on the goal",
        ),
        (with_end(&end.replacen("\"local_rewards\":[", "\"local_rewards\":[7", 1)), n, "local reward of module 0"),
    ];
    for (bad, line, needle) in cases {
        let e = Trace::parse(&bad).expect_err(needle);
        assert_eq!(e.line, line, "{e}");
        assert!(e.to_string().contains(needle), "{e} should contain {needle:?}");
    }
    // An observation past the sensors' range.
    let first = lines[1];
    let obs = first.split("\"obs\":").nth(1).unwrap().split(',').next().unwrap();
    let bad = text.replacen(&format!("\"obs\":{obs},"), "\"obs\":59049,", 1);
    let e = Trace::parse(&bad).unwrap_err();
    assert_eq!(e.line, 2);
    assert!(
        e.to_string().contains("obs 59049 is out of range for ternary observations with sensors gradient8 (0..59049)"),
        "{e}"
    );
}

/// A reach episode that succeeds (the first seed whose random walk gets a
/// module onto the goal) and a shape episode, both real.
fn task_traces() -> (Trace, Trace) {
    let easy = "observation = ternary\n.....\n...*.\nooo..\nooo.#\nooo.#\n";
    let reach = (1..)
        .map(|seed| run_task(task_world(easy, TaskKind::Reach, "gradient8", MotionModel::Free, 40), seed).0)
        .map(|text| Trace::parse(&text).unwrap())
        .find(|t| t.end.as_ref().unwrap().success == Some(true))
        .unwrap();
    let (text, _) = run_task(task_world(SHAPE_MAP, TaskKind::Shape, "none", MotionModel::Sliding, 30), 3);
    (reach, Trace::parse(&text).unwrap())
}

#[test]
fn svg_draws_the_goal_the_targets_and_the_measure() {
    let (reach, shape) = task_traces();
    let svg = render_svg(&reach, &SvgOptions::default()).data;
    assert_eq!(svg.matches("<polygon class=\"g\"").count(), 1, "one star");
    assert!(svg.contains(", reach task</title>"));
    let start = reach.task_measure().at(&reach.header.modules);
    assert!(svg.contains(&format!(">turn 0/40 \u{b7} {start}<")), "the start's distance");
    assert!(svg.contains(" \u{b7} d = 0 \u{b7} success<"), "the end: on the goal, and the success");
    assert_eq!(svg.matches("class=\"t\"").count(), 0);
    let svg = render_svg(&shape, &SvgOptions::default()).data;
    assert_eq!(svg.matches("<rect class=\"t\"").count(), 9, "one rect per target cell");
    assert!(svg.contains("fill-opacity=\".55\""), "targets under modules start filled");
    assert!(svg.contains("<animate attributeName=\"fill-opacity\""), "and change as modules come and go");
    assert!(svg.contains(" \u{b7} F = 6/9<"), "{}", &svg[svg.find("turn 0/").unwrap()..][..40]);
    assert!(svg.contains(" \u{b7} no success<"));
    assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
}

/// The GIF's last frame, as palette indices.
fn last_gif_frame(data: &[u8]) -> (Vec<u8>, usize, usize) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(data).unwrap();
    let (w, h) = (d.width() as usize, d.height() as usize);
    assert_eq!(d.global_palette().unwrap().len(), 48, "the task palette: 16 colours");
    let mut canvas = vec![0u8; w * h];
    while let Some(f) = d.read_next_frame().unwrap() {
        for row in 0..f.height as usize {
            let dst = (f.top as usize + row) * w + f.left as usize;
            canvas[dst..dst + f.width as usize]
                .copy_from_slice(&f.buffer[row * f.width as usize..(row + 1) * f.width as usize]);
        }
    }
    (canvas, w, h)
}

#[test]
fn gif_draws_the_goal_and_the_targets() {
    use crate::raster::colour;
    let (reach, shape) = task_traces();
    for trace in [&reach, &shape] {
        let (canvas, w, _) = last_gif_frame(&render_gif(trace, &GifOptions::default()).unwrap().data);
        let e = trace.extent();
        let cell = 12usize;
        let at = |p: Pos, dx: usize, dy: usize| {
            canvas[(7 + (e.y_max + 1 - p.y) as usize * cell + dy) * w + (p.x - e.x_min + 1) as usize * cell + dx]
        };
        let last = trace.frame(trace.frame_count() - 1).unwrap().positions;
        if let Some(g) = trace.header.cells.goal {
            assert_eq!(at(g, 6, 6), colour::GOAL, "the goal's disc");
        }
        for &t in &trace.header.cells.targets {
            let want = if last.contains(&t) { colour::ON_TARGET } else { colour::BACKGROUND };
            assert_eq!(at(t, 5, 5), want, "target {t}: its inside");
            if !last.contains(&t) {
                assert_eq!(at(t, 0, 5), colour::TARGET, "target {t}: its outline");
            }
        }
    }
}

#[test]
fn html_embeds_the_task_and_fills_every_mark() {
    let (reach, shape) = task_traces();
    let json = |html: &str| -> serde_json::Value {
        let start = html.find("id=\"modlearn-trace\">").unwrap() + "id=\"modlearn-trace\">".len();
        serde_json::from_str(&html[start..start + html[start..].find("</script>").unwrap()]).unwrap()
    };
    let html = render_html(&reach, &HtmlOptions::default());
    let v = json(&html);
    assert_eq!((v["task"].as_str(), v["success"].as_bool()), (Some("reach"), Some(true)));
    assert_eq!(v["sensors"], serde_json::json!(["gradient8"]));
    assert_eq!(v["goal"], serde_json::json!([3, 3]));
    assert!(html.contains("id=\"chart\"") && html.contains("function taskPanel"));
    let html = render_html(&shape, &HtmlOptions::default());
    for t in [&reach, &shape] {
        let h = &t.header;
        let bound = 48 * 1024 + 16 * t.steps.len() + 16 * (h.modules.len() + h.obstacles.len() + h.cells.targets.len());
        let n = render_html(t, &HtmlOptions::default()).len();
        assert!(n <= bound, "{n} bytes > {bound}");
    }
    let v = json(&html);
    assert_eq!((v["task"].as_str(), v["success"].as_bool()), (Some("shape"), Some(false)));
    assert_eq!(v["targets"].as_array().unwrap().len(), 18);
    // Every mark is filled, for a task and for plain locomotion.
    let plain = Trace::parse(FIXTURES[0].1).unwrap();
    for html in [html, render_html(&plain, &HtmlOptions::default())] {
        assert!(!html.contains("/*@") && !html.contains("<!--@"), "a mark left");
    }
    let marks = crate::html::TEMPLATE.matches("/*@").count() + crate::html::TEMPLATE.matches("<!--@").count();
    assert_eq!(marks, crate::html::TASK_PARTS.matches("\n@@").count(), "one part per mark");
}
