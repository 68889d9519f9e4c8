//! Training speed in module-actions per second, one thread: GAPS, DGAPS and
//! masked GAPS training at 9 modules (`free`, `T = 50`), all learning
//! bookkeeping included, next to the simulator alone with a random controller.
//!
//! `cargo run --release -p modlearn-learn --example speed [EPISODES [NAME]]`
//! (NAME runs only that one: random, GAPS, DGAPS, ...).

use std::time::Instant;

use modlearn_learn::{Algo, LearnConfig, Mask, Trainer, WorldSpec};
use modlearn_sim::{RandomController, WorldConfig, rng_from_seed};

fn main() {
    let episodes: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let only = std::env::args().nth(2).unwrap_or_default();
    let spec = WorldSpec::default_with(WorldConfig::default(), 9);

    if only.is_empty() || only == "random" {
        let mut world = spec.build(None).expect("world");
        let mut rng = rng_from_seed(1);
        let start = Instant::now();
        for _ in 0..episodes {
            world.run_episode(&mut RandomController, &mut rng, &mut ());
        }
        let secs = start.elapsed().as_secs_f64();
        report("simulator, random controller", episodes * 9 * 50, secs, None);
    }

    for (name, algo, mask) in [
        ("GAPS", Algo::Gaps, Mask::None),
        ("DGAPS", Algo::Dgaps, Mask::None),
        ("GAPS mask=illegal", Algo::Gaps, Mask::Illegal),
        ("Q-learning", Algo::QLearning, Mask::None),
    ] {
        if !only.is_empty() && name != only {
            continue;
        }
        let config = LearnConfig { algo, mask, ..LearnConfig::default() };
        let mut trainer = Trainer::new(&spec, &config, 1).expect("trainer");
        let start = Instant::now();
        trainer.run(episodes, |_| {});
        let secs = start.elapsed().as_secs_f64();
        let r = trainer.rewards();
        let tail = &r[r.len() - r.len() / 10..];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        report(name, trainer.actions(), secs, Some(mean));
    }
}

fn report(name: &str, actions: u64, secs: f64, final_mean: Option<f64>) {
    let rate = actions as f64 / secs / 1e6;
    match final_mean {
        Some(m) => {
            println!("{name:30} {rate:6.2} M module-actions/s  ({actions} in {secs:.2} s; last-10% mean reward {m:.2})")
        }
        None => println!("{name:30} {rate:6.2} M module-actions/s  ({actions} in {secs:.2} s)"),
    }
}
