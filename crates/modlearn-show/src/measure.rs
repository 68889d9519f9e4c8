//! The task's measure of a frame (SPEC v3 section 13): what the pictures
//! show beside the robot, and what the end line's rewards are checked with.

use crate::trace::{Header, Trace};
use modlearn_sim::{Pos, StepDistances, TaskKind};
use std::fmt;

/// A task's measure of one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// `locomotion`: the column of the centre of mass, `X`.
    CentreX(f64),
    /// `tower`: the height of the highest module, `H = max y + 1`.
    Height(i64),
    /// `reach`: the goal's distance to the nearest module, in steps of the
    /// motion model through cells that are not obstacles or ground (`None`:
    /// every module is walled off from the goal).
    GoalDistance(Option<u32>),
    /// `shape`: the modules on target cells, `F` of `N`.
    OnTargets {
        /// `F`.
        filled: usize,
        /// `N`, the number of target cells.
        of: usize,
    },
}

impl fmt::Display for Measure {
    /// `X = 2.33`, `H = 3`, `d = 5` (`d = ∞` walled off), `F = 4/9`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Measure::CentreX(x) => write!(f, "X = {x:.2}"),
            Measure::Height(h) => write!(f, "H = {h}"),
            Measure::GoalDistance(Some(d)) => write!(f, "d = {d}"),
            Measure::GoalDistance(None) => write!(f, "d = \u{221e}"),
            Measure::OnTargets { filled, of } => write!(f, "F = {filled}/{of}"),
        }
    }
}

/// Measures the frames of one trace: built once (for `reach`, one
/// breadth-first search of the goal's distances over the episode's box, the
/// field the simulator uses), then O(N) a frame.
#[derive(Clone, Debug)]
pub struct TaskMeasure {
    task: TaskKind,
    goal: Option<Pos>,
    targets: Vec<Pos>,
    field: Option<StepDistances>,
}

impl TaskMeasure {
    /// The measure of `header`'s task, for frames whose cells lie in the
    /// box of `cover` (and of the obstacles and the goal).
    pub(crate) fn new(header: &Header, cover: &[Pos]) -> TaskMeasure {
        let goal = header.cells.goal;
        let field = match (header.task, goal) {
            (TaskKind::Reach, Some(g)) => Some(StepDistances::new(header.motion, &header.obstacles, &[g], cover)),
            _ => None,
        };
        let mut targets = header.cells.targets.clone();
        targets.sort();
        TaskMeasure { task: header.task, goal, targets, field }
    }

    /// The task measured.
    pub fn task(&self) -> TaskKind {
        self.task
    }

    /// The measure of a frame whose modules stand on `positions`.
    pub fn at(&self, positions: &[Pos]) -> Measure {
        match self.task {
            TaskKind::Locomotion => {
                let sum: i64 = positions.iter().map(|p| p.x as i64).sum();
                Measure::CentreX(sum as f64 / positions.len().max(1) as f64)
            }
            TaskKind::Tower => Measure::Height(positions.iter().map(|p| p.y as i64 + 1).max().unwrap_or(0)),
            TaskKind::Reach => Measure::GoalDistance(self.field.as_ref().and_then(|f| f.nearest(positions))),
            TaskKind::Shape => Measure::OnTargets {
                filled: positions.iter().filter(|p| self.is_target(**p)).count(),
                of: self.targets.len(),
            },
        }
    }

    /// Whether `p` is a target cell.
    pub fn is_target(&self, p: Pos) -> bool {
        self.targets.binary_search(&p).is_ok()
    }

    /// A module's own score at `p`, whose change over the episode is its
    /// local reward `R_m`: `x`, `y`, minus its goal distance, or 1 on a
    /// target cell and 0 elsewhere. `None` for a cell walled off from the
    /// goal (the simulator then counts one step past the farthest cell of
    /// its lattice, a number that depends on the lattice's window).
    pub fn module_score(&self, p: Pos) -> Option<i64> {
        match self.task {
            TaskKind::Locomotion => Some(p.x as i64),
            TaskKind::Tower => Some(p.y as i64),
            TaskKind::Reach => self.field.as_ref().and_then(|f| f.get(p)).map(|d| -(d as i64)),
            TaskKind::Shape => Some(i64::from(self.is_target(p))),
        }
    }

    /// Whether the task's success holds for `positions` (a module on the
    /// goal; every module on a target cell); `None` for tasks without one.
    pub fn succeeded(&self, positions: &[Pos]) -> Option<bool> {
        match self.task {
            TaskKind::Reach => Some(self.goal.is_some_and(|g| positions.contains(&g))),
            TaskKind::Shape => Some(positions.iter().all(|p| self.is_target(*p))),
            TaskKind::Locomotion | TaskKind::Tower => None,
        }
    }
}

impl Trace {
    /// The measure of this trace's task, for any of its frames.
    ///
    /// ```
    /// let text = r#"{"trace":"modlearn-episode","version":1,"motion":"free","observation":"binary","ground":"solid","turns":5,"order":"fixed","task":"reach","goal":[4,0],"obstacles":[[2,0]],"modules":[[0,0],[1,0]]}"#;
    /// let trace = modlearn_show::Trace::parse(text)?;
    /// let m = trace.task_measure();
    /// // Over the obstacle at (2, 0): (1, 0) → (2, 1) → (3, 0) → (4, 0).
    /// assert_eq!(m.at(&trace.header.modules), modlearn_show::Measure::GoalDistance(Some(3)));
    /// assert_eq!(m.at(&trace.header.modules).to_string(), "d = 3");
    /// # Ok::<(), modlearn_show::TraceError>(())
    /// ```
    pub fn task_measure(&self) -> TaskMeasure {
        let e = self.extent();
        TaskMeasure::new(&self.header, &[Pos::new(e.x_min, 0), Pos::new(e.x_max, e.y_max)])
    }
}
