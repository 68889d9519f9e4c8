//! `modlearn run`: episodes of a controller, and their reward.

use crate::limits;
use crate::output::{mean_std, write_atomic};
use crate::policy::{CONTROLLERS, controller, rules_world_defaults};
use crate::setup::Resolved;
use crate::setup::WorldArgs;
use anyhow::{Context, Result};
use clap::Args;
use modlearn_sim::{TraceWriter, percent_of_t, rng_from_seed};
use std::path::PathBuf;

/// Flags of `modlearn run`. With a world family (`--scenario` repeated or a
/// folder, `--modules A..B` or `A,B,C`) it prints one row per world and the
/// mean over the worlds; each world is run from `--seed` afresh.
#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub world: WorldArgs,
    /// Number of episodes K
    #[arg(long, short = 'k', default_value_t = 1000)]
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

pub fn main(args: RunArgs) -> Result<()> {
    anyhow::ensure!(args.episodes > 0, "--episodes must be at least 1");
    let mut world_args = args.world.clone();
    rules_world_defaults(&args.controller, &mut world_args)?;
    if world_args.is_family() {
        anyhow::ensure!(args.trace.is_none(), "--trace writes one episode of one world; it takes no world family");
        let members = world_args.resolve_family()?;
        limits::check_items("episodes' rewards", args.episodes as u64, 8)?;
        let rows = crate::per_world::evaluate(&members, args.episodes, args.seed, |w| controller(&args.controller, w))?;
        crate::per_world::print(
            &rows,
            &members[0].resolved.config,
            &args.controller,
            args.seed,
            args.episodes,
            args.json,
        );
        return Ok(());
    }
    let resolved = world_args.resolve()?;
    let mut world = resolved.world()?;
    limits::check_items("episodes' rewards", args.episodes as u64, 8)?;
    if args.trace.is_some() {
        limits::check_trace(&world)?;
    }
    let mut ctrl = controller(&args.controller, &world)?;
    let _ = CONTROLLERS;
    let mut rng = rng_from_seed(args.seed);
    let mut rewards = Vec::with_capacity(args.episodes);
    let started = std::time::Instant::now();
    if let Some(path) = &args.trace {
        let mut tw = TraceWriter::new(Vec::new());
        rewards.push(world.run_episode(&mut ctrl, &mut rng, &mut tw).reward);
        let bytes = tw.finish().context("writing the trace")?;
        write_atomic(path, &bytes)?;
    }
    while rewards.len() < args.episodes {
        rewards.push(world.run_episode(&mut ctrl, &mut rng, &mut ()).reward);
    }
    let wall = started.elapsed().as_secs_f64();
    report(&args, &resolved, world.len(), &rewards, wall);
    Ok(())
}

/// Prints the reward of a set of episodes, as text or JSON.
pub fn report(args: &RunArgs, resolved: &Resolved, modules: usize, rewards: &[f64], wall: f64) {
    let (mean, std) = mean_std(rewards);
    // One episode has no spread: `null` in JSON, said in words in text.
    let std = std.is_finite().then_some(std);
    let turns = resolved.config.turns;
    if args.json {
        let v = serde_json::json!({
            "episodes": args.episodes,
            "modules": modules,
            "turns": turns,
            "motion": resolved.config.motion.name(),
            "observation": resolved.config.observation.name(),
            "timing": resolved.config.timing.name(),
            "controller": args.controller,
            "seed": args.seed,
            "mean_reward": mean,
            "std_reward": std,
            "percent_of_t": percent_of_t(mean, turns),
            "std_percent_of_t": std.map(|s| percent_of_t(s, turns)),
            "wall_seconds": wall,
        });
        println!("{v}");
    } else {
        let reward = match std {
            Some(std) => format!(
                "reward {mean:.3} ± {std:.3} ({:.1}% ± {:.1}% of T)",
                percent_of_t(mean, turns),
                percent_of_t(std, turns)
            ),
            None => format!("reward {mean:.3} ({:.1}% of T; one episode, so no spread)", percent_of_t(mean, turns)),
        };
        println!(
            "{} episode{} of `{}`, {} modules, T = {}, {} motion, {} timing: {reward}",
            args.episodes,
            if args.episodes == 1 { "" } else { "s" },
            args.controller,
            modules,
            turns,
            resolved.config.motion,
            resolved.config.timing,
        );
    }
}
