//! The trace model: a parsed, checked SPEC-11 episode trace.

use modlearn_sim::{
    Action, Controller, GroundMode, ModuleId, ModuleOrder, MotionModel, Observation, ObservationMode, Pos, Sensors,
    SimRng, TaskCells, TaskKind, TraceWriter, UnknownValue, World,
};

/// The settings and start of an episode: the trace's first line.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// The motion model.
    pub motion: MotionModel,
    /// The observation encoding (decides how `obs` decodes: base 2 or 3).
    pub observation: ObservationMode,
    /// Whether the ground is felt.
    pub ground: GroundMode,
    /// The episode length `T` the run was configured with.
    pub turns: u32,
    /// The module order within a turn.
    pub order: ModuleOrder,
    /// Obstacle cells.
    pub obstacles: Vec<Pos>,
    /// Module `i`'s start cell is `modules[i]`.
    pub modules: Vec<Pos>,
    /// The task (SPEC v3 section 13): `locomotion` where the header names none.
    pub task: TaskKind,
    /// The sensors, in their order: none where the header names none.
    pub sensors: Sensors,
    /// The task's cells, the `goal` of `reach` and the `targets` of `shape`
    /// (sorted): none where the header names none.
    pub cells: TaskCells,
}

impl Header {
    /// Whether this is a plain locomotion episode (no task, sensors or task
    /// cells): its pictures are drawn exactly as before tasks existed.
    pub fn is_plain_locomotion(&self) -> bool {
        self.task.is_locomotion() && self.sensors.is_empty() && self.cells.is_empty()
    }

    /// The number of distinct `obs` values: the neighbours' (256 binary,
    /// 6561 ternary) times the sensors' values.
    pub fn observation_size(&self) -> u64 {
        self.observation.size() as u64 * self.sensors.values() as u64
    }
}

/// One module action: a line of the trace after the header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    /// The turn, from 0.
    pub turn: u32,
    /// The acting module.
    pub module: ModuleId,
    /// Its observation just before acting.
    pub obs: Observation,
    /// The chosen action.
    pub action: Action,
    /// Whether the move was executed.
    pub moved: bool,
    /// The module's cell before the move.
    pub from: Pos,
    /// The module's cell after the move itself, before any fall.
    pub to: Pos,
    /// How many rows the whole robot fell after the move.
    pub fall: u32,
}

/// The trace's last line.
#[derive(Clone, Debug, PartialEq)]
pub struct End {
    /// The global reward `R` (`None` where the trace wrote `null`).
    pub reward: Option<f64>,
    /// The local rewards `R_m`, by module id.
    pub local_rewards: Vec<i64>,
    /// Whether the task succeeded (`reach`, `shape`; `None` where the line
    /// has no `success` or writes `null`).
    pub success: Option<bool>,
}

/// A parsed and checked episode trace (SPEC section 11).
///
/// Parsing replays every action, so a trace that parses is self-consistent:
/// every `from` is where the module stood, every executed move goes one cell
/// in the action's direction into a free cell, and the end line's local
/// rewards and success match the replay.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// The header.
    pub header: Header,
    /// The actions, in the order they happened.
    pub steps: Vec<Step>,
    /// The end line, or `None` for a trace cut short (still viewable).
    pub end: Option<End>,
}

/// A trace that could not be read: the 1-based line and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("trace line {line}: {problem}")]
pub struct TraceError {
    /// The 1-based line number.
    pub line: usize,
    /// What is wrong with it.
    pub problem: TraceProblem,
}

/// What is wrong with a trace line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TraceProblem {
    /// The text has no header line.
    #[error("the trace is empty (expected a header line)")]
    Empty,
    /// A line is not the JSON object expected there.
    #[error("{expected}: {reason}")]
    Json {
        /// Which kind of line was expected.
        expected: &'static str,
        /// serde_json's message.
        reason: String,
    },
    /// The header does not name the trace format.
    #[error("not a modlearn episode trace (\"trace\" is {0:?}, expected \"modlearn-episode\")")]
    NotATrace(String),
    /// A format version this reader does not know.
    #[error("unsupported trace version {0} (this reader knows version 1)")]
    Version(u32),
    /// A setting with an unknown name.
    #[error(transparent)]
    Setting(#[from] UnknownValue),
    /// The header's robot is impossible.
    #[error("bad start: {0}")]
    Start(String),
    /// A module id out of range.
    #[error("module {module} does not exist (the robot has {count} modules)")]
    NoSuchModule {
        /// The id given.
        module: u32,
        /// The number of modules.
        count: usize,
    },
    /// An action index out of range.
    #[error("action {0} is out of range (0..9)")]
    Action(u32),
    /// An observation index out of range for the header's mode and sensors.
    #[error("obs {obs} is out of range for {mode} observations{} (0..{size})", with_sensors(sensors))]
    Observation {
        /// The index given.
        obs: u32,
        /// The header's mode.
        mode: ObservationMode,
        /// The header's sensors.
        sensors: Sensors,
        /// The number of observations.
        size: u64,
    },
    /// A turn out of order or past the episode's length.
    #[error("turn {turn} after turn {previous} (turns must not decrease and must be below {turns})")]
    Turn {
        /// The turn given.
        turn: u32,
        /// The previous line's turn.
        previous: u32,
        /// The header's `turns`.
        turns: u32,
    },
    /// `from` is not where the module stands.
    #[error("module {module} is at {actual}, but the line says it moves from {from}")]
    From {
        /// The module.
        module: u32,
        /// Where the replay has it.
        actual: Pos,
        /// Where the line says it is.
        from: Pos,
    },
    /// `to` does not follow from `from`, `action` and `moved`.
    #[error("`to` {to} does not follow from {from} with action {action} and moved = {moved}")]
    To {
        /// The line's `from`.
        from: Pos,
        /// The line's `to`.
        to: Pos,
        /// The line's action.
        action: Action,
        /// The line's `moved`.
        moved: bool,
    },
    /// A move into an occupied cell, an obstacle or the ground.
    #[error("module {module} moves into {to}, which is {what}")]
    Blocked {
        /// The module.
        module: u32,
        /// The target cell.
        to: Pos,
        /// "another module", "an obstacle" or "ground".
        what: &'static str,
    },
    /// A fall after a move that was not executed.
    #[error("fall {0} after a move that was not executed")]
    FallWithoutMove(u32),
    /// A fall that puts the robot under the ground.
    #[error("the robot falls {fall} rows, below the ground")]
    FallIntoGround {
        /// The line's `fall`.
        fall: u32,
    },
    /// The end line's local rewards do not match the replay.
    #[error("local_rewards has {given} entries for {count} modules")]
    LocalRewardsLength {
        /// Entries given.
        given: usize,
        /// Modules.
        count: usize,
    },
    /// A local reward that differs from the replay's.
    #[error("local reward of module {module} is {given}, but the replay gives {actual}")]
    LocalReward {
        /// The module.
        module: usize,
        /// The value given.
        given: i64,
        /// The replay's: `x(T) − x(0)` (locomotion), `y(T) − y(0)` (tower),
        /// `d(0) − d(T)` (reach), `[on a target]` at `T` minus at 0 (shape).
        actual: i64,
    },
    /// The header's task cells do not fit its task (SPEC v3 section 13).
    #[error("the task's cells: {0}")]
    Task(String),
    /// The end line's `success` disagrees with the replay's last frame.
    #[error("the end line says success is {claimed}, but the replay ends with {what}")]
    Success {
        /// What the line says.
        claimed: bool,
        /// What the last frame shows.
        what: String,
    },
    /// A line after the end line.
    #[error("a line after the end line")]
    AfterEnd,
}

fn with_sensors(sensors: &Sensors) -> String {
    if sensors.is_empty() { String::new() } else { format!(" with sensors {sensors}") }
}

impl Trace {
    /// Runs one episode of `controller` in `world` (as [`World::run_episode`]
    /// does) and returns its trace, written by the simulator's
    /// [`TraceWriter`] and parsed back, so that a live episode and a trace
    /// file are shown the same way.
    pub fn record<C: Controller + ?Sized>(world: &mut World, controller: &mut C, rng: &mut SimRng) -> Trace {
        let mut writer = TraceWriter::new(Vec::new());
        world.run_episode(controller, rng, &mut writer);
        let bytes = writer.finish().expect("writing to a Vec cannot fail");
        let text = String::from_utf8(bytes).expect("the simulator writes UTF-8");
        Trace::parse(&text).expect("the simulator writes valid traces")
    }

    /// The number of modules.
    pub fn module_count(&self) -> usize {
        self.header.modules.len()
    }

    /// The number of frames: one before the first action, one after each.
    pub fn frame_count(&self) -> usize {
        self.steps.len() + 1
    }

    /// The number of turns that have actions in the trace (the last action's
    /// turn + 1; 0 for a trace without actions).
    pub fn turn_count(&self) -> u32 {
        self.steps.last().map_or(0, |s| s.turn + 1)
    }

    /// The frame index at the end of each turn, starting with frame 0 (the
    /// start): `[0, end of turn 0, end of turn 1, ...]`, so `turn_ends()[t]`
    /// is the frame after `t` whole turns.
    pub fn turn_ends(&self) -> Vec<usize> {
        let mut ends = vec![0];
        for (i, s) in self.steps.iter().enumerate() {
            let next_turn = self.steps.get(i + 1).map(|n| n.turn);
            if next_turn != Some(s.turn) {
                ends.push(i + 1);
            }
        }
        ends
    }
}
