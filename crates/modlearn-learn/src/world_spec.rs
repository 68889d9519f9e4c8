//! What a learner learns in: [`WorldSpec`], a world's settings, obstacles
//! and start shape, as plain serde data (the trainer builds the world from
//! it, IGAPS at other robot sizes).

use modlearn_sim::{Pos, TaskCells, World, WorldConfig, default_shape};
use serde::{Deserialize, Serialize};

use crate::error::LearnError;

/// The start shape of a [`WorldSpec`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeSpec {
    /// The SPEC default shape of `modules` modules, bottom-left cell at `origin`.
    Default {
        /// `N`.
        modules: usize,
        /// The bottom-left cell.
        origin: Pos,
    },
    /// Explicit cells (from a scenario map).
    Cells(Vec<Pos>),
}

/// A world to learn in: settings, obstacles and start shape.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WorldSpec {
    /// The world's settings.
    pub config: WorldConfig,
    /// Obstacle cells.
    pub obstacles: Vec<Pos>,
    /// The robot's start shape.
    pub shape: ShapeSpec,
    /// The task's cells: the goal of `reach`, the targets of `shape` (absent
    /// for `locomotion` and `tower`).
    #[serde(default, skip_serializing_if = "TaskCells::is_empty")]
    pub task_cells: TaskCells,
}

impl WorldSpec {
    /// The SPEC default world of `modules` modules, no obstacles, at the origin.
    pub fn default_with(config: WorldConfig, modules: usize) -> WorldSpec {
        WorldSpec {
            config,
            obstacles: Vec::new(),
            shape: ShapeSpec::Default { modules, origin: Pos::new(0, 0) },
            task_cells: TaskCells::none(),
        }
    }

    /// The robot's size `N`.
    pub fn modules(&self) -> usize {
        match &self.shape {
            ShapeSpec::Default { modules, .. } => *modules,
            ShapeSpec::Cells(cells) => cells.len(),
        }
    }

    /// The start cells of a robot of `modules` modules (default: `N`).
    ///
    /// IGAPS stages need robots of other sizes: for a default shape they are
    /// the default shape of that size at the same origin; for explicit cells,
    /// a size equal to the cells' count gives the cells themselves and any
    /// other size the default shape of that size whose bottom-left cell is
    /// the bottom-left corner of the cells' bounding box (the world check then
    /// rejects it if it overlaps an obstacle).
    pub fn cells(&self, modules: Option<usize>) -> Vec<Pos> {
        match &self.shape {
            ShapeSpec::Default { modules: n, origin } => default_shape(modules.unwrap_or(*n), *origin),
            ShapeSpec::Cells(cells) => match modules {
                Some(n) if n != cells.len() => {
                    let x = cells.iter().map(|p| p.x).min().unwrap_or(0);
                    let y = cells.iter().map(|p| p.y).min().unwrap_or(0);
                    default_shape(n, Pos::new(x, y))
                }
                _ => cells.clone(),
            },
        }
    }

    /// Builds the world, optionally with another robot size (see [`WorldSpec::cells`]).
    pub fn build(&self, modules_override: Option<usize>) -> Result<World, LearnError> {
        Ok(World::with_task(self.config, &self.obstacles, &self.task_cells, &self.cells(modules_override))?)
    }
}
