//! `modlearn merge`: the output folders of a sharded `train --shard I/N`
//! joined into one, as if the run had not been split.

use crate::checkpoint;
use crate::output::write_atomic;
use crate::train::write_results;
use anyhow::{Context, Result};
use clap::Args;
use modlearn_learn::SeedRun;
use modlearn_run::{ResolvedTrain, load_toml, read_text, relative_to};
use std::path::{Path, PathBuf};

/// Flags of `modlearn merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The output folders of the shards (`modlearn train --shard I/N --out DIR`)
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the merged results
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Reads a finished seed back from its folder: rewards from the checkpoint,
/// the rest from summary.json.
fn load_seed(dir: &Path, seed: u64, cfg: &ResolvedTrain, summary: &serde_json::Value) -> Result<SeedRun> {
    let trainer = checkpoint::load_finished(cfg, dir, seed)?;
    let run = summary["runs"]
        .as_array()
        .and_then(|runs| runs.iter().find(|r| r["seed"].as_u64() == Some(seed)))
        .with_context(|| format!("{}/summary.json has no run for seed {seed}", dir.display()))?;
    let policy_path = dir.join("policies").join(format!("seed-{seed}.json"));
    let policy = modlearn_run::load_policy(&policy_path)?;
    let f = |k: &str| run[k].as_f64().unwrap_or(f64::NAN);
    let mut seed_run = SeedRun::of(&trainer, f("wall_seconds"), f("actions_per_sec"));
    seed_run.policy = Some(policy);
    Ok(seed_run)
}

pub fn merge(args: MergeArgs) -> Result<()> {
    let mut base: Option<ResolvedTrain> = None;
    let mut runs = Vec::new();
    for dir in &args.dirs {
        let cfg: ResolvedTrain =
            load_toml(&dir.join("config.toml")).with_context(|| format!("{} holds no run", dir.display()))?;
        let summary_path = dir.join("summary.json");
        let text =
            read_text(&summary_path, "summary").with_context(|| format!("{} has not finished", dir.display()))?;
        let summary: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}:{}:{}: {e}", summary_path.display(), e.line(), e.column()))?;
        if let Some(b) = &base {
            let same = b.spec == cfg.spec
                && toml::to_string(&b.learn)? == toml::to_string(&cfg.learn)?
                && b.run.episodes == cfg.run.episodes
                && b.run.all_seeds == cfg.run.all_seeds;
            anyhow::ensure!(
                same,
                "{} was trained with another configuration than {}",
                dir.display(),
                args.dirs[0].display()
            );
        }
        for &seed in &cfg.run.seeds {
            anyhow::ensure!(!runs.iter().any(|r: &SeedRun| r.seed == seed), "seed {seed} appears in two shards");
            runs.push(load_seed(dir, seed, &cfg, &summary)?);
        }
        base.get_or_insert(cfg);
    }
    let mut cfg = base.context("no folders")?;
    let order = cfg.run.all_seeds.clone().unwrap_or_else(|| runs.iter().map(|r| r.seed).collect());
    runs.sort_by_key(|r| order.iter().position(|&s| s == r.seed).unwrap_or(usize::MAX));
    if let Some(all) = &cfg.run.all_seeds {
        let have: Vec<u64> = runs.iter().map(|r| r.seed).collect();
        let missing: Vec<_> = all.iter().filter(|s| !have.contains(s)).collect();
        if !missing.is_empty() {
            eprintln!(
                "warning: seeds {missing:?} are in no shard given; the merge covers {} of {} seeds",
                have.len(),
                all.len()
            );
        }
    }
    cfg.run.seeds = runs.iter().map(|r| r.seed).collect();
    // Relative to the first shard's folder, as it was written; now relative to the merged folder.
    let first = &args.dirs[0];
    cfg.world.scenario = cfg
        .world
        .scenario
        .iter()
        .map(|p| relative_to(&if p.is_relative() { first.join(p) } else { p.clone() }, &args.out))
        .collect();
    cfg.run.shard = None;
    cfg.run.all_seeds = None;
    write_atomic(&args.out.join("config.toml"), toml::to_string(&cfg)?.as_bytes())?;
    write_results(&cfg, &args.out, &runs)?;
    println!("merged {} seeds from {} folders into {}", runs.len(), args.dirs.len(), args.out.display());
    Ok(())
}
