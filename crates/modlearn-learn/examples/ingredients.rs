//! Quick measurements of learner ingredients (the runs behind `docs/learning.md`):
//! 9 modules, `T = 50`, every seed from scratch, at most two threads.
//!
//! `cargo run --release -p modlearn-learn --example ingredients -- MOTION SEEDS EPISODES TARGET 'JSON'`
//! e.g. `... -- free 1-10 20000 44.6 '{"mask":"illegal","baseline":0.01}'`: the JSON
//! object overrides fields of `LearnConfig::default()`. Prints per seed the final
//! mean `L`, the verdict, and the first block of 100 episodes whose mean reaches TARGET.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use modlearn_learn::{LearnConfig, Trainer, WorldSpec};
use modlearn_sim::{MotionModel, WorldConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let motion: MotionModel = args.get(1).map_or("free", String::as_str).parse().expect("motion");
    let seeds: Vec<u64> = {
        let s = args.get(2).map_or("1-3", String::as_str);
        let (a, b) = s.split_once('-').unwrap_or((s, s));
        (a.parse().expect("seed")..=b.parse().expect("seed")).collect()
    };
    let episodes: u64 = args.get(3).map_or(Ok(20_000), |e| e.parse()).expect("episodes");
    let target: f64 = args.get(4).map_or(Ok(44.6), |e| e.parse()).expect("target");
    let overrides: serde_json::Value =
        serde_json::from_str(args.get(5).map_or("{}", String::as_str)).expect("JSON overrides");
    let mut base = serde_json::to_value(LearnConfig::default()).expect("config");
    for (k, v) in overrides.as_object().expect("a JSON object") {
        base[k] = v.clone();
    }
    let config: LearnConfig = serde_json::from_value(base).expect("config");
    let spec = WorldSpec::default_with(WorldConfig { motion, ..WorldConfig::default() }, 9);
    let next = AtomicUsize::new(0);
    let out = Mutex::new(Vec::new());
    let start = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&seed) = seeds.get(i) else { break };
                    let mut t = Trainer::new(&spec, &config, seed).expect("trainer");
                    t.run(episodes, |_| {});
                    let r = t.convergence();
                    let first = r.block_means.iter().position(|&b| b >= target).map(|i| (i + 1) * 100);
                    let l = r.final_mean.unwrap_or(f64::NAN);
                    println!("seed {seed}: L={l:.2} {:?} first>=target {first:?}", r.convergence);
                    out.lock().unwrap().push((l, r.convergence.episodes(), first));
                }
            });
        }
    });
    let runs = out.into_inner().unwrap();
    let n = runs.len() as f64;
    let m = runs.iter().map(|r| r.0).sum::<f64>() / n;
    let sd = (runs.iter().map(|r| (r.0 - m).powi(2)).sum::<f64>() / n).sqrt();
    let conv = runs.iter().filter(|r| r.1.is_some()).count();
    let hit = runs.iter().filter(|r| r.0 >= target).count();
    let mut firsts: Vec<usize> = runs.iter().filter_map(|r| r.2).collect();
    firsts.sort();
    println!(
        "SUMMARY {} L={m:.2}±{sd:.2} converged {conv}/{} final>=target {hit} first-hit {:?} ({:.0}s)",
        args.get(5).map_or("{}", String::as_str),
        runs.len(),
        firsts,
        start.elapsed().as_secs_f64()
    );
}
