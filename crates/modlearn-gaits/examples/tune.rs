//! The coordinate search that found the "tuned exception" rules of the gaits:
//! starting from a gait's table, it tries every action for every visited
//! observation and keeps a change when the mean reward (minus, with a penalty
//! weight, 20 × the excess of bounding-box area / N over 1.35) improves on
//! common random numbers. Prints the changed observations as `Rule::new` lines.
//!
//! `cargo run --release -p modlearn-gaits --example tune -- GAIT MOTION SIZES EPISODES [PENALTY]`
//! e.g. `-- hand-fast free 9 400` or `-- hand-shape free 9 200 1`.
use modlearn_gaits::*;
use modlearn_sim::*;
use std::collections::HashSet;

struct Visits(HashSet<u32>);
impl Observer for Visits {
    fn action(&mut self, _w: &World, e: &ActionEvent) {
        self.0.insert(e.observation.0);
    }
}

fn score(t: &mut RuleTable, config: WorldConfig, sizes: &[usize], eps: usize, pen: f64) -> f64 {
    sizes
        .iter()
        .map(|&n| {
            let m = measure(t, config, n, eps, 7).unwrap();
            m.mean - pen * (m.mean_area_ratio - 1.35).max(0.0) * 20.0
        })
        .sum::<f64>()
        / sizes.len() as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let gait: Gait = args[1].parse().unwrap();
    let motion: MotionModel = args[2].parse().unwrap();
    let sizes: Vec<usize> = args[3].split(',').map(|s| s.parse().unwrap()).collect();
    let eps: usize = args[4].parse().unwrap();
    let pen: f64 = args.get(5).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    let obs = ObservationMode::Binary;
    let base = gait.table(motion, obs);
    let mut t = base.clone();
    let config = WorldConfig { motion, observation: obs, ..WorldConfig::default() };
    let mut best = score(&mut t, config, &sizes, eps, pen);
    eprintln!("start {best:.3}");
    for sweep in 0..4 {
        let mut visits = Visits(HashSet::new());
        for &n in &sizes {
            let mut w = World::new(config, &[], &default_shape(n, Pos::new(0, 0))).unwrap();
            let mut rng = rng_from_seed(3);
            for _ in 0..50 {
                w.run_episode(&mut t, &mut rng, &mut visits);
            }
        }
        let mut obs_list: Vec<u32> = visits.0.into_iter().collect();
        obs_list.sort();
        let mut improved = false;
        for &o in &obs_list {
            let o = Observation(o);
            let cur = t.action(o);
            let mut best_a = cur;
            for a in Action::ALL {
                if a == cur {
                    continue;
                }
                t.set(o, a);
                let s = score(&mut t, config, &sizes, eps, pen);
                if s > best + 0.02 {
                    best = s;
                    best_a = a;
                    improved = true;
                }
            }
            t.set(o, best_a);
        }
        eprintln!("sweep {sweep}: {best:.3}");
        if !improved {
            break;
        }
    }
    for (o, a) in t.rules() {
        if base.action(o) != a {
            let p = observation_picture(o, obs, Some(a));
            let b = base.action(o);
            let _ = b;
            let pat = format!("{} / {} / {}", p[0], p[1], p[2]).replace(a.arrow(), "@");
            println!("        Rule::new(\"{pat}\", Action::{a:?}, \"tuned\"),");
        }
    }
}
