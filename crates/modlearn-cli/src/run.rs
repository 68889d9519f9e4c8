//! `modlearn run`: episodes of a controller, and their reward.

use crate::output::write_atomic;
use anyhow::Result;
use clap::Args;
use modlearn_run::{
    RunRecord, WorldOptions, check_items, check_trace, controller, family_json, family_rows, family_text,
    rules_world_defaults, run_episodes,
};
use std::path::PathBuf;

/// Flags of `modlearn run`. With a world family (`--scenario` repeated or a
/// folder, `--modules A..B` or `A,B,C`) it prints one row per world and the
/// mean over the worlds; each world is run from `--seed` afresh.
#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub world: WorldOptions,
    /// Number of episodes K
    #[arg(long, short = 'k', default_value_t = 1000, allow_negative_numbers = true, value_parser = parse_episodes)]
    pub episodes: usize,
    /// Seed of the run's one random number generator
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Controller: random (uniform over the 9 actions), hand-fast (fastest
    /// hand-designed gait), hand-shape (shape-keeping gait), rules:FILE (a
    /// rule file, docs/rules.md), policy:FILE (a learned policy, sampled),
    /// greedy:FILE (a learned policy, argmax)
    #[arg(long, default_value = "random")]
    pub controller: String,
    /// Write the first episode's trace (SPEC section 11, JSON Lines) to FILE
    #[arg(long, value_name = "FILE")]
    pub trace: Option<PathBuf>,
    /// Print the result as one JSON object
    #[arg(long)]
    pub json: bool,
}

/// A number of episodes (negative numbers reach this check, not the flag parser).
pub fn parse_episodes(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(0) | Err(_) => Err(format!("`{s}` is not a number of episodes (a whole number from 1)")),
        Ok(k) => Ok(k),
    }
}

/// Prints one world's record, as text or JSON.
pub fn print_record(record: &RunRecord, world: Option<&str>, json: bool) {
    if json {
        println!("{}", record.to_json());
    } else {
        println!("{}", record.text(world));
    }
}

pub fn main(args: RunArgs) -> Result<()> {
    let mut world_args = args.world.clone();
    rules_world_defaults(&args.controller, &mut world_args)?;
    if world_args.is_family() {
        anyhow::ensure!(args.trace.is_none(), "--trace writes one episode of one world; it takes no world family");
        let members = world_args.resolve_family()?;
        check_items("episodes' rewards", args.episodes as u64, 8)?;
        let rows = family_rows(&members, args.episodes, args.seed, |w| controller(&args.controller, w))?;
        let config = &members[0].resolved.config;
        if args.json {
            println!("{}", family_json(&rows, config, &args.controller, args.seed, args.episodes));
        } else {
            print!("{}", family_text(&rows, config, &args.controller, args.seed, args.episodes));
        }
        return Ok(());
    }
    let resolved = world_args.resolve()?;
    let mut world = resolved.world()?;
    check_items("episodes' rewards", args.episodes as u64, 8)?;
    if args.trace.is_some() {
        check_trace(&world)?;
    }
    let mut ctrl = controller(&args.controller, &world)?;
    let run = run_episodes(&mut world, ctrl.as_mut(), args.episodes, args.seed, args.trace.is_some(), None)?;
    if let (Some(path), Some(bytes)) = (&args.trace, &run.trace) {
        write_atomic(path, bytes)?;
    }
    let record = RunRecord::of(&resolved.config, world.len(), &args.controller, args.seed, &run);
    print_record(&record, world_args.scenario.first().map(|p| p.to_str().unwrap_or("the scenario")), args.json);
    Ok(())
}
