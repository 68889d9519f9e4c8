//! Shared test machinery: a plain re-implementation of SPEC sections 3–5
//! (the "reference model"), an [`Observer`] that checks every action of an
//! episode against it, a controller that checks `legal_actions`, shape
//! generators, and the picture-to-world helper of the snapshot tests.
//!
//! The reference model is `modlearn_sim::reference`, written for
//! obviousness, not speed: hash sets of cells, a plain BFS for connectivity,
//! and the SPEC's sentences turned into `if`s one by one. It shares no code
//! with the simulator's ring tables, search or lattice window.

use modlearn_sim::reference;
use modlearn_sim::{
    Action, ActionEvent, Controller, Decision, Direction, EpisodeOutcome, ModuleId, MotionModel, OFFSETS,
    ObservationMode, Observer, Pos, Scenario, SimRng, World, WorldConfig, below, unit,
};
use std::collections::HashSet;

// The reference model is the library's own (`modlearn_sim::reference`,
// also the fuzz target's other side), under the names these tests use.
pub use reference::{
    check_invariants, is_possible as ref_possible_in, observe as ref_observe, possible as ref_possible,
    step as ref_step,
};

fn at(p: Pos, (dx, dy): (i32, i32)) -> Pos {
    Pos::new(p.x + dx, p.y + dy)
}

/// Counts of what the checked episodes did, so tests can assert that they
/// exercised what they claim to (moves, refusals, falls).
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    pub episodes: u64,
    pub actions: u64,
    pub moved: u64,
    pub refused: u64,
    pub falls: u64,
}

/// An [`Observer`] that replays every action on the reference model and
/// compares observation, outcome and resulting cells, then checks the
/// invariants; at the end it checks the rewards. The first failure is kept
/// (checking stops there) so that a proptest can report and shrink it.
pub struct Checker {
    obstacles: HashSet<Pos>,
    shadow: Vec<Pos>,
    start: Vec<Pos>,
    n: usize,
    pub fail: Option<String>,
    pub stats: Stats,
    /// The local rewards of the last episode, from the positions.
    pub last_local: Vec<i32>,
}

impl Checker {
    pub fn new(world: &World) -> Checker {
        Checker {
            obstacles: world.obstacles().iter().copied().collect(),
            shadow: Vec::new(),
            start: Vec::new(),
            n: world.len(),
            fail: None,
            stats: Stats::default(),
            last_local: Vec::new(),
        }
    }

    fn fail(&mut self, msg: String) {
        if self.fail.is_none() {
            self.fail = Some(msg);
        }
    }
}

impl Observer for Checker {
    fn episode_start(&mut self, world: &World) {
        self.stats.episodes += 1;
        self.shadow = world.positions().to_vec();
        self.start = self.shadow.clone();
        if let Err(e) = check_invariants(world, self.n, &self.obstacles) {
            self.fail(format!("at the start of an episode: {e}"));
        }
    }

    fn action(&mut self, world: &World, e: &ActionEvent) {
        if self.fail.is_some() {
            return;
        }
        self.stats.actions += 1;
        let c = world.config();
        let m = e.module.index();
        let before = self.shadow.clone();
        let obs = ref_observe(&before, &self.obstacles, m, c.observation, c.ground);
        if e.observation.0 != obs {
            let pic = modlearn_sim::draw_picture(before.iter().copied(), world.obstacles());
            return self.fail(format!(
                "module {m} at {} observed {} but the SPEC reading is {obs} ({} / {}):\n{pic}",
                before[m], e.observation.0, c.observation, c.ground
            ));
        }
        let ((moved, to, fall), after) = ref_step(c.motion, &self.obstacles, &before, m, e.action);
        let got = (e.outcome.moved, e.outcome.from, e.outcome.to, e.outcome.fall);
        if got != (moved, before[m], to, fall) || world.positions() != after.as_slice() {
            let pic = modlearn_sim::draw_picture(before.iter().copied(), world.obstacles());
            return self.fail(format!(
                "{} model: module {m} at {} tried {}: the simulator gave (moved, from, to, fall) = {got:?}, \
                 the reference {:?}\nbefore:\n{pic}simulator after:\n{}reference after:\n{}",
                c.motion,
                before[m],
                e.action,
                (moved, before[m], to, fall),
                world.picture(),
                modlearn_sim::draw_picture(after.iter().copied(), world.obstacles()),
            ));
        }
        if let Err(err) = check_invariants(world, self.n, &self.obstacles) {
            return self.fail(format!("after module {m} tried {}: {err}", e.action));
        }
        if moved {
            self.stats.moved += 1;
        } else if e.action != Action::Nop {
            self.stats.refused += 1;
        }
        if fall > 0 {
            self.stats.falls += 1;
        }
        self.shadow = after;
    }

    fn episode_end(&mut self, world: &World, outcome: &EpisodeOutcome<'_>) {
        if self.fail.is_some() {
            return;
        }
        let n = self.n as f64;
        let dx: Vec<i32> = self.shadow.iter().zip(&self.start).map(|(a, b)| a.x - b.x).collect();
        // X(T) − X(0), computed as a difference of two means.
        let com = |cells: &[Pos]| cells.iter().map(|p| p.x as f64).sum::<f64>() / n;
        let want = com(&self.shadow) - com(&self.start);
        if (outcome.reward - want).abs() > 1e-9 {
            return self.fail(format!("reward {} but the centre of mass moved {want}", outcome.reward));
        }
        if outcome.local_rewards != dx.as_slice() || world.local_rewards() != dx.as_slice() {
            return self.fail(format!("local rewards {:?}, x changes {dx:?}", outcome.local_rewards));
        }
        let t = outcome.turns as f64;
        if outcome.reward > t || dx.iter().any(|&d| d.unsigned_abs() > outcome.turns) {
            self.fail(format!("a reward exceeds T = {t}: {} {dx:?}", outcome.reward));
        }
        self.last_local = dx;
    }
}

/// A controller that checks [`Decision::legal_actions`] against the
/// reference model at every decision, then picks an action: a legal one with
/// probability `p_legal` (so that robots move a lot), a legal one of E/NE/SE
/// (if any) with probability `p_east` (so that they travel), otherwise any of
/// the nine.
pub struct Chaos {
    pub p_legal: f64,
    pub p_east: f64,
    /// The moves preferred with probability `p_east` (E, NE, SE by default).
    pub drift: [Action; 3],
    obstacles: HashSet<Pos>,
    pub fail: Option<String>,
}

impl Chaos {
    pub fn new(world: &World, p_legal: f64, p_east: f64) -> Chaos {
        let drift = [Action::E, Action::NE, Action::SE];
        Chaos { p_legal, p_east, drift, obstacles: world.obstacles().iter().copied().collect(), fail: None }
    }
}

impl Controller for Chaos {
    fn act(&mut self, d: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let legal = d.legal_actions();
        let m = d.module().index();
        if self.fail.is_none() {
            let w = d.world();
            let modules: HashSet<Pos> = w.positions().iter().copied().collect();
            let want: Vec<Action> = Direction::ALL
                .into_iter()
                .filter(|&dir| ref_possible_in(w.config().motion, &self.obstacles, &modules, w.positions(), m, dir))
                .map(Action::from)
                .chain([Action::Nop])
                .collect();
            let got: Vec<Action> = legal.iter().collect();
            if got != want {
                self.fail = Some(format!(
                    "{} model: legal_actions of module {m} at {} = {got:?}, reference {want:?}\n{}",
                    w.config().motion,
                    w.position(d.module()),
                    w.picture()
                ));
            }
            if d.observation() != w.observe(d.module()) {
                self.fail = Some("the decision's observation is not the module's".to_string());
            }
        }
        let u = unit(rng);
        if u < self.p_legal {
            let options: Vec<Action> = legal.iter().collect();
            options[below(rng, options.len() as u32) as usize]
        } else if u < self.p_legal + self.p_east {
            let east: Vec<Action> = self.drift.into_iter().filter(|&a| legal.contains(a)).collect();
            if east.is_empty() {
                Action::ALL[below(rng, 9) as usize]
            } else {
                east[below(rng, east.len() as u32) as usize]
            }
        } else {
            Action::ALL[below(rng, 9) as usize]
        }
    }
}

/// Grows a random connected shape of up to `n` cells from `seed_cell`, one
/// neighbour (under `motion`'s connectivity) of a random cell at a time,
/// avoiding the ground and `blocked`.
pub fn grow_shape(rng: &mut SimRng, n: usize, seed_cell: Pos, motion: MotionModel, blocked: &HashSet<Pos>) -> Vec<Pos> {
    let mut cells = vec![seed_cell];
    let mut set: HashSet<Pos> = cells.iter().copied().collect();
    let mut tries = 0;
    while cells.len() < n && tries < 50 * n {
        tries += 1;
        let base = cells[below(rng, cells.len() as u32) as usize];
        let k = below(rng, 8) as usize;
        let k = if motion == MotionModel::Sliding { k & !1 } else { k };
        let c = at(base, OFFSETS[k]);
        if c.y >= 0 && !blocked.contains(&c) && set.insert(c) {
            cells.push(c);
        }
    }
    cells
}

/// Removes leading indentation and blank edge lines from an indented literal.
pub fn dedent(text: &str) -> String {
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let first = lines.iter().position(|l| !l.is_empty()).unwrap_or(0);
    let last = lines.iter().rposition(|l| !l.is_empty()).map_or(0, |i| i + 1);
    lines[first..last].iter().map(|l| format!("{l}\n")).collect()
}

/// A world from a scenario picture (indented is fine), in which the cell
/// drawn `@` is a module and gets id 0; the other modules get ids in the
/// order of [`World::start_cells`]. Settings come from the header lines;
/// observation defaults by SPEC section 3 (ternary iff obstacles).
/// Panics if the picture is not a valid scenario.
pub fn world_from_picture(picture: &str) -> World {
    let text = dedent(picture);
    let map_rows: Vec<&str> = text.lines().filter(|l| !l.contains('=') && !l.starts_with("//")).collect();
    let mut mover = None;
    for (r, row) in map_rows.iter().enumerate() {
        if let Some(col) = row.find('@') {
            assert!(mover.is_none(), "more than one `@` in\n{text}");
            mover = Some(Pos::new(col as i32, (map_rows.len() - 1 - r) as i32));
        }
    }
    let scenario = Scenario::parse("picture", &text.replace('@', "o")).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let config = WorldConfig {
        motion: scenario.motion.unwrap_or_default(),
        observation: scenario.observation.unwrap_or(ObservationMode::default_for(!scenario.obstacles.is_empty())),
        ground: scenario.ground.unwrap_or_default(),
        order: scenario.order.unwrap_or_default(),
        turns: scenario.turns.unwrap_or(modlearn_sim::DEFAULT_TURNS),
        timing: scenario.timing.unwrap_or_default(),
        ..WorldConfig::default()
    };
    let mut world = World::new(config, &scenario.obstacles, &scenario.modules).unwrap_or_else(|e| panic!("{e}"));
    if let Some(mover) = mover {
        // Move pictures are drawn at rest, so the mover is where it was drawn.
        let (mut drawn, mut placed) = (scenario.modules.clone(), world.start_cells().to_vec());
        drawn.sort();
        placed.sort();
        assert_eq!(drawn, placed, "the picture is not at rest:\n{text}");
        let mut cells = vec![mover];
        cells.extend(world.start_cells().iter().copied().filter(|&c| c != mover));
        world.reset_to(&cells).unwrap();
    }
    world
}

/// [`World::picture`] with module `m` drawn as `@`.
pub fn picture_marking(world: &World, m: ModuleId) -> String {
    let pic = world.picture();
    let all: Vec<Pos> = world.positions().iter().chain(world.obstacles()).copied().collect();
    let xmin = all.iter().map(|p| p.x).min().unwrap() - 1;
    let ymax = all.iter().map(|p| p.y).max().unwrap() + 1;
    let p = world.position(m);
    let mut rows: Vec<String> = pic.lines().map(str::to_string).collect();
    let row = (ymax - p.y) as usize;
    let col = (p.x - xmin) as usize;
    rows[row].replace_range(col..col + 1, "@");
    rows.iter().map(|r| format!("{r}\n")).collect()
}
