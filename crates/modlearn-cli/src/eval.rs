//! `modlearn eval`: a learned policy's reward over fresh episodes.

use crate::run::{parse_episodes, print_record};
use anyhow::Result;
use clap::Args;
use modlearn_learn::EvalMode;
use modlearn_run::{
    RunRecord, Sizes, WorldOptions, check_items, family_json, family_rows, family_text, load_policy, rules_table,
    rules_world_defaults, run_episodes,
};
use std::path::PathBuf;

/// Flags of `modlearn eval`. With a world family (`--scenario` repeated or a
/// folder, `--modules A..B` or `A,B,C`) it prints one row per world and the
/// mean over the worlds; each world is run from `--seed` afresh.
#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    pub world: WorldOptions,
    /// The policy file (`policy.json` of a `modlearn train` output folder)
    #[arg(long, value_name = "FILE", required_unless_present = "rules")]
    pub policy: Option<PathBuf>,
    /// Evaluate a rule file instead (docs/rules.md; deterministic)
    #[arg(long, value_name = "FILE", conflicts_with_all = ["policy", "greedy", "sample"])]
    pub rules: Option<PathBuf>,
    /// Act by argmax θ (or Q) [default for Q-learning policies, whose training
    /// behaviour, ε-greedy, is not the Boltzmann distribution]
    #[arg(long, conflicts_with = "sample")]
    pub greedy: bool,
    /// Sample the Boltzmann distribution at the policy's τ [default for GAPS, DGAPS, IGAPS]
    #[arg(long)]
    pub sample: bool,
    /// Number of episodes K
    #[arg(long, short = 'k', default_value_t = 1000, allow_negative_numbers = true, value_parser = parse_episodes)]
    pub episodes: usize,
    /// Seed
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the result as one JSON object (a family: a JSON array, one
    /// object per world, then the mean's; docs/families.md)
    #[arg(long)]
    pub json: bool,
}

pub fn main(args: EvalArgs) -> Result<()> {
    if let Some(path) = &args.rules {
        return eval_rules(&args, path);
    }
    let policy_path = args.policy.clone().expect("clap requires --policy or --rules");
    let policy = load_policy(&policy_path)?;
    // The world defaults to the one the policy was trained in.
    let mut world_args = args.world.clone();
    world_args.observation = world_args.observation.or(Some(policy.observation));
    if let Some(t) = policy.trained_in {
        world_args.motion = world_args.motion.or(Some(t.motion));
        world_args.turns = world_args.turns.or(Some(t.turns));
        world_args.timing = world_args.timing.or(Some(t.timing));
    }
    // Its sensors are part of what its observations mean; its task is what it learned.
    world_args.sensors = world_args.sensors.or(Some(policy.sensors));
    if world_args.scenario.is_empty() && !policy.task.is_locomotion() {
        world_args.task = world_args.task.or(Some(policy.task));
    }
    // A shared table runs at any size, but the size it learned at is the
    // one a user evaluates unless told otherwise (a 16-module policy
    // silently scored on 9 modules misleads).
    if world_args.scenario.is_empty() {
        world_args.modules = world_args.modules.or(Some(Sizes::one(policy.modules)));
    }
    let greedy = args.greedy || (policy.kind == modlearn_learn::TableKind::QValues && !args.sample);
    let mode = if greedy { EvalMode::Greedy } else { EvalMode::Stochastic };
    let name = format!("{}{}", if greedy { "greedy:" } else { "policy:" }, policy_path.display());
    if world_args.is_family() {
        let members = world_args.resolve_family()?;
        check_items("episodes' rewards", args.episodes as u64, 8)?;
        let rows =
            family_rows(&members, args.episodes, args.seed, |world| Ok(Box::new(policy.controller(world, mode)?)))?;
        let config = &members[0].resolved.config;
        if args.json {
            println!("{}", family_json(&rows, config, &name, args.seed, args.episodes));
        } else {
            print!("{}", family_text(&rows, config, &name, args.seed, args.episodes));
        }
        return Ok(());
    }
    let resolved = world_args.resolve()?;
    let mut world = resolved.world()?;
    check_items("episodes' rewards", args.episodes as u64, 8)?;
    let mut ctrl = policy.controller(&world, mode)?;
    let run = run_episodes(&mut world, &mut ctrl, args.episodes, args.seed, false, None)?;
    let record = RunRecord::of(&resolved.config, world.len(), &name, args.seed, &run);
    print_record(&record, world_args.scenario.first().and_then(|p| p.to_str()), args.json);
    Ok(())
}

/// `modlearn eval --rules FILE`: a rule file's reward over fresh episodes.
fn eval_rules(args: &EvalArgs, path: &std::path::Path) -> Result<()> {
    let name = format!("rules:{}", path.display());
    let mut world_args = args.world.clone();
    rules_world_defaults(&name, &mut world_args)?;
    let resolved = world_args.resolve()?;
    let mut world = resolved.world()?;
    let mut ctrl = rules_table(path, &world)?;
    let run = run_episodes(&mut world, &mut ctrl, args.episodes, args.seed, false, None)?;
    let record = RunRecord::of(&resolved.config, world.len(), &name, args.seed, &run);
    print_record(&record, world_args.scenario.first().and_then(|p| p.to_str()), args.json);
    Ok(())
}
