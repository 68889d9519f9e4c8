//! Prints every rule of every gait as 3×3 pictures (Markdown code blocks),
//! the rule pictures of `docs/gaits.md`.
//!
//! `cargo run -p modlearn-gaits --example print_rules`

use modlearn_gaits::{Gait, draw_rules};
use modlearn_sim::{MotionModel, ObservationMode};

fn main() {
    for gait in Gait::ALL {
        for motion in [MotionModel::Free, MotionModel::Sliding] {
            let rules = gait.rules(motion, ObservationMode::Binary);
            let tuned = rules.iter().filter(|r| r.note == "tuned exception").count();
            println!("### {gait}, {motion}: {} rules ({tuned} tuned exceptions first)\n", rules.len());
            for (i, r) in rules.iter().enumerate().filter(|(_, r)| r.note != "tuned exception") {
                println!("- rule {}: {} → {}", i + 1, r.note, r.action);
            }
            println!("\n```text\n{}```\n", draw_rules(&rules, 10));
        }
    }
}
