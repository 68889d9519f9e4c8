//! `modlearn course`: generated obstacle courses as scenario files, for world
//! families (the generator is `modlearn_sim::generate_course`).

use crate::output::write_atomic;
use crate::train::{Seeds, parse_seeds};
use anyhow::{Context, Result};
use clap::Args;
use modlearn_sim::{CourseKind, CourseOptions, generate_course};
use std::path::PathBuf;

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
    /// peak and down), mixed (each feature one of the five)
    #[arg(long, default_value_t = defaults().kind, value_parser = |s: &str| s.parse::<CourseKind>().map_err(|e| e.to_string()))]
    pub kind: CourseKind,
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
    /// Output file (one seed) or folder (--seeds) [default: print the course]
    #[arg(long, value_name = "FILE|DIR")]
    pub out: Option<PathBuf>,
}

impl CourseArgs {
    fn options(&self) -> CourseOptions {
        CourseOptions {
            kind: self.kind,
            modules: self.modules,
            width: self.width,
            run_up: self.run_up,
            step: (self.min_step, self.max_step),
            feature_width: (self.feature_width.0, self.feature_width.1),
            gap: (self.gap.0, self.gap.1),
            clearance: (self.clearance.0, self.clearance.1),
        }
    }
}

pub fn main(args: CourseArgs) -> Result<()> {
    let options = args.options();
    options.validate().context("cannot make this course")?;
    let Some(Seeds(seeds)) = &args.seeds else {
        let course = generate_course(&options, args.seed)?;
        match &args.out {
            Some(path) => {
                write_atomic(path, course.to_scenario().as_bytes())?;
                eprintln!("wrote {} ({} obstacle cells)", path.display(), course.obstacles.len());
            }
            None => print!("{}", course.to_scenario()),
        }
        return Ok(());
    };
    let dir = args.out.as_ref().context("--seeds writes one file per seed: give the folder with --out DIR")?;
    anyhow::ensure!(!dir.is_file(), "--out {} is a file; with --seeds it must be a folder", dir.display());
    for &seed in seeds {
        let course = generate_course(&options, seed)?;
        write_atomic(&dir.join(format!("{}-{seed:03}.txt", options.kind)), course.to_scenario().as_bytes())?;
    }
    eprintln!("wrote {} {} courses into {}", seeds.len(), options.kind, dir.display());
    Ok(())
}
