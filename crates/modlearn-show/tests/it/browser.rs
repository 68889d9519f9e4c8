//! The viewer, opened in headless chromium: a script in the page steps
//! through every frame and compares what was drawn (the viewer's positions
//! and the canvas pixels) with the simulator's own positions, embedded by
//! this test; `--dump-dom` returns its verdict. A screenshot must not be
//! blank. A second test times `goto` on long episodes.

use modlearn_show::{HtmlOptions, SvgOptions, Trace, render_html, render_svg};
use modlearn_sim::{
    ActionEvent, EpisodeOutcome, ModuleOrder, MotionModel, Observer, Pos, RandomController, Scenario, TaskCells,
    TaskKind, TraceWriter, World, WorldConfig, default_shape, rng_from_seed,
};
use std::fmt::Write as _;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The flags of the issue: no sandbox (root in CI), no GPU, no network
/// chatter, and a fresh profile per run (added in [`chromium`]).
const FLAGS: &[&str] = &[
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
];

/// Where the tests look for the browser.
pub const WHERE: &str = "$MODLEARN_CHROMIUM, /usr/bin/chromium or /usr/bin/chromium-browser";

/// The browser: `$MODLEARN_CHROMIUM`, else Debian's or Ubuntu's chromium.
pub fn browser() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("MODLEARN_CHROMIUM") {
        return Some(PathBuf::from(p)).filter(|p| p.exists());
    }
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"].iter().map(PathBuf::from).find(|p| p.exists())
}

/// Whether a missing browser fails the tests (CI sets MODLEARN_REQUIRE_BROWSER=1)
/// rather than leaving them ignored.
pub fn required() -> bool {
    std::env::var("MODLEARN_REQUIRE_BROWSER").is_ok_and(|v| v == "1")
}

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_nanos();
        let p = std::env::temp_dir().join(format!("modlearn-show-{name}-{}-{nanos}", std::process::id()));
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs chromium on `file` with `extra` flags and a fresh profile; returns
/// its stdout. Killed after `timeout`.
fn chromium(exe: &Path, dir: &Path, extra: &[String], file: &Path, timeout: Duration) -> String {
    static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let run = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let profile = dir.join(format!("profile-{run}"));
    let mut child = Command::new(exe)
        .args(FLAGS)
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(format!("file://{}", file.display()))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within {timeout:?}: {}", err.join().unwrap_or_default());
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let stderr = err.join().unwrap_or_default();
    let stdout = out.join().unwrap_or_default();
    assert!(!stdout.is_empty() || extra.iter().any(|a| a.starts_with("--screenshot")), "no output; stderr: {stderr}");
    stdout
}

/// The text of the element `<pre id="{id}">` in a dumped DOM.
fn element_text(dom: &str, id: &str) -> Option<String> {
    let open = format!("<pre id=\"{id}\">");
    let start = dom.find(&open)? + open.len();
    let end = dom[start..].find("</pre>")? + start;
    Some(dom[start..end].replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&amp;", "&"))
}

/// Simulator-side truth: positions after every action and what each step was.
struct Recorder {
    writer: TraceWriter<Vec<u8>>,
    frames: Vec<Vec<Pos>>,
    steps: Vec<(u32, [u8; 8], usize, bool, u32)>,
    mode: modlearn_sim::ObservationMode,
    /// The simulator's task measure after every action (not for locomotion).
    measures: Vec<i64>,
}

/// The simulator's own measure of its task: the goal's distance, the
/// height, the modules on targets.
fn sim_measure(world: &World) -> Option<i64> {
    match world.config().task {
        TaskKind::Locomotion => None,
        TaskKind::Tower => Some(world.height()),
        TaskKind::Reach => world.goal_distance(),
        TaskKind::Shape => Some(world.on_targets() as i64),
    }
}

impl Observer for Recorder {
    fn episode_start(&mut self, world: &World) {
        self.writer.episode_start(world);
        self.frames.push(world.positions().to_vec());
        self.measures.extend(sim_measure(world));
    }
    fn action(&mut self, world: &World, e: &ActionEvent) {
        self.writer.action(world, e);
        self.frames.push(world.positions().to_vec());
        self.measures.extend(sim_measure(world));
        let o = &e.outcome;
        self.steps.push((e.module.0, e.observation.digits(self.mode), e.action.index(), o.moved, o.fall));
    }
    fn episode_end(&mut self, world: &World, o: &EpisodeOutcome<'_>) {
        self.writer.episode_end(world, o);
    }
}

fn record(n: usize, turns: u32, seed: u64) -> (Trace, Recorder) {
    let config = WorldConfig { turns, order: ModuleOrder::Random, ..WorldConfig::default() };
    record_world(World::new(config, &[], &default_shape(n, Pos::new(0, 0))).unwrap(), seed)
}

fn record_world(mut world: World, seed: u64) -> (Trace, Recorder) {
    let mut rec = Recorder {
        writer: TraceWriter::new(Vec::new()),
        frames: Vec::new(),
        steps: Vec::new(),
        mode: world.config().observation,
        measures: Vec::new(),
    };
    world.run_episode(&mut RandomController, &mut rng_from_seed(seed), &mut rec);
    let text =
        String::from_utf8(std::mem::replace(&mut rec.writer, TraceWriter::new(Vec::new())).finish().unwrap()).unwrap();
    (Trace::parse(&text).unwrap(), rec)
}

/// The expected data, as a script: `window.EXPECTED`.
fn expected_script(trace: &Trace, rec: &Recorder) -> String {
    let mut s = String::from("<script>window.EXPECTED={\"frames\":[");
    for (i, f) in rec.frames.iter().enumerate() {
        s.push_str(if i > 0 { ",[" } else { "[" });
        for (j, p) in f.iter().enumerate() {
            let _ = write!(s, "{}{},{}", if j > 0 { "," } else { "" }, p.x, p.y);
        }
        s.push(']');
    }
    s.push_str("],\"steps\":[");
    for (i, (m, d, a, moved, fall)) in rec.steps.iter().enumerate() {
        let digits: Vec<String> = d.iter().map(|x| x.to_string()).collect();
        let _ = write!(
            s,
            "{}{{\"module\":{m},\"digits\":[{}],\"action\":{a},\"moved\":{moved},\"fall\":{fall}}}",
            if i > 0 { "," } else { "" },
            digits.join(",")
        );
    }
    let all = rec.frames.iter().flatten();
    let (x_min, x_max) = all.clone().fold((i32::MAX, i32::MIN), |(a, b), p| (a.min(p.x), b.max(p.x)));
    let y_max = all.map(|p| p.y).max().unwrap();
    let ends: Vec<String> = trace.turn_ends().iter().map(|e| e.to_string()).collect();
    let _ = write!(s, "],\"xmin\":{x_min},\"xmax\":{x_max},\"ymax\":{y_max},\"turnEnds\":[{}]", ends.join(","));
    if !rec.measures.is_empty() {
        let m: Vec<String> = rec.measures.iter().map(|v| v.to_string()).collect();
        let success = match trace.end.as_ref().and_then(|e| e.success) {
            Some(b) => b.to_string(),
            None => "null".to_string(),
        };
        let _ = write!(s, ",\"measures\":[{}],\"success\":{success}", m.join(","));
    }
    s.push_str("};</script>");
    s
}

/// The in-page check: every frame by goto (forwards, backwards, random),
/// by single steps both ways and by turns both ways; each time the
/// viewer's drawn positions, the canvas pixels of every cell of the episode's
/// box and the side panel are compared with the simulator's.
const CHECK: &str = r#"<script>
(function () {
  var V = window.modlearnViewer, E = window.EXPECTED, bad = [], checks = 0, n = 0;
  function fail(m) { if (bad.length < 12) bad.push(m); }
  function hex(h) { return [parseInt(h.slice(1, 3), 16), parseInt(h.slice(3, 5), 16), parseInt(h.slice(5, 7), 16)]; }
  try {
    if (!V) throw new Error('window.modlearnViewer is missing');
    if (document.documentElement.dataset.viewer !== 'ready') fail('viewer not ready');
    n = V.frameCount();
    if (n !== E.frames.length) fail('frameCount ' + n + ' != ' + E.frames.length);
    var cv = V.canvas, ctx = cv.getContext('2d'), cs = V.cellSize(), W = cv.width;
    var MOD = hex(V.colours.module), ACT = hex(V.colours.active);
    var DRAWN = V.colours.onTarget ? [MOD, ACT, hex(V.colours.onTarget)] : [MOD, ACT];
    var GRID = [7, 0, 1, 6, -1, 2, 5, 4, 3];
    var cellsEl = document.getElementById('obs').children, aside = document.querySelector('aside');
    function drawnAt(d, x, y) {
      var p = V.pixelOf(x, y); if (!p) return null;
      var o = Math.floor(cs / 2) - 2, pts = [[p[0] - o, p[1] - o], [p[0] + o - 1, p[1] + o - 1]];
      for (var k = 0; k < 2; k++) {
        var i = (pts[k][1] * W + pts[k][0]) * 4;
        for (var c of DRAWN) if (d[i] === c[0] && d[i + 1] === c[1] && d[i + 2] === c[2]) return true;
      }
      return false;
    }
    function check(i, how) {
      checks++;
      var tag = how + ' frame ' + i + ': ';
      if (V.frame() !== i) fail(tag + 'frame() = ' + V.frame());
      var pos = V.positions(), want = E.frames[i], occ = {};
      for (var m = 0; m < want.length / 2; m++) {
        occ[want[2 * m] + ',' + want[2 * m + 1]] = true;
        if (pos[m][0] !== want[2 * m] || pos[m][1] !== want[2 * m + 1])
          fail(tag + 'module ' + m + ' drawn at ' + pos[m] + ', simulator has ' + want[2 * m] + ',' + want[2 * m + 1]);
      }
      var d = ctx.getImageData(0, 0, W, cv.height).data;
      for (var x = E.xmin; x <= E.xmax; x++) for (var y = 0; y <= E.ymax; y++) {
        var got = drawnAt(d, x, y);
        if (got !== !!occ[x + ',' + y]) fail(tag + 'pixel of cell ' + x + ',' + y + ' says ' + got);
      }
      if (E.measures) {
        var mv = V.measure();
        if (mv !== E.measures[i]) fail(tag + 'measure ' + mv + ', simulator ' + E.measures[i]);
        if (aside.dataset.measure !== String(E.measures[i])) fail(tag + 'panel measure ' + aside.dataset.measure);
        if (V.success() !== E.success) fail(tag + 'success ' + V.success() + ' != ' + E.success);
      }
      if (i > 0) {
        var s = E.steps[i - 1];
        if (aside.dataset.module !== String(s.module)) fail(tag + 'panel module ' + aside.dataset.module + ' != ' + s.module);
        if (aside.dataset.action !== String(s.action)) fail(tag + 'panel action ' + aside.dataset.action + ' != ' + s.action);
        if (aside.dataset.moved !== String(s.moved)) fail(tag + 'panel moved ' + aside.dataset.moved + ' != ' + s.moved);
        if (aside.dataset.fall !== String(s.fall)) fail(tag + 'panel fall');
        for (var q = 0; q < 9; q++) if (GRID[q] >= 0 && cellsEl[q].dataset.code !== String(s.digits[GRID[q]]))
          fail(tag + 'obs cell ' + q + ' shows ' + cellsEl[q].dataset.code + ', digit ' + s.digits[GRID[q]]);
      }
    }
    var i, t;
    for (i = 0; i < n; i++) { V.goto(i); check(i, 'goto'); }
    for (i = n - 1; i >= 0; i--) { V.goto(i); check(i, 'goto back'); }
    V.goto(0);
    for (i = 1; i < n; i++) { V.stepAction(1); check(i, 'step'); }
    for (i = n - 2; i >= 0; i--) { V.stepAction(-1); check(i, 'step back'); }
    var ends = E.turnEnds;
    V.goto(0);
    for (t = 1; t < ends.length; t++) { V.stepTurn(1); check(ends[t], 'turn'); }
    for (t = ends.length - 2; t >= 0; t--) { V.stepTurn(-1); check(ends[t], 'turn back'); }
    var seed = 7;
    for (var k = 0; k < 300; k++) { seed = (seed * 1103515245 + 12345) % 2147483648; i = seed % n; V.goto(i); check(i, 'random'); }
    V.goto(Math.floor(n / 2));
  } catch (e) { fail('exception: ' + e); }
  var pre = document.createElement('pre'); pre.id = 'verdict';
  pre.textContent = (bad.length ? 'FAIL ' + bad.join(' | ') : 'PASS') + ' frames=' + n + ' checks=' + checks;
  document.body.appendChild(pre);
})();
</script>"#;

/// Decodes a PNG; returns (width, height, RGB(A) pixels, channels).
fn decode_png(bytes: Vec<u8>) -> (u32, u32, Vec<u8>, usize) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    buf.truncate(info.line_size * info.height as usize);
    let channels = info.color_type.samples();
    (info.width, info.height, buf, channels)
}

/// Luminance variance and the share of "module blue" pixels.
fn picture_stats(bytes: Vec<u8>) -> (f64, f64, u32, u32) {
    let (w, h, px, ch) = decode_png(bytes);
    assert!(ch >= 3, "colour PNG expected");
    let lum: Vec<f64> =
        px.chunks(ch).map(|p| 0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64).collect();
    let mean = lum.iter().sum::<f64>() / lum.len() as f64;
    let var = lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len() as f64;
    let blue = px
        .chunks(ch)
        .filter(|p| p[0].abs_diff(0x3b) < 12 && p[1].abs_diff(0x6f) < 12 && p[2].abs_diff(0xd4) < 12)
        .count();
    (var, blue as f64 / lum.len() as f64, w, h)
}

pub fn viewer_draws_every_frame_of_a_real_episode(exe: &Path) {
    let dir = TempDir::new("viewer");
    let (trace, rec) = record(9, 30, 11);
    assert_eq!(trace.frame_count(), 271);
    let html = render_html(&trace, &HtmlOptions::default());
    let page = html.replacen("</body>", &format!("{}{CHECK}</body>", expected_script(&trace, &rec)), 1);
    let file = dir.0.join("viewer.html");
    std::fs::write(&file, &page).unwrap();

    let dom = chromium(exe, &dir.0, &["--dump-dom".into()], &file, Duration::from_secs(120));
    let verdict = element_text(&dom, "verdict").unwrap_or_else(|| panic!("no verdict in the DOM:\n{dom}"));
    println!("in-browser check: {verdict}");
    assert!(verdict.starts_with("PASS"), "{verdict}");
    assert!(verdict.contains("frames=271"), "{verdict}");

    // Negative control: the same check against a simulator frame moved by
    // one cell must fail, on the positions and on the pixels.
    let mut wrong = expected_script(&trace, &rec);
    let at = wrong.find("\"frames\":[[").unwrap() + "\"frames\":[[".len();
    let first: String = wrong[at..].chars().take_while(|c| *c != ',').collect();
    let moved = (first.parse::<i32>().unwrap() + 7).to_string();
    wrong.replace_range(at..at + first.len(), &moved);
    let bad_page = html.replacen("</body>", &format!("{wrong}{CHECK}</body>"), 1);
    let bad_file = dir.0.join("sabotaged.html");
    std::fs::write(&bad_file, &bad_page).unwrap();
    let dom = chromium(exe, &dir.0, &["--dump-dom".into()], &bad_file, Duration::from_secs(120));
    let verdict = element_text(&dom, "verdict").expect("a verdict");
    assert!(verdict.starts_with("FAIL") && verdict.contains("module 0 drawn at"), "{verdict}");
    assert!(verdict.contains("pixel of cell"), "{verdict}");

    // A screenshot of the viewer (the unmodified file) is not blank.
    let plain = dir.0.join("plain.html");
    std::fs::write(&plain, &html).unwrap();
    let shot = dir.0.join("viewer.png");
    let args = [format!("--screenshot={}", shot.display()), "--window-size=1280,800".into()];
    chromium(exe, &dir.0, &args, &plain, Duration::from_secs(120));
    let (var, blue, w, h) = picture_stats(std::fs::read(&shot).expect("the screenshot"));
    println!("viewer screenshot: {w}x{h}, luminance variance {var:.0}, module-blue share {blue:.4}");
    assert_eq!((w, h), (1280, 800));
    assert!(var > 100.0 && blue > 0.002, "blank screenshot? variance {var}, blue {blue}");

    // And the animated SVG renders (not blank) in the same browser.
    let svg = dir.0.join("episode.svg");
    std::fs::write(&svg, render_svg(&trace, &SvgOptions::default()).data).unwrap();
    let shot = dir.0.join("svg.png");
    let args = [format!("--screenshot={}", shot.display()), "--window-size=600,400".into()];
    chromium(exe, &dir.0, &args, &svg, Duration::from_secs(120));
    let (var, blue, ..) = picture_stats(std::fs::read(&shot).expect("the SVG screenshot"));
    println!("SVG screenshot: luminance variance {var:.0}, module-blue share {blue:.4}");
    assert!(var > 100.0 && blue > 0.002, "blank SVG? variance {var}, blue {blue}");
}

/// A world of the scenario `map` with a task.
fn task_world(map: &str, task: TaskKind, sensors: &str, motion: MotionModel, turns: u32) -> World {
    let sc = Scenario::parse("test", map).unwrap_or_else(|e| panic!("{e}"));
    let config = WorldConfig {
        turns,
        motion,
        observation: modlearn_sim::ObservationMode::Ternary,
        task,
        sensors: sensors.parse().unwrap(),
        ..WorldConfig::default()
    };
    let cells = TaskCells { goal: sc.goal, targets: sc.targets.clone() };
    World::with_task(config, &sc.obstacles, &cells, &sc.modules).unwrap_or_else(|e| panic!("{e}"))
}

/// The in-page check on `trace`; returns the verdict.
fn verdict(exe: &Path, dir: &Path, name: &str, html: &str, expected: &str) -> String {
    let page = html.replacen("</body>", &format!("{expected}{CHECK}</body>"), 1);
    let file = dir.join(format!("{name}.html"));
    std::fs::write(&file, &page).unwrap();
    let dom = chromium(exe, dir, &["--dump-dom".into()], &file, Duration::from_secs(120));
    element_text(&dom, "verdict").unwrap_or_else(|| panic!("no verdict in the DOM:\n{dom}"))
}

/// Task episodes (SPEC v3 section 13): a reach episode that succeeds, with
/// obstacles and the gradient8 sensor; a shape episode (sliding); a tower
/// episode. Besides what the first test checks, every frame's measure (in
/// the page's API and its panel) must equal the simulator's own (the goal
/// distance, the modules on targets, the height), and the success the
/// end line's. A sabotaged measure must fail; the reach viewer's last frame,
/// screenshot, shows the goal's gold star.
pub fn viewer_draws_task_episodes(exe: &Path) {
    let dir = TempDir::new("tasks");
    let reach_map = "..........\n....*.....\n...##.....\nooo.......\nooo.....#.\nooo.....#.\n";
    let shape_map = "..........\n.o@@+.....\n.o@@+.....\n.o@@+.##..\n";
    let reach = (1..200)
        .map(|seed| record_world(task_world(reach_map, TaskKind::Reach, "gradient8", MotionModel::Free, 60), seed))
        .find(|(t, _)| t.end.as_ref().and_then(|e| e.success) == Some(true))
        .expect("a random walk that reaches the goal");
    let shape = record_world(task_world(shape_map, TaskKind::Shape, "target", MotionModel::Sliding, 25), 2);
    let tower =
        record_world(task_world("ooo...\nooo...\nooo..#\n", TaskKind::Tower, "gradient4", MotionModel::Free, 25), 4);
    for (name, (trace, rec)) in [("reach", &reach), ("shape", &shape), ("tower", &tower)] {
        assert_eq!(rec.measures.len(), trace.frame_count());
        let html = render_html(trace, &HtmlOptions::default());
        let v = verdict(exe, &dir.0, name, &html, &expected_script(trace, rec));
        println!("in-browser check, {name} ({} frames): {v}", trace.frame_count());
        assert!(v.starts_with("PASS"), "{name}: {v}");
    }
    // Negative control: one measure off by one.
    let (trace, rec) = &reach;
    let mut wrong = Recorder {
        measures: rec.measures.clone(),
        frames: rec.frames.clone(),
        steps: rec.steps.clone(),
        mode: rec.mode,
        writer: TraceWriter::new(Vec::new()),
    };
    wrong.measures[3] += 1;
    let html = render_html(trace, &HtmlOptions::default());
    let v = verdict(exe, &dir.0, "reach-sabotaged", &html, &expected_script(trace, &wrong));
    assert!(v.starts_with("FAIL") && v.contains("frame 3: measure"), "{v}");
    // The last frame shows the goal (a gold star) under the module on it.
    let end = html.replacen("</body>", "<script>window.modlearnViewer.goto(1e9);</script></body>", 1);
    let file = dir.0.join("reach-end.html");
    std::fs::write(&file, end).unwrap();
    let shot = dir.0.join("reach.png");
    let args = [format!("--screenshot={}", shot.display()), "--window-size=1280,800".into()];
    chromium(exe, &dir.0, &args, &file, Duration::from_secs(120));
    let (var, blue, ..) = picture_stats(std::fs::read(&shot).expect("the screenshot"));
    let gold = colour_share(std::fs::read(&shot).unwrap(), [0xff, 0xc8, 0x00]);
    println!("reach viewer screenshot: luminance variance {var:.0}, module-blue share {blue:.4}, gold share {gold:.5}");
    assert!(var > 100.0 && blue > 0.001 && gold > 0.0001, "variance {var}, blue {blue}, gold {gold}");
}

/// The share of pixels within 12 of `rgb` in each channel.
fn colour_share(bytes: Vec<u8>, rgb: [u8; 3]) -> f64 {
    let (_, _, px, ch) = decode_png(bytes);
    let hits = px.chunks(ch).filter(|p| (0..3).all(|i| p[i].abs_diff(rgb[i]) < 12)).count();
    hits as f64 / (px.len() / ch) as f64
}

/// The timing script: goto over every frame forwards, backwards and in a
/// random order, and the page's start-up (parse + checkpoint pass + draw).
const TIMING: &str = r#"<script>
(function () {
  var V = window.modlearnViewer, n = V.frameCount(), i, t0, r = {};
  r.frames = n; r.modules = V.moduleCount();
  r.init_ms = window.T_READY - window.T0;
  // Every frame where there are at most 10,000; else the first and last 1,000.
  var span = Math.min(n, 1000), all = n <= 10000;
  r.timed_frames = all ? n : 2 * span;
  t0 = performance.now();
  if (all) { for (i = 0; i < n; i++) V.goto(i); } else { for (i = 0; i < span; i++) V.goto(i); for (i = n - span; i < n; i++) V.goto(i); }
  r.forward_ms_per_frame = (performance.now() - t0) / r.timed_frames;
  t0 = performance.now();
  if (all) { for (i = n - 1; i >= 0; i--) V.goto(i); } else { for (i = n - 1; i >= n - span; i--) V.goto(i); for (i = span - 1; i >= 0; i--) V.goto(i); }
  r.backward_ms_per_frame = (performance.now() - t0) / r.timed_frames;
  var seed = 3, k = Math.min(n, 1000);
  t0 = performance.now(); for (i = 0; i < k; i++) { seed = (seed * 1103515245 + 12345) % 2147483648; V.goto(seed % n); }
  r.random_ms_per_goto = (performance.now() - t0) / k;
  var pre = document.createElement('pre'); pre.id = 'timing'; pre.textContent = JSON.stringify(r);
  document.body.appendChild(pre);
})();
</script>"#;

fn time_viewer(exe: &Path, dir: &Path, name: &str, trace: &Trace) -> serde_json::Value {
    let html = render_html(trace, &HtmlOptions::default());
    let page = html.replacen("<head>", "<head><script>window.T0 = performance.now();</script>", 1).replacen(
        "</body>",
        &format!("<script>window.T_READY = performance.now();</script>{TIMING}</body>"),
        1,
    );
    let file = dir.join(format!("{name}.html"));
    std::fs::write(&file, &page).unwrap();
    let dom = chromium(exe, dir, &["--dump-dom".into()], &file, Duration::from_secs(300));
    let text =
        element_text(&dom, "timing").unwrap_or_else(|| panic!("no timing in the DOM: {}", &dom[..dom.len().min(2000)]));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    println!("{name}: {} bytes of HTML; {v}", html.len());
    v
}

/// A trace text of `n` modules two cells apart, all moving every turn.
fn busy_trace_text(n: usize, turns: u32) -> String {
    let cells: Vec<(i32, i32)> = (0..n as i32).map(|i| (2 * (i % 100), 2 * (i / 100))).collect();
    let mut s = String::from(
        "{\"trace\":\"modlearn-episode\",\"version\":1,\"motion\":\"free\",\"observation\":\"binary\",\"ground\":\"solid\",",
    );
    let list: Vec<String> = cells.iter().map(|(x, y)| format!("[{x},{y}]")).collect();
    let _ = writeln!(s, "\"turns\":{turns},\"order\":\"fixed\",\"obstacles\":[],\"modules\":[{}]}}", list.join(","));
    let mut at = cells;
    for t in 0..turns {
        let (a, dx) = if t % 2 == 0 { (2, 1) } else { (6, -1) };
        for (m, c) in at.iter_mut().enumerate() {
            let from = *c;
            c.0 += dx;
            let _ = writeln!(
                s,
                "{{\"turn\":{t},\"module\":{m},\"obs\":17,\"action\":{a},\"moved\":true,\"from\":[{},{}],\"to\":[{},{}],\"fall\":0}}",
                from.0, from.1, c.0, c.1
            );
        }
    }
    s
}

pub fn viewer_stays_responsive_on_long_episodes(exe: &Path) {
    let dir = TempDir::new("timing");
    // A real 1,000-turn episode (9 modules: 9,001 frames).
    let (long, _) = record(9, 1000, 5);
    let v = time_viewer(exe, &dir.0, "turns-1000", &long);
    assert_eq!(v["frames"], 9001);
    // 10,000 modules, every one moving every turn, 20 turns (200,001 frames).
    let big = Trace::parse(&busy_trace_text(10_000, 20)).unwrap();
    let w = time_viewer(exe, &dir.0, "modules-10000", &big);
    assert_eq!(w["frames"], 200_001);
    // Generous limits: they catch quadratic work, not a slow machine.
    for (v, limit) in [(&v, 5.0), (&w, 50.0)] {
        for key in ["forward_ms_per_frame", "backward_ms_per_frame", "random_ms_per_goto"] {
            let ms = v[key].as_f64().unwrap();
            assert!(ms < limit, "{key} = {ms} ms (limit {limit})");
        }
    }
}
