//! A finished run's files: `curve.csv` (and one per seed), the policies,
//! `policy.json` (the best seed's) and `summary.json`, each written atomically.

use crate::output::{mean_std, write_atomic};
use anyhow::Result;
use modlearn_learn::SeedRun;
use modlearn_run::{ResolvedTrain, summary_json};
use std::path::Path;

/// `curve.csv` rows: per block of `W` episodes, statistics over every episode
/// of that block in every given seed.
pub fn curve_csv(runs: &[&SeedRun], block: usize) -> String {
    let mut out = String::from("episode,mean,std,min,max,seeds\n");
    let longest = runs.iter().map(|r| r.rewards.len()).max().unwrap_or(0);
    let mut start = 0;
    while start < longest {
        let end = (start + block).min(longest);
        let mut xs = Vec::new();
        let mut seeds = 0;
        for r in runs {
            if r.rewards.len() > start {
                xs.extend_from_slice(&r.rewards[start..end.min(r.rewards.len())]);
                seeds += 1;
            }
        }
        let (m, s) = mean_std(&xs);
        let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // A block of one episode has no spread: an empty field, not NaN.
        let s = if s.is_finite() { s.to_string() } else { String::new() };
        out.push_str(&format!("{end},{m},{s},{min},{max},{seeds}\n"));
        start = end;
    }
    out
}

/// Writes every result file of `runs` into `dir`.
pub fn write_results(cfg: &ResolvedTrain, dir: &Path, runs: &[SeedRun]) -> Result<()> {
    let block = cfg.learn.convergence.block.max(1);
    let all: Vec<&SeedRun> = runs.iter().collect();
    write_atomic(&dir.join("curve.csv"), curve_csv(&all, block).as_bytes())?;
    for r in runs {
        write_atomic(&dir.join("curves").join(format!("seed-{}.csv", r.seed)), curve_csv(&[r], block).as_bytes())?;
        if let Some(p) = &r.policy {
            write_atomic(&dir.join("policies").join(format!("seed-{}.json", r.seed)), &serde_json::to_vec(p)?)?;
        }
    }
    // The top-level policy is the seed with the best final reward.
    if let Some(best) = runs.iter().max_by(|a, b| a.final_mean_reward.total_cmp(&b.final_mean_reward))
        && let Some(p) = &best.policy
    {
        write_atomic(&dir.join("policy.json"), &serde_json::to_vec(p)?)?;
    }
    let summary = summary_json(cfg, runs);
    write_atomic(&dir.join("summary.json"), serde_json::to_string_pretty(&summary)?.as_bytes())?;
    Ok(())
}
