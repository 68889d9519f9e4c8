//! `modlearn eval` and `modlearn run` over a world family: one row per world
//! and the mean over the worlds.
//!
//! Every world is run with its own generator, `rng_from_seed(seed)`, so a
//! world's row does not depend on which other worlds are listed: it equals
//! the single-world command's result for that world.

use crate::family::Member;
use crate::output::mean_std;
use anyhow::{Context, Result};
use modlearn_sim::{Controller, World, WorldConfig, percent_of_t, rng_from_seed};

/// One world's rewards.
pub struct Row {
    /// The scenario's name (`None`: flat ground).
    pub scenario: Option<String>,
    /// The robot's size.
    pub modules: usize,
    /// Every episode's reward.
    pub rewards: Vec<f64>,
}

/// Runs `episodes` episodes on each world with the controller `make` builds
/// for it. The worlds must share every setting, as a training family's do.
pub fn evaluate(
    members: &[Member],
    episodes: usize,
    seed: u64,
    make: impl Fn(&World) -> Result<Box<dyn Controller>>,
) -> Result<Vec<Row>> {
    crate::family::world_family(members)?;
    members
        .iter()
        .map(|m| {
            let mut world = m.resolved.world().with_context(|| describe(m))?;
            let mut ctrl = make(&world).with_context(|| describe(m))?;
            let mut rng = rng_from_seed(seed);
            let rewards = (0..episodes).map(|_| world.run_episode(&mut ctrl, &mut rng, &mut ()).reward).collect();
            Ok(Row { scenario: m.name(), modules: world.len(), rewards })
        })
        .collect()
}

fn describe(m: &Member) -> String {
    format!("in the world {} × {} modules", m.name().as_deref().unwrap_or("flat ground"), m.resolved.shape.len())
}

/// Prints the rows and their mean, as a table or (`json`) as one JSON array:
/// a `"row": "world"` object per world, then a `"row": "mean"` object whose
/// `mean_reward` is the mean of the worlds' means and `std_reward` their
/// standard deviation over the worlds.
pub fn print(rows: &[Row], config: &WorldConfig, controller: &str, seed: u64, episodes: usize, json: bool) {
    let turns = config.turns;
    let means: Vec<f64> = rows.iter().map(|r| mean_std(&r.rewards).0).collect();
    let (mean, spread) = mean_std(&means);
    if json {
        let mut out: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| {
                let (m, s) = mean_std(&r.rewards);
                serde_json::json!({
                    "row": "world",
                    "scenario": r.scenario,
                    "modules": r.modules,
                    "episodes": episodes,
                    "turns": turns,
                    "motion": config.motion.name(),
                    "observation": config.observation.name(),
                    "timing": config.timing.name(),
                    "controller": controller,
                    "seed": seed,
                    "mean_reward": m,
                    "std_reward": s,
                    "percent_of_t": percent_of_t(m, turns),
                    "std_percent_of_t": percent_of_t(s, turns),
                })
            })
            .collect();
        out.push(serde_json::json!({
            "row": "mean",
            "scenario": null,
            "modules": null,
            "worlds": rows.len(),
            "episodes": episodes,
            "turns": turns,
            "controller": controller,
            "seed": seed,
            "mean_reward": mean,
            "std_reward": if spread.is_finite() { Some(spread) } else { None },
            "percent_of_t": percent_of_t(mean, turns),
        }));
        println!("{}", serde_json::Value::Array(out));
        return;
    }
    println!(
        "`{controller}`, {episodes} episode{} per world (seed {seed}), T = {turns}, {} motion, {} observations, {} timing",
        if episodes == 1 { "" } else { "s" },
        config.motion,
        config.observation,
        config.timing
    );
    let names: Vec<String> = rows.iter().map(|r| r.scenario.clone().unwrap_or_else(|| "flat ground".into())).collect();
    let width = names.iter().map(|n| n.chars().count()).max().unwrap_or(0).max(8);
    println!("{:<width$}  {:>7}  {:>16}  {:>7}", "scenario", "modules", "reward", "% of T");
    for (r, name) in rows.iter().zip(&names) {
        let (m, s) = mean_std(&r.rewards);
        println!(
            "{name:<width$}  {:>7}  {:>16}  {:>6.1}%",
            r.modules,
            format!("{m:.3} ± {s:.3}"),
            percent_of_t(m, turns)
        );
    }
    let label = format!("mean of {} world{}", rows.len(), if rows.len() == 1 { "" } else { "s" });
    println!(
        "{label:<width$}  {:>7}  {:>16}  {:>6.1}%",
        "",
        if spread.is_finite() { format!("{mean:.3} ± {spread:.3}") } else { format!("{mean:.3}") },
        percent_of_t(mean, turns)
    );
}
