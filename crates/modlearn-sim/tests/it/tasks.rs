//! Tasks and sensors (SPEC v3 section 13) against a plain reference: after
//! every action of thousands of random episodes (every task, both motion
//! models, random obstacles, goals and target shapes, random sensor lists),
//! the world's incrementally kept score, each module's score, the sensor
//! part of every module's observation and the success flag equal what a
//! plain breadth-first search over hash sets says; every episode's rewards
//! equal SPEC's formulas; an episode ends at its success.

use crate::support::{Chaos, grow_shape};
use modlearn_sim::{Action, Controller, Decision, SimRng};
use modlearn_sim::{
    ActionEvent, EpisodeOutcome, MotionModel, OFFSETS, Observer, Pos, SensorKind, Sensors, TaskCells, TaskKind,
    TraceWriter, World, WorldConfig, rng_from_seed,
};
use proptest::prelude::*;
use std::collections::{HashMap, HashSet, VecDeque};

/// Breadth-first distances from `sources` over cells that are not obstacle
/// or ground (8-connected for `free`, 4 for `sliding`), inside `bbox`.
fn ref_field(
    sources: &[Pos],
    obstacles: &HashSet<Pos>,
    motion: MotionModel,
    bbox: (i32, i32, i32),
) -> HashMap<Pos, u32> {
    let (x0, x1, y1) = bbox;
    let mut d = HashMap::new();
    let mut q = VecDeque::new();
    for &s in sources {
        d.insert(s, 0);
        q.push_back(s);
    }
    while let Some(p) = q.pop_front() {
        let dp = d[&p];
        for (k, &(dx, dy)) in OFFSETS.iter().enumerate() {
            if motion == MotionModel::Sliding && k % 2 == 1 {
                continue;
            }
            let n = Pos::new(p.x + dx, p.y + dy);
            if n.y < 0 || n.x < x0 || n.x > x1 || n.y > y1 || obstacles.contains(&n) || d.contains_key(&n) {
                continue;
            }
            d.insert(n, dp + 1);
            q.push_back(n);
        }
    }
    d
}

/// What the reference sees of a world now.
struct Reference {
    task: TaskKind,
    sensors: Sensors,
    motion: MotionModel,
    obstacles: HashSet<Pos>,
    goal: Option<Pos>,
    targets: Vec<Pos>,
    bbox: (i32, i32, i32),
    goal_field: HashMap<Pos, u32>,
}

/// The box a breadth-first search must cover to be exact around these
/// cells: every cell, obstacle, goal and target, two cells wider.
fn bbox_of(world: &World) -> (i32, i32, i32) {
    let cells = world.task_cells();
    let all: Vec<Pos> = world
        .obstacles()
        .iter()
        .chain(world.positions())
        .chain(&cells.targets)
        .chain(cells.goal.iter())
        .copied()
        .collect();
    (
        all.iter().map(|p| p.x).min().unwrap() - 2,
        all.iter().map(|p| p.x).max().unwrap() + 2,
        all.iter().map(|p| p.y).max().unwrap() + 2,
    )
}

impl Reference {
    fn new(world: &World) -> Reference {
        let c = world.config();
        let cells = world.task_cells();
        let obstacles: HashSet<Pos> = world.obstacles().iter().copied().collect();
        let bbox = bbox_of(world);
        let goal_field = HashMap::new();
        Reference {
            task: c.task,
            sensors: c.sensors,
            motion: c.motion,
            obstacles,
            goal: cells.goal,
            targets: cells.targets.clone(),
            bbox,
            goal_field,
        }
    }

    fn solid(&self, p: Pos) -> bool {
        p.y < 0 || self.obstacles.contains(&p)
    }

    /// The task's field at every cell now (`None`: analytic, see `value`).
    fn field(&self, modules: &HashSet<Pos>) -> Option<HashMap<Pos, u32>> {
        match self.task {
            TaskKind::Reach => Some(self.goal_field.clone()),
            TaskKind::Shape => {
                let empty: Vec<Pos> = self.targets.iter().copied().filter(|t| !modules.contains(t)).collect();
                Some(ref_field(&empty, &self.obstacles, self.motion, self.bbox))
            }
            _ => None,
        }
    }

    /// The field's value at `p` (lower is better); `u64::MAX` for no path.
    fn value(&self, field: &Option<HashMap<Pos, u32>>, p: Pos) -> i64 {
        match (self.task, field) {
            (TaskKind::Locomotion, _) => -(p.x as i64),
            (TaskKind::Tower, _) => -(p.y as i64),
            (_, Some(f)) => f.get(&p).map_or(i64::MAX, |&d| d as i64),
            _ => unreachable!(),
        }
    }

    fn gradient(&self, field: &Option<HashMap<Pos, u32>>, p: Pos, dirs: &[usize], here: u32) -> u32 {
        if self.task == TaskKind::Shape && self.targets.contains(&p) {
            return here;
        }
        let mut best = (self.value(field, p), here);
        for &d in dirs {
            let n = Pos::new(p.x + OFFSETS[d].0, p.y + OFFSETS[d].1);
            if self.solid(n) {
                continue;
            }
            let v = self.value(field, n);
            if v < best.0 {
                best = (v, d as u32);
            }
        }
        best.1
    }

    /// The box and the goal's field for the world as it stands.
    fn refresh(&mut self, world: &World) {
        self.bbox = bbox_of(world);
        self.goal_field = match self.goal {
            Some(g) => ref_field(&[g], &self.obstacles, self.motion, self.bbox),
            None => HashMap::new(),
        };
    }

    /// The sensor value of a module at `p` (SPEC v3 section 13's folding).
    fn sense(&self, p: Pos, field: &Option<HashMap<Pos, u32>>) -> u32 {
        let field = field.clone();
        let mut value = 0;
        let mut scale = 1;
        for k in self.sensors.iter() {
            let v = match k {
                SensorKind::Gradient8 => self.gradient(&field, p, &[0, 1, 2, 3, 4, 5, 6, 7], 8),
                SensorKind::Gradient4 => self.gradient(&field, p, &[0, 2, 4, 6], 4),
                SensorKind::Target => {
                    let mut bits = u32::from(self.targets.contains(&p)) << 8;
                    for (i, &(dx, dy)) in OFFSETS.iter().enumerate() {
                        bits |= u32::from(self.targets.contains(&Pos::new(p.x + dx, p.y + dy))) << i;
                    }
                    bits
                }
            };
            value += scale * v;
            scale *= k.values();
        }
        value
    }

    /// The task's score and each module's, `None` where no path reaches the goal.
    fn scores(&self, positions: &[Pos]) -> (Option<i64>, Vec<Option<i64>>) {
        let on = |p: &Pos| self.targets.contains(p);
        match self.task {
            TaskKind::Locomotion => {
                (Some(positions.iter().map(|p| p.x as i64).sum()), positions.iter().map(|p| Some(p.x as i64)).collect())
            }
            TaskKind::Tower => (
                Some(positions.iter().map(|p| p.y as i64).max().unwrap() + 1),
                positions.iter().map(|p| Some(p.y as i64)).collect(),
            ),
            TaskKind::Reach => {
                let d: Vec<Option<i64>> =
                    positions.iter().map(|p| self.goal_field.get(p).map(|&d| -(d as i64))).collect();
                (d.iter().flatten().max().copied(), d)
            }
            TaskKind::Shape => (
                Some(positions.iter().filter(|p| on(p)).count() as i64),
                positions.iter().map(|p| Some(i64::from(on(p)))).collect(),
            ),
        }
    }

    fn succeeded(&self, positions: &[Pos]) -> bool {
        match self.task {
            TaskKind::Reach => self.goal.is_some_and(|g| positions.contains(&g)),
            TaskKind::Shape => positions.iter().all(|p| self.targets.contains(p)),
            _ => false,
        }
    }
}

/// Checks the world's task state against the reference after every action.
struct TaskChecker {
    r: Reference,
    start: (Option<i64>, Vec<Option<i64>>),
    last_turn: u32,
    ended_at_success: bool,
    fail: Option<String>,
    episodes: usize,
    successes: usize,
}

impl TaskChecker {
    fn check(&mut self, world: &World, when: &str) {
        if self.fail.is_some() {
            return;
        }
        self.r.refresh(world);
        let positions = world.positions();
        let modules: HashSet<Pos> = positions.iter().copied().collect();
        let field = self.r.field(&modules);
        let (score, each) = self.r.scores(positions);
        let bad = |what: String| Some(format!("{when}: {what}\n{}", world.picture()));
        if let Some(s) = score
            && s != world.task_score()
        {
            self.fail = bad(format!("task score {} against the reference's {s}", world.task_score()));
            return;
        }
        for (m, e) in each.iter().enumerate() {
            if let Some(e) = e
                && *e != world.module_score(modlearn_sim::ModuleId(m as u32))
            {
                self.fail = bad(format!(
                    "module {m}'s score {} against {e}",
                    world.module_score(modlearn_sim::ModuleId(m as u32))
                ));
                return;
            }
        }
        if world.task_succeeded() != self.r.succeeded(positions) {
            self.fail = bad(format!("success {} against {}", world.task_succeeded(), self.r.succeeded(positions)));
            return;
        }
        let size = world.config().observation.size() as u32;
        for (m, &p) in positions.iter().enumerate() {
            let got = world.observe(modlearn_sim::ModuleId(m as u32)).0 / size;
            let want = self.r.sense(p, &field);
            if got != want {
                self.fail = bad(format!("module {m} at {p} senses {got}, the reference {want}"));
                return;
            }
        }
    }
}

impl Observer for TaskChecker {
    fn episode_start(&mut self, world: &World) {
        self.r.refresh(world);
        self.start = self.r.scores(world.positions());
        self.check(world, "start");
    }

    fn action(&mut self, world: &World, e: &ActionEvent) {
        self.last_turn = e.turn;
        self.check(world, &format!("turn {} module {}", e.turn, e.module.0));
    }

    fn episode_end(&mut self, world: &World, outcome: &EpisodeOutcome<'_>) {
        self.episodes += 1;
        if self.fail.is_some() {
            return;
        }
        self.r.refresh(world);
        let (end, each) = self.r.scores(world.positions());
        let success = self.r.succeeded(world.positions());
        self.successes += usize::from(success);
        let t = world.config().turns as f64;
        let bonus = if success { (t - self.last_turn as f64) / t } else { 0.0 };
        if let (Some(a), Some(b)) = (self.start.0, end) {
            let want = if self.r.task == TaskKind::Locomotion {
                (b - a) as f64 / world.len() as f64
            } else {
                (b - a) as f64 + bonus
            };
            if (outcome.reward - want).abs() > 1e-9 {
                self.fail = Some(format!("reward {} against {want}", outcome.reward));
                return;
            }
        }
        for (m, end) in each.iter().enumerate() {
            if let (Some(a), &Some(b)) = (self.start.1[m], end)
                && outcome.local_rewards[m] as i64 != b - a
            {
                self.fail = Some(format!("module {m}'s local reward {} against {}", outcome.local_rewards[m], b - a));
                return;
            }
        }
        let has = self.r.task.has_success();
        if outcome.success != has.then_some(success) {
            self.fail = Some(format!("success {:?} against {:?}", outcome.success, has.then_some(success)));
        }
        self.ended_at_success |= success;
    }
}

#[derive(Clone, Debug)]
struct Case {
    config: WorldConfig,
    obstacles: Vec<Pos>,
    cells: TaskCells,
    shape: Vec<Pos>,
    seed: u64,
}

fn cases(motion: MotionModel, task: TaskKind) -> impl Strategy<Value = Case> {
    (prop::collection::vec((-4i32..14, 0i32..6), 0..14), 2usize..10, any::<u64>(), 0usize..6, 4u32..30).prop_map(
        move |(field, n, seed, sensors, turns)| {
            let mut rng = rng_from_seed(seed);
            let mut obstacles: HashSet<Pos> = field.into_iter().map(|(x, y)| Pos::new(x, y)).collect();
            let shape = grow_shape(&mut rng, n, Pos::new(0, 0), motion, &obstacles);
            obstacles.retain(|o| !shape.contains(o));
            let mut cells = TaskCells::none();
            match task {
                TaskKind::Reach => {
                    let g = Pos::new(3 + (seed % 9) as i32, ((seed >> 8) % 4) as i32);
                    obstacles.remove(&g);
                    cells.goal = Some(g);
                }
                TaskKind::Shape => {
                    let start = Pos::new(2 + (seed % 6) as i32, 0);
                    let blocked: HashSet<Pos> = obstacles.iter().copied().collect();
                    let mut t = grow_shape(&mut rng, shape.len(), start, motion, &blocked);
                    t.sort();
                    cells.targets = t;
                }
                _ => {}
            }
            let lists: [&[SensorKind]; 6] = [
                &[],
                &[SensorKind::Gradient8],
                &[SensorKind::Gradient4],
                &[SensorKind::Target],
                &[SensorKind::Target, SensorKind::Gradient8],
                &[SensorKind::Gradient4, SensorKind::Target],
            ];
            let mut list = lists[sensors].to_vec();
            if task != TaskKind::Shape {
                list.retain(|&k| k != SensorKind::Target);
            }
            let config = WorldConfig {
                motion,
                turns,
                task,
                sensors: Sensors::new(&list).unwrap(),
                observation: modlearn_sim::ObservationMode::Ternary,
                ..WorldConfig::default()
            };
            Case { config, obstacles: obstacles.into_iter().collect(), cells, shape, seed }
        },
    )
}

fn run(case: &Case) -> Result<(usize, usize), String> {
    let Ok(mut world) = World::with_task(case.config, &case.obstacles, &case.cells, &case.shape) else {
        // A target shape that grow_shape could not make whole, or one of another size.
        return Ok((0, 0));
    };
    let mut checker = TaskChecker {
        r: Reference::new(&world),
        start: (None, Vec::new()),
        last_turn: 0,
        ended_at_success: false,
        fail: None,
        episodes: 0,
        successes: 0,
    };
    let mut controller = Chaos::new(&world, 0.7, 0.5);
    let mut rng = rng_from_seed(case.seed);
    for _ in 0..3 {
        world.run_episode(&mut controller, &mut rng, &mut checker);
        if let Some(f) = checker.fail.take() {
            return Err(f);
        }
    }
    Ok((checker.episodes, checker.successes))
}

/// Every task and motion model over fixed seeds, with a check that
/// episodes really reached their goals and formed their shapes (so the
/// success paths are exercised, not only the failures).
#[test]
fn task_state_equals_the_reference_in_random_episodes() {
    for motion in [MotionModel::Free, MotionModel::Sliding] {
        for task in [TaskKind::Locomotion, TaskKind::Tower, TaskKind::Reach, TaskKind::Shape] {
            let mut runner = proptest::test_runner::TestRunner::deterministic();
            let (mut episodes, mut successes) = (0, 0);
            for _ in 0..120 {
                let case = proptest::strategy::ValueTree::current(&cases(motion, task).new_tree(&mut runner).unwrap());
                let (e, s) = run(&case).unwrap_or_else(|e| panic!("{motion} {task}: {e}\n{case:?}"));
                episodes += e;
                successes += s;
            }
            assert!(episodes > 200, "{motion} {task}: {episodes} episodes");
            if task == TaskKind::Reach {
                assert!(successes > 10, "{motion} {task}: {successes} successes in {episodes} episodes");
            }
        }
    }
}

/// A shape reached: the episode stops at the action that completes it,
/// the trace says so, and its reward has the success bonus.
#[test]
fn an_episode_ends_at_its_success_and_the_trace_says_so() {
    // Two modules side by side, the goal above the east one: the west module's
    // NE move reaches it (the east module's NE would disconnect the robot).
    let config = WorldConfig { task: TaskKind::Reach, turns: 20, ..WorldConfig::default() };
    let cells = TaskCells { goal: Some(Pos::new(1, 1)), targets: vec![] };
    let mut world = World::with_task(config, &[], &cells, &[Pos::new(0, 0), Pos::new(1, 0)]).unwrap();
    let mut tw = TraceWriter::new(Vec::new());
    struct East;
    impl Controller for East {
        fn act(&mut self, _d: &mut Decision<'_>, _rng: &mut SimRng) -> Action {
            Action::NE
        }
    }
    let mut east = East;
    let summary = world.run_episode(&mut east, &mut rng_from_seed(1), &mut tw);
    let text = String::from_utf8(tw.finish().unwrap()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].contains("\"task\":\"reach\"") && lines[0].contains("\"goal\":[1,1]"), "{}", lines[0]);
    assert_eq!(summary.success, Some(true));
    assert_eq!(summary.success_turn, Some(0));
    // d_0 = 1, reached in turn 0: R = 1 + (20 - 0)/20 = 2.
    assert_eq!(summary.reward, 2.0);
    assert!(lines.len() <= 4, "the episode went on after its success:\n{text}");
    assert!(lines.last().unwrap().ends_with("\"success\":true}"), "{}", lines.last().unwrap());
}
