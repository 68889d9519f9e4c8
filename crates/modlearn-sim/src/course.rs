//! Generated obstacle courses (`modlearn course`): a scenario of features
//! east of the default start shape, deterministic per seed, always valid.
//! Reach courses, a goal past an obstacle, are made by [`generate_reach_course`].
//!
//! A course is `width` columns wide (`x = 0 .. width`). The robot is placed by
//! the scenario header `modules = N` at `x = 0`; the first `run_up` columns
//! east of it stay empty, then features follow, separated by gaps of empty
//! columns. A feature that does not fit is cut at the course's east end;
//! east of the course the ground is flat.
//!
//! Features (every height and width drawn uniformly from its range):
//! - **step**: a block `w` columns wide, all of one height `h`;
//! - **irregular**: `w` columns, each of its own height;
//! - **wall**: one column of the largest height, `max_step`;
//! - **overhang**: a roof `w` columns wide and one row thick, floating
//!   `c` empty rows above the ground (`c` from the clearance range), which
//!   the robot passes under or climbs over;
//! - **ramp**: a staircase up to a peak `p` and down again, each stair
//!   `w` columns wide (heights `1, 2, …, p, …, 2, 1`).
//!
//! ```
//! use modlearn_sim::{CourseKind, CourseOptions, Scenario, generate_course};
//!
//! let options = CourseOptions { kind: CourseKind::Steps, ..CourseOptions::default() };
//! let course = generate_course(&options, 7)?;
//! assert_eq!(course, generate_course(&options, 7)?, "deterministic per seed");
//! let mut sc = Scenario::parse("steps-7.txt", &course.to_scenario()).expect("a valid scenario");
//! sc.obstacles.sort_by_key(|p| (p.x, p.y));
//! assert_eq!(sc.obstacles, course.obstacles);
//! # Ok::<(), modlearn_sim::CourseError>(())
//! ```

mod reach;

pub use reach::{ReachCourse, ReachKind, ReachOptions, generate_reach_course};

use crate::config::WorldConfig;
use crate::geometry::Pos;
use crate::random::{SimRng, below, rng_from_seed};
use crate::shape::{default_dimensions, default_shape};
use crate::world::World;
use std::fmt;

/// What a course is made of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CourseKind {
    /// No obstacles: flat ground (a family's obstacle-free member).
    Flat,
    /// Blocks of one height each.
    #[default]
    Steps,
    /// Blocks whose columns each have their own height.
    Irregular,
    /// One-column walls of the largest height.
    Walls,
    /// Roofs floating above the ground.
    Overhang,
    /// Staircases up and down.
    Ramps,
    /// Each feature one of step, irregular, wall, overhang and ramp.
    Mixed,
}

impl CourseKind {
    /// Every kind.
    pub const ALL: [CourseKind; 7] = [
        CourseKind::Flat,
        CourseKind::Steps,
        CourseKind::Irregular,
        CourseKind::Walls,
        CourseKind::Overhang,
        CourseKind::Ramps,
        CourseKind::Mixed,
    ];

    /// The command-line name.
    pub const fn name(self) -> &'static str {
        match self {
            CourseKind::Flat => "flat",
            CourseKind::Steps => "steps",
            CourseKind::Irregular => "irregular",
            CourseKind::Walls => "walls",
            CourseKind::Overhang => "overhang",
            CourseKind::Ramps => "ramps",
            CourseKind::Mixed => "mixed",
        }
    }
}

impl fmt::Display for CourseKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl std::str::FromStr for CourseKind {
    type Err = CourseError;
    fn from_str(s: &str) -> Result<CourseKind, CourseError> {
        CourseKind::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| CourseError::UnknownKind(s.to_string()))
    }
}

/// The tallest feature a course may have, in rows.
pub const MAX_COURSE_HEIGHT: u32 = 100;
/// The widest course, in columns.
pub const MAX_COURSE_WIDTH: u32 = 10_000;

/// The options of a course (`modlearn course`); ranges are inclusive `(low, high)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CourseOptions {
    /// What the course is made of.
    pub kind: CourseKind,
    /// The robot's size `N` (the header `modules = N`).
    pub modules: usize,
    /// Map columns, `x = 0 .. width`.
    pub width: u32,
    /// Empty columns between the robot's east edge and the first feature.
    pub run_up: u32,
    /// Heights of steps, irregular columns and ramp peaks (walls take the high end).
    pub step: (u32, u32),
    /// Widths of steps, irregular blocks, roofs and stairs.
    pub feature_width: (u32, u32),
    /// Empty columns between features.
    pub gap: (u32, u32),
    /// Empty rows under an overhang's roof.
    pub clearance: (u32, u32),
}

impl Default for CourseOptions {
    /// 9 modules, 60 columns (an episode's travel at full speed), a run-up of
    /// 4, steps 1–2 high and 1–2 wide, gaps of 3–6, clearance 2–3: the
    /// shape of the report's obstacle course.
    fn default() -> CourseOptions {
        CourseOptions {
            kind: CourseKind::Steps,
            modules: 9,
            width: 60,
            run_up: 4,
            step: (1, 2),
            feature_width: (1, 2),
            gap: (3, 6),
            clearance: (2, 3),
        }
    }
}

/// Options that cannot make a course.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CourseError {
    /// A kind name that is not known.
    #[error(
        "unknown course kind `{0}` (expected one of: flat, steps, irregular, walls, overhang, ramps, mixed, reach, reach-ledge, reach-step, reach-wall, reach-flat)"
    )]
    UnknownKind(String),
    /// A reach course whose goal cannot stand where the options ask.
    #[error("{kind}: {reason}")]
    NoGoal {
        /// The reach kind.
        kind: &'static str,
        /// Why not.
        reason: String,
    },
    /// A robot of no modules.
    #[error("the robot needs at least 1 module")]
    NoModules,
    /// An empty or reversed range, or one that starts below its minimum.
    #[error(
        "{name} {low}..{high} is not a range of whole numbers from {min} up (write LOW..HIGH with {min} <= LOW <= HIGH)"
    )]
    BadRange {
        /// The option's name.
        name: &'static str,
        /// The low end given.
        low: u32,
        /// The high end given.
        high: u32,
        /// The least allowed low end.
        min: u32,
    },
    /// A feature taller than [`MAX_COURSE_HEIGHT`].
    #[error("{name} reaches {value} rows; a course is at most {MAX_COURSE_HEIGHT} rows tall")]
    TooTall {
        /// The option's name.
        name: &'static str,
        /// The height it reaches.
        value: u32,
    },
    /// A course wider than [`MAX_COURSE_WIDTH`].
    #[error("width {0} is more than the {MAX_COURSE_WIDTH} columns a course may have")]
    TooWide(u32),
    /// No column east of the robot and its run-up.
    #[error(
        "a course {width} columns wide has no room for an obstacle: the robot of {modules} modules takes {robot} columns and the run-up {run_up}, so the width must be at least {need}"
    )]
    NoRoom {
        /// The width given.
        width: u32,
        /// The robot's size.
        modules: usize,
        /// The robot's columns.
        robot: u32,
        /// The run-up given.
        run_up: u32,
        /// The least width that holds one obstacle column.
        need: u32,
    },
    /// The generated course is not a valid world (a defect: the generator's
    /// construction rules it out, and the tests check it).
    #[error("the generated course is not a valid world: {0}")]
    Invalid(String),
}

/// A generated course: its obstacles and the options and seed that made it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Course {
    /// The options.
    pub options: CourseOptions,
    /// The seed.
    pub seed: u64,
    /// Obstacle cells, sorted by `(x, y)`.
    pub obstacles: Vec<Pos>,
}

fn check_range(name: &'static str, (low, high): (u32, u32), min: u32) -> Result<(), CourseError> {
    if low < min || low > high {
        return Err(CourseError::BadRange { name, low, high, min });
    }
    Ok(())
}

impl CourseOptions {
    /// Refuses options that cannot make a course, with the reason.
    pub fn validate(&self) -> Result<(), CourseError> {
        if self.modules == 0 {
            return Err(CourseError::NoModules);
        }
        if self.width == 0 {
            return Err(CourseError::BadRange { name: "width", low: 0, high: 0, min: 1 });
        }
        if self.width > MAX_COURSE_WIDTH {
            return Err(CourseError::TooWide(self.width));
        }
        if self.kind == CourseKind::Flat {
            return Ok(());
        }
        check_range("step", self.step, 1)?;
        check_range("feature width", self.feature_width, 1)?;
        check_range("gap", self.gap, 1)?;
        check_range("clearance", self.clearance, 1)?;
        if self.step.1 > MAX_COURSE_HEIGHT {
            return Err(CourseError::TooTall { name: "step", value: self.step.1 });
        }
        if self.clearance.1 >= MAX_COURSE_HEIGHT {
            return Err(CourseError::TooTall { name: "clearance", value: self.clearance.1 + 1 });
        }
        let robot = self.robot_columns();
        let need = robot.saturating_add(self.run_up).saturating_add(1);
        if self.width < need {
            return Err(CourseError::NoRoom {
                width: self.width,
                modules: self.modules,
                robot,
                run_up: self.run_up,
                need,
            });
        }
        Ok(())
    }

    /// The columns of the default start shape of `modules` modules.
    pub fn robot_columns(&self) -> u32 {
        robot_columns(self.modules)
    }
}

/// The columns of the default start shape of `modules` modules.
fn robot_columns(modules: usize) -> u32 {
    default_dimensions(modules.max(1)).0.min(u32::MAX as usize) as u32
}

/// A uniform draw from an inclusive range.
fn draw(rng: &mut SimRng, (low, high): (u32, u32)) -> u32 {
    low + below(rng, high - low + 1)
}

/// The feature kinds of [`CourseKind::Mixed`], in draw order.
const MIXED: [CourseKind; 5] =
    [CourseKind::Steps, CourseKind::Irregular, CourseKind::Walls, CourseKind::Overhang, CourseKind::Ramps];

/// Places one feature of `kind` with its west edge at `x`; returns its width.
fn feature(kind: CourseKind, x: i32, o: &CourseOptions, rng: &mut SimRng, out: &mut Vec<Pos>) -> u32 {
    let column = |out: &mut Vec<Pos>, x: i32, h: u32| out.extend((0..h as i32).map(|y| Pos::new(x, y)));
    match kind {
        CourseKind::Flat => 0,
        CourseKind::Steps => {
            let (w, h) = (draw(rng, o.feature_width), draw(rng, o.step));
            (0..w as i32).for_each(|i| column(out, x + i, h));
            w
        }
        CourseKind::Irregular => {
            let w = draw(rng, o.feature_width);
            for i in 0..w as i32 {
                let h = draw(rng, o.step);
                column(out, x + i, h);
            }
            w
        }
        CourseKind::Walls => {
            column(out, x, o.step.1);
            1
        }
        CourseKind::Overhang => {
            let (w, c) = (draw(rng, o.feature_width), draw(rng, o.clearance));
            out.extend((0..w as i32).map(|i| Pos::new(x + i, c as i32)));
            w
        }
        CourseKind::Ramps => {
            let (w, peak) = (draw(rng, o.feature_width), draw(rng, o.step));
            let heights = (1..=peak).chain((1..peak).rev());
            let mut cx = x;
            for h in heights {
                for _ in 0..w {
                    column(out, cx, h);
                    cx += 1;
                }
            }
            (cx - x) as u32
        }
        CourseKind::Mixed => {
            let k = MIXED[below(rng, MIXED.len() as u32) as usize];
            feature(k, x, o, rng, out)
        }
    }
}

/// Generates the course of `options` for `seed`: the same options and seed
/// always give the same course, and every course is a valid world for its
/// robot (checked before it is returned).
pub fn generate_course(options: &CourseOptions, seed: u64) -> Result<Course, CourseError> {
    options.validate()?;
    let mut rng = rng_from_seed(seed);
    let mut obstacles = Vec::new();
    if options.kind != CourseKind::Flat {
        let width = options.width as i32;
        let mut x = (options.robot_columns() + options.run_up) as i32;
        while x < width {
            let w = feature(options.kind, x, options, &mut rng, &mut obstacles);
            x += w as i32 + draw(&mut rng, options.gap) as i32;
        }
        obstacles.retain(|p| p.x < width);
    }
    obstacles.sort_by_key(|p| (p.x, p.y));
    obstacles.dedup();
    let course = Course { options: *options, seed, obstacles };
    World::new(WorldConfig::default(), &course.obstacles, &course.start_cells())
        .map_err(|e| CourseError::Invalid(e.to_string()))?;
    Ok(course)
}

impl Course {
    /// The robot's start cells: the default shape at `x = 0`.
    pub fn start_cells(&self) -> Vec<Pos> {
        default_shape(self.options.modules, Pos::new(0, 0))
    }

    /// The command line that makes this course again.
    pub fn command(&self) -> String {
        let o = &self.options;
        let mut s = format!(
            "modlearn course --kind {} --seed {} --modules {} --width {}",
            o.kind, self.seed, o.modules, o.width
        );
        if o.kind != CourseKind::Flat {
            s += &format!(
                " --run-up {} --min-step {} --max-step {} --feature-width {}..{} --gap {}..{} --clearance {}..{}",
                o.run_up,
                o.step.0,
                o.step.1,
                o.feature_width.0,
                o.feature_width.1,
                o.gap.0,
                o.gap.1,
                o.clearance.0,
                o.clearance.1
            );
        }
        s
    }

    /// The course as scenario text: a comment with [`Course::command`], the
    /// header `modules = N`, and the map (no `observation` header, so that a
    /// family of courses and flat ground agrees on one encoding).
    pub fn to_scenario(&self) -> String {
        let width = self.options.width as usize;
        let height = self.obstacles.iter().map(|p| p.y + 1).max().unwrap_or(1) as usize;
        let mut rows = vec![vec![b'.'; width]; height];
        for p in &self.obstacles {
            rows[height - 1 - p.y as usize][p.x as usize] = b'#';
        }
        let mut text = format!(
            "// A generated {} course: {}\n// Made by: {}\nmodules = {}\n",
            self.options.kind,
            self.describe(),
            self.command(),
            self.options.modules
        );
        for row in rows {
            text.push_str(std::str::from_utf8(&row).expect("ASCII"));
            text.push('\n');
        }
        text
    }

    fn describe(&self) -> String {
        if self.obstacles.is_empty() {
            return "flat ground, no obstacles".to_string();
        }
        let top = self.obstacles.iter().map(|p| p.y + 1).max().unwrap_or(0);
        format!("{} obstacle cells, at most {} rows high", self.obstacles.len(), top)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_feature_starts_after_the_run_up() {
        for kind in CourseKind::ALL.into_iter().filter(|k| *k != CourseKind::Flat) {
            let o = CourseOptions { kind, ..CourseOptions::default() };
            let c = generate_course(&o, 3).unwrap();
            let first = c.obstacles.iter().map(|p| p.x).min().unwrap();
            assert_eq!(first, 3 + 4, "{kind}");
        }
    }
}
