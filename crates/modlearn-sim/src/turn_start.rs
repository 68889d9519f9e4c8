//! The episode loop of decision timing `turn-start` (SPEC v2 section 6): every
//! module observes and chooses at the start of the turn, then the chosen moves
//! execute one at a time in the turn's order; a move that the earlier moves
//! made impossible is not executed. This is the PettingZoo Parallel
//! environment's semantics.
//!
//! The sequential loop (`World::run_from_current`) is untouched: this is a
//! separate loop, chosen once per episode by the world's config.
//!
//! Random draws, in order: the per-episode shuffle, then per turn the turn's
//! shuffle followed by the controller's decisions, asked in the turn's order.
//! [`crate::Stepper::step_turn`] draws the same world randomness, so an
//! episode driven from outside with the same actions is the same episode.
//! Under masking, the legal actions a controller sees are those at its
//! observation, the turn's start.

use crate::config::ModuleOrder;
use crate::episode::{ActionEvent, Controller, Decision, EpisodeOutcome, EpisodeSummary, Observer, shuffle};
use crate::geometry::Action;
use crate::random::SimRng;
use crate::world::{ModuleId, World};

impl World {
    /// [`World::run_from_current`] under decision timing `turn-start`.
    pub(crate) fn run_turn_start_from_current<C, O>(
        &mut self,
        controller: &mut C,
        rng: &mut SimRng,
        observer: &mut O,
    ) -> EpisodeSummary
    where
        C: Controller + ?Sized,
        O: Observer + ?Sized,
    {
        let n = self.len();
        let turns = self.config().turns;
        let order_mode = self.config().order;
        let mut buf = std::mem::take(self.buffers_mut());
        buf.order.clear();
        buf.order.extend(0..n as u32);
        buf.plan.clear();
        buf.plan.resize(n, (crate::world::Observation(0), Action::Nop));
        let start = self.begin_scores(&mut buf);
        if order_mode == ModuleOrder::PerEpisode {
            shuffle(&mut buf.order, rng);
        }
        controller.begin_episode(self);
        observer.episode_start(self);
        let mut success_turn = None;
        let ends = self.config().task.has_success();
        'episode: for turn in 0..turns {
            if order_mode == ModuleOrder::Random {
                shuffle(&mut buf.order, rng);
            }
            // Nothing moves while the modules choose, so each sees the turn's start.
            for &id in &buf.order {
                let module = ModuleId(id);
                let (observation, ring) = self.observe_with_code(module);
                // The legal actions the controller may ask for are the turn
                // start's; the move is decided again when it executes.
                let mut decision = Decision::new(self, module, observation, turn, ring);
                let action = controller.act(&mut decision, rng);
                buf.plan[id as usize] = (observation, action);
            }
            for &id in &buf.order {
                let module = ModuleId(id);
                let (observation, action) = buf.plan[id as usize];
                let outcome = self.try_move(module, action);
                observer.action(self, &ActionEvent { turn, module, observation, action, outcome });
                if ends && self.task_succeeded() {
                    success_turn = Some(turn);
                    break 'episode;
                }
            }
        }
        let (reward, success) = self.end_scores(&mut buf, start, success_turn);
        *self.buffers_mut() = buf;
        let outcome = EpisodeOutcome { reward, local_rewards: self.local_rewards(), turns, success, success_turn };
        controller.end_episode(&outcome);
        observer.episode_end(self, &outcome);
        EpisodeSummary { reward, turns, success, success_turn, moves: self.moves() }
    }
}
