//! Scenario files: an ASCII map of the robot and obstacles, with optional
//! `key = value` header lines.
//!
//! ```text
//! // A low wall three cells east of a 3×2 robot.
//! motion = sliding
//! turns = 80
//!
//! .........
//! ooo...#..
//! ooo...#..
//! ```
//!
//! `o` is a module, `#` an obstacle, `.` empty, and for the tasks of SPEC v3
//! section 13 `*` the goal cell, `+` a target cell and `@` a module standing
//! on a target cell; the last map line stands on the ground (`y = 0`) and its
//! first column is `x = 0`. Lines starting with `//` are comments, and a line
//! of `=` (the ground, as pictures draw it) is skipped. Header keys: `motion`,
//! `turns`, `observation`, `ground`, `order`, `timing`, `task`, `sensors`,
//! and `modules = N` (with optional `start = X`), which places the default
//! start shape of `N` modules with its bottom-left cell at `(X, 0)` instead
//! of drawing the robot, so one obstacle course serves every size.

use crate::config::{DecisionTiming, GroundMode, ModuleOrder, MotionModel, ObservationMode, UnknownValue};
use crate::geometry::Pos;
use crate::limits;
use crate::shape::default_shape;
use crate::task::{Sensors, TaskKind};
use std::fmt;

/// A parsed scenario. Settings it leaves out are `None` (the caller's defaults apply).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scenario {
    /// The robot's start cells.
    pub modules: Vec<Pos>,
    /// Obstacle cells.
    pub obstacles: Vec<Pos>,
    /// `motion = free|sliding`.
    pub motion: Option<MotionModel>,
    /// `turns = T`.
    pub turns: Option<u32>,
    /// `observation = binary|ternary`.
    pub observation: Option<ObservationMode>,
    /// `ground = solid|hidden`.
    pub ground: Option<GroundMode>,
    /// `order = random|fixed|per-episode`.
    pub order: Option<ModuleOrder>,
    /// `timing = sequential|turn-start`.
    pub timing: Option<DecisionTiming>,
    /// `task = locomotion|tower|reach|shape`.
    pub task: Option<TaskKind>,
    /// `sensors = gradient8,target` (a list).
    pub sensors: Option<Sensors>,
    /// The goal cell (`*`).
    pub goal: Option<Pos>,
    /// The target cells (`+`, and `@` under a module), sorted.
    pub targets: Vec<Pos>,
    /// Where each module and obstacle was written, for error messages.
    origins: Origins,
}

#[derive(Clone, Debug, Default, PartialEq)]
struct Origins {
    name: String,
    /// Line (1-based) of each map row, indexed by `y`.
    row_lines: Vec<usize>,
    /// Line of the `modules = N` header, when the robot is placed by it.
    modules_line: Option<usize>,
}

/// Why a scenario was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ScenarioProblem {
    /// A map character other than `o`, `#`, `.`, `*`, `+`, `@`.
    UnknownCharacter(char),
    /// A second goal cell.
    TwoGoals,
    /// The task's cells do not fit the task (its message says how).
    BadTask(String),
    /// The map has no module and no `modules = N` header.
    NoModules,
    /// A map row of a different width than the first.
    RaggedRow {
        /// This row's width.
        width: usize,
        /// The first row's width.
        expected: usize,
    },
    /// A header key that is not known.
    UnknownKey(String),
    /// A header value that is not valid for its key.
    BadValue(String),
    /// A key given twice.
    DuplicateKey(String),
    /// A header line after the map began.
    HeaderAfterMap,
    /// A robot given both by the map and by `modules = N`.
    TwoRobots,
    /// The robot is not one piece under the motion model's connectivity.
    Disconnected {
        /// The motion model whose connectivity was used.
        motion: MotionModel,
        /// How many pieces.
        pieces: usize,
    },
    /// A module placed on an obstacle (by `modules = N`).
    ModuleOnObstacle,
    /// No map at all.
    NoMap,
}

impl fmt::Display for ScenarioProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioProblem::UnknownCharacter(c) => {
                write!(
                    f,
                    "unknown character {c:?} (a map uses `o` module, `#` obstacle, `.` empty, `*` goal, `+` target, `@` module on a target)"
                )
            }
            ScenarioProblem::TwoGoals => write!(f, "a second goal `*`: a `reach` world has one goal cell"),
            ScenarioProblem::BadTask(msg) => f.write_str(msg),
            ScenarioProblem::NoModules => write!(f, "no modules: draw some `o` or give `modules = N`"),
            ScenarioProblem::RaggedRow { width, expected } => {
                write!(f, "ragged map: this row has {width} cells, the first row has {expected}")
            }
            ScenarioProblem::UnknownKey(k) => {
                write!(
                    f,
                    "unknown key `{k}` (known: motion, turns, observation, ground, order, timing, task, sensors, modules, start)"
                )
            }
            ScenarioProblem::BadValue(msg) => f.write_str(msg),
            ScenarioProblem::DuplicateKey(k) => write!(f, "key `{k}` given twice"),
            ScenarioProblem::HeaderAfterMap => write!(f, "a `key = value` line after the map began"),
            ScenarioProblem::TwoRobots => write!(f, "the map draws modules and `modules = N` places a robot too"),
            ScenarioProblem::Disconnected { motion, pieces } => {
                let how = match motion {
                    MotionModel::Free => "8-neighbour (edge or corner) connectivity of the `free` model",
                    MotionModel::Sliding => "4-neighbour (shared edge) connectivity of the `sliding` model",
                };
                write!(
                    f,
                    "the robot is disconnected: {pieces} pieces under the {how}; this module is not in the largest"
                )
            }
            ScenarioProblem::ModuleOnObstacle => write!(f, "a module of `modules = N` overlaps this obstacle"),
            ScenarioProblem::NoMap => write!(f, "no map lines"),
        }
    }
}

/// A refused scenario: where (file, line, column, all 1-based) and why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{name}:{line}:{column}: {problem}")]
pub struct ScenarioError {
    /// The name the caller gave the text (usually its path).
    pub name: String,
    /// Line, 1-based.
    pub line: usize,
    /// Column, 1-based.
    pub column: usize,
    /// The problem.
    pub problem: ScenarioProblem,
}

impl Scenario {
    /// Parses scenario text; `name` (usually the file's path) is used in errors.
    /// The robot's connectivity is checked under the scenario's own motion model,
    /// or `free` if it names none; call [`Scenario::check_connected`] again if the
    /// caller overrides the model.
    pub fn parse(name: &str, text: &str) -> Result<Scenario, ScenarioError> {
        let err = |line: usize, column: usize, problem| ScenarioError { name: name.to_string(), line, column, problem };
        let mut sc =
            Scenario { origins: Origins { name: name.to_string(), ..Origins::default() }, ..Scenario::default() };
        let mut rows: Vec<(usize, &str)> = Vec::new();
        let mut seen_keys: Vec<String> = Vec::new();
        let mut modules_n: Option<(usize, usize, usize)> = None; // (n, line, column)
        let mut start_x: i32 = 0;
        for (i, raw) in text.lines().enumerate() {
            let lineno = i + 1;
            let line = raw.trim_end();
            let trimmed = line.trim_start();
            if trimmed.is_empty() || trimmed.starts_with("//") {
                continue;
            }
            // A ground line of `=` (as `World::picture` draws it) marks y = -1; skip it.
            if trimmed.chars().all(|c| c == '=') {
                continue;
            }
            if let Some(eq) = line.find('=') {
                if !rows.is_empty() {
                    return Err(err(lineno, 1, ScenarioProblem::HeaderAfterMap));
                }
                let key = line[..eq].trim();
                let value = line[eq + 1..].trim();
                let key_col = line.find(key).unwrap_or(0) + 1;
                let value_col = eq + 2 + (line[eq + 1..].len() - line[eq + 1..].trim_start().len());
                if seen_keys.iter().any(|k| k == key) {
                    return Err(err(lineno, key_col, ScenarioProblem::DuplicateKey(key.to_string())));
                }
                seen_keys.push(key.to_string());
                let bad = |e: String| err(lineno, value_col, ScenarioProblem::BadValue(e));
                let unknown = |e: UnknownValue| bad(e.to_string());
                match key {
                    "motion" => sc.motion = Some(value.parse().map_err(unknown)?),
                    "observation" => sc.observation = Some(value.parse().map_err(unknown)?),
                    "ground" => sc.ground = Some(value.parse().map_err(unknown)?),
                    "order" => sc.order = Some(value.parse().map_err(unknown)?),
                    "timing" => sc.timing = Some(value.parse().map_err(unknown)?),
                    "task" => sc.task = Some(value.parse().map_err(unknown)?),
                    "sensors" => sc.sensors = Some(value.parse().map_err(unknown)?),
                    "turns" => {
                        let t: u32 = value
                            .parse()
                            .ok()
                            .filter(|&t| t > 0)
                            .ok_or_else(|| bad(format!("turns must be a positive whole number, not `{value}`")))?;
                        sc.turns = Some(t);
                    }
                    "modules" => {
                        let n: usize =
                            value.parse().ok().filter(|&n| n > 0).ok_or_else(|| {
                                bad(format!("modules must be a positive whole number, not `{value}`"))
                            })?;
                        if n > limits::MAX_MODULES {
                            return Err(bad(format!(
                                "modules = {n} is more than the simulator's limit of {} modules",
                                limits::MAX_MODULES
                            )));
                        }
                        modules_n = Some((n, lineno, value_col));
                    }
                    "start" => {
                        start_x = value
                            .parse()
                            .ok()
                            .filter(|x: &i32| x.unsigned_abs() <= limits::MAX_COORD as u32)
                            .ok_or_else(|| {
                                bad(format!(
                                    "start must be a whole number (a column) within ±{}, not `{value}`",
                                    limits::MAX_COORD
                                ))
                            })?;
                    }
                    _ => return Err(err(lineno, key_col, ScenarioProblem::UnknownKey(key.to_string()))),
                }
                continue;
            }
            rows.push((lineno, line));
        }
        if rows.is_empty() && modules_n.is_none() {
            return Err(err(text.lines().count().max(1), 1, ScenarioProblem::NoMap));
        }
        let expected = rows.first().map(|r| r.1.chars().count()).unwrap_or(0);
        let height = rows.len() as i32;
        for (r, &(lineno, line)) in rows.iter().enumerate() {
            let width = line.chars().count();
            if width != expected {
                return Err(err(lineno, width.min(expected) + 1, ScenarioProblem::RaggedRow { width, expected }));
            }
            let y = height - 1 - r as i32;
            for (col, ch) in line.chars().enumerate() {
                let p = Pos::new(col as i32, y);
                match ch {
                    'o' => sc.modules.push(p),
                    '#' => sc.obstacles.push(p),
                    '.' => {}
                    '+' => sc.targets.push(p),
                    '@' => {
                        sc.modules.push(p);
                        sc.targets.push(p);
                    }
                    '*' => {
                        if sc.goal.is_some() {
                            return Err(err(lineno, col + 1, ScenarioProblem::TwoGoals));
                        }
                        sc.goal = Some(p);
                    }
                    c => return Err(err(lineno, col + 1, ScenarioProblem::UnknownCharacter(c))),
                }
            }
        }
        sc.origins.row_lines = rows.iter().rev().map(|r| r.0).collect();
        sc.targets.sort();
        if let Some((n, lineno, col)) = modules_n {
            if !sc.modules.is_empty() {
                return Err(err(lineno, col, ScenarioProblem::TwoRobots));
            }
            sc.modules = default_shape(n, Pos::new(start_x, 0));
            sc.origins.modules_line = Some(lineno);
            // The default shape fills its box row by row: a cell is in it by
            // arithmetic, so a large robot costs no search per obstacle.
            let (w, _) = crate::shape::default_dimensions(n);
            let in_shape = |o: &Pos| {
                let dx = o.x as i64 - start_x as i64;
                o.y >= 0 && (0..w as i64).contains(&dx) && (o.y as i64 * w as i64 + dx) < n as i64
            };
            if let Some(&o) = sc.obstacles.iter().find(|o| in_shape(o)) {
                let (line, column) = sc.locate(o);
                return Err(err(line, column, ScenarioProblem::ModuleOnObstacle));
            }
        }
        if sc.modules.is_empty() {
            let line = rows.first().map(|r| r.0).unwrap_or(1);
            return Err(err(line, 1, ScenarioProblem::NoModules));
        }
        sc.check_connected(sc.motion.unwrap_or_default())?;
        Ok(sc)
    }

    /// Checks that the robot is one piece under `motion`'s connectivity,
    /// naming a module outside the largest piece if it is not.
    pub fn check_connected(&self, motion: MotionModel) -> Result<(), ScenarioError> {
        if self.origins.modules_line.is_some() {
            // The default shape (`modules = N`) is one piece under both models.
            return Ok(());
        }
        let pieces = crate::shape::pieces(&self.modules, motion);
        if pieces.len() <= 1 {
            return Ok(());
        }
        let (line, column) = match self.origins.modules_line {
            Some(l) => (l, 1),
            None => self.locate(pieces[1][0]),
        };
        Err(ScenarioError {
            name: self.origins.name.clone(),
            line,
            column,
            problem: ScenarioProblem::Disconnected { motion, pieces: pieces.len() },
        })
    }

    /// Checks the task's cells against the task (see [`crate::check_task`]),
    /// naming the map cell a problem is about.
    pub fn check_task(
        &self,
        config: &crate::WorldConfig,
        cells: &crate::TaskCells,
        modules: usize,
    ) -> Result<(), ScenarioError> {
        crate::task_check::check_task(config, cells, &self.obstacles, modules).map_err(|e| {
            let (line, column) = match e.cell {
                Some(p) if p.y >= 0 && (p.y as usize) < self.origins.row_lines.len() => self.locate(p),
                _ => (self.origins.row_lines.last().copied().unwrap_or(1), 1),
            };
            ScenarioError {
                name: self.origins.name.clone(),
                line,
                column,
                problem: ScenarioProblem::BadTask(e.message),
            }
        })
    }

    /// The (line, column) of a map cell.
    fn locate(&self, p: Pos) -> (usize, usize) {
        let line = self.origins.row_lines.get(p.y as usize).copied().unwrap_or(0);
        (line, p.x as usize + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_picture_parses_back() {
        let text = "..o..\n.ooo.\n=====\n";
        let sc = Scenario::parse("picture", text).unwrap();
        assert_eq!(sc.modules.len(), 4);
        assert!(sc.modules.contains(&Pos::new(2, 1)));
    }
}
