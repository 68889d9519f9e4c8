//! The trace model: a parsed, checked SPEC-11 episode trace.

use modlearn_sim::limits::MAX_COORD;
use modlearn_sim::{
    Action, Controller, GroundMode, ModuleId, ModuleOrder, MotionModel, Observation, ObservationMode, Pos, SimRng,
    TraceWriter, UnknownValue, World,
};
use serde::Deserialize;
use std::collections::HashSet;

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
}

/// A parsed and checked episode trace (SPEC section 11).
///
/// Parsing replays every action, so a trace that parses is self-consistent:
/// every `from` is where the module stood, every executed move goes one cell
/// in the action's direction into a free cell, and the end line's local
/// rewards match the replay.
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
    /// An observation index out of range for the header's mode.
    #[error("obs {obs} is out of range for {mode} observations (0..{})", mode.size())]
    Observation {
        /// The index given.
        obs: u32,
        /// The header's mode.
        mode: ObservationMode,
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
        /// The replay's `x(T) − x(0)`.
        actual: i64,
    },
    /// A line after the end line.
    #[error("a line after the end line")]
    AfterEnd,
}

#[derive(Deserialize)]
struct RawHeader {
    trace: String,
    version: u32,
    motion: String,
    observation: String,
    ground: String,
    turns: u32,
    order: String,
    obstacles: Vec<[i32; 2]>,
    modules: Vec<[i32; 2]>,
}

#[derive(Deserialize)]
struct RawStep {
    turn: u32,
    module: u32,
    obs: u32,
    action: u32,
    moved: bool,
    from: [i32; 2],
    to: [i32; 2],
    fall: u32,
}

#[derive(Deserialize)]
struct RawEnd {
    #[allow(dead_code)]
    end: bool,
    reward: Option<f64>,
    local_rewards: Vec<i64>,
}

fn pos(c: [i32; 2]) -> Pos {
    Pos::new(c[0], c[1])
}

fn json_problem(expected: &'static str, e: serde_json::Error) -> TraceProblem {
    TraceProblem::Json { expected, reason: e.to_string() }
}

impl Trace {
    /// Parses and checks the text of a trace. Blank lines are skipped; a
    /// missing end line is allowed (a trace cut short can still be shown).
    ///
    /// ```
    /// let text = r#"{"trace":"modlearn-episode","version":1,"motion":"free","observation":"binary","ground":"solid","turns":1,"order":"fixed","obstacles":[],"modules":[[0,0],[1,0]]}
    /// {"turn":0,"module":0,"obs":4,"action":1,"moved":true,"from":[0,0],"to":[1,1],"fall":0}
    /// {"turn":0,"module":1,"obs":17,"action":8,"moved":false,"from":[1,0],"to":[1,0],"fall":0}
    /// {"end":true,"reward":0.5,"local_rewards":[1,0]}
    /// "#;
    /// let trace = modlearn_show::Trace::parse(text)?;
    /// assert_eq!(trace.frame_count(), 3);
    /// # Ok::<(), modlearn_show::TraceError>(())
    /// ```
    pub fn parse(text: &str) -> Result<Trace, TraceError> {
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty());
        let Some((hline, htext)) = lines.next() else {
            return Err(TraceError { line: 1, problem: TraceProblem::Empty });
        };
        let at = |line: usize| move |problem: TraceProblem| TraceError { line, problem };
        let header = parse_header(htext).map_err(at(hline))?;
        let mut check = Checker::new(&header).map_err(at(hline))?;
        let mut steps = Vec::new();
        let mut end = None;
        for (n, l) in lines {
            if end.is_some() {
                return Err(at(n)(TraceProblem::AfterEnd));
            }
            match serde_json::from_str::<RawStep>(l) {
                Ok(raw) => {
                    let step = check.step(&header, &raw).map_err(at(n))?;
                    steps.push(step);
                }
                Err(step_err) => {
                    if !l.contains("\"end\"") {
                        return Err(at(n)(json_problem("an action line", step_err)));
                    }
                    let raw: RawEnd = serde_json::from_str(l).map_err(|e| at(n)(json_problem("the end line", e)))?;
                    check.end(&raw).map_err(at(n))?;
                    end = Some(End { reward: raw.reward, local_rewards: raw.local_rewards });
                }
            }
        }
        Ok(Trace { header, steps, end })
    }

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

fn parse_header(text: &str) -> Result<Header, TraceProblem> {
    let raw: RawHeader = serde_json::from_str(text).map_err(|e| json_problem("the header line", e))?;
    if raw.trace != "modlearn-episode" {
        return Err(TraceProblem::NotATrace(raw.trace));
    }
    if raw.version != 1 {
        return Err(TraceProblem::Version(raw.version));
    }
    Ok(Header {
        motion: raw.motion.parse()?,
        observation: raw.observation.parse()?,
        ground: raw.ground.parse()?,
        turns: raw.turns,
        order: raw.order.parse()?,
        obstacles: raw.obstacles.into_iter().map(pos).collect(),
        modules: raw.modules.into_iter().map(pos).collect(),
    })
}

/// Replays a trace while it is parsed. Occupancy is kept in "unfallen"
/// coordinates (`y + total fall so far`): a fall shifts every module alike,
/// so it changes no relation between modules and costs O(1) here.
struct Checker {
    positions: Vec<Pos>,
    start_x: Vec<i32>,
    occupied: HashSet<(i32, i32)>,
    obstacles: HashSet<Pos>,
    fallen: i64,
    previous_turn: u32,
}

impl Checker {
    fn new(h: &Header) -> Result<Checker, TraceProblem> {
        if h.modules.is_empty() {
            return Err(TraceProblem::Start("the robot has no modules".into()));
        }
        let far = |p: &&Pos| p.x.unsigned_abs() > MAX_COORD as u32 || p.y.unsigned_abs() > MAX_COORD as u32;
        if let Some(p) = h.modules.iter().chain(&h.obstacles).find(far) {
            return Err(TraceProblem::Start(format!(
                "the cell {p} is too far out: coordinates must lie within ±{MAX_COORD}"
            )));
        }
        let obstacles: HashSet<Pos> = h.obstacles.iter().copied().collect();
        let mut occupied = HashSet::with_capacity(h.modules.len());
        for &p in &h.modules {
            if p.y < 0 {
                return Err(TraceProblem::Start(format!("a module at {p} is under the ground")));
            }
            if obstacles.contains(&p) {
                return Err(TraceProblem::Start(format!("a module at {p} overlaps an obstacle")));
            }
            if !occupied.insert((p.x, p.y)) {
                return Err(TraceProblem::Start(format!("two modules at {p}")));
            }
        }
        Ok(Checker {
            positions: h.modules.clone(),
            start_x: h.modules.iter().map(|p| p.x).collect(),
            occupied,
            obstacles,
            fallen: 0,
            previous_turn: 0,
        })
    }

    fn step(&mut self, h: &Header, raw: &RawStep) -> Result<Step, TraceProblem> {
        let count = self.positions.len();
        if raw.module as usize >= count {
            return Err(TraceProblem::NoSuchModule { module: raw.module, count });
        }
        let action = Action::from_index(raw.action as usize).ok_or(TraceProblem::Action(raw.action))?;
        if raw.obs as usize >= h.observation.size() {
            return Err(TraceProblem::Observation { obs: raw.obs, mode: h.observation });
        }
        if raw.turn < self.previous_turn || raw.turn >= h.turns {
            return Err(TraceProblem::Turn { turn: raw.turn, previous: self.previous_turn, turns: h.turns });
        }
        self.previous_turn = raw.turn;
        let (from, to) = (pos(raw.from), pos(raw.to));
        let m = raw.module as usize;
        let actual = self.positions[m];
        if actual != from {
            return Err(TraceProblem::From { module: raw.module, actual, from });
        }
        let expected_to = match (raw.moved, action.direction()) {
            (true, Some(d)) => from.step(d),
            (false, _) => from,
            (true, None) => return Err(TraceProblem::To { from, to, action, moved: true }),
        };
        if to != expected_to {
            return Err(TraceProblem::To { from, to, action, moved: raw.moved });
        }
        if raw.moved {
            let what = if to.y < 0 {
                Some("ground")
            } else if self.obstacles.contains(&to) {
                Some("an obstacle")
            } else if self.occupied.contains(&self.unfallen(to)) {
                Some("another module")
            } else {
                None
            };
            if let Some(what) = what {
                return Err(TraceProblem::Blocked { module: raw.module, to, what });
            }
            let old = self.unfallen(from);
            self.occupied.remove(&old);
            self.occupied.insert(self.unfallen(to));
            self.positions[m] = to;
        } else if raw.fall > 0 {
            return Err(TraceProblem::FallWithoutMove(raw.fall));
        }
        if raw.fall > 0 {
            // O(N), but only on a fall (rare: the robot must be unsupported).
            let min_y = self.positions.iter().map(|p| p.y).min().unwrap_or(0);
            if (min_y as i64) < raw.fall as i64 {
                return Err(TraceProblem::FallIntoGround { fall: raw.fall });
            }
            for p in &mut self.positions {
                p.y -= raw.fall as i32;
            }
            self.fallen += raw.fall as i64;
        }
        Ok(Step {
            turn: raw.turn,
            module: ModuleId(raw.module),
            obs: Observation(raw.obs),
            action,
            moved: raw.moved,
            from,
            to,
            fall: raw.fall,
        })
    }

    fn unfallen(&self, p: Pos) -> (i32, i32) {
        (p.x, (p.y as i64 + self.fallen) as i32)
    }

    fn end(&self, raw: &RawEnd) -> Result<(), TraceProblem> {
        let count = self.positions.len();
        if raw.local_rewards.len() != count {
            return Err(TraceProblem::LocalRewardsLength { given: raw.local_rewards.len(), count });
        }
        for (m, (&given, (p, &x0))) in
            raw.local_rewards.iter().zip(self.positions.iter().zip(&self.start_x)).enumerate()
        {
            let actual = (p.x - x0) as i64;
            if given != actual {
                return Err(TraceProblem::LocalReward { module: m, given, actual });
            }
        }
        Ok(())
    }
}
