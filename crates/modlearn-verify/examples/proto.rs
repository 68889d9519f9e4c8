use modlearn_gaits::{hand_fast, hand_shape};
use modlearn_sim::{ModuleOrder, MotionModel, ObservationMode, Pos, WorldConfig, default_shape};
use modlearn_verify::{Deterministic, Options, Problem, verify};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let motion: MotionModel = a.get(2).map(|s| s.parse().unwrap()).unwrap_or_default();
    let order: ModuleOrder = a.get(3).map(|s| s.parse().unwrap()).unwrap_or_default();
    let gait = a.get(4).cloned().unwrap_or("fast".into());
    let table = if gait == "fast" {
        hand_fast(motion, ObservationMode::Binary)
    } else {
        hand_shape(motion, ObservationMode::Binary)
    };
    let c = Deterministic::shared(table);
    let config = WorldConfig { motion, order, ..WorldConfig::default() };
    let t = std::time::Instant::now();
    let start = default_shape(n, Pos::new(0, 0));
    let p = Problem { config, obstacles: &[], start: &start, controller: &c };
    let r = verify(&p, &Options { max_states: 50_000_000, ..Options::default() }, &mut |_| {}).unwrap();
    println!(
        "E[R] {} states {} intra {} shapes {} speeds {:?} stall {} p {} worst {:?} witness {:?} in {:?}",
        r.expected_reward,
        r.states,
        r.intra_states,
        r.shapes,
        r.speeds,
        r.stall,
        r.stall_probability,
        r.worst_case,
        r.witness.as_ref().map(|w| (w.kind, w.prefix_turns, w.cycle_turns, w.cycle_displacement)),
        t.elapsed()
    );
}
