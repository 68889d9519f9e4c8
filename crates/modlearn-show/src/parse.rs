//! Reading a trace: the JSON lines of SPEC section 11 (and the task fields of
//! SPEC v3 section 13), replayed and checked while they are read.

use crate::measure::TaskMeasure;
use crate::trace::{End, Header, Step, Trace, TraceError, TraceProblem};
use modlearn_sim::limits::MAX_COORD;
use modlearn_sim::{Action, ModuleId, Observation, Pos, Sensors, TaskCells, TaskKind, WorldConfig};
use serde::Deserialize;
use std::collections::HashSet;

#[derive(Deserialize)]
struct RawHeader {
    trace: String,
    version: u32,
    motion: String,
    observation: String,
    ground: String,
    turns: u32,
    order: String,
    #[serde(default)]
    task: Option<String>,
    #[serde(default)]
    sensors: Vec<String>,
    #[serde(default)]
    goal: Option<[i32; 2]>,
    #[serde(default)]
    targets: Vec<[i32; 2]>,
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
    #[serde(default)]
    success: Option<bool>,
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
                    check.end(&header, &raw).map_err(at(n))?;
                    end = Some(End { reward: raw.reward, local_rewards: raw.local_rewards, success: raw.success });
                }
            }
        }
        Ok(Trace { header, steps, end })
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
    let sensors = raw.sensors.iter().map(|s| s.parse()).collect::<Result<Vec<_>, _>>()?;
    let mut targets: Vec<Pos> = raw.targets.into_iter().map(pos).collect();
    targets.sort();
    Ok(Header {
        motion: raw.motion.parse()?,
        observation: raw.observation.parse()?,
        ground: raw.ground.parse()?,
        turns: raw.turns,
        order: raw.order.parse()?,
        obstacles: raw.obstacles.into_iter().map(pos).collect(),
        modules: raw.modules.into_iter().map(pos).collect(),
        task: raw.task.as_deref().map_or(Ok(Default::default()), str::parse)?,
        sensors: Sensors::new(&sensors)?,
        cells: TaskCells { goal: raw.goal.map(pos), targets },
    })
}

/// Replays a trace while it is parsed. Occupancy is kept in "unfallen"
/// coordinates (`y + total fall so far`): a fall shifts every module alike,
/// so it changes no relation between modules and costs O(1) here.
struct Checker {
    positions: Vec<Pos>,
    start: Vec<Pos>,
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
        let task_cells = h.cells.goal.iter().chain(&h.cells.targets);
        if let Some(p) = h.modules.iter().chain(&h.obstacles).chain(task_cells).find(far) {
            return Err(TraceProblem::Start(format!(
                "the cell {p} is too far out: coordinates must lie within ±{MAX_COORD}"
            )));
        }
        let config = WorldConfig {
            motion: h.motion,
            observation: h.observation,
            ground: h.ground,
            order: h.order,
            turns: h.turns,
            task: h.task,
            sensors: h.sensors,
            ..WorldConfig::default()
        };
        modlearn_sim::check_task(&config, &h.cells, &h.obstacles, h.modules.len())
            .map_err(|e| TraceProblem::Task(e.message))?;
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
            start: h.modules.clone(),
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
        let size = h.observation_size();
        if raw.obs as u64 >= size {
            return Err(TraceProblem::Observation { obs: raw.obs, mode: h.observation, sensors: h.sensors, size });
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

    fn end(&self, h: &Header, raw: &RawEnd) -> Result<(), TraceProblem> {
        let count = self.positions.len();
        if raw.local_rewards.len() != count {
            return Err(TraceProblem::LocalRewardsLength { given: raw.local_rewards.len(), count });
        }
        let cover: Vec<Pos> = self.start.iter().chain(&self.positions).copied().collect();
        let measure = TaskMeasure::new(h, &cover);
        for (m, (&given, (&p, &p0))) in raw.local_rewards.iter().zip(self.positions.iter().zip(&self.start)).enumerate()
        {
            // A cell walled off from the goal has no score the replay can
            // know (see `TaskMeasure::module_score`): not checked.
            let (Some(now), Some(then)) = (measure.module_score(p), measure.module_score(p0)) else { continue };
            let actual = now - then;
            if given != actual {
                return Err(TraceProblem::LocalReward { module: m, given, actual });
            }
        }
        if let (Some(claimed), Some(holds)) = (raw.success, measure.succeeded(&self.positions))
            && claimed != holds
        {
            let what = match (h.task, holds) {
                (TaskKind::Reach, true) => "a module on the goal",
                (TaskKind::Reach, false) => "no module on the goal",
                (_, true) => "every module on a target cell",
                (_, false) => "modules off the target cells",
            };
            return Err(TraceProblem::Success { claimed, what: what.to_string() });
        }
        Ok(())
    }
}
