//! Reach courses (`modlearn course --kind reach…`): a `reach` scenario
//! (SPEC v3 section 13) whose goal is drawn per seed, east of the default
//! start shape, on flat ground or past an obstacle.
//!
//! The goal stands `east` columns east of the robot's east edge (its column
//! is `robot columns − 1 + east`) and `up` rows above the ground (its row is
//! `up`; 0 is on the ground). Where it is (each number drawn uniformly from
//! its range):
//! - **ledge**: on a platform one row thick at row `up − 1` (so `up ≥ 1`),
//!   floating with empty rows under it, from 0–2 columns west of the goal
//!   to 0–2 columns east of it;
//! - **step**: on top of a rise of `up` rows (so `up ≥ 1`) that starts 0–2
//!   columns west of the goal and runs to the map's east edge;
//! - **wall**: on the ground (`up = 0`), 1–3 columns behind a wall one
//!   column thick and `wall` rows high;
//! - **flat**: on the ground (`up = 0`), nothing in the way;
//! - **mixed** (`reach`): each seed one of the four (those the ranges allow).
//!
//! Every obstacle keeps one empty column between itself and the robot, the
//! map ends three columns east of the goal, and every course is checked
//! before it is returned: the goal is not in an obstacle, and a breadth-first
//! search over the cells that are not obstacles or ground reaches it from
//! the robot under the 4-neighbour connectivity (so under the 8-neighbour
//! one too). The header says `task = reach`, `turns = T` and `modules = N`.
//!
//! ```
//! use modlearn_sim::{ReachKind, ReachOptions, Scenario, generate_reach_course};
//!
//! let options = ReachOptions { kind: ReachKind::Step, ..ReachOptions::default() };
//! let course = generate_reach_course(&options, 7)?;
//! assert_eq!(course, generate_reach_course(&options, 7)?, "deterministic per seed");
//! let sc = Scenario::parse("reach-step-7.txt", &course.to_scenario()).expect("a valid scenario");
//! assert_eq!(sc.goal, Some(course.goal));
//! assert!((1..=3).contains(&course.goal.y), "on a step 1 to 3 rows high");
//! # Ok::<(), modlearn_sim::CourseError>(())
//! ```

use super::{CourseError, MAX_COURSE_HEIGHT, MAX_COURSE_WIDTH, check_range, draw, robot_columns};
use crate::config::WorldConfig;
use crate::distance::StepDistances;
use crate::geometry::Pos;
use crate::motion::MotionModel;
use crate::named_enum;
use crate::random::{below, rng_from_seed};
use crate::shape::default_shape;
use crate::task::{TaskCells, TaskKind};
use crate::world::World;

/// Where a reach course puts its goal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ReachKind {
    /// Each seed one of ledge, step, wall and flat (`reach`).
    #[default]
    Mixed,
    /// On a platform floating `up − 1` rows above the ground (`reach-ledge`).
    Ledge,
    /// On top of a rise `up` rows high (`reach-step`).
    Step,
    /// On the ground behind a low wall (`reach-wall`).
    Wall,
    /// On flat ground (`reach-flat`).
    Flat,
}

named_enum!(ReachKind, "reach course kind", {
    Mixed => "reach", Ledge => "reach-ledge", Step => "reach-step", Wall => "reach-wall", Flat => "reach-flat"
});

impl ReachKind {
    /// The kinds a mixed course draws from, in draw order.
    const DRAWN: [ReachKind; 4] = [ReachKind::Ledge, ReachKind::Step, ReachKind::Wall, ReachKind::Flat];

    /// What the goal stands on, for messages and the file's comment.
    fn what(self) -> &'static str {
        match self {
            ReachKind::Mixed => "a ledge, a step, behind a wall or on flat ground",
            ReachKind::Ledge => "a ledge",
            ReachKind::Step => "a step",
            ReachKind::Wall => "the ground behind a wall",
            ReachKind::Flat => "flat ground",
        }
    }

    /// The rows the goal may stand at, and the fewest columns east.
    fn allows(self) -> (Range, u32) {
        match self {
            ReachKind::Ledge | ReachKind::Step => ((1, u32::MAX), 2),
            ReachKind::Wall => ((0, 0), 3),
            ReachKind::Flat | ReachKind::Mixed => ((0, 0), 1),
        }
    }
}

/// The options of a reach course; ranges are inclusive `(low, high)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ReachOptions {
    /// Where the goal is.
    pub kind: ReachKind,
    /// The robot's size `N` (the header `modules = N`).
    pub modules: usize,
    /// The episode length (the header `turns = T`).
    pub turns: u32,
    /// Columns from the robot's east edge to the goal.
    pub east: (u32, u32),
    /// The goal's row: rows above the ground (0 on the ground).
    pub up: (u32, u32),
    /// Heights of the walls in front of `wall` goals.
    pub wall: (u32, u32),
}

impl Default for ReachOptions {
    /// Issue 23's target for 9 modules and T = 80: the goal 8–15 columns
    /// east and 0–3 rows up, walls 1–2 rows high.
    fn default() -> ReachOptions {
        ReachOptions { kind: ReachKind::Mixed, modules: 9, turns: 80, east: (8, 15), up: (0, 3), wall: (1, 2) }
    }
}

/// A generated reach course.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReachCourse {
    /// The options.
    pub options: ReachOptions,
    /// The seed.
    pub seed: u64,
    /// Where this seed put the goal (never [`ReachKind::Mixed`]).
    pub kind: ReachKind,
    /// The goal cell.
    pub goal: Pos,
    /// Obstacle cells, sorted by `(x, y)`.
    pub obstacles: Vec<Pos>,
}

/// An inclusive range `(low, high)`.
type Range = (u32, u32);

/// `range ∩ allowed`, if not empty.
fn within((low, high): Range, (a, b): Range) -> Option<Range> {
    let (l, h) = (low.max(a), high.min(b));
    (l <= h).then_some((l, h))
}

impl ReachOptions {
    /// The ranges of `east` and `up` that `kind` can use, or why it can use none.
    fn ranges(&self, kind: ReachKind) -> Result<(Range, Range), CourseError> {
        let (rows, min_east) = kind.allows();
        let no = |reason: String| CourseError::NoGoal { kind: kind.name(), reason };
        let up = within(self.up, rows).ok_or_else(|| {
            let (a, b) = self.up;
            no(match rows.0 {
                0 => format!("the goal stands on the ground (0 rows up), which --goal-up {a}..{b} leaves out"),
                _ => format!("the goal stands at least 1 row up, which --goal-up {a}..{b} leaves out"),
            })
        })?;
        let east = within(self.east, (min_east, u32::MAX)).ok_or_else(|| {
            no(format!(
                "the goal needs at least {min_east} columns east of the robot (an empty column, then the obstacle), which --goal-east {}..{} leaves out",
                self.east.0, self.east.1
            ))
        })?;
        Ok((east, up))
    }

    /// The kinds a seed may draw: the kind itself, or for mixed every kind
    /// the ranges allow.
    fn kinds(&self) -> Result<Vec<ReachKind>, CourseError> {
        if self.kind != ReachKind::Mixed {
            self.ranges(self.kind)?;
            return Ok(vec![self.kind]);
        }
        let kinds: Vec<ReachKind> = ReachKind::DRAWN.into_iter().filter(|&k| self.ranges(k).is_ok()).collect();
        if kinds.is_empty() {
            return Err(CourseError::NoGoal {
                kind: ReachKind::Mixed.name(),
                reason: "no goal fits the ranges (flat and wall goals stand on the ground, ledges and steps 1 row up or more)"
                    .into(),
            });
        }
        Ok(kinds)
    }

    /// Refuses options that cannot make a course, with the reason.
    pub fn validate(&self) -> Result<(), CourseError> {
        if self.modules == 0 {
            return Err(CourseError::NoModules);
        }
        if self.turns == 0 {
            return Err(CourseError::BadRange { name: "turns", low: 0, high: 0, min: 1 });
        }
        check_range("goal east", self.east, 1)?;
        check_range("goal up", self.up, 0)?;
        check_range("wall height", self.wall, 1)?;
        if self.up.1 >= MAX_COURSE_HEIGHT || self.wall.1 > MAX_COURSE_HEIGHT {
            return Err(CourseError::TooTall { name: "goal up or wall height", value: self.up.1.max(self.wall.1) });
        }
        let width = self.robot_columns() as u64 + self.east.1 as u64 + 3;
        if width > MAX_COURSE_WIDTH as u64 {
            return Err(CourseError::TooWide(width.min(u32::MAX as u64) as u32));
        }
        self.kinds().map(|_| ())
    }

    /// The columns of the default start shape of `modules` modules.
    pub fn robot_columns(&self) -> u32 {
        robot_columns(self.modules)
    }
}

/// Generates the reach course of `options` for `seed`: the same options and
/// seed always give the same course, and every course's goal is reachable
/// (checked before it is returned).
pub fn generate_reach_course(options: &ReachOptions, seed: u64) -> Result<ReachCourse, CourseError> {
    options.validate()?;
    let kinds = options.kinds()?;
    let mut rng = rng_from_seed(seed);
    let kind = if kinds.len() == 1 { kinds[0] } else { kinds[below(&mut rng, kinds.len() as u32) as usize] };
    let (east, up) = options.ranges(kind)?;
    let (east, up) = (draw(&mut rng, east), draw(&mut rng, up));
    let robot_east = options.robot_columns() as i32 - 1;
    let goal = Pos::new(robot_east + east as i32, up as i32);
    let map_east = goal.x + 3;
    // How far west of the goal an obstacle may start, keeping an empty column after the robot.
    let room = (east as i32 - 2).max(0);
    let mut obstacles = Vec::new();
    match kind {
        ReachKind::Ledge => {
            let (west, beyond) = (draw(&mut rng, (0, room.min(2) as u32)), draw(&mut rng, (0, 2)));
            obstacles.extend((goal.x - west as i32..=goal.x + beyond as i32).map(|x| Pos::new(x, goal.y - 1)));
        }
        ReachKind::Step => {
            let west = draw(&mut rng, (0, room.min(2) as u32));
            for x in goal.x - west as i32..=map_east {
                obstacles.extend((0..goal.y).map(|y| Pos::new(x, y)));
            }
        }
        ReachKind::Wall => {
            let (behind, height) = (draw(&mut rng, (1, room.min(3) as u32)), draw(&mut rng, options.wall));
            obstacles.extend((0..height as i32).map(|y| Pos::new(goal.x - behind as i32, y)));
        }
        ReachKind::Flat | ReachKind::Mixed => {}
    }
    obstacles.sort_by_key(|p| (p.x, p.y));
    let course = ReachCourse { options: *options, seed, kind, goal, obstacles };
    course.check()?;
    Ok(course)
}

impl ReachCourse {
    /// The robot's start cells: the default shape at `x = 0`.
    pub fn start_cells(&self) -> Vec<Pos> {
        default_shape(self.options.modules, Pos::new(0, 0))
    }

    /// The goal's columns east of the robot's east edge.
    pub fn east(&self) -> u32 {
        (self.goal.x - (self.options.robot_columns() as i32 - 1)) as u32
    }

    /// Builds the world and searches a path from the robot to the goal.
    fn check(&self) -> Result<(), CourseError> {
        let invalid = |e: String| CourseError::Invalid(format!("{} seed {}: {e}", self.options.kind, self.seed));
        let config = WorldConfig { task: TaskKind::Reach, turns: self.options.turns, ..WorldConfig::default() };
        let cells = TaskCells { goal: Some(self.goal), targets: Vec::new() };
        let start = self.start_cells();
        World::with_task(config, &self.obstacles, &cells, &start).map_err(|e| invalid(e.to_string()))?;
        let field = StepDistances::new(MotionModel::Sliding, &self.obstacles, &[self.goal], &start);
        if field.nearest(&start).is_none() {
            return Err(invalid(format!("the goal {} is walled off from the robot", self.goal)));
        }
        Ok(())
    }

    /// The command line that makes this course again.
    pub fn command(&self) -> String {
        let o = &self.options;
        let mut s = format!(
            "modlearn course --kind {} --seed {} --modules {} --turns {} --goal-east {}..{} --goal-up {}..{}",
            o.kind, self.seed, o.modules, o.turns, o.east.0, o.east.1, o.up.0, o.up.1
        );
        if matches!(o.kind, ReachKind::Mixed | ReachKind::Wall) {
            s += &format!(" --wall-height {}..{}", o.wall.0, o.wall.1);
        }
        s
    }

    /// The course as scenario text: comments with what it is and
    /// [`ReachCourse::command`], the header `task = reach`, `turns = T`,
    /// `modules = N`, and the map (`*` the goal, `#` obstacles), which ends
    /// three columns east of the goal.
    pub fn to_scenario(&self) -> String {
        let width = (self.goal.x + 4) as usize;
        let top = self.obstacles.iter().map(|p| p.y).chain([self.goal.y]).max().unwrap_or(0);
        let height = top as usize + 2;
        let mut rows = vec![vec![b'.'; width]; height];
        let mut put = |p: Pos, c: u8| rows[height - 1 - p.y as usize][p.x as usize] = c;
        self.obstacles.iter().for_each(|&p| put(p, b'#'));
        put(self.goal, b'*');
        let wall = match self.kind {
            ReachKind::Wall => {
                let rows = self.obstacles.len();
                format!(" ({rows} row{} high)", if rows == 1 { "" } else { "s" })
            }
            _ => String::new(),
        };
        let mut text = format!(
            "// A generated {} course: the goal {} columns east of the robot and {} up, on {}{wall}\n// Made by: {}\ntask = reach\nturns = {}\nmodules = {}\n",
            self.options.kind,
            self.east(),
            if self.goal.y == 1 { "1 row".to_string() } else { format!("{} rows", self.goal.y) },
            self.kind.what(),
            self.command(),
            self.options.turns,
            self.options.modules
        );
        for row in rows {
            text.push_str(std::str::from_utf8(&row).expect("ASCII"));
            text.push('\n');
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    /// Every check of one course: its text parses back to a reach world
    /// with its goal, the goal is reachable under both models, and the
    /// goal and obstacles are where the options ask.
    fn check_course(o: &ReachOptions, seed: u64) -> ReachCourse {
        let c = generate_reach_course(o, seed).unwrap_or_else(|e| panic!("{} seed {seed}: {e}", o.kind));
        assert_eq!(c, generate_reach_course(o, seed).unwrap(), "deterministic per seed");
        let name = format!("{}-{seed}.txt", o.kind);
        let sc = Scenario::parse(&name, &c.to_scenario()).unwrap_or_else(|e| panic!("{e}\n{}", c.to_scenario()));
        assert_eq!((sc.task, sc.turns, sc.goal), (Some(TaskKind::Reach), Some(o.turns), Some(c.goal)));
        let mut obstacles = sc.obstacles.clone();
        obstacles.sort_by_key(|p| (p.x, p.y));
        assert_eq!(obstacles, c.obstacles);
        for motion in [MotionModel::Free, MotionModel::Sliding] {
            let config = WorldConfig { motion, task: TaskKind::Reach, turns: o.turns, ..WorldConfig::default() };
            let cells = TaskCells { goal: sc.goal, targets: sc.targets.clone() };
            let world = World::with_task(config, &sc.obstacles, &cells, &sc.modules).unwrap();
            let field = StepDistances::new(motion, &sc.obstacles, &[c.goal], &sc.modules);
            let d = field.nearest(&sc.modules).unwrap_or_else(|| panic!("{name}: the goal is walled off"));
            assert_eq!(world.goal_distance(), Some(d as i64), "{name} {motion}: the world's own field agrees");
        }
        assert!((o.east.0..=o.east.1).contains(&c.east()), "{name}: east {}", c.east());
        assert!((o.up.0..=o.up.1).contains(&(c.goal.y as u32)), "{name}: up {}", c.goal.y);
        let robot_east = o.robot_columns() as i32 - 1;
        assert!(c.obstacles.iter().all(|p| p.x >= robot_east + 2), "{name}: an empty column after the robot");
        let below_goal = c.obstacles.contains(&Pos::new(c.goal.x, c.goal.y - 1));
        match c.kind {
            ReachKind::Ledge => {
                assert!(c.goal.y >= 1 && below_goal && c.obstacles.iter().all(|p| p.y == c.goal.y - 1), "{name}")
            }
            ReachKind::Step => {
                assert!(c.goal.y >= 1 && (0..c.goal.y).all(|y| c.obstacles.contains(&Pos::new(c.goal.x, y))))
            }
            ReachKind::Wall => {
                let h = c.obstacles.len() as u32;
                assert!(c.goal.y == 0 && (o.wall.0..=o.wall.1).contains(&h), "{name}: a wall {h} high");
                assert!(c.obstacles.iter().all(|p| p.x == c.obstacles[0].x && p.x < c.goal.x && p.x >= c.goal.x - 3));
            }
            ReachKind::Flat => assert!(c.goal.y == 0 && c.obstacles.is_empty()),
            ReachKind::Mixed => panic!("a course is of one kind"),
        }
        c
    }

    #[test]
    fn every_reach_course_parses_builds_and_reaches_its_goal_within_the_ranges() {
        let mut drawn = Vec::new();
        for &kind in ReachKind::ALL {
            for seed in 1..=30 {
                let c = check_course(&ReachOptions { kind, ..ReachOptions::default() }, seed);
                if kind == ReachKind::Mixed && seed <= 20 {
                    drawn.push(c.kind);
                }
            }
        }
        for kind in ReachKind::DRAWN {
            assert!(drawn.contains(&kind), "seeds 1..20 of `reach` draw {kind} too");
        }
        // Other sizes and ranges.
        for (modules, east, up) in
            [(4, (3, 4), (0, 1)), (25, (2, 20), (2, 5)), (1, (3, 3), (0, 0)), (9, (8, 15), (1, 3))]
        {
            for &kind in ReachKind::ALL {
                let o = ReachOptions { kind, modules, east, up, turns: 50, ..ReachOptions::default() };
                if o.validate().is_ok() {
                    (1..=10).for_each(|seed| drop(check_course(&o, seed)));
                }
            }
        }
    }

    #[test]
    fn options_that_cannot_place_a_goal_are_refused_with_the_reason() {
        let refused = |kind, east, up| {
            let o = ReachOptions { kind, east, up, ..ReachOptions::default() };
            generate_reach_course(&o, 1).unwrap_err().to_string()
        };
        assert_eq!(
            refused(ReachKind::Step, (8, 15), (0, 0)),
            "reach-step: the goal stands at least 1 row up, which --goal-up 0..0 leaves out"
        );
        assert!(refused(ReachKind::Wall, (8, 15), (1, 3)).contains("on the ground (0 rows up)"));
        assert!(refused(ReachKind::Wall, (1, 2), (0, 3)).contains("at least 3 columns east"));
        assert!(refused(ReachKind::Ledge, (5, 3), (0, 3)).contains("goal east 5..3 is not a range"));
        assert!(refused(ReachKind::Flat, (0, 3), (0, 3)).contains("goal east 0..3"));
        // A mixed course draws only what the ranges allow.
        let o = ReachOptions { up: (2, 3), ..ReachOptions::default() };
        assert!(
            (1..=20).all(|s| matches!(generate_reach_course(&o, s).unwrap().kind, ReachKind::Ledge | ReachKind::Step))
        );
        assert!("reach-cliff".parse::<ReachKind>().unwrap_err().to_string().contains("reach-ledge, reach-step"));
    }
}
