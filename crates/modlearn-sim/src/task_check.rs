//! Whether a task's cells fit the task and the world (SPEC v3 section 13),
//! for every front end and the world itself.

use crate::geometry::Pos;
use crate::task::{SensorKind, TaskCells, TaskKind};

/// Why a task's cells do not fit it, and the cell to point at (if any).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskProblem {
    /// What is wrong.
    pub message: String,
    /// The cell it is about.
    pub cell: Option<Pos>,
}

/// Checks the task's cells against the world (SPEC v3 section 13): `reach`
/// needs a goal that is not an obstacle; `shape` needs exactly one target
/// cell per module, connected under the motion model's connectivity and
/// stable under gravity (a cell on the ground or on an obstacle), none on an
/// obstacle; the `target` sensor needs the `shape` task.
pub fn check_task(
    config: &crate::WorldConfig,
    cells: &TaskCells,
    obstacles: &[Pos],
    modules: usize,
) -> Result<(), TaskProblem> {
    let bad = |message: String, cell: Option<Pos>| Err(TaskProblem { message, cell });
    if config.sensors.contains(SensorKind::Target) && config.task != TaskKind::Shape {
        return bad(
            format!(
                "the `target` sensor senses target cells, which only the `shape` task has (this world's task is `{}`)",
                config.task
            ),
            None,
        );
    }
    match config.task {
        TaskKind::Reach => {
            let Some(g) = cells.goal else {
                return bad("the `reach` task needs a goal cell (`*` in the map, or a goal given)".into(), None);
            };
            if g.is_ground() {
                return bad(format!("the goal {g} is inside the ground (y < 0)"), Some(g));
            }
            if obstacles.contains(&g) {
                return bad(format!("the goal {g} is inside an obstacle"), Some(g));
            }
        }
        TaskKind::Shape => {
            let t = &cells.targets;
            if t.len() != modules {
                return bad(
                    format!(
                        "the `shape` task needs one target cell per module: {} target cells for {modules} modules",
                        t.len()
                    ),
                    t.first().copied(),
                );
            }
            if let Some(&p) = t.iter().find(|p| p.is_ground()) {
                return bad(format!("the target cell {p} is inside the ground (y < 0)"), Some(p));
            }
            if let Some(&p) = t.iter().find(|p| obstacles.contains(p)) {
                return bad(format!("the target cell {p} is inside an obstacle"), Some(p));
            }
            let pieces = crate::shape::pieces(t, config.motion);
            if pieces.len() > 1 {
                return bad(
                    format!(
                        "the target shape is disconnected: {} pieces under the {} connectivity of the `{}` model, so no robot can hold it",
                        pieces.len(),
                        crate::connectivity_name(config.motion),
                        config.motion
                    ),
                    Some(pieces[1][0]),
                );
            }
            let stable = t.iter().any(|p| p.y == 0 || obstacles.contains(&Pos::new(p.x, p.y - 1)));
            if !stable {
                return bad(
                    "the target shape is not stable under gravity: none of its cells rests on the ground or an obstacle"
                        .into(),
                    t.first().copied(),
                );
            }
        }
        TaskKind::Locomotion | TaskKind::Tower => {}
    }
    Ok(())
}
