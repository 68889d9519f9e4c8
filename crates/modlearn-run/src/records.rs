//! Episodes of a controller and the records `run` and `eval` print: one
//! world's ([`RunRecord`]), and a family's, one row per world and the mean
//! ([`family_rows`], [`family_json`], [`family_text`]).
//!
//! Every world is run with its own generator, `rng_from_seed(seed)`, so a
//! world's row does not depend on which other worlds are listed: it equals
//! the one-world result for that world.

use anyhow::{Context, Result};
use modlearn_learn::{TaskRecord, TaskStats, mean_std};
use modlearn_sim::{Controller, TraceWriter, World, WorldConfig, percent_of_t, rng_from_seed};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::family::{Member, world_family};

/// The episodes of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Episodes {
    /// Every episode's reward, in order.
    pub rewards: Vec<f64>,
    /// Seconds they took.
    pub wall_seconds: f64,
    /// The first episode's trace (SPEC section 11), if asked for.
    pub trace: Option<Vec<u8>>,
    /// Every episode's success, turns, moves and task measure.
    pub records: Vec<TaskRecord>,
}

/// Runs `episodes` episodes of `controller` in `world` from `rng_from_seed(seed)`,
/// writing the first one's trace if `trace`; stops early (with the episodes
/// done) once `stop` is raised.
pub fn run_episodes(
    world: &mut World,
    controller: &mut dyn Controller,
    episodes: usize,
    seed: u64,
    trace: bool,
    stop: Option<&AtomicBool>,
) -> Result<Episodes> {
    let mut rng = rng_from_seed(seed);
    let mut rewards = Vec::with_capacity(episodes);
    let mut records = Vec::with_capacity(episodes);
    let started = Instant::now();
    let mut trace_bytes = None;
    if trace && episodes > 0 {
        let mut tw = TraceWriter::new(Vec::new());
        let summary = world.run_episode(controller, &mut rng, &mut tw);
        rewards.push(summary.reward);
        records.push(TaskRecord::of(&summary, world));
        trace_bytes = Some(tw.finish().context("writing the trace")?);
    }
    while rewards.len() < episodes && !stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
        let summary = world.run_episode(controller, &mut rng, &mut ());
        rewards.push(summary.reward);
        records.push(TaskRecord::of(&summary, world));
    }
    Ok(Episodes { rewards, wall_seconds: started.elapsed().as_secs_f64(), trace: trace_bytes, records })
}

/// What `run --json` and `eval --json` print for one world.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunRecord {
    /// Episodes run.
    pub episodes: usize,
    /// The robot's size.
    pub modules: usize,
    /// `T`.
    pub turns: u32,
    /// The motion model.
    pub motion: &'static str,
    /// The observation encoding.
    pub observation: &'static str,
    /// The decision timing.
    pub timing: &'static str,
    /// The controller's name.
    pub controller: String,
    /// The seed.
    pub seed: u64,
    /// The mean reward.
    pub mean_reward: f64,
    /// Its standard deviation (`None` for one episode).
    pub std_reward: Option<f64>,
    /// The mean as a percentage of `T`.
    pub percent_of_t: f64,
    /// The standard deviation as a percentage of `T`.
    pub std_percent_of_t: Option<f64>,
    /// Seconds the episodes took.
    pub wall_seconds: f64,
    /// The task's figures (SPEC v3 section 13): `task`, `success_rate` and
    /// `turns_to_success` for every task (`null` without a success), and
    /// the task's own (`final_height`, `final_overlap`, `moves_to_success`,
    /// `final_distance`).
    #[serde(flatten)]
    pub task: TaskStats,
}

impl RunRecord {
    /// The record of the episodes `run` of `controller` in a world of `modules` modules.
    pub fn of(config: &WorldConfig, modules: usize, controller: &str, seed: u64, run: &Episodes) -> RunRecord {
        let mut r = RunRecord::new(config, modules, controller, seed, &run.rewards, run.wall_seconds);
        r.task = TaskStats::of(config.task, &run.records);
        r
    }

    /// The record of `rewards` of `controller` in a world of `modules` modules.
    pub fn new(
        config: &WorldConfig,
        modules: usize,
        controller: &str,
        seed: u64,
        rewards: &[f64],
        wall_seconds: f64,
    ) -> RunRecord {
        let (mean, std) = mean_std(rewards);
        // One episode has no spread: `null` in JSON, said in words in text.
        let std = std.is_finite().then_some(std);
        let turns = config.turns;
        RunRecord {
            episodes: rewards.len(),
            modules,
            turns,
            motion: config.motion.name(),
            observation: config.observation.name(),
            timing: config.timing.name(),
            controller: controller.to_string(),
            seed,
            mean_reward: mean,
            std_reward: std,
            percent_of_t: percent_of_t(mean, turns),
            std_percent_of_t: std.map(|s| percent_of_t(s, turns)),
            wall_seconds,
            task: TaskStats::of(config.task, &[]),
        }
    }

    /// As a JSON object (keys in name order).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("a record is plain data")
    }

    /// The one line of text `run` and `eval` print; `world` names the
    /// scenario (`None`: flat ground).
    pub fn text(&self, world: Option<&str>) -> String {
        let (mean, turns) = (self.mean_reward, self.turns);
        let reward = match self.std_reward {
            Some(std) => format!(
                "reward {mean:.3} ± {std:.3} ({:.1}% ± {:.1}% of T)",
                percent_of_t(mean, turns),
                percent_of_t(std, turns)
            ),
            None => format!("reward {mean:.3} ({:.1}% of T; one episode, so no spread)", percent_of_t(mean, turns)),
        };
        let reward = match (self.task.success_rate, self.task.turns_to_success) {
            (Some(rate), Some(t)) => format!("{reward}; success {:.1}% in {t:.1} turns on average", 100.0 * rate),
            (Some(rate), None) => format!("{reward}; success {:.1}%", 100.0 * rate),
            _ => match self.task.final_height {
                Some(h) => format!("{reward}; final height {h:.2}"),
                None => reward,
            },
        };
        format!(
            "{} episode{} of `{}` on {}{}, {} modules, T = {}, {} motion, {} observations, {} timing: {reward}",
            self.episodes,
            if self.episodes == 1 { "" } else { "s" },
            self.controller,
            world.unwrap_or("flat ground"),
            if self.task.task == "locomotion" { String::new() } else { format!(" ({} task)", self.task.task) },
            self.modules,
            turns,
            self.motion,
            self.observation,
            self.timing,
        )
    }
}

/// One world's rewards in a family's evaluation.
pub struct FamilyRow {
    /// The scenario's name (`None`: flat ground).
    pub scenario: Option<String>,
    /// The robot's size.
    pub modules: usize,
    /// Every episode's reward.
    pub rewards: Vec<f64>,
    /// Every episode's task record.
    pub records: Vec<TaskRecord>,
}

/// Runs `episodes` episodes on each world with the controller `make` builds
/// for it. The worlds must share every setting, as a training family's do.
pub fn family_rows(
    members: &[Member],
    episodes: usize,
    seed: u64,
    make: impl Fn(&World) -> Result<Box<dyn Controller + Send>>,
) -> Result<Vec<FamilyRow>> {
    world_family(members)?;
    members
        .iter()
        .map(|m| {
            let mut world = m.resolved.world().with_context(|| m.describe())?;
            let mut ctrl = make(&world).with_context(|| m.describe())?;
            let run = run_episodes(&mut world, ctrl.as_mut(), episodes, seed, false, None)?;
            Ok(FamilyRow { scenario: m.name(), modules: world.len(), rewards: run.rewards, records: run.records })
        })
        .collect()
}

/// The rows and their mean as one JSON array: a `"row": "world"` object per
/// world, then a `"row": "mean"` object whose `mean_reward` is the mean of
/// the worlds' means and `std_reward` their standard deviation over the worlds.
pub fn family_json(
    rows: &[FamilyRow],
    config: &WorldConfig,
    controller: &str,
    seed: u64,
    episodes: usize,
) -> serde_json::Value {
    let turns = config.turns;
    let means: Vec<f64> = rows.iter().map(|r| mean_std(&r.rewards).0).collect();
    let (mean, spread) = mean_std(&means);
    let mut out: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            let (m, s) = mean_std(&r.rewards);
            let mut row = serde_json::json!({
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
            });
            add_task(&mut row, &TaskStats::of(config.task, &r.records), config);
            row
        })
        .collect();
    let each: Vec<TaskStats> = rows.iter().map(|r| TaskStats::of(config.task, &r.records)).collect();
    let mut mean_row = serde_json::json!({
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
    });
    add_task(&mut mean_row, &TaskStats::mean(config.task, &each), config);
    out.push(mean_row);
    serde_json::Value::Array(out)
}

/// A task's figures into a row of a family's JSON (none for `locomotion`,
/// whose rows keep their keys).
fn add_task(row: &mut serde_json::Value, stats: &TaskStats, config: &WorldConfig) {
    if config.task.is_locomotion() {
        return;
    }
    if let (Some(obj), serde_json::Value::Object(task)) =
        (row.as_object_mut(), serde_json::to_value(stats).expect("plain data"))
    {
        obj.extend(task);
    }
}

/// The rows and their mean as a table.
pub fn family_text(rows: &[FamilyRow], config: &WorldConfig, controller: &str, seed: u64, episodes: usize) -> String {
    use std::fmt::Write;
    let turns = config.turns;
    let means: Vec<f64> = rows.iter().map(|r| mean_std(&r.rewards).0).collect();
    let (mean, spread) = mean_std(&means);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "`{controller}`, {episodes} episode{} per world (seed {seed}), T = {turns}, {} motion, {} observations, {} timing",
        if episodes == 1 { "" } else { "s" },
        config.motion,
        config.observation,
        config.timing
    );
    let names: Vec<String> = rows.iter().map(|r| r.scenario.clone().unwrap_or_else(|| "flat ground".into())).collect();
    let width = names.iter().map(|n| n.chars().count()).max().unwrap_or(0).max(8);
    let _ = writeln!(out, "{:<width$}  {:>7}  {:>16}  {:>7}", "scenario", "modules", "reward", "% of T");
    for (r, name) in rows.iter().zip(&names) {
        let (m, s) = mean_std(&r.rewards);
        let _ = writeln!(
            out,
            "{name:<width$}  {:>7}  {:>16}  {:>6.1}%",
            r.modules,
            format!("{m:.3} ± {s:.3}"),
            percent_of_t(m, turns)
        );
    }
    let label = format!("mean of {} world{}", rows.len(), if rows.len() == 1 { "" } else { "s" });
    let _ = writeln!(
        out,
        "{label:<width$}  {:>7}  {:>16}  {:>6.1}%",
        "",
        if spread.is_finite() { format!("{mean:.3} ± {spread:.3}") } else { format!("{mean:.3}") },
        percent_of_t(mean, turns)
    );
    out
}
