//! Measures every hand-designed gait and the uniformly random controller at
//! 4, 6, 9, 16 and 25 modules in both motion models (binary observations,
//! solid ground, random module order, `T = 50`) and prints a Markdown table.
//!
//! `cargo run --release -p modlearn-gaits --example measure_gaits [EPISODES]`
//! (default 1000 episodes per cell: 4 seeds × 250 episodes).

use modlearn_gaits::{Gait, Measurement, measure};
use modlearn_sim::{Controller, MotionModel, ObservationMode, RandomController, WorldConfig};

const SIZES: [usize; 5] = [4, 6, 9, 16, 25];
const SEEDS: [u64; 4] = [1, 2, 3, 4];

/// Pools the seeds' batches into one mean, std and shape figure.
fn pooled<C: Controller>(controller: &mut C, config: WorldConfig, n: usize, episodes: usize) -> Measurement {
    let per_seed = episodes.div_ceil(SEEDS.len());
    let parts: Vec<Measurement> = SEEDS
        .iter()
        .map(|&s| measure(controller, config, n, per_seed, s * 1000 + n as u64).expect("default shape is valid"))
        .collect();
    let k = parts.len() as f64;
    let mean = parts.iter().map(|m| m.mean).sum::<f64>() / k;
    // Equal batch sizes: pooled variance = mean of (var + mean²) − pooled mean².
    let second = parts.iter().map(|m| m.std * m.std + m.mean * m.mean).sum::<f64>() / k;
    Measurement {
        episodes: per_seed * SEEDS.len(),
        mean,
        std: (second - mean * mean).max(0.0).sqrt(),
        percent_of_t: parts.iter().map(|m| m.percent_of_t).sum::<f64>() / k,
        mean_area_ratio: parts.iter().map(|m| m.mean_area_ratio).sum::<f64>() / k,
        max_area_ratio: parts.iter().map(|m| m.max_area_ratio).fold(0.0, f64::max),
    }
}

fn main() {
    let episodes: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let observation = ObservationMode::Binary;
    println!("| controller | model | {} |", SIZES.map(|n| format!("N = {n}")).join(" | "));
    println!("|---|---|{}", "---|".repeat(SIZES.len()));
    let mut shapes = Vec::new();
    for motion in [MotionModel::Free, MotionModel::Sliding] {
        let config = WorldConfig { motion, observation, ..WorldConfig::default() };
        let mut rows: Vec<(String, Vec<Measurement>)> = Vec::new();
        for gait in Gait::ALL {
            let mut table = gait.table(motion, observation);
            rows.push((gait.name().to_string(), SIZES.map(|n| pooled(&mut table, config, n, episodes)).to_vec()));
        }
        rows.push(("random".to_string(), SIZES.map(|n| pooled(&mut RandomController, config, n, episodes)).to_vec()));
        for (name, ms) in rows {
            let cells: Vec<String> =
                ms.iter().map(|m| format!("{:.1} ± {:.1} ({:.0}%)", m.mean, m.std, m.percent_of_t)).collect();
            println!("| {name} | {motion} | {} |", cells.join(" | "));
            let area: Vec<String> =
                ms.iter().map(|m| format!("{:.2} (max {:.1})", m.mean_area_ratio, m.max_area_ratio)).collect();
            shapes.push(format!("| {name} | {motion} | {} |", area.join(" | ")));
        }
    }
    println!();
    println!("Bounding-box area / N, mean over the end of every turn (max over all turns):");
    println!();
    println!("| controller | model | {} |", SIZES.map(|n| format!("N = {n}")).join(" | "));
    println!("|---|---|{}", "---|".repeat(SIZES.len()));
    for line in shapes {
        println!("{line}");
    }
    println!();
    println!(
        "{episodes} episodes per cell ({} seeds × {}), T = 50, binary observations, random order.",
        SEEDS.len(),
        episodes.div_ceil(SEEDS.len())
    );
}
