//! The frame model: the robot after each action of a trace.

use crate::trace::{Step, Trace};
use modlearn_sim::Pos;

/// One frame, owned: the robot after `index` actions.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The frame's index: 0 is the start, `k` is after the `k`-th action.
    pub index: usize,
    /// The action that led to this frame (`None` for frame 0): the acting
    /// module, its obs, the action, whether it moved, its `fall` and turn.
    pub step: Option<Step>,
    /// Every module's cell, by id, after the action and its fall.
    pub positions: Vec<Pos>,
}

impl Frame {
    /// The turn this frame belongs to (frame 0 counts as turn 0).
    pub fn turn(&self) -> u32 {
        self.step.map_or(0, |s| s.turn)
    }
}

/// A cursor over a trace's frames that updates one set of positions in
/// place: O(1) per action, O(N) per action that makes the robot fall.
///
/// ```
/// # let text = r#"{"trace":"modlearn-episode","version":1,"motion":"free","observation":"binary","ground":"solid","turns":1,"order":"fixed","obstacles":[],"modules":[[0,0],[1,0]]}
/// # {"turn":0,"module":0,"obs":4,"action":1,"moved":true,"from":[0,0],"to":[1,1],"fall":0}"#;
/// use modlearn_sim::Pos;
/// let trace = modlearn_show::Trace::parse(text)?;
/// let mut replay = trace.replay();
/// assert_eq!(replay.positions(), &[Pos::new(0, 0), Pos::new(1, 0)]);
/// assert!(replay.advance());
/// assert_eq!(replay.positions(), &[Pos::new(1, 1), Pos::new(1, 0)]);
/// assert!(!replay.advance());
/// # Ok::<(), modlearn_show::TraceError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Replay<'t> {
    trace: &'t Trace,
    index: usize,
    positions: Vec<Pos>,
    sum_x: i64,
    sum_y: i64,
}

impl<'t> Replay<'t> {
    pub(crate) fn new(trace: &'t Trace) -> Replay<'t> {
        let positions = trace.header.modules.clone();
        let sum_x = positions.iter().map(|p| p.x as i64).sum();
        let sum_y = positions.iter().map(|p| p.y as i64).sum();
        Replay { trace, index: 0, positions, sum_x, sum_y }
    }

    /// The current frame's index.
    pub fn index(&self) -> usize {
        self.index
    }

    /// Every module's cell in the current frame, by id.
    pub fn positions(&self) -> &[Pos] {
        &self.positions
    }

    /// The action that led to the current frame (`None` at frame 0).
    pub fn step(&self) -> Option<&'t Step> {
        self.index.checked_sub(1).map(|i| &self.trace.steps[i])
    }

    /// The turn of the current frame (frame 0 counts as turn 0).
    pub fn turn(&self) -> u32 {
        self.step().map_or(0, |s| s.turn)
    }

    /// The centre of mass `(X, Y)` of the module cells (mean of x and of y).
    pub fn center_of_mass(&self) -> (f64, f64) {
        let n = self.positions.len() as f64;
        (self.sum_x as f64 / n, self.sum_y as f64 / n)
    }

    /// Moves to the next frame; `false` (and no change) at the last one.
    pub fn advance(&mut self) -> bool {
        let Some(s) = self.trace.steps.get(self.index) else { return false };
        let p = &mut self.positions[s.module.index()];
        self.sum_x += (s.to.x - p.x) as i64;
        self.sum_y += (s.to.y - p.y) as i64;
        *p = s.to;
        if s.fall > 0 {
            let fall = s.fall as i32;
            for p in &mut self.positions {
                p.y -= fall;
            }
            self.sum_y -= fall as i64 * self.positions.len() as i64;
        }
        self.index += 1;
        true
    }

    /// Advances to frame `index` (or the last frame); never goes back.
    pub fn advance_to(&mut self, index: usize) {
        while self.index < index && self.advance() {}
    }

    /// The current frame, owned (copies the positions: O(N)).
    pub fn to_frame(&self) -> Frame {
        Frame { index: self.index, step: self.step().copied(), positions: self.positions.clone() }
    }
}

/// An iterator of owned [`Frame`]s, from frame 0 to the last. Each frame
/// copies the N positions; use [`Trace::replay`] for long episodes.
#[derive(Clone, Debug)]
pub struct Frames<'t> {
    replay: Replay<'t>,
    started: bool,
}

impl Iterator for Frames<'_> {
    type Item = Frame;

    fn next(&mut self) -> Option<Frame> {
        if self.started {
            if !self.replay.advance() {
                return None;
            }
        } else {
            self.started = true;
        }
        Some(self.replay.to_frame())
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.replay.trace.frame_count() - self.replay.index - usize::from(self.started);
        (left, Some(left))
    }
}

impl ExactSizeIterator for Frames<'_> {}

/// The cells an episode ever touches: the box that every view must show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Extent {
    /// The westmost column of any module (in any frame), obstacle or task cell.
    pub x_min: i32,
    /// The eastmost such column.
    pub x_max: i32,
    /// The highest row of any module (in any frame) or obstacle.
    pub y_max: i32,
}

impl Extent {
    /// Width in cells (a trace's cells lie within the simulator's
    /// coordinate caps, so this cannot overflow).
    pub fn width(&self) -> i32 {
        self.x_max.saturating_sub(self.x_min).saturating_add(1)
    }

    /// Height in cells, from row 0 up.
    pub fn height(&self) -> i32 {
        self.y_max.saturating_add(1)
    }
}

impl Trace {
    /// A cursor at frame 0.
    pub fn replay(&self) -> Replay<'_> {
        Replay::new(self)
    }

    /// Every frame, owned (frame 0 = the header's start cells, then one per
    /// action, each after the move and its fall).
    pub fn frames(&self) -> Frames<'_> {
        Frames { replay: self.replay(), started: false }
    }

    /// The frame at `index` (replays from the start: O(index)).
    pub fn frame(&self, index: usize) -> Option<Frame> {
        if index >= self.frame_count() {
            return None;
        }
        let mut r = self.replay();
        r.advance_to(index);
        Some(r.to_frame())
    }

    /// The box of every cell the episode touches, and of the task's cells.
    /// A module is highest right after its own move (a fall only lowers the
    /// robot), so this is one pass over the start cells, obstacles, task
    /// cells and every `to`.
    pub fn extent(&self) -> Extent {
        let h = &self.header;
        let task = h.cells.goal.iter().chain(&h.cells.targets);
        let cells = h.modules.iter().chain(&h.obstacles).chain(task).chain(self.steps.iter().map(|s| &s.to));
        let mut e = Extent { x_min: i32::MAX, x_max: i32::MIN, y_max: 0 };
        for p in cells {
            e.x_min = e.x_min.min(p.x);
            e.x_max = e.x_max.max(p.x);
            e.y_max = e.y_max.max(p.y);
        }
        e
    }
}
