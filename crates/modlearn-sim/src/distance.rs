//! Step distances outside a world (SPEC v3 section 13's goal field): how
//! many steps of a motion model separate cells, through cells that are not
//! obstacles or ground, with module cells passable. The world keeps its own
//! field in its lattice; this one serves what has no world: the course
//! generator's reachability check and the trace viewer's measures.

use crate::geometry::{OFFSETS, Pos};
use crate::motion::MotionModel;

/// Breadth-first step distances from a set of source cells, within a box
/// that holds every obstacle, every source and every cell asked about, with
/// one free column on each side and one free row above.
///
/// Inside that box the distances equal the unbounded lattice's: a shortest
/// path that leaves the box can be clamped back onto its free border (a
/// clamped step is still a step, or none) without getting longer. So they
/// are the distances the simulator's goal field has for the same cells.
///
/// ```
/// use modlearn_sim::{MotionModel, Pos, StepDistances};
/// // A wall two high between (0, 0) and (2, 0).
/// let wall = [Pos::new(1, 0), Pos::new(1, 1)];
/// let free = StepDistances::new(MotionModel::Free, &wall, &[Pos::new(2, 0)], &[Pos::new(0, 0)]);
/// assert_eq!(free.get(Pos::new(0, 0)), Some(4)); // up, over the top diagonally, down
/// let sliding = StepDistances::new(MotionModel::Sliding, &wall, &[Pos::new(2, 0)], &[Pos::new(0, 0)]);
/// assert_eq!(sliding.get(Pos::new(0, 0)), Some(6));
/// assert_eq!(free.get(Pos::new(1, 0)), None, "an obstacle has no distance");
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StepDistances {
    x0: i32,
    width: usize,
    height: usize,
    /// By cell `(x - x0) + width * y`; `u32::MAX` for obstacles and cells
    /// no path reaches.
    steps: Vec<u32>,
}

const NONE: u32 = u32::MAX;

impl StepDistances {
    /// The distances from `sources` under `motion`'s connectivity (8
    /// neighbours for `free`, the 4 edge neighbours for `sliding`), over a
    /// box covering `obstacles`, `sources` and `cover` (the cells the caller
    /// will ask about). Sources on obstacles or in the ground are left out.
    /// Memory and time are linear in the box's area.
    pub fn new(motion: MotionModel, obstacles: &[Pos], sources: &[Pos], cover: &[Pos]) -> StepDistances {
        let all = || obstacles.iter().chain(sources).chain(cover).filter(|p| p.y >= 0);
        let x_min = all().map(|p| p.x).min().unwrap_or(0);
        let x_max = all().map(|p| p.x).max().unwrap_or(0);
        let y_max = all().map(|p| p.y).max().unwrap_or(0);
        let x0 = x_min - 1;
        let width = (x_max as i64 - x0 as i64 + 2) as usize;
        let height = y_max as usize + 2;
        let mut d = StepDistances { x0, width, height, steps: vec![NONE; width * height] };
        let mut blocked = vec![false; width * height];
        for &o in obstacles {
            if let Some(i) = d.index(o) {
                blocked[i] = true;
            }
        }
        let mut queue: Vec<usize> = Vec::new();
        for &s in sources {
            if let Some(i) = d.index(s).filter(|&i| !blocked[i] && d.steps[i] == NONE) {
                d.steps[i] = 0;
                queue.push(i);
            }
        }
        let step = if motion == MotionModel::Free { 1 } else { 2 };
        let mut head = 0;
        while head < queue.len() {
            let i = queue[head];
            head += 1;
            let (x, y) = ((i % width) as i64, (i / width) as i64);
            let next = d.steps[i] + 1;
            for &(dx, dy) in OFFSETS.iter().step_by(step) {
                let (nx, ny) = (x + dx as i64, y + dy as i64);
                if nx < 0 || ny < 0 || nx >= width as i64 || ny >= height as i64 {
                    continue;
                }
                let j = nx as usize + width * ny as usize;
                if !blocked[j] && d.steps[j] == NONE {
                    d.steps[j] = next;
                    queue.push(j);
                }
            }
        }
        d
    }

    fn index(&self, p: Pos) -> Option<usize> {
        let dx = p.x as i64 - self.x0 as i64;
        (p.y >= 0 && dx >= 0 && (dx as usize) < self.width && (p.y as usize) < self.height)
            .then(|| dx as usize + self.width * p.y as usize)
    }

    /// The steps from the nearest source to `p`; `None` for an obstacle, the
    /// ground, a cell no path reaches (walled off), or a cell outside the
    /// box (one the constructor was not told about).
    pub fn get(&self, p: Pos) -> Option<u32> {
        self.index(p).map(|i| self.steps[i]).filter(|&s| s != NONE)
    }

    /// The smallest distance of any of `cells`, `None` if none is reached.
    pub fn nearest(&self, cells: &[Pos]) -> Option<u32> {
        cells.iter().filter_map(|&p| self.get(p)).min()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pocket_is_walled_off_and_the_ground_is_solid() {
        // A cup: (1, 0) is enclosed by obstacles on three sides and the lid above.
        let cup = [Pos::new(0, 0), Pos::new(2, 0), Pos::new(0, 1), Pos::new(1, 1), Pos::new(2, 1)];
        for motion in [MotionModel::Free, MotionModel::Sliding] {
            let d = StepDistances::new(motion, &cup, &[Pos::new(5, 0)], &[Pos::new(1, 0), Pos::new(-3, 0)]);
            assert_eq!(d.get(Pos::new(1, 0)), None, "{motion}");
            assert_eq!(d.get(Pos::new(1, -1)), None);
            assert_eq!(d.get(Pos::new(4, 0)), Some(1));
            let around = if motion == MotionModel::Free { 8 } else { 12 };
            assert_eq!(d.get(Pos::new(-3, 0)), Some(around), "{motion}: over the cup");
        }
    }
}
