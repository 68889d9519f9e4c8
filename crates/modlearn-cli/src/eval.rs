//! `modlearn eval`: a learned policy's reward over fresh episodes.

use crate::policy::load_policy;
use crate::run::{RunArgs, report};
use crate::setup::{Sizes, WorldArgs};
use anyhow::Result;
use clap::Args;
use modlearn_learn::EvalMode;
use modlearn_sim::rng_from_seed;
use std::path::PathBuf;

/// Flags of `modlearn eval`. With a world family (`--scenario` repeated or a
/// folder, `--modules A..B` or `A,B,C`) it prints one row per world and the
/// mean over the worlds; each world is run from `--seed` afresh.
#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    pub world: WorldArgs,
    /// The policy file (`policy.json` of a `modlearn train` output folder)
    #[arg(long, value_name = "FILE")]
    pub policy: PathBuf,
    /// Act by argmax θ (or Q) [default for Q-learning policies, whose training
    /// behaviour, ε-greedy, is not the Boltzmann distribution]
    #[arg(long, conflicts_with = "sample")]
    pub greedy: bool,
    /// Sample the Boltzmann distribution at the policy's τ [default for GAPS, DGAPS, IGAPS]
    #[arg(long)]
    pub sample: bool,
    /// Number of episodes K
    #[arg(long, short = 'k', default_value_t = 1000)]
    pub episodes: usize,
    /// Seed
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the result as one JSON object (a family: a JSON array, one
    /// object per world, then the mean's; docs/generalisation.md)
    #[arg(long)]
    pub json: bool,
}

pub fn main(args: EvalArgs) -> Result<()> {
    anyhow::ensure!(args.episodes > 0, "--episodes must be at least 1");
    let policy = load_policy(&args.policy)?;
    // The world defaults to the one the policy was trained in.
    let mut world_args = args.world.clone();
    world_args.observation = world_args.observation.or(Some(policy.observation));
    if let Some(t) = policy.trained_in {
        world_args.motion = world_args.motion.or(Some(t.motion));
        world_args.turns = world_args.turns.or(Some(t.turns));
        world_args.timing = world_args.timing.or(Some(t.timing));
    }
    if policy.per_module() && world_args.scenario.is_empty() {
        world_args.modules = world_args.modules.or(Some(Sizes::one(policy.modules)));
    }
    let greedy = args.greedy || (policy.kind == modlearn_learn::TableKind::QValues && !args.sample);
    let mode = if greedy { EvalMode::Greedy } else { EvalMode::Stochastic };
    let name = format!("{}{}", if greedy { "greedy:" } else { "policy:" }, args.policy.display());
    if world_args.is_family() {
        let members = world_args.resolve_family()?;
        let rows = crate::per_world::evaluate(&members, args.episodes, args.seed, |world| {
            Ok(Box::new(policy.controller(world, mode)?))
        })?;
        crate::per_world::print(&rows, &members[0].resolved.config, &name, args.seed, args.episodes, args.json);
        return Ok(());
    }
    let resolved = world_args.resolve()?;
    let mut world = resolved.world()?;
    let mut ctrl = policy.controller(&world, mode)?;
    let mut rng = rng_from_seed(args.seed);
    let started = std::time::Instant::now();
    let rewards: Vec<f64> =
        (0..args.episodes).map(|_| world.run_episode(&mut ctrl, &mut rng, &mut ()).reward).collect();
    let run = RunArgs {
        world: args.world,
        episodes: args.episodes,
        seed: args.seed,
        controller: name,
        trace: None,
        json: args.json,
    };
    report(&run, &resolved, world.len(), &rewards, started.elapsed().as_secs_f64());
    Ok(())
}
