//! The checks of the coverage-guided fuzz targets (`fuzz/fuzz_targets/*.rs`,
//! `docs/fuzzing.md`). Each takes arbitrary bytes and feeds them to one
//! reader of user input, or to the simulator, the way the commands do. A
//! reader must return a value or a clear error, never panic, abort or
//! allocate past the limits; the simulator must keep the SPEC invariants after
//! every action and agree with the plain rules of [`modlearn_sim::reference`].
//! A check panics, with the reason, only when one of these is broken.
//!
//! The corpus replay test (`tests/it/corpus.rs`) runs the same functions on
//! every file of `fuzz/corpus/<target>/` on stable Rust, so `cargo test`
//! keeps what the fuzzers found.

use crate::train::TrainArgs;
use modlearn_learn::{EvalMode, PolicyFile, Trainer, extract_rules};
use modlearn_run::ResolvedTrain;
use modlearn_show::{GifOptions, HtmlOptions, SvgOptions, Trace, render_gif, render_html, render_svg};
use modlearn_sim::limits::{MAX_COORD, world_bytes};
use modlearn_sim::reference;
use modlearn_sim::{
    Action, DecisionTiming, Direction, GroundMode, ModuleId, ModuleOrder, MotionModel, ObservationMode, Pos,
    RandomController, Scenario, SetupError, World, WorldConfig, rng_from_seed,
};
use std::collections::HashSet;

/// The memory limit the checks run under (so that a fuzzed size is refused
/// by the same estimate a user would meet, at a size the fuzzer can afford).
pub const FUZZ_MEMORY: u64 = 256 << 20;

/// The largest robot a check builds a world of (a `modules = N` header can
/// ask for millions; the parser's own work is checked at any size).
const FUZZ_MODULES: usize = 10_000;

/// The most module-actions a check simulates for one input.
const FUZZ_ACTIONS: u64 = 20_000;

fn setup() {
    modlearn_run::set_front_end(modlearn_run::FrontEnd::Cli { max_memory: Some(FUZZ_MEMORY) });
}

/// A world small enough to simulate in a check: `(world, turns)` for at most
/// [`FUZZ_ACTIONS`] module-actions.
fn small_episode_turns(world: &World) -> u32 {
    let per_turn = world.len().max(1) as u64;
    (FUZZ_ACTIONS / per_turn).min(world.config().turns as u64) as u32
}

/// A scenario file (`--scenario`): parsed; refused with `name:line:column:`;
/// or accepted, and then its world is built and a short episode runs in it.
pub fn scenario(data: &[u8]) {
    setup();
    let Ok(text) = std::str::from_utf8(data) else { return };
    let sc = match Scenario::parse("fuzz.txt", text) {
        Ok(sc) => sc,
        Err(e) => {
            let lines = text.lines().count().max(1);
            assert!(e.line >= 1 && e.line <= lines + 1 && e.column >= 1, "bad location in {e}");
            assert!(e.to_string().starts_with("fuzz.txt:"), "{e}");
            return;
        }
    };
    assert!(!sc.modules.is_empty(), "a scenario without modules was accepted");
    if sc.modules.len() > FUZZ_MODULES {
        return;
    }
    for motion in MotionModel::ALL {
        let connected = sc.check_connected(*motion).is_ok();
        assert_eq!(connected, reference::is_connected(&sc.modules, *motion), "check_connected disagrees");
        if !connected {
            continue;
        }
        let config = WorldConfig {
            motion: *motion,
            observation: sc.observation.unwrap_or(ObservationMode::default_for(!sc.obstacles.is_empty())),
            ground: sc.ground.unwrap_or_default(),
            order: sc.order.unwrap_or_default(),
            turns: sc.turns.unwrap_or(50),
            timing: sc.timing.unwrap_or_default(),
            ..WorldConfig::default()
        };
        if modlearn_run::check_world(&config, &sc.obstacles, &sc.modules).is_err() {
            continue;
        }
        match World::new(config, &sc.obstacles, &sc.modules) {
            Ok(world) => short_episode(world),
            Err(SetupError::OnObstacle(p)) => assert!(sc.obstacles.contains(&p), "OnObstacle at {p}"),
            Err(e) => panic!("a parsed, connected scenario was refused: {e}"),
        }
    }
}

/// A short episode of the random controller, its invariants checked at the end.
fn short_episode(mut world: World) {
    let turns = small_episode_turns(&world);
    if turns == 0 {
        return;
    }
    let config = WorldConfig { turns, ..*world.config() };
    let Ok(w) = World::new(config, world.obstacles(), world.start_cells()) else {
        panic!("a world's own start cells were refused");
    };
    world = w;
    let obstacles: HashSet<Pos> = world.obstacles().iter().copied().collect();
    let summary = world.run_episode(&mut RandomController, &mut rng_from_seed(1), &mut ());
    assert!(summary.reward.abs() <= turns as f64, "reward {} beyond T = {turns}", summary.reward);
    if let Err(e) = reference::check_invariants(&world, world.len(), &obstacles) {
        panic!("after an episode: {e}");
    }
}

/// A training config file (`--config FILE.toml`, with `--preset NAME` if
/// its first line is `# preset NAME`): resolved as `modlearn train` resolves
/// it, its limits checked; a resolved config
/// written as `config.toml` must read back the same, and a small one trains
/// for a few episodes.
pub fn config(data: &[u8]) {
    setup();
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = std::env::temp_dir().join(format!("modlearn-fuzz-config-{}.toml", std::process::id()));
    if std::fs::write(&path, text).is_err() {
        return;
    }
    // A first line `# preset NAME` (a TOML comment) adds `--preset NAME`.
    let preset = text.lines().next().and_then(|l| l.strip_prefix("# preset ")).and_then(|p| p.trim().parse().ok());
    let args = TrainArgs { config: Some(path.clone()), preset, ..TrainArgs::default() };
    let resolved = args.request().resolve();
    let _ = std::fs::remove_file(&path);
    let Ok(cfg) = resolved else { return };
    let written = toml::to_string(&cfg).expect("a resolved config serialises");
    let back: ResolvedTrain =
        toml::from_str(&written).unwrap_or_else(|e| panic!("config.toml does not read back: {e}"));
    assert_eq!(toml::to_string(&back).expect("serialises"), written, "config.toml changes on a round trip");
    if modlearn_run::check_run(&cfg).is_err() {
        return;
    }
    let actions = (cfg.spec.modules() as u64).saturating_mul(cfg.spec.config.turns as u64);
    if actions > FUZZ_ACTIONS {
        return;
    }
    // IGAPS builds every stage's world before training: Σ sizes cells.
    let stage_cells: usize = cfg.learn.schedule.iter().flatten().sum();
    if stage_cells > 100 * FUZZ_MODULES {
        return;
    }
    let seed = cfg.run.seeds.first().copied().unwrap_or(1);
    let mut trainer = Trainer::new(&cfg.spec, &cfg.learn, seed).unwrap_or_else(|e| panic!("a resolved config: {e}"));
    trainer.run((FUZZ_ACTIONS / actions.max(1)).clamp(1, 3), |_| {});
    if trainer.check_finite().is_ok() {
        let policy = trainer.policy();
        policy.validate().unwrap_or_else(|e| panic!("a trained policy does not validate: {e}"));
        let resumed = Trainer::builder(&cfg.spec, &cfg.learn).resume(trainer.checkpoint());
        resumed.unwrap_or_else(|e| panic!("a checkpoint does not resume: {e}"));
    }
}

/// A policy file (`eval --policy`, `run --controller policy:FILE`, `rules`):
/// parsed and validated; a valid one reads back the same, gives its rules,
/// and acts in a short episode of a world that fits it.
pub fn policy(data: &[u8]) {
    setup();
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(policy) = serde_json::from_str::<PolicyFile>(text) else { return };
    if policy.validate().is_err() {
        return;
    }
    let json = serde_json::to_string(&policy).expect("a valid policy serialises");
    let back: PolicyFile = serde_json::from_str(&json).unwrap_or_else(|e| panic!("a policy does not read back: {e}"));
    assert_eq!(back, policy, "a policy changes on a round trip");
    for t in 0..policy.tables.len() {
        let rules = extract_rules(&policy, t).unwrap_or_else(|e| panic!("rules of a valid policy: {e}"));
        let _ = crate::rules::format_rules(&rules, policy.observation);
    }
    assert!(extract_rules(&policy, policy.tables.len()).is_err(), "rules of a table that does not exist");
    let modules = if policy.per_module() { policy.tables.len() } else { 9 };
    if modules > 64 {
        return;
    }
    let config = WorldConfig { observation: policy.observation, turns: 10, ..WorldConfig::default() };
    let mut world =
        World::new(config, &[], &modlearn_sim::default_shape(modules, Pos::new(0, 0))).expect("a default world");
    for mode in [EvalMode::Stochastic, EvalMode::Greedy] {
        let mut ctrl = policy.controller(&world, mode).unwrap_or_else(|e| panic!("a valid policy: {e}"));
        let r = world.run_episode(&mut ctrl, &mut rng_from_seed(1), &mut ()).reward;
        assert!(r.is_finite() && r.abs() <= 10.0, "reward {r}");
    }
}

/// A trace file (`show --trace`): parsed and checked; a valid one is drawn
/// as SVG, GIF and HTML within their size bounds.
pub fn trace(data: &[u8]) {
    setup();
    let Ok(text) = std::str::from_utf8(data) else { return };
    let trace = match Trace::parse(text) {
        Ok(t) => t,
        Err(e) => {
            assert!(e.line >= 1, "{e}");
            return;
        }
    };
    assert_eq!(trace.frame_count(), trace.steps.len() + 1);
    let svg = render_svg(&trace, &SvgOptions::default());
    assert!(svg.data.len() <= SvgOptions::default().max_bytes.max(1 << 20) * 2, "SVG of {} bytes", svg.data.len());
    if let Ok(gif) = render_gif(&trace, &GifOptions::default()) {
        assert_eq!(&gif.data[..6], b"GIF89a");
    }
    let _ = render_html(&trace, &HtmlOptions::default());
}

/// Reads bytes as a small world and a sequence of actions.
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn next(&mut self) -> u8 {
        let (b, rest) = self.0.split_first().map_or((0, &[][..]), |(b, r)| (*b, r));
        self.0 = rest;
        b
    }
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// The simulator: an arbitrary small world (settings, up to 8 × 6 cells of
/// modules and obstacles, anywhere up to and past the coordinate caps; one
/// whose memory estimate every front end refuses is skipped) and an
/// arbitrary sequence of (module, action). The world is refused exactly when
/// the reference says the start is impossible; after every action the
/// simulator's observation, legal actions, outcome and cells equal the
/// reference's, and the invariants hold (no overlap, connected under the
/// model's connectivity, module count kept, nothing inside ground or
/// obstacles, gravity settled); then a random episode in the same world,
/// under either decision timing (sequential or turn-start, a flag bit),
/// keeps them.
pub fn world(data: &[u8]) {
    let mut b = Bytes(data);
    let flags = b.next();
    let motion = if flags & 1 == 0 { MotionModel::Free } else { MotionModel::Sliding };
    let order = ModuleOrder::ALL[(flags as usize >> 1) % 3];
    let observation = if flags & 8 == 0 { ObservationMode::Binary } else { ObservationMode::Ternary };
    let ground = if flags & 16 == 0 { GroundMode::Solid } else { GroundMode::Hidden };
    // The timing only matters to the episode at the end (single moves are timeless).
    let timing = if flags & 128 == 0 { DecisionTiming::Sequential } else { DecisionTiming::TurnStart };
    let (w, h) = (1 + (b.next() % 8) as i32, 1 + (b.next() % 6) as i32);
    let origin = if flags & 64 != 0 {
        // Far out, near the coordinate caps (and past them, to be refused).
        let x = i32::from_le_bytes([b.next(), b.next(), b.next(), b.next()]);
        let y = u16::from_le_bytes([b.next(), b.next()]) as i32;
        let x = x % (MAX_COORD + 8);
        Pos::new(x, if y & 1 == 0 { (y >> 1) % 64 } else { MAX_COORD - (y >> 1) })
    } else {
        Pos::new(b.next() as i8 as i32, (b.next() % 4) as i32)
    };
    let (mut shape, mut obstacles) = (Vec::new(), Vec::new());
    let mut bits = 0u32;
    let mut left = 0;
    for y in 0..h {
        for x in 0..w {
            if left == 0 {
                bits = b.next() as u32;
                left = 4;
            }
            let p = Pos::new(origin.x + x, origin.y + y);
            // 1 is a module, 2 an obstacle, 3 a module unless flag 32 asks for sparser robots.
            match (bits & 3, flags & 32 == 0) {
                (1, _) | (3, true) => shape.push(p),
                (2, _) => obstacles.push(p),
                _ => {}
            }
            bits >>= 2;
            left -= 1;
        }
    }
    let turns = 1 + (b.next() % 8) as u32;
    let config = WorldConfig { motion, observation, ground, order, turns, timing, ..WorldConfig::default() };
    let expected = expected_setup(&config, &obstacles, &shape);
    if expected.is_ok() && world_bytes(&config, &obstacles, &shape) > FUZZ_MEMORY {
        // Every front end refuses this world by its estimate (a robot far up
        // needs its window down to the ground), before `World::new`.
        return;
    }
    let mut world = match (World::new(config, &obstacles, &shape), expected) {
        (Ok(world), Ok(())) => world,
        (Err(_), Err(())) => return,
        (got, want) => panic!(
            "World::new gave {:?}, but the reference says the start is {}\n{}",
            got.map(|_| ()),
            if want.is_ok() { "possible" } else { "impossible" },
            modlearn_sim::draw_picture(shape.iter().copied(), &obstacles)
        ),
    };
    let obstacle_set: HashSet<Pos> = obstacles.iter().copied().collect();
    let n = world.len();
    let mut settled = shape.clone();
    reference::fall(&mut settled, &obstacle_set);
    let mut start = world.start_cells().to_vec();
    start.sort();
    settled.sort();
    assert_eq!(start, settled, "the start shape did not fall as the reference says");
    if let Err(e) = reference::check_invariants(&world, n, &obstacle_set) {
        panic!("at the start: {e}");
    }
    if b.next() & 1 == 1 {
        world.reset(&mut rng_from_seed(b.next() as u64));
    }
    while !b.is_empty() {
        let m = b.next() as usize % n;
        let a = Action::ALL[b.next() as usize % 9];
        let before = world.positions().to_vec();
        let want_obs = reference::observe(&before, &obstacle_set, m, observation, ground);
        assert_eq!(world.observe(ModuleId(m as u32)).0, want_obs, "observation of module {m}\n{}", world.picture());
        let legal = world.legal_actions(ModuleId(m as u32));
        for dir in Direction::ALL {
            let want = reference::possible(motion, &obstacle_set, &before, m, dir);
            assert_eq!(legal.contains(Action::from(dir)), want, "legal {dir:?} of module {m}\n{}", world.picture());
        }
        assert_eq!(world.positions(), before.as_slice(), "legal_actions moved a module");
        let ((moved, to, fall), after) = reference::step(motion, &obstacle_set, &before, m, a);
        let got = world.try_move(ModuleId(m as u32), a);
        assert_eq!(
            (got.moved, got.from, got.to, got.fall),
            (moved, before[m], to, fall),
            "{motion} module {m} at {} tried {a}\n{}",
            before[m],
            modlearn_sim::draw_picture(before.iter().copied(), &obstacles)
        );
        assert_eq!(world.positions(), after.as_slice(), "cells after module {m} tried {a}");
        if let Err(e) = reference::check_invariants(&world, n, &obstacle_set) {
            panic!("after module {m} tried {a}: {e}");
        }
    }
    // The episode loop over the same world keeps the invariants too.
    let turns = small_episode_turns(&world);
    if turns > 0 {
        world.run_episode(&mut RandomController, &mut rng_from_seed(7), &mut ());
        if let Err(e) = reference::check_invariants(&world, n, &obstacle_set) {
            panic!("after an episode: {e}");
        }
    }
}

/// Whether the reference model accepts a start (SPEC section 2 and the caps).
fn expected_setup(config: &WorldConfig, obstacles: &[Pos], shape: &[Pos]) -> Result<(), ()> {
    if modlearn_sim::limits::check_world(config, obstacles, shape).is_err() || shape.is_empty() {
        return Err(());
    }
    let cells: HashSet<Pos> = shape.iter().copied().collect();
    let blocked = |p: &Pos| p.y < 0 || obstacles.contains(p);
    if cells.len() != shape.len() || shape.iter().any(blocked) || obstacles.iter().any(|o| o.y < 0) {
        return Err(());
    }
    if reference::is_connected(shape, config.motion) { Ok(()) } else { Err(()) }
}

/// A rule file (`--controller rules:FILE`, `verify`, `eval --rules`): parsed
/// or refused with a line and column inside the text; a parsed rule set
/// writes back to a text that reads back equal, expands to a table in both
/// observation modes that agrees with its rules (first match wins, NOP when
/// none matches), and runs as a controller.
pub fn rules(data: &[u8]) {
    setup();
    let Ok(text) = std::str::from_utf8(data) else { return };
    let set = match modlearn_gaits::parse(text) {
        Ok(set) => set,
        Err(e) => {
            let lines = text.lines().count().max(1);
            assert!(e.line >= 1 && e.line <= lines + 1 && e.column >= 1, "bad location in {e}");
            return;
        }
    };
    let again = modlearn_gaits::parse(&set.to_text("fuzz")).expect("a written rule file reads back");
    assert_eq!(again, set, "a rule file does not read back equal");
    for mode in [ObservationMode::Binary, ObservationMode::Ternary] {
        if set.observation.is_some_and(|m| m != mode) {
            continue;
        }
        let table = set.table(mode);
        for o in (0..mode.size()).step_by(7) {
            let o = modlearn_sim::Observation(o as u32);
            let first = set.rules.iter().find(|r| r.pattern.matches(o, mode)).map_or(Action::Nop, |r| r.action);
            assert_eq!(table.action(o), first, "observation {} expands to another action", o.0);
        }
        let motion = set.motion.unwrap_or_default();
        let config = WorldConfig { motion, observation: mode, turns: 5, ..WorldConfig::default() };
        let mut world = World::new(config, &[], &modlearn_sim::default_shape(6, Pos::new(0, 0))).expect("a world");
        let mut controller = table;
        world.run_episode(&mut controller, &mut rng_from_seed(1), &mut ());
    }
}
