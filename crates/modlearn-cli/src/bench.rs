//! `modlearn bench`: simulator speed under the random controller, plain
//! (observe, choose, move) and masked (observe, legal actions, choose among
//! them, move: the simulator's share of a masked learner's decision).

use anyhow::Result;
use clap::{Args, ValueEnum};
use modlearn_sim::{
    Action, Controller, Decision, MotionModel, Pos, RandomController, Sensors, SimRng, TaskCells, TaskKind, World,
    WorldConfig, below, default_shape, rng_from_seed,
};
use std::time::Instant;

/// Which decision a benchmark row times.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BenchMask {
    /// A uniform action of the nine (the plain action).
    None,
    /// A uniform action among the legal ones (`Decision::legal_actions`).
    Illegal,
}

impl BenchMask {
    fn name(self) -> &'static str {
        match self {
            BenchMask::None => "none",
            BenchMask::Illegal => "illegal",
        }
    }
}

/// Picks uniformly among the legal actions: the masked decision.
struct RandomLegal;

impl Controller for RandomLegal {
    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let legal = decision.legal_actions().bits() as u32;
        // The k-th set bit for a uniform k.
        let mut k = below(rng, legal.count_ones());
        let mut bits = legal;
        while k > 0 {
            bits &= bits - 1;
            k -= 1;
        }
        Action::ALL[bits.trailing_zeros() as usize]
    }
}

/// Flags of `modlearn bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Module counts to measure, comma-separated
    #[arg(long, value_delimiter = ',', default_value = "9,100,1000,10000")]
    pub modules: Vec<usize>,
    /// Motion models to measure, comma-separated
    #[arg(long, value_delimiter = ',', default_value = "free,sliding")]
    pub motion: Vec<MotionModel>,
    /// Decisions to time, comma-separated: none (a uniform action of nine)
    /// and illegal (a uniform legal action, after `legal_actions`)
    #[arg(long, value_delimiter = ',', default_value = "none,illegal")]
    pub mask: Vec<BenchMask>,
    /// Module-actions to run per measurement (each repeat)
    #[arg(long, default_value_t = 20_000_000)]
    pub actions: u64,
    /// Repeats per row; the median is reported
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Turns per episode
    #[arg(long, default_value_t = 50)]
    pub turns: u32,
    /// Tasks to measure, comma-separated (SPEC v3 section 13): locomotion,
    /// tower, reach (the goal 20 columns east, on the ground) or shape (the
    /// start shape moved 20 columns east, so it is never reached)
    #[arg(long, value_delimiter = ',', default_value = "locomotion")]
    pub task: Vec<TaskKind>,
    /// Sensor lists to measure, separated by `;` (e.g. `none;gradient8;target,gradient8`)
    #[arg(long, value_delimiter = ';', default_value = "none")]
    pub sensors: Vec<Sensors>,
    /// Print a JSON array of rows
    #[arg(long)]
    pub json: bool,
}

/// Every row's settings, in the table's order: task, sensors, motion, mask, size.
fn combinations(args: &BenchArgs) -> Vec<(&TaskKind, &Sensors, &MotionModel, &BenchMask, &usize)> {
    let mut out = Vec::new();
    for task in &args.task {
        for sensors in &args.sensors {
            for motion in &args.motion {
                for mask in &args.mask {
                    for n in &args.modules {
                        out.push((task, sensors, motion, mask, n));
                    }
                }
            }
        }
    }
    out
}

/// The task cells of a benchmark world: a goal 20 columns east on the
/// ground (reach), the start shape 20 columns east (shape).
fn bench_cells(task: TaskKind, shape: &[Pos]) -> TaskCells {
    let east = shape.iter().map(|p| p.x).max().unwrap_or(0) + 20;
    match task {
        TaskKind::Reach => TaskCells { goal: Some(Pos::new(east, 0)), targets: Vec::new() },
        TaskKind::Shape => TaskCells { goal: None, targets: shape.iter().map(|p| Pos::new(p.x + east, p.y)).collect() },
        _ => TaskCells::none(),
    }
}

pub fn main(args: BenchArgs) -> Result<()> {
    anyhow::ensure!(args.repeats > 0 && args.actions > 0, "--repeats and --actions must be positive");
    anyhow::ensure!(args.turns > 0, "--turns must be at least 1");
    modlearn_run::check_items("repeats' rates", args.repeats as u64, 8)?;
    let mut rows = Vec::new();
    for (&task, &sensors, &motion, &mask, &n) in combinations(&args) {
        anyhow::ensure!(n > 0, "module counts must be positive");
        let config = WorldConfig { motion, turns: args.turns, task, sensors, ..WorldConfig::default() };
        modlearn_run::check_default_world(&config, &[], n, Pos::new(0, 0))?;
        let shape = default_shape(n, Pos::new(0, 0));
        let cells = bench_cells(task, &shape);
        let mut world = World::with_task(config, &[], &cells, &shape)?;
        let per_episode = n as u64 * args.turns as u64;
        let episodes = args.actions.div_ceil(per_episode).max(1);
        let mut rates = Vec::new();
        let mut searches = 0;
        for r in 0..args.repeats {
            let mut rng = rng_from_seed(r as u64 + 1);
            let before = world.search_calls();
            let t = Instant::now();
            let mut sink = 0.0;
            for _ in 0..episodes {
                sink += match mask {
                    BenchMask::None => world.run_episode(&mut RandomController, &mut rng, &mut ()).reward,
                    BenchMask::Illegal => world.run_episode(&mut RandomLegal, &mut rng, &mut ()).reward,
                };
            }
            let secs = t.elapsed().as_secs_f64();
            std::hint::black_box(sink);
            rates.push((episodes * per_episode) as f64 / secs);
            searches = world.search_calls() - before;
        }
        rates.sort_by(|a, b| a.total_cmp(b));
        let median = rates[rates.len() / 2];
        let actions = episodes * per_episode;
        let mut row = serde_json::json!({
            "motion": motion.name(),
            "mask": mask.name(),
            "modules": n,
            "actions_per_sec": median,
            "ns_per_action": 1e9 / median,
            "min_actions_per_sec": rates[0],
            "max_actions_per_sec": rates[rates.len() - 1],
            "repeats": args.repeats,
            "actions_per_repeat": actions,
            "search_fraction": searches as f64 / actions as f64,
        });
        // The task and sensors only on their rows, so that the
        // locomotion rows keep their keys.
        if !task.is_locomotion() || !sensors.is_empty() {
            row["task"] = serde_json::json!(task.name());
            row["sensors"] = serde_json::json!(sensors.to_string());
        }
        rows.push(row);
        if !args.json {
            let what = if task.is_locomotion() && sensors.is_empty() {
                String::new()
            } else {
                format!(" [{task}, sensors {sensors}]")
            };
            // The table is the result: stdout, a row as soon as it is measured.
            println!(
                "{:<8} {:<8} {:>6} modules: {:>7.2} M actions/s ({:>6.1} ns/action; {:.4}% of actions searched){what}",
                motion.name(),
                mask.name(),
                n,
                median / 1e6,
                1e9 / median,
                100.0 * searches as f64 / actions as f64
            );
        }
    }
    if args.json {
        println!("{}", serde_json::Value::Array(rows));
    }
    Ok(())
}
