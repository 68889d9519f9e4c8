//! A small sweep of the learning rate (and the sanity runs of
//! `docs/learning-defaults.md`): 9 modules, `free`, `T = 50`, every
//! (α, seed) pair trained from scratch, at most two threads.
//!
//! `cargo run --release -p modlearn-learn --example sweep -- ALGO ALPHAS SEEDS EPISODES [MASK]`
//! e.g. `... -- gaps 0.001,0.003,0.01 1-5 20000`. Prints one line per run and
//! one summary line per α: `L` = mean of the last 10 blocks of 100 episodes
//! (SPEC section 9), as raw reward and % of `T`, and the convergence verdict.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use modlearn_learn::{Algo, Convergence, LearnConfig, Mask, Trainer, WorldSpec};
use modlearn_sim::WorldConfig;

struct Run {
    alpha: f64,
    #[allow(dead_code)]
    seed: u64,
    final_mean: f64,
    convergence: Convergence,
    tail_spread: f64,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let algo: Algo = args.get(1).map_or("gaps", String::as_str).parse().expect("algorithm");
    let alphas: Vec<f64> =
        args.get(2).map_or("0.003", String::as_str).split(',').map(|a| a.parse().expect("alpha")).collect();
    let seeds: Vec<u64> = {
        let s = args.get(3).map_or("1-3", String::as_str);
        let (a, b) = s.split_once('-').unwrap_or((s, s));
        (a.parse().expect("seed")..=b.parse().expect("seed")).collect()
    };
    let episodes: u64 = args.get(4).map_or(Ok(20_000), |e| e.parse()).expect("episodes");
    let mask: Mask = args.get(5).map_or("none", String::as_str).parse().expect("mask");
    let spec = WorldSpec::default_with(WorldConfig::default(), 9);
    let jobs: Vec<(f64, u64)> = alphas.iter().flat_map(|&a| seeds.iter().map(move |&s| (a, s))).collect();
    let next = AtomicUsize::new(0);
    let runs = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(alpha, seed)) = jobs.get(i) else { break };
                    let config = LearnConfig { algo, alpha, mask, ..LearnConfig::default() };
                    let mut t = Trainer::new(&spec, &config, seed).expect("trainer");
                    t.run(episodes, |_| {});
                    let report = t.convergence();
                    let b = &report.block_means;
                    let tail = &b[b.len() - b.len() / 5..];
                    let spread = tail.iter().copied().fold(f64::MIN, f64::max) - tail.iter().copied().fold(f64::MAX, f64::min);
                    let run = Run {
                        alpha,
                        seed,
                        final_mean: report.final_mean.unwrap_or(f64::NAN),
                        convergence: report.convergence,
                        tail_spread: spread,
                    };
                    let last = &t.rewards()[t.rewards().len().saturating_sub(2000)..];
                    let m = last.iter().sum::<f64>() / last.len() as f64;
                    let sd = (last.iter().map(|r| (r - m) * (r - m)).sum::<f64>() / last.len() as f64).sqrt();
                    println!(
                        "{algo} alpha={alpha} seed={seed}: L={:.2} ({:.1}% of T) {:?} last-20% block-mean spread {:.2}; \
                         per-episode reward sd over the last 2000 episodes {sd:.2}",
                        run.final_mean,
                        run.final_mean * 2.0,
                        run.convergence,
                        run.tail_spread
                    );
                    if !t.stages().is_empty() {
                        let stages: Vec<String> = t
                            .stages()
                            .iter()
                            .map(|s| {
                                let how = if s.converged { "plateau" } else { "budget" };
                                format!("{}m:{}ep:{how}:{:.2}", s.modules, s.episodes, s.plateau_mean.unwrap_or(f64::NAN))
                            })
                            .collect();
                        println!("  stages {}", stages.join(" "));
                    }
                    runs.lock().unwrap().push(run);
                }
            });
        }
    });
    let runs = runs.into_inner().unwrap();
    println!(
        "| algo | alpha | seeds | L mean | L min–max | % of T | converged | episodes to convergence (mean) | last-20% spread (mean) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for &alpha in &alphas {
        let rs: Vec<&Run> = runs.iter().filter(|r| r.alpha == alpha).collect();
        let n = rs.len() as f64;
        let mean = rs.iter().map(|r| r.final_mean).sum::<f64>() / n;
        let min = rs.iter().map(|r| r.final_mean).fold(f64::MAX, f64::min);
        let max = rs.iter().map(|r| r.final_mean).fold(f64::MIN, f64::max);
        let conv: Vec<u64> = rs.iter().filter_map(|r| r.convergence.episodes()).collect();
        let etc = if conv.is_empty() {
            "—".to_string()
        } else {
            format!("{:.0}", conv.iter().sum::<u64>() as f64 / conv.len() as f64)
        };
        let spread = rs.iter().map(|r| r.tail_spread).sum::<f64>() / n;
        println!(
            "| {algo} | {alpha} | {} | {mean:.2} | {min:.2}–{max:.2} | {:.1} | {}/{} | {etc} | {spread:.2} |",
            rs.len(),
            mean * 2.0,
            conv.len(),
            rs.len()
        );
    }
}
