//! Integration tests of the learners (one binary, one module per area).
#![allow(clippy::needless_range_loop)]

mod equivalence;
mod family;
mod gaps_update;
mod ingredients;
mod limits;
mod masked_gradient;
mod softmax;
mod trainer;

use modlearn_sim::{ActionEvent, Observer, World};

/// Records every action event of an episode.
#[derive(Default)]
pub struct Recorder(pub Vec<ActionEvent>);

impl Observer for Recorder {
    fn action(&mut self, _world: &World, event: &ActionEvent) {
        self.0.push(*event);
    }
}
