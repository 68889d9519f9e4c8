//! Episodes: turns of module actions chosen by a [`Controller`], watched by an
//! [`Observer`] (such as a [`crate::TraceWriter`]).

use crate::config::{DecisionTiming, ModuleOrder};
use crate::geometry::{Action, ActionSet, Pos};
use crate::random::{SimRng, below};
use crate::task::TaskKind;
use crate::world::{EpisodeBuffers, ModuleId, MoveOutcome, Observation, RingRead, World};

/// What a controller sees when it is asked for a module's action.
pub struct Decision<'a> {
    world: &'a mut World,
    module: ModuleId,
    observation: Observation,
    turn: u32,
    ring: RingRead,
    /// The legal actions, once asked for: the move is then executed without
    /// being decided again.
    legal: Option<ActionSet>,
}

impl<'a> Decision<'a> {
    /// The decision of `module`, which observed `observation` (read from
    /// `ring`, which must still be its ring) in `turn`.
    pub(crate) fn new(
        world: &'a mut World,
        module: ModuleId,
        observation: Observation,
        turn: u32,
        ring: RingRead,
    ) -> Decision<'a> {
        Decision { world, module, observation, turn, ring, legal: None }
    }
}

impl Decision<'_> {
    /// The acting module.
    #[inline]
    pub fn module(&self) -> ModuleId {
        self.module
    }

    /// Its observation, taken just before it acts (decision timing
    /// `turn-start`: at the turn's start, which is when it chooses).
    #[inline]
    pub fn observation(&self) -> Observation {
        self.observation
    }

    /// The turn, from 0.
    #[inline]
    pub fn turn(&self) -> u32 {
        self.turn
    }

    /// The module's cell (for learners whose reward is the module's own motion).
    #[inline]
    pub fn position(&self) -> Pos {
        self.world.position(self.module)
    }

    /// The actions that are physically possible now (`Nop` always is): one
    /// ring lookup, and one analysis of the robot when the ring cannot decide
    /// every move ([`World::legal_actions`]). Asked twice, it answers from
    /// memory; the chosen move is then not decided again.
    #[inline]
    pub fn legal_actions(&mut self) -> ActionSet {
        match self.legal {
            Some(legal) => legal,
            None => {
                let legal = self.world.legal_actions_with_code(self.module, self.ring);
                self.legal = Some(legal);
                legal
            }
        }
    }

    /// The world, read-only.
    pub fn world(&self) -> &World {
        self.world
    }

    /// The acting module's own running score (`x` for `locomotion`; see
    /// [`World::module_score`]), from which its local reward is measured.
    #[inline]
    pub fn module_score(&self) -> i64 {
        self.world.module_score(self.module)
    }
}

/// The end of an episode, as told to controllers and observers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeOutcome<'a> {
    /// Global reward `R` (for `locomotion`, `X(T) − X(0)`; SPEC v3 section 13 for the others).
    pub reward: f64,
    /// Local rewards `R_m` (for `locomotion`, `x_m(T) − x_m(0)`), by module id.
    pub local_rewards: &'a [i32],
    /// The episode's length `T`.
    pub turns: u32,
    /// Whether the task succeeded (`None` for tasks without a success).
    pub success: Option<bool>,
    /// The turn (from 0) of the action that made the task succeed, if it did.
    pub success_turn: Option<u32>,
}

impl EpisodeOutcome<'_> {
    /// The global reward as a percentage of its upper bound `T`.
    pub fn percent_of_t(&self) -> f64 {
        percent_of_t(self.reward, self.turns)
    }
}

/// `reward / T` as a percentage (SPEC section 7: `R ≤ T`).
pub fn percent_of_t(reward: f64, turns: u32) -> f64 {
    100.0 * reward / turns as f64
}

/// A policy for every module: observation in, action out.
pub trait Controller {
    /// Called once before the first turn of every episode.
    fn begin_episode(&mut self, _world: &World) {}

    /// The action of the module described by `decision`.
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action;

    /// Called once after the last turn, with the rewards.
    fn end_episode(&mut self, _outcome: &EpisodeOutcome<'_>) {}
}

impl<C: Controller + ?Sized> Controller for &mut C {
    fn begin_episode(&mut self, world: &World) {
        (**self).begin_episode(world)
    }
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        (**self).act(decision, rng)
    }
    fn end_episode(&mut self, outcome: &EpisodeOutcome<'_>) {
        (**self).end_episode(outcome)
    }
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn begin_episode(&mut self, world: &World) {
        (**self).begin_episode(world)
    }
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        (**self).act(decision, rng)
    }
    fn end_episode(&mut self, outcome: &EpisodeOutcome<'_>) {
        (**self).end_episode(outcome)
    }
}

/// Picks each of the nine actions with equal probability.
#[derive(Clone, Copy, Debug, Default)]
pub struct RandomController;

impl Controller for RandomController {
    #[inline]
    fn act(&mut self, _decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        Action::ALL[below(rng, 9) as usize]
    }
}

/// One module action, as it happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ActionEvent {
    /// The turn, from 0.
    pub turn: u32,
    /// The acting module.
    pub module: ModuleId,
    /// What it observed just before acting.
    pub observation: Observation,
    /// What it chose.
    pub action: Action,
    /// What happened.
    pub outcome: MoveOutcome,
}

/// Watches an episode; `()` watches nothing and costs nothing.
pub trait Observer {
    /// After the start configuration is placed, before the first turn.
    fn episode_start(&mut self, _world: &World) {}
    /// After every module action.
    fn action(&mut self, _world: &World, _event: &ActionEvent) {}
    /// After the last turn.
    fn episode_end(&mut self, _world: &World, _outcome: &EpisodeOutcome<'_>) {}
}

impl Observer for () {}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn episode_start(&mut self, world: &World) {
        (**self).episode_start(world)
    }
    fn action(&mut self, world: &World, event: &ActionEvent) {
        (**self).action(world, event)
    }
    fn episode_end(&mut self, world: &World, outcome: &EpisodeOutcome<'_>) {
        (**self).episode_end(world, outcome)
    }
}

/// The result of one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeSummary {
    /// Global reward `R` (for `locomotion`, `X(T) − X(0)`).
    pub reward: f64,
    /// `T`.
    pub turns: u32,
    /// Whether the task succeeded (`None` for tasks without a success).
    pub success: Option<bool>,
    /// The turn (from 0) of the action that made the task succeed.
    pub success_turn: Option<u32>,
    /// Moves executed in the episode (counted for tasks other than `locomotion`).
    pub moves: Option<u64>,
}

impl EpisodeSummary {
    /// The reward as a percentage of `T`.
    pub fn percent_of_t(&self) -> f64 {
        percent_of_t(self.reward, self.turns)
    }
}

impl World {
    /// Runs one episode from a fresh start configuration (SPEC section 6):
    /// `T` turns, every module acting once a turn in the configured order,
    /// observing just before it acts (or, with decision timing `turn-start`,
    /// every module observing and choosing at the turn's start). Local rewards are then in
    /// [`World::local_rewards`].
    pub fn run_episode<C, O>(&mut self, controller: &mut C, rng: &mut SimRng, observer: &mut O) -> EpisodeSummary
    where
        C: Controller + ?Sized,
        O: Observer + ?Sized,
    {
        self.reset(rng);
        self.run_from_current(controller, rng, observer)
    }

    /// Runs one episode from the robot as it stands (after [`World::reset`] or
    /// [`World::reset_to`]), with the world's decision timing.
    pub fn run_from_current<C, O>(&mut self, controller: &mut C, rng: &mut SimRng, observer: &mut O) -> EpisodeSummary
    where
        C: Controller + ?Sized,
        O: Observer + ?Sized,
    {
        if self.config().timing == DecisionTiming::TurnStart {
            return self.run_turn_start_from_current(controller, rng, observer);
        }
        // The loop comes in two copies: the paper's world (no task but
        // locomotion, no sensors) asks nothing of the task per action.
        if self.task_is_plain() {
            self.run_sequential::<false, C, O>(controller, rng, observer)
        } else {
            self.run_sequential::<true, C, O>(controller, rng, observer)
        }
    }

    /// The sequential episode loop; `TASK`: whether the world's task or
    /// sensors need asking (false for plain locomotion).
    fn run_sequential<const TASK: bool, C, O>(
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
        let start = self.begin_scores(&mut buf);
        if order_mode == ModuleOrder::PerEpisode {
            shuffle(&mut buf.order, rng);
        }
        controller.begin_episode(self);
        observer.episode_start(self);
        let mut success_turn = None;
        let ends = TASK && self.config().task.has_success();
        'episode: for turn in 0..turns {
            if order_mode == ModuleOrder::Random {
                shuffle(&mut buf.order, rng);
            }
            for &id in &buf.order {
                let module = ModuleId(id);
                let (observation, ring) = self.observe_for::<TASK>(module);
                let mut decision = Decision { world: self, module, observation, turn, ring, legal: None };
                let action = controller.act(&mut decision, rng);
                // The controller cannot change the cells (see `try_move_with_code`),
                // so the ring read for the observation is still the mover's
                // ring, and legal actions it asked for are still legal.
                let outcome = match decision.legal {
                    None => self.try_move_with_code::<TASK>(module, action, ring),
                    Some(legal) => self.apply_decided::<TASK>(module, action, ring, legal.contains(action)),
                };
                observer.action(self, &ActionEvent { turn, module, observation, action, outcome });
                if ends && self.task_succeeded() {
                    success_turn = Some(turn);
                    break 'episode;
                }
            }
        }
        let (reward, success) = self.end_scores(&mut buf, start, success_turn);
        // Put the buffers back before the end callbacks, so that an observer
        // reading `world.local_rewards()` in `episode_end` sees this episode's
        // rewards (it used to see an empty slice).
        *self.buffers_mut() = buf;
        let outcome = EpisodeOutcome { reward, local_rewards: self.local_rewards(), turns, success, success_turn };
        controller.end_episode(&outcome);
        observer.episode_end(self, &outcome);
        EpisodeSummary { reward, turns, success, success_turn, moves: self.moves() }
    }

    /// Records the scores an episode's rewards are measured from (the task's
    /// and each module's) and starts its count of moves.
    pub(crate) fn begin_scores(&mut self, buf: &mut EpisodeBuffers) -> i64 {
        self.reset_moves();
        buf.start_x.clear();
        buf.start_x.extend(self.positions().iter().map(|p| p.x));
        if self.config().task == TaskKind::Locomotion {
            return buf.start_x.iter().map(|&x| x as i64).sum();
        }
        buf.start_scores.clear();
        buf.start_scores.extend((0..self.len() as u32).map(|m| self.module_score(ModuleId(m))));
        self.task_score()
    }

    /// The episode's rewards (SPEC v3 section 13) from the scores recorded by
    /// [`World::begin_scores`], into `buf.local`; returns `R` and the success.
    pub(crate) fn end_scores(
        &mut self,
        buf: &mut EpisodeBuffers,
        start: i64,
        success_turn: Option<u32>,
    ) -> (f64, Option<bool>) {
        let task = self.config().task;
        buf.local.clear();
        if task == TaskKind::Locomotion {
            buf.local.extend(self.positions().iter().zip(&buf.start_x).map(|(p, &x0)| p.x - x0));
            return ((self.sum_x() - start) as f64 / self.len() as f64, None);
        }
        buf.local.extend((0..self.len()).map(|m| (self.module_score(ModuleId(m as u32)) - buf.start_scores[m]) as i32));
        let turns = self.config().turns as f64;
        let bonus = success_turn.map_or(0.0, |t| (turns - t as f64) / turns);
        let reward = (self.task_score() - start) as f64 + bonus;
        (reward, task.has_success().then_some(success_turn.is_some()))
    }

    /// The local rewards `R_m` of the last episode, by module id.
    pub fn local_rewards(&self) -> &[i32] {
        &self.buffers().local
    }
}

pub(crate) fn shuffle(order: &mut [u32], rng: &mut SimRng) {
    for i in (1..order.len()).rev() {
        let j = below(rng, i as u32 + 1) as usize;
        order.swap(i, j);
    }
}
