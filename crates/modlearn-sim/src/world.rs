//! The world: a lattice, a robot on it, and the rules that move it.

use crate::board;
use crate::config::{GroundMode, MotionModel, ObservationMode, WorldConfig};
use crate::geometry::{Action, Direction, Pos};
use crate::lattice::{Cell, Lattice, Reach};
use crate::random::{SimRng, below};
use crate::rules::{MoveTables, POW3, SOLID, Verdict, VerdictTable, tables, verdict_of};
use crate::task::{TaskCells, TaskKind};

mod legality;
mod search;
mod task;
mod window;

use search::Search;
pub(crate) use task::TaskState;

use crate::SetupError;
pub use legality::LegalityStats;

/// A module's identity, `0..N`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ModuleId(pub u32);

impl ModuleId {
    /// The id as an index.
    #[inline]
    pub const fn index(self) -> usize {
        self.0 as usize
    }
}

/// A module's observation index: `0..256` (binary) or `0..6561` (ternary),
/// times the sensors' values when the world has sensors (SPEC v3 section 13).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Observation(pub u32);

impl Observation {
    /// The index, for table lookups.
    #[inline]
    pub const fn index(self) -> usize {
        self.0 as usize
    }

    /// The 8 neighbour codes in observation order (0/1 binary; 0/1/2 ternary);
    /// the sensors' part of the index (SPEC v3 section 13) is left out.
    pub fn digits(self, mode: ObservationMode) -> [u8; 8] {
        let base = match mode {
            ObservationMode::Binary => 2,
            ObservationMode::Ternary => 3,
        };
        let mut d = [0u8; 8];
        let mut c = self.0 % mode.size() as u32;
        for slot in &mut d {
            *slot = (c % base) as u8;
            c /= base;
        }
        d
    }

    /// The sensors' value of the index (`v_1 + k_1 (v_2 + …)`, SPEC v3
    /// section 13; 0 without sensors).
    pub fn sensed(self, mode: ObservationMode) -> u32 {
        self.0 / mode.size() as u32
    }

    /// The observation with the given neighbour codes.
    pub fn from_digits(digits: [u8; 8], mode: ObservationMode) -> Observation {
        let base: u32 = match mode {
            ObservationMode::Binary => 2,
            ObservationMode::Ternary => 3,
        };
        Observation(digits.iter().rev().fold(0u32, |acc, &d| acc * base + d as u32))
    }
}

/// What happened when a module tried an action: a plain value, never an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MoveOutcome {
    /// Whether a move was executed (`false` for `Nop` and for impossible moves).
    pub moved: bool,
    /// The module's cell before the move.
    pub from: Pos,
    /// The module's cell after the move itself (before any fall).
    pub to: Pos,
    /// How many rows the whole robot fell after the move.
    pub fall: u32,
}

/// A module's cell index in the lattice and the ternary code of its ring, as
/// read for its observation and reused by its move.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RingRead {
    pub(crate) cell: usize,
    pub(crate) code: u16,
}

/// The world: lattice, obstacles, the robot's start shape and its modules.
///
/// The hot path (`observe`, `try_move`) allocates nothing and returns plain values.
#[derive(Clone, Debug)]
pub struct World {
    config: WorldConfig,
    lattice: Lattice,
    obstacles: Vec<Pos>,
    start_cells: Vec<Pos>,
    positions: Vec<Pos>,
    /// `Σ x_m`, kept up to date by the moves.
    sum_x: i64,
    supported: u32,
    /// The robot's tight box (see [`board::Bounds`]), valid while
    /// `bounds_tight`: a move makes it stale, and only the bit-board analysis
    /// draws it again (most moves never need it).
    bounds: board::Bounds,
    bounds_tight: bool,
    search: Search,
    tables: &'static MoveTables,
    /// The verdict table of this world's motion model (the config never changes).
    verdicts: &'static VerdictTable,
    /// The window spread table of this world's motion model.
    spread: &'static [[u32; 256]; crate::rules::WINDOW_CELLS],
    buffers: EpisodeBuffers,
    /// The task's cells and measures (SPEC v3 section 13).
    task: TaskState,
}

impl World {
    /// A world with the given obstacles and start shape (the cells the robot
    /// occupies; ids are assigned per episode). The shape is refused if it is
    /// empty, overlaps itself, an obstacle or the ground, or is disconnected
    /// under the motion model's connectivity. A shape that floats falls now.
    /// Until the first [`World::reset`], module `i` stands on the `i`-th
    /// start cell.
    pub fn new(config: WorldConfig, obstacles: &[Pos], shape: &[Pos]) -> Result<World, SetupError> {
        World::with_task(config, obstacles, &TaskCells::none(), shape)
    }

    /// [`World::new`] with the cells of the world's task (SPEC v3 section
    /// 13): the goal of `reach`, the target cells of `shape`. Refused with
    /// the reason if they do not fit the task (see [`crate::check_task`]).
    pub fn with_task(
        config: WorldConfig,
        obstacles: &[Pos],
        cells: &TaskCells,
        shape: &[Pos],
    ) -> Result<World, SetupError> {
        crate::limits::check_world(&config, obstacles, shape)?;
        validate(config.motion, obstacles, shape)?;
        crate::task_check::check_task(&config, cells, obstacles, shape.len())
            .map_err(|e| SetupError::Task(e.message))?;
        let mut cells = cells.clone();
        cells.targets.sort();
        let (mut xmin, mut xmax, mut ymax) = (i32::MAX, i32::MIN, 0);
        for p in shape.iter().chain(obstacles).chain(cells.goal.iter()).chain(&cells.targets) {
            xmin = xmin.min(p.x);
            xmax = xmax.max(p.x);
            ymax = ymax.max(p.y);
        }
        let (x0, x1, y1) =
            crate::limits::first_window(xmin as i64, xmax as i64, ymax as i64, config.turns, shape.len());
        let robot = crate::limits::RobotBox::of(shape);
        let obstacle_top = obstacles.iter().map(|p| p.y as i64).max();
        let reach = Reach::of_episodes(shape.len(), robot.x_min, robot.x_max, robot.y_max, obstacle_top, config.turns);
        // The caps keep these inside `i32` (see `limits`).
        let lattice = Lattice::new(x0 as i32, x1 as i32, y1 as i32, obstacles, reach);
        let mut obstacles = obstacles.to_vec();
        obstacles.sort();
        let mut world = World {
            config,
            lattice,
            obstacles,
            start_cells: shape.to_vec(),
            positions: shape.to_vec(),
            sum_x: 0,
            supported: 0,
            bounds: board::Bounds::of(shape),
            bounds_tight: true,
            search: Search::default(),
            tables: tables(),
            verdicts: &tables().verdicts[config.motion as usize],
            spread: &tables().spread[config.motion as usize],
            buffers: Default::default(),
            task: TaskState::new(&config, &cells, shape.len()),
        };
        world.place_all();
        world.settle();
        world.start_cells.clone_from(&world.positions);
        world.rebuild_task();
        // The robot stays placed (module `i` on the `i`-th start cell) so that
        // the lattice agrees with `positions()` before the first `reset`:
        // clearing it here left a world whose modules could not see or lean
        // on each other (observe, is_possible, try_move) until reset.
        Ok(world)
    }

    /// The world's settings.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// The lattice (cells).
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// The obstacles, sorted.
    pub fn obstacles(&self) -> &[Pos] {
        &self.obstacles
    }

    /// The cells of the start shape, after its initial fall.
    pub fn start_cells(&self) -> &[Pos] {
        &self.start_cells
    }

    /// The number of modules `N`.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the robot has no modules (never true for a valid world).
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Every module's cell, indexed by id.
    pub fn positions(&self) -> &[Pos] {
        &self.positions
    }

    /// One module's cell.
    #[inline]
    pub fn position(&self, m: ModuleId) -> Pos {
        self.positions[m.index()]
    }

    /// The sum of the modules' `x`, from which centre-of-mass rewards are taken.
    #[inline]
    pub fn sum_x(&self) -> i64 {
        debug_assert_eq!(self.sum_x, self.positions.iter().map(|p| p.x as i64).sum::<i64>());
        self.sum_x
    }

    /// The centre of mass `X = (1/N) Σ x_m`.
    pub fn center_of_mass_x(&self) -> f64 {
        self.sum_x() as f64 / self.len() as f64
    }

    pub(crate) fn buffers(&self) -> &EpisodeBuffers {
        &self.buffers
    }

    pub(crate) fn buffers_mut(&mut self) -> &mut EpisodeBuffers {
        &mut self.buffers
    }

    /// How many move checks (or legality queries) so far needed a search
    /// of the whole robot, on the bit board of a small robot or on the
    /// lattice (see [`World::legality_stats`]).
    pub fn search_calls(&self) -> u64 {
        self.search.robot_searches()
    }

    /// How many of [`World::search_calls`] were decided on the bit board of a
    /// small robot (for tests that must exercise both searches).
    #[doc(hidden)]
    pub fn board_search_calls(&self) -> u64 {
        self.search.board_searches()
    }

    /// Starts an episode: the start shape's cells get the module ids by a
    /// uniformly random permutation (SPEC section 2).
    pub fn reset(&mut self, rng: &mut SimRng) {
        self.clear_all();
        self.positions.clone_from(&self.start_cells);
        for i in (1..self.positions.len()).rev() {
            let j = below(rng, i as u32 + 1) as usize;
            self.positions.swap(i, j);
        }
        self.place_all();
    }

    /// Places the robot with module `i` at `cells[i]`, bypassing the random
    /// assignment (for tests and replays). The cells must be the start shape's.
    pub fn reset_to(&mut self, cells: &[Pos]) -> Result<(), SetupError> {
        let mut a = cells.to_vec();
        let mut b = self.start_cells.clone();
        a.sort();
        b.sort();
        if a != b {
            return Err(SetupError::NotStartShape);
        }
        self.clear_all();
        self.positions.copy_from_slice(cells);
        self.place_all();
        Ok(())
    }

    fn clear_all(&mut self) {
        for i in 0..self.positions.len() {
            let c = self.lattice.index(self.positions[i]);
            self.lattice.remove_module(c);
        }
    }

    fn place_all(&mut self) {
        self.supported = 0;
        for i in 0..self.positions.len() {
            let p = self.positions[i];
            self.grow_for(p);
            let c = self.lattice.index(p);
            self.lattice.place_module(c);
            self.supported += u32::from(self.lattice.solid_below(c));
        }
        self.bounds = board::Bounds::of(&self.positions);
        self.bounds_tight = true;
        self.sum_x = self.positions.iter().map(|p| p.x as i64).sum();
        if self.task.tracks_moves() {
            self.task.reset_measures(&self.lattice, &self.positions);
        }
    }

    /// Grows the lattice if needed so that `p` is well inside it.
    fn grow_for(&mut self, p: Pos) {
        if self.lattice.ensure(p) {
            self.search.forget_cells();
            self.rebuild_task();
        }
    }

    /// The task's tables for the lattice as it is (its cell indices changed).
    fn rebuild_task(&mut self) {
        if self.task.has_tables() {
            self.task.rebuild(&self.lattice, &self.obstacles, &self.positions);
        }
    }

    /// The physical ternary code of the ring around cell index `c`.
    #[inline]
    fn ring_code(&self, c: usize) -> u16 {
        self.lattice.ring_code(c)
    }

    /// What module `m` observes now (SPEC section 3).
    #[inline]
    pub fn observe(&self, m: ModuleId) -> Observation {
        self.observe_with_code(m).0
    }

    /// What module `m` observes, and where it was read (for
    /// [`World::try_move_with_code`], so that one action reads its ring once).
    #[inline]
    pub(crate) fn observe_with_code(&self, m: ModuleId) -> (Observation, RingRead) {
        self.observe_for::<true>(m)
    }

    /// Whether the world is the paper's kind: `locomotion` without sensors
    /// (its episode loop then never asks the task anything).
    #[inline]
    pub(crate) fn task_is_plain(&self) -> bool {
        !self.task.tracks_moves() && !self.task.senses()
    }

    /// [`World::observe_with_code`]; `SENSES = false` leaves the sensors out
    /// (for a world without any, [`World::task_is_plain`]).
    #[inline(always)]
    pub(crate) fn observe_for<const SENSES: bool>(&self, m: ModuleId) -> (Observation, RingRead) {
        let p = self.positions[m.index()];
        let cell = self.lattice.index(p);
        let ring = RingRead { cell, code: self.ring_code(cell) };
        let mut code = ring.code;
        if self.config.ground == GroundMode::Hidden && p.y == 0 {
            // SE, S and SW are ground here; read them as empty.
            code -= 2 * (POW3[3] + POW3[4] + POW3[5]);
        }
        let mut observation = match self.config.observation {
            ObservationMode::Ternary => Observation(u32::from(code)),
            ObservationMode::Binary => Observation(u32::from(self.tables.to_binary[code as usize])),
        };
        if SENSES && self.task.senses() {
            observation = self.with_sensors(observation, ring);
        }
        (observation, ring)
    }

    /// `observation` with the sensors' values folded in (SPEC v3 section 13):
    /// `o + |neighbours| · v`.
    #[inline(never)]
    fn with_sensors(&self, observation: Observation, ring: RingRead) -> Observation {
        let size = self.config.observation.size() as u32;
        Observation(observation.0 + size * self.task.sense(&self.lattice, ring.cell, ring.code))
    }

    /// Whether module `m` could execute `a` now. `Nop` always can.
    pub fn is_possible(&mut self, m: ModuleId, a: Action) -> bool {
        let Some(dir) = a.direction() else { return true };
        let p = self.positions[m.index()];
        let c = self.lattice.index(p);
        match verdict_of(self.verdicts, self.ring_code(c), dir.index()) {
            Verdict::Impossible => false,
            Verdict::Possible => true,
            Verdict::NeedsSearch => {
                self.decide_open(p, RingRead { cell: c, code: self.ring_code(c) }, 1 << dir.index()) != 0
            }
        }
    }

    /// Module `m` tries action `a`: the move is executed if physically possible
    /// (SPEC section 4), then gravity settles the robot (section 5).
    #[inline]
    pub fn try_move(&mut self, m: ModuleId, a: Action) -> MoveOutcome {
        let cell = self.lattice.index(self.positions[m.index()]);
        self.try_move_with_code::<true>(m, a, RingRead { cell, code: self.ring_code(cell) })
    }

    /// [`World::try_move`] with module `m`'s cell index and physical ring code
    /// already read (by [`World::observe_with_code`]). They must be current: nothing
    /// may have changed the cells since it was read. In the episode loop only
    /// the controller runs in between, and all it can do to the world is
    /// [`World::legal_actions`], which leaves every cell as it found it.
    #[inline]
    /// `TASK = false` for a world whose task tracks no move ([`World::task_is_plain`]).
    pub(crate) fn try_move_with_code<const TASK: bool>(
        &mut self,
        m: ModuleId,
        a: Action,
        ring: RingRead,
    ) -> MoveOutcome {
        let p = self.positions[m.index()];
        let stay = MoveOutcome { moved: false, from: p, to: p, fall: 0 };
        let Some(dir) = a.direction() else { return stay };
        let RingRead { cell: c, code } = ring;
        debug_assert_eq!(c, self.lattice.index(p), "stale cell for module {}", m.0);
        debug_assert_eq!(code, self.ring_code(c), "stale ring code for module {}", m.0);
        let ok = match verdict_of(self.verdicts, code, dir.index()) {
            Verdict::Impossible => false,
            Verdict::Possible => true,
            Verdict::NeedsSearch => self.decide_open(p, ring, 1 << dir.index()) != 0,
        };
        if !ok {
            return stay;
        }
        self.execute_move::<TASK>(m, c, dir)
    }

    /// Module `m` tries action `a` whose legality is already known (from
    /// [`World::legal_actions`] on the same cells): an illegal move is not
    /// executed, a legal one is, without deciding it again. `ring` as for
    /// [`World::try_move_with_code`].
    #[inline]
    pub(crate) fn apply_decided<const TASK: bool>(
        &mut self,
        m: ModuleId,
        a: Action,
        ring: RingRead,
        legal: bool,
    ) -> MoveOutcome {
        let p = self.positions[m.index()];
        debug_assert_eq!(ring.cell, self.lattice.index(p), "stale cell for module {}", m.0);
        match a.direction() {
            Some(dir) if legal => self.execute_move::<TASK>(m, ring.cell, dir),
            _ => MoveOutcome { moved: false, from: p, to: p, fall: 0 },
        }
    }

    /// Moves module `m`, on cell index `c`, one step towards `dir` (a move
    /// already found possible), then lets gravity settle the robot.
    #[inline]
    fn execute_move<const TASK: bool>(&mut self, m: ModuleId, c: usize, dir: Direction) -> MoveOutcome {
        let p = self.positions[m.index()];
        let q = p.step(dir);
        let cq = c.wrapping_add_signed(self.lattice.ring()[dir.index()]);
        self.lattice.remove_module(c);
        self.lattice.place_module(cq);
        self.supported =
            self.supported - u32::from(self.lattice.solid_below(c)) + u32::from(self.lattice.solid_below(cq));
        self.positions[m.index()] = q;
        self.sum_x += i64::from(q.x - p.x);
        self.bounds_tight = false;
        if TASK && self.task.tracks_moves() {
            self.task.moved(&self.lattice, &self.positions, c, cq, p, q);
        }
        let fall = if self.supported == 0 { self.fall() } else { 0 };
        self.grow_for(q);
        MoveOutcome { moved: true, from: p, to: q, fall }
    }

    /// Lets an unsupported robot fall, rigidly, until some module is supported.
    fn settle(&mut self) -> u32 {
        if self.supported == 0 { self.fall() } else { 0 }
    }

    #[cold]
    fn fall(&mut self) -> u32 {
        let drop = if self.obstacles.is_empty() {
            self.positions.iter().map(|p| p.y).min().unwrap_or(0)
        } else {
            self.positions.iter().map(|&p| self.lattice.drop_below(p)).min().unwrap_or(0)
        };
        if drop == 0 {
            return 0;
        }
        self.clear_all();
        for p in &mut self.positions {
            p.y -= drop;
        }
        self.place_all();
        debug_assert!(self.supported > 0);
        drop as u32
    }
}

/// Reusable buffers of the episode loop.
#[derive(Clone, Debug, Default)]
pub(crate) struct EpisodeBuffers {
    pub(crate) order: Vec<u32>,
    pub(crate) start_x: Vec<i32>,
    pub(crate) local: Vec<i32>,
    /// Decision timing `turn-start`: each module's observation and choice at
    /// the turn's start, by id.
    pub(crate) plan: Vec<(Observation, Action)>,
    /// Tasks but `locomotion`: each module's score at the episode's start.
    pub(crate) start_scores: Vec<i64>,
}

/// Checks a start shape against obstacles and the model's connectivity.
fn validate(motion: MotionModel, obstacles: &[Pos], shape: &[Pos]) -> Result<(), SetupError> {
    if shape.is_empty() {
        return Err(SetupError::NoModules);
    }
    let mut seen = std::collections::HashSet::with_capacity(shape.len());
    for &p in shape {
        if p.is_ground() {
            return Err(SetupError::UnderGround(p));
        }
        if !seen.insert(p) {
            return Err(SetupError::Overlap(p));
        }
    }
    let mut obstacle_cells = std::collections::HashSet::with_capacity(obstacles.len());
    for &o in obstacles {
        if o.is_ground() {
            return Err(SetupError::ObstacleUnderGround(o));
        }
        obstacle_cells.insert(o);
    }
    if let Some(&p) = shape.iter().find(|p| obstacle_cells.contains(p)) {
        return Err(SetupError::OnObstacle(p));
    }
    let pieces = crate::shape::pieces(shape, motion);
    if pieces.len() > 1 {
        return Err(SetupError::Disconnected { motion, pieces: pieces.len(), example: pieces[1][0] });
    }
    Ok(())
}

/// The task's view of the world (SPEC v3 section 13): its running score,
/// each module's, and its end. Learners read these where they read `Σ x`
/// and `x_m` before (credit to-go, Q-learning's per-action reward), so a
/// task changes nothing in them.
impl World {
    /// The task's cells (goal, targets).
    pub fn task_cells(&self) -> &TaskCells {
        self.task.cells()
    }

    /// The task's running score `Φ`: `R = (Φ(T) − Φ(0)) / d` (plus a success
    /// bonus), `d` being [`World::task_score_divisor`]. `Σ x` for
    /// `locomotion`, the height `H` for `tower`, minus the goal's distance
    /// for `reach`, the modules on targets `F` for `shape`.
    #[inline]
    pub fn task_score(&self) -> i64 {
        self.task.score(self.sum_x)
    }

    /// What divides the score's change into `R`: `N` for `locomotion` (the
    /// centre of mass), 1 otherwise.
    #[inline]
    pub fn task_score_divisor(&self) -> f64 {
        match self.config.task {
            TaskKind::Locomotion => self.positions.len() as f64,
            _ => 1.0,
        }
    }

    /// Module `m`'s running score, whose change is its local reward `R_m`:
    /// `x_m`, `y_m`, minus its distance to the goal, or 1 on a target cell.
    #[inline]
    pub fn module_score(&self, m: ModuleId) -> i64 {
        let p = self.positions[m.index()];
        match self.config.task {
            TaskKind::Locomotion => p.x as i64,
            _ => self.task.module_score(self.lattice.index(p), p),
        }
    }

    /// Whether the task's success has happened (a module on the goal, the
    /// robot on its targets): the episode ends there.
    #[inline]
    pub fn task_succeeded(&self) -> bool {
        self.task.succeeded()
    }

    /// Moves executed since the episode began, for tasks other than
    /// `locomotion` (which counts none, to keep its moves as cheap as they were).
    pub fn moves(&self) -> Option<u64> {
        self.task.tracks_moves().then_some(self.task.moves)
    }

    pub(crate) fn reset_moves(&mut self) {
        self.task.moves = 0;
    }

    /// The height of the highest module, `H = max y + 1`.
    pub fn height(&self) -> i64 {
        self.positions.iter().map(|p| p.y as i64).max().map_or(0, |y| y + 1)
    }

    /// How many modules stand on target cells (`shape`).
    pub fn on_targets(&self) -> usize {
        let targets = &self.task.cells().targets;
        self.positions.iter().filter(|p| targets.binary_search(p).is_ok()).count()
    }

    /// The task's measure now (SPEC v3 section 13): the height `H` (`tower`),
    /// the overlap `F/N` (`shape`), the goal's distance (`reach`); `None`
    /// for `locomotion`.
    pub fn task_measure(&self) -> Option<f64> {
        match self.config.task {
            TaskKind::Locomotion => None,
            TaskKind::Tower => Some(self.task_score() as f64),
            TaskKind::Reach => Some(-self.task_score() as f64),
            TaskKind::Shape => Some(self.task_score() as f64 / self.positions.len() as f64),
        }
    }

    /// The goal's distance to the nearest module (`reach`), in steps of the
    /// motion model through cells that are not obstacles or ground.
    pub fn goal_distance(&self) -> Option<i64> {
        (self.config.task == TaskKind::Reach).then(|| -self.task_score())
    }
}

impl World {
    /// The module at `p`, if any (a linear scan: for tests and pictures, not the hot path).
    pub fn module_at(&self, p: Pos) -> Option<ModuleId> {
        self.positions.iter().position(|&q| q == p).map(|i| ModuleId(i as u32))
    }

    /// Whether every module rests so that gravity has nothing to do.
    pub fn is_settled(&self) -> bool {
        self.positions.iter().any(|&p| {
            let below = Pos::new(p.x, p.y - 1);
            matches!(self.lattice.cell(below), Cell::Ground | Cell::Obstacle)
        })
    }

    /// An ASCII picture: `o` module, `#` obstacle, `.` empty, `=` the ground row,
    /// covering the robot and obstacles with one cell of border.
    pub fn picture(&self) -> String {
        crate::picture::draw(self.positions.iter().copied(), &self.obstacles)
    }

    #[doc(hidden)]
    pub fn debug_code_is_solid(&self, p: Pos) -> bool {
        self.lattice.code(self.lattice.index(p)) == SOLID
    }
}
