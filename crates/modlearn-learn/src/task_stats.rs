//! What a task's episodes achieved (SPEC v3 section 13), beyond the reward:
//! one [`TaskRecord`] an episode, and the figures the reports give
//! ([`TaskStats`]): the success rate, the turns and moves to success, and
//! the task's final measure (the height of `tower`, the overlap of `shape`,
//! the goal's distance of `reach`).

use modlearn_sim::{EpisodeSummary, TaskKind, World};
use serde::{Deserialize, Serialize};

/// One episode of a task other than `locomotion`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TaskRecord {
    /// Whether it succeeded.
    pub success: bool,
    /// The turns it took to succeed (the success turn + 1), or `T`.
    pub turns: u32,
    /// Moves executed (to the success, when it succeeded).
    pub moves: u64,
    /// The task's measure at the end (see [`World::task_measure`]).
    pub measure: f64,
}

impl TaskRecord {
    /// The record of the episode `summary` just ran in `world`.
    pub fn of(summary: &EpisodeSummary, world: &World) -> TaskRecord {
        TaskRecord {
            success: summary.success.unwrap_or(false),
            turns: summary.success_turn.map_or(summary.turns, |t| t + 1),
            moves: summary.moves.unwrap_or(0),
            measure: world.task_measure().unwrap_or(f64::NAN),
        }
    }
}

/// A task's figures over a set of episodes; a field is `None` where it has
/// no value (no success for a task without one, no successful episode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TaskStats {
    /// The task's name.
    pub task: &'static str,
    /// The share of episodes that succeeded (`reach`, `shape`; `None` otherwise).
    pub success_rate: Option<f64>,
    /// The mean turns to success over the successful episodes.
    pub turns_to_success: Option<f64>,
    /// `shape`: the median executed moves to success over the successful episodes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moves_to_success: Option<f64>,
    /// `tower`: the mean final height `H(T)`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_height: Option<f64>,
    /// `shape`: the mean final overlap `F/N`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_overlap: Option<f64>,
    /// `reach`: the mean distance from the goal to the nearest module at the end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_distance: Option<f64>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The mean of `xs` (NaN for none).
fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The median of `xs` (the mean of the middle two for an even count).
pub fn median(xs: &mut [f64]) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    xs.sort_by(f64::total_cmp);
    let k = xs.len() / 2;
    Some(if xs.len() % 2 == 1 { xs[k] } else { (xs[k - 1] + xs[k]) / 2.0 })
}

impl TaskStats {
    /// The figures of `task` over `records`.
    pub fn of(task: TaskKind, records: &[TaskRecord]) -> TaskStats {
        let successes: Vec<&TaskRecord> = records.iter().filter(|r| r.success).collect();
        let has = task.has_success();
        let turns: Vec<f64> = successes.iter().map(|r| r.turns as f64).collect();
        let mut moves: Vec<f64> = successes.iter().map(|r| r.moves as f64).collect();
        let measure = finite(mean(&records.iter().map(|r| r.measure).collect::<Vec<_>>()));
        TaskStats {
            task: task.name(),
            success_rate: (has && !records.is_empty()).then(|| successes.len() as f64 / records.len() as f64),
            turns_to_success: if has { finite(mean(&turns)) } else { None },
            moves_to_success: if task == TaskKind::Shape { median(&mut moves) } else { None },
            final_height: if task == TaskKind::Tower { measure } else { None },
            final_overlap: if task == TaskKind::Shape { measure } else { None },
            final_distance: if task == TaskKind::Reach { measure } else { None },
        }
    }

    /// The mean of each figure over several sets (seeds), `None` where no set has it.
    pub fn mean(task: TaskKind, all: &[TaskStats]) -> TaskStats {
        let m = |f: fn(&TaskStats) -> Option<f64>| {
            let xs: Vec<f64> = all.iter().filter_map(f).collect();
            finite(mean(&xs))
        };
        TaskStats {
            task: task.name(),
            success_rate: m(|s| s.success_rate),
            turns_to_success: m(|s| s.turns_to_success),
            moves_to_success: m(|s| s.moves_to_success),
            final_height: m(|s| s.final_height),
            final_overlap: m(|s| s.final_overlap),
            final_distance: m(|s| s.final_distance),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_over_episodes() {
        let r = |success, turns, moves, measure| TaskRecord { success, turns, moves, measure };
        let s = TaskStats::of(TaskKind::Shape, &[r(true, 10, 30, 1.0), r(false, 50, 90, 0.5), r(true, 20, 10, 1.0)]);
        assert_eq!(s.success_rate, Some(2.0 / 3.0));
        assert_eq!(s.turns_to_success, Some(15.0));
        assert_eq!(s.moves_to_success, Some(20.0));
        assert_eq!(s.final_overlap, Some(2.5 / 3.0));
        let t = TaskStats::of(TaskKind::Tower, &[r(false, 50, 0, 7.0), r(false, 50, 0, 9.0)]);
        assert_eq!((t.success_rate, t.turns_to_success, t.final_height), (None, None, Some(8.0)));
        let none = TaskStats::of(TaskKind::Reach, &[r(false, 80, 5, 3.0)]);
        assert_eq!((none.success_rate, none.turns_to_success, none.final_distance), (Some(0.0), None, Some(3.0)));
    }
}
