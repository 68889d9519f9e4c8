//! `modlearn course`: generated obstacle courses as scenario files, for world
//! families (the generators are `modlearn_sim::generate_course` and, for
//! the `reach` task's kinds, `modlearn_sim::generate_reach_course`).

use crate::output::write_atomic;
use crate::train::{Seeds, parse_seeds};
use anyhow::{Context, Result};
use clap::Args;
use modlearn_sim::{CourseKind, CourseOptions, ReachKind, ReachOptions, generate_course, generate_reach_course};
use std::path::PathBuf;

/// A course kind: terrain for walking east, or a goal for the `reach` task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Terrain (`flat`, `steps`, …, `mixed`).
    Terrain(CourseKind),
    /// A reach course (`reach`, `reach-ledge`, …).
    Reach(ReachKind),
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Kind::Terrain(k) => k.fmt(f),
            Kind::Reach(k) => k.fmt(f),
        }
    }
}

fn parse_kind(s: &str) -> Result<Kind, String> {
    // Either family's names; unknown, the message lists both.
    s.parse::<CourseKind>()
        .map(Kind::Terrain)
        .or_else(|e| s.parse::<ReachKind>().map(Kind::Reach).map_err(|_| e.to_string()))
}

/// An inclusive range `A..B` (or one number `A`, meaning `A..A`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Span(pub u32, pub u32);

impl std::fmt::Display for Span {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.0, self.1)
    }
}

pub fn parse_span(s: &str) -> Result<Span, String> {
    let bad = || format!("`{s}` is not a range (write A..B, inclusive, or one number)");
    let n = |x: &str| x.trim().parse::<u32>().map_err(|_| bad());
    match s.split_once("..") {
        Some((a, b)) => Ok(Span(n(a)?, n(b.strip_prefix('=').unwrap_or(b))?)),
        None => {
            let v = n(s)?;
            Ok(Span(v, v))
        }
    }
}

fn defaults() -> CourseOptions {
    CourseOptions::default()
}

/// Flags of `modlearn course`. Every course is a valid scenario: the robot
/// (header `modules = N`, default shape at x = 0) never overlaps an obstacle,
/// and options that cannot make a course are refused with the reason. The
/// file's first lines say how it was made (docs/families.md).
#[derive(Args, Debug)]
pub struct CourseArgs {
    /// What the course is made of: flat (no obstacles), steps (blocks of one
    /// height), irregular (blocks whose columns each have their own height),
    /// walls (one column, --max-step high), overhang (roofs one row thick
    /// floating --clearance rows above the ground), ramps (staircases up to a
    /// peak and down), mixed (each feature one of the five); and for the reach
    /// task, a goal: reach (each seed one of the four that follow), reach-ledge (the
    /// goal on a floating platform), reach-step (on top of a rise), reach-wall
    /// (on the ground behind a low wall), reach-flat (on flat ground)
    #[arg(long, default_value_t = Kind::Terrain(defaults().kind), value_parser = parse_kind)]
    pub kind: Kind,
    /// Seed: the same options and seed always make the same course
    #[arg(long, default_value_t = 1, conflicts_with = "seeds")]
    pub seed: u64,
    /// Several courses, one per seed (`1..20` inclusive, or `1,5,9`); --out is
    /// then a folder, and each file is named KIND-SEED.txt
    #[arg(long, value_parser = parse_seeds)]
    pub seeds: Option<Seeds>,
    /// The robot's size N (the header `modules = N`)
    #[arg(long, short = 'n', default_value_t = defaults().modules)]
    pub modules: usize,
    /// Map columns, x = 0 .. W (east of it the ground is flat); 60 covers an
    /// episode of 50 turns at full speed
    #[arg(long, default_value_t = defaults().width)]
    pub width: u32,
    /// Empty columns between the robot's east edge and the first feature
    #[arg(long, default_value_t = defaults().run_up)]
    pub run_up: u32,
    /// Lowest step, irregular column and ramp peak, in rows
    #[arg(long, default_value_t = defaults().step.0)]
    pub min_step: u32,
    /// Highest step, irregular column and ramp peak, in rows (and the height of walls)
    #[arg(long, default_value_t = defaults().step.1)]
    pub max_step: u32,
    /// Widths of steps, irregular blocks, roofs and stairs: A..B, inclusive
    #[arg(long, value_name = "A..B", default_value_t = Span(defaults().feature_width.0, defaults().feature_width.1), value_parser = parse_span)]
    pub feature_width: Span,
    /// Empty columns between features: A..B, inclusive
    #[arg(long, value_name = "A..B", default_value_t = Span(defaults().gap.0, defaults().gap.1), value_parser = parse_span)]
    pub gap: Span,
    /// Empty rows under an overhang's roof: A..B, inclusive
    #[arg(long, value_name = "A..B", default_value_t = Span(defaults().clearance.0, defaults().clearance.1), value_parser = parse_span)]
    pub clearance: Span,
    /// Reach kinds: the episode length, the header `turns = T` [default: 80]
    #[arg(long, value_name = "T")]
    pub turns: Option<u32>,
    /// Reach kinds: columns from the robot's east edge to the goal, A..B [default: 8..15]
    #[arg(long, value_name = "A..B", value_parser = parse_span)]
    pub goal_east: Option<Span>,
    /// Reach kinds: the goal's row, rows above the ground (0: on the ground), A..B;
    /// ledge and step goals stand 1 row up or more, wall and flat goals on the ground [default: 0..3]
    #[arg(long, value_name = "A..B", value_parser = parse_span)]
    pub goal_up: Option<Span>,
    /// reach and reach-wall: heights of the wall in front of the goal, A..B [default: 1..2]
    #[arg(long, value_name = "A..B", value_parser = parse_span)]
    pub wall_height: Option<Span>,
    /// Output file (one seed) or folder (--seeds) [default: print the course]
    #[arg(long, value_name = "FILE|DIR")]
    pub out: Option<PathBuf>,
}

impl CourseArgs {
    fn options(&self, kind: CourseKind) -> CourseOptions {
        CourseOptions {
            kind,
            modules: self.modules,
            width: self.width,
            run_up: self.run_up,
            step: (self.min_step, self.max_step),
            feature_width: (self.feature_width.0, self.feature_width.1),
            gap: (self.gap.0, self.gap.1),
            clearance: (self.clearance.0, self.clearance.1),
        }
    }

    /// The options of a reach course; terrain options other than their
    /// defaults are refused (a reach course has no use for them).
    fn reach_options(&self, kind: ReachKind) -> Result<ReachOptions> {
        let (t, d) = (self.options(defaults().kind), defaults());
        let unused = [
            ("--width", t.width != d.width),
            ("--run-up", t.run_up != d.run_up),
            ("--min-step/--max-step", t.step != d.step),
            ("--feature-width", t.feature_width != d.feature_width),
            ("--gap", t.gap != d.gap),
            ("--clearance", t.clearance != d.clearance),
        ];
        if let Some((flag, _)) = unused.iter().find(|u| u.1) {
            anyhow::bail!(
                "{flag} shapes terrain courses; a {kind} course is set by --goal-east, --goal-up, --wall-height and --turns (the map ends 3 columns east of the goal)"
            );
        }
        let r = ReachOptions::default();
        let span = |s: Option<Span>, d: (u32, u32)| s.map_or(d, |s| (s.0, s.1));
        Ok(ReachOptions {
            kind,
            modules: self.modules,
            turns: self.turns.unwrap_or(r.turns),
            east: span(self.goal_east, r.east),
            up: span(self.goal_up, r.up),
            wall: span(self.wall_height, r.wall),
        })
    }
}

/// A course's scenario text and what to say about it once written.
type Made = (String, String);

pub fn main(args: CourseArgs) -> Result<()> {
    let make: Box<dyn Fn(u64) -> Result<Made>> = match args.kind {
        Kind::Terrain(kind) => {
            let reach_only = [
                ("--turns", args.turns.is_some()),
                ("--goal-east", args.goal_east.is_some()),
                ("--goal-up", args.goal_up.is_some()),
                ("--wall-height", args.wall_height.is_some()),
            ];
            if let Some((flag, _)) = reach_only.iter().find(|u| u.1) {
                anyhow::bail!(
                    "{flag} is for reach courses (--kind reach, reach-ledge, reach-step, reach-wall, reach-flat), not {kind}"
                );
            }
            let options = args.options(kind);
            options.validate().context("cannot make this course")?;
            Box::new(move |seed| {
                let course = generate_course(&options, seed)?;
                Ok((course.to_scenario(), format!("{} obstacle cells", course.obstacles.len())))
            })
        }
        Kind::Reach(kind) => {
            let options = args.reach_options(kind)?;
            options.validate().context("cannot make this course")?;
            Box::new(move |seed| {
                let course = generate_reach_course(&options, seed)?;
                Ok((course.to_scenario(), format!("the goal at {}, {}", course.goal, course.kind)))
            })
        }
    };
    let Some(Seeds(seeds)) = &args.seeds else {
        let (text, what) = make(args.seed)?;
        match &args.out {
            Some(path) => {
                write_atomic(path, text.as_bytes())?;
                eprintln!("wrote {} ({what})", path.display());
            }
            None => print!("{text}"),
        }
        return Ok(());
    };
    let dir = args.out.as_ref().context("--seeds writes one file per seed: give the folder with --out DIR")?;
    anyhow::ensure!(!dir.is_file(), "--out {} is a file; with --seeds it must be a folder", dir.display());
    for &seed in seeds {
        let (text, _) = make(seed)?;
        write_atomic(&dir.join(format!("{}-{seed:03}.txt", args.kind)), text.as_bytes())?;
    }
    eprintln!("wrote {} {} courses into {}", seeds.len(), args.kind, dir.display());
    Ok(())
}
