//! One module action at a time: an episode driven from outside (a Python
//! environment, a batched stepper) instead of by a [`crate::Controller`].
//!
//! [`Stepper`] owns a [`World`] and replays [`World::run_from_current`]'s
//! sequence of random draws exactly: the per-episode shuffle when the episode
//! begins, then each turn's shuffle before that turn's first action. It shuffles
//! the next turn's order eagerly, right after the previous turn's last action;
//! that is the same point in the draw sequence as `run_from_current`'s shuffle
//! at the top of its turn loop (nothing draws in between), so even a caller that
//! draws its actions from the same generator sees the same episode.

use crate::config::ModuleOrder;
use crate::episode::{ActionEvent, EpisodeOutcome};
use crate::geometry::{Action, ActionSet};
use crate::random::{SimRng, below};
use crate::task::TaskKind;
use crate::world::{ModuleId, Observation, World};

/// An episode stepped one module action at a time (SPEC section 6).
///
/// ```
/// use modlearn_sim::{Action, Pos, Stepper, World, WorldConfig, default_shape, rng_from_seed};
///
/// let world = World::new(WorldConfig::default(), &[], &default_shape(4, Pos::new(0, 0)))?;
/// let mut rng = rng_from_seed(3);
/// let mut stepper = Stepper::new(world);
/// stepper.reset(&mut rng);
/// while let Some(module) = stepper.current() {
///     let _seen = stepper.world().observe(module);
///     stepper.step(Action::E, &mut rng);
/// }
/// assert!(stepper.reward() <= 50.0);
/// # Ok::<(), modlearn_sim::SetupError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Stepper {
    world: World,
    order: Vec<u32>,
    start_x: Vec<i32>,
    start_sum: i64,
    turn: u32,
    slot: usize,
    local: Vec<i32>,
    /// The observations at the start of a `step_turn`, by id.
    seen: Vec<Observation>,
    /// Tasks but `locomotion`: the task's and each module's score at the start.
    start_score: i64,
    start_scores: Vec<i64>,
    /// The turn of the action that made the task succeed.
    success_turn: Option<u32>,
}

impl Stepper {
    /// A stepper over `world`. Call [`Stepper::reset`] (or [`Stepper::begin`])
    /// before the first step; until then the episode counts as over.
    pub fn new(world: World) -> Stepper {
        let turns = world.config().turns;
        let n = world.len();
        Stepper {
            world,
            order: (0..n as u32).collect(),
            start_x: Vec::with_capacity(n),
            start_sum: 0,
            turn: turns,
            slot: 0,
            local: vec![0; n],
            seen: Vec::with_capacity(n),
            start_score: 0,
            start_scores: Vec::new(),
            success_turn: None,
        }
    }

    /// Whether the world's task is not `locomotion` (its rewards are scores).
    fn scored(&self) -> bool {
        self.world.config().task != TaskKind::Locomotion
    }

    /// After an action: the local rewards of a scored task, and its success.
    fn after_action(&mut self, turn: u32) {
        if !self.scored() {
            return;
        }
        for m in 0..self.local.len() {
            self.local[m] = (self.world.module_score(ModuleId(m as u32)) - self.start_scores[m]) as i32;
        }
        if self.success_turn.is_none() && self.world.task_succeeded() {
            self.success_turn = Some(turn);
        }
    }

    /// Starts an episode from a fresh start configuration, as
    /// [`World::run_episode`] does: the random id assignment, then [`Stepper::begin`].
    pub fn reset(&mut self, rng: &mut SimRng) {
        self.world.reset(rng);
        self.begin(rng);
    }

    /// Starts an episode from the robot as it stands, as
    /// [`World::run_from_current`] does (order shuffles included).
    pub fn begin(&mut self, rng: &mut SimRng) {
        let n = self.world.len();
        self.order.clear();
        self.order.extend(0..n as u32);
        self.start_x.clear();
        self.start_x.extend(self.world.positions().iter().map(|p| p.x));
        self.start_sum = self.start_x.iter().map(|&x| x as i64).sum();
        self.local.iter_mut().for_each(|r| *r = 0);
        self.world.reset_moves();
        self.success_turn = None;
        if self.scored() {
            self.start_score = self.world.task_score();
            self.start_scores = (0..n as u32).map(|m| self.world.module_score(ModuleId(m))).collect();
        }
        let mode = self.world.config().order;
        if mode == ModuleOrder::PerEpisode {
            shuffle(&mut self.order, rng);
        }
        self.turn = 0;
        self.slot = 0;
        if self.world.config().turns > 0 && mode == ModuleOrder::Random {
            shuffle(&mut self.order, rng);
        }
    }

    /// The world, read-only.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Gives the world back.
    pub fn into_world(self) -> World {
        self.world
    }

    /// The module whose action is next, or `None` once all `T` turns are done.
    #[inline]
    pub fn current(&self) -> Option<ModuleId> {
        (!self.is_done()).then(|| ModuleId(self.order[self.slot]))
    }

    /// Whether the episode is over: all `T` turns done, or the task succeeded.
    #[inline]
    pub fn is_done(&self) -> bool {
        self.turn >= self.world.config().turns || self.success_turn.is_some()
    }

    /// The turn (from 0) of the action that made the task succeed, if it did.
    pub fn success_turn(&self) -> Option<u32> {
        self.success_turn
    }

    /// The current turn, from 0 (`T` once done).
    #[inline]
    pub fn turn(&self) -> u32 {
        self.turn
    }

    /// The position of the next actor in this turn's order, from 0.
    #[inline]
    pub fn slot(&self) -> usize {
        self.slot
    }

    /// This turn's order of module ids.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The next actor's observation, taken now, just before it acts.
    #[inline]
    pub fn observe_current(&self) -> Option<Observation> {
        self.current().map(|m| self.world.observe(m))
    }

    /// The actions physically possible for the next actor now.
    pub fn legal_actions(&mut self) -> ActionSet {
        match self.current() {
            Some(m) => self.world.legal_actions(m),
            None => ActionSet::EMPTY,
        }
    }

    /// The actions physically possible for module `m` now.
    pub fn legal_actions_of(&mut self, m: ModuleId) -> ActionSet {
        self.world.legal_actions(m)
    }

    /// The next actor tries `action`; returns what happened, or `None` if the
    /// episode is over. After a turn's last action, the next turn's order is
    /// drawn from `rng` (order `random`).
    #[inline]
    pub fn step(&mut self, action: Action, rng: &mut SimRng) -> Option<ActionEvent> {
        let module = self.current()?;
        let observation = self.world.observe(module);
        let outcome = self.world.try_move(module, action);
        let event = ActionEvent { turn: self.turn, module, observation, action, outcome };
        self.local[module.index()] += outcome.to.x - outcome.from.x;
        self.after_action(event.turn);
        self.advance(rng);
        Some(event)
    }

    /// Past one action: the next slot, and after a turn's last action the next
    /// turn's order, drawn from `rng` (order `random`).
    #[inline]
    fn advance(&mut self, rng: &mut SimRng) {
        self.slot += 1;
        if self.slot == self.order.len() {
            self.slot = 0;
            self.turn += 1;
            if !self.is_done() && self.world.config().order == ModuleOrder::Random {
                shuffle(&mut self.order, rng);
            }
        }
    }

    /// A whole turn under decision timing `turn-start` (SPEC v2 section 6):
    /// `actions[m]` is module m's action, chosen from the observations at the
    /// turn's start; they execute in this turn's order (a move that earlier
    /// moves made impossible is not executed). `each` sees every action as it
    /// happens; an event's observation is the module's at the turn's start.
    /// Returns `false` (and does nothing) if the episode is over, the turn is
    /// under way, or `actions` does not have one action per module. The world
    /// randomness drawn is that of [`World::run_episode`] under `turn-start`.
    pub fn step_turn(
        &mut self,
        actions: &[Action],
        rng: &mut SimRng,
        mut each: impl FnMut(&World, &ActionEvent),
    ) -> bool {
        let n = self.world.len();
        if self.is_done() || self.slot != 0 || actions.len() != n {
            return false;
        }
        self.seen.clear();
        self.seen.extend((0..n as u32).map(|m| self.world.observe(ModuleId(m))));
        for _ in 0..n {
            let module = ModuleId(self.order[self.slot]);
            let action = actions[module.index()];
            let outcome = self.world.try_move(module, action);
            let event =
                ActionEvent { turn: self.turn, module, observation: self.seen[module.index()], action, outcome };
            self.local[module.index()] += outcome.to.x - outcome.from.x;
            self.after_action(event.turn);
            self.advance(rng);
            each(&self.world, &event);
            if self.success_turn.is_some() {
                break;
            }
        }
        true
    }

    /// The global reward so far: `X(now) − X(0)` for `locomotion`, the
    /// task's score's change (and its success bonus) for the others.
    pub fn reward(&self) -> f64 {
        if !self.scored() {
            return (self.world.sum_x() - self.start_sum) as f64 / self.world.len().max(1) as f64;
        }
        let turns = self.world.config().turns as f64;
        let bonus = self.success_turn.map_or(0.0, |t| (turns - t as f64) / turns);
        (self.world.task_score() - self.start_score) as f64 + bonus
    }

    /// The local rewards so far (`x_m(now) − x_m(0)` for `locomotion`), by module id.
    pub fn local_rewards(&self) -> &[i32] {
        &self.local
    }

    /// Whether the task succeeded (`None` for tasks without a success).
    pub fn success(&self) -> Option<bool> {
        self.world.config().task.has_success().then_some(self.success_turn.is_some())
    }

    /// The episode's outcome so far (final once [`Stepper::is_done`]).
    pub fn outcome(&self) -> EpisodeOutcome<'_> {
        EpisodeOutcome {
            reward: self.reward(),
            local_rewards: &self.local,
            turns: self.world.config().turns,
            success: self.success(),
            success_turn: self.success_turn,
        }
    }
}

/// The same Fisher–Yates shuffle as the episode loop's (same draws).
fn shuffle(order: &mut [u32], rng: &mut SimRng) {
    for i in (1..order.len()).rev() {
        let j = below(rng, i as u32 + 1) as usize;
        order.swap(i, j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::{Controller, Decision, Observer, RandomController};
    use crate::trace::TraceWriter;
    use crate::{GroundMode, MotionModel, Pos, WorldConfig, default_shape, rng_from_seed};

    /// Replays a fixed list of actions, drawing nothing from the generator.
    struct Replay(Vec<Action>, usize);

    impl Controller for Replay {
        fn act(&mut self, _d: &mut Decision<'_>, _rng: &mut SimRng) -> Action {
            let a = self.0[self.1 % self.0.len()];
            self.1 += 1;
            a
        }
    }

    fn fixed_actions(seed: u64, len: usize) -> Vec<Action> {
        let mut r = rng_from_seed(seed ^ 0x5eed);
        (0..len).map(|_| Action::ALL[below(&mut r, 9) as usize]).collect()
    }

    /// The trace of an episode driven by a stepper, whose actions come from `pick`.
    fn stepper_trace(
        world: World,
        rng: &mut SimRng,
        mut pick: impl FnMut(&World, ModuleId, &mut SimRng) -> Action,
    ) -> String {
        let mut st = Stepper::new(world);
        let mut tw = TraceWriter::new(Vec::new());
        st.reset(rng);
        tw.episode_start(st.world());
        while let Some(m) = st.current() {
            let a = pick(st.world(), m, rng);
            let e = st.step(a, rng).expect("a step");
            tw.action(st.world(), &e);
        }
        let local = st.local_rewards().to_vec();
        let outcome = EpisodeOutcome {
            reward: st.reward(),
            local_rewards: &local,
            turns: st.world().config().turns,
            success: st.success(),
            success_turn: st.success_turn(),
        };
        tw.episode_end(st.world(), &outcome);
        String::from_utf8(tw.finish().expect("trace")).expect("utf-8")
    }

    fn episode_trace<C: Controller>(mut world: World, rng: &mut SimRng, c: &mut C) -> String {
        let mut tw = TraceWriter::new(Vec::new());
        world.run_episode(c, rng, &mut tw);
        String::from_utf8(tw.finish().expect("trace")).expect("utf-8")
    }

    fn worlds() -> Vec<World> {
        let mut out = Vec::new();
        for motion in [MotionModel::Free, MotionModel::Sliding] {
            for order in ModuleOrder::ALL {
                for ground in [GroundMode::Solid, GroundMode::Hidden] {
                    let config = WorldConfig { motion, order: *order, ground, turns: 12, ..WorldConfig::default() };
                    out.push(World::new(config, &[], &default_shape(9, Pos::new(0, 0))).expect("world"));
                    let obstacles = [Pos::new(4, 0), Pos::new(5, 0), Pos::new(5, 1)];
                    let config = WorldConfig { observation: crate::ObservationMode::Ternary, ..config };
                    out.push(World::new(config, &obstacles, &default_shape(6, Pos::new(0, 0))).expect("world"));
                }
            }
        }
        out
    }

    #[test]
    fn fixed_actions_give_the_episode_loop_trace() {
        for (i, world) in worlds().into_iter().enumerate() {
            for seed in 0..4u64 {
                let actions = fixed_actions(seed + 10 * i as u64, 12 * 9);
                let expected = episode_trace(world.clone(), &mut rng_from_seed(seed), &mut Replay(actions.clone(), 0));
                let mut k = 0;
                let got = stepper_trace(world.clone(), &mut rng_from_seed(seed), |_, _, _| {
                    k += 1;
                    actions[(k - 1) % actions.len()]
                });
                assert_eq!(got, expected, "world {i}, seed {seed}");
            }
        }
    }

    #[test]
    fn a_controller_drawing_from_the_same_generator_sees_the_same_episode() {
        for (i, world) in worlds().into_iter().enumerate() {
            let expected = episode_trace(world.clone(), &mut rng_from_seed(i as u64), &mut RandomController);
            let got =
                stepper_trace(world, &mut rng_from_seed(i as u64), |_, _, rng| Action::ALL[below(rng, 9) as usize]);
            assert_eq!(got, expected, "world {i}");
        }
    }

    #[test]
    fn several_episodes_continue_one_generator_like_run_episode() {
        let world = worlds().remove(0);
        let mut a = world.clone();
        let mut rng_a = rng_from_seed(5);
        let mut st = Stepper::new(world);
        let mut rng_b = rng_from_seed(5);
        for _ in 0..5 {
            let r = a.run_episode(&mut Replay(vec![Action::E, Action::NE, Action::N], 0), &mut rng_a, &mut ()).reward;
            st.reset(&mut rng_b);
            let mut k = 0;
            while st.current().is_some() {
                st.step([Action::E, Action::NE, Action::N][k % 3], &mut rng_b);
                k += 1;
            }
            assert_eq!(st.reward(), r);
            assert_eq!(st.local_rewards(), a.local_rewards());
        }
    }
}
