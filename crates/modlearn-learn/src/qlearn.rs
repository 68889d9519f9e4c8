//! Distributed Q-learning, the baseline of SPEC section 8.

use modlearn_sim::{Action, ActionSet, Controller, Decision, EpisodeOutcome, NUM_ACTIONS, SimRng, World, below, unit};

use crate::config::QParams;
use crate::options::{Exploration, Mask};
use crate::policy::{exp_nonpositive, pick_probabilities};

#[derive(Clone, Copy, Debug)]
struct Pending {
    observation: u32,
    action: u8,
    x: i64,
}

/// Distributed Q-learning: module `m` keeps `Q_m[o][a]`. The reward of one
/// action is the module's own change in `x` from just before that action to
/// just before its next one (so pushes and falls caused by others count); the
/// next state is its observation at its next turn; the last action of an
/// episode gets a terminal update (no bootstrap) with the change up to the
/// episode's end.
///
/// With `mask = illegal` both exploration and the greedy choice are limited to
/// the legal actions; the bootstrap `max_a Q[o'][a]` is over all actions.
#[derive(Clone, Debug)]
pub struct QLearning {
    tables: Vec<Vec<[f64; NUM_ACTIONS]>>,
    visits: Vec<Vec<u64>>,
    params: QParams,
    tau: f64,
    mask: Mask,
    pending: Vec<Option<Pending>>,
    /// Each module's own score (`x` for locomotion) at the episode's start.
    start_score: Vec<i64>,
}

impl QLearning {
    /// `modules` learners with `Q = 0`.
    pub fn new(modules: usize, obs_size: usize, params: QParams, tau: f64, mask: Mask) -> QLearning {
        QLearning::with_tables(vec![vec![[0.0; NUM_ACTIONS]; obs_size]; modules], params, tau, mask)
    }

    /// One learner per given table.
    pub fn with_tables(tables: Vec<Vec<[f64; NUM_ACTIONS]>>, params: QParams, tau: f64, mask: Mask) -> QLearning {
        let visits = tables.iter().map(|t| vec![0; t.len()]).collect();
        let n = tables.len();
        QLearning { tables, visits, params, tau, mask, pending: vec![None; n], start_score: vec![0; n] }
    }

    /// The Q tables, by module.
    pub fn tables(&self) -> &[Vec<[f64; NUM_ACTIONS]>] {
        &self.tables
    }

    /// Cumulative visits of each observation, by module.
    pub fn visits(&self) -> &[Vec<u64>] {
        &self.visits
    }

    pub(crate) fn visits_mut(&mut self) -> &mut Vec<Vec<u64>> {
        &mut self.visits
    }

    fn explore(&self, q: &[f64; NUM_ACTIONS], allowed: ActionSet, rng: &mut SimRng) -> Action {
        match self.params.exploration {
            Exploration::EpsilonGreedy => {
                if unit(rng) < self.params.epsilon {
                    let k = below(rng, allowed.len() as u32) as usize;
                    return allowed.iter().nth(k).unwrap_or(Action::Nop);
                }
                let best = allowed.iter().map(|a| q[a.index()]).fold(f64::NEG_INFINITY, f64::max);
                let ties = allowed.iter().filter(|a| q[a.index()] == best).count();
                let k = if ties > 1 { below(rng, ties as u32) as usize } else { 0 };
                allowed.iter().filter(|a| q[a.index()] == best).nth(k).unwrap_or(Action::Nop)
            }
            Exploration::Boltzmann => {
                let max = allowed.iter().map(|a| q[a.index()]).fold(f64::NEG_INFINITY, f64::max);
                let mut p = [0.0; NUM_ACTIONS];
                let mut total = 0.0;
                for a in allowed.iter() {
                    let w = exp_nonpositive((q[a.index()] - max) / self.tau);
                    p[a.index()] = w;
                    total += w;
                }
                for x in &mut p {
                    *x /= total;
                }
                Action::ALL[pick_probabilities(&p, unit(rng))]
            }
        }
    }
}

impl Controller for QLearning {
    fn begin_episode(&mut self, world: &World) {
        self.start_score.clear();
        self.start_score.extend((0..world.len() as u32).map(|m| world.module_score(modlearn_sim::ModuleId(m))));
        self.pending.iter_mut().for_each(|p| *p = None);
    }

    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let m = decision.module().index();
        let o = decision.observation().index();
        // The module's own score: `x` walking east (SPEC section 8), its task's otherwise.
        let x = decision.module_score();
        let (alpha, gamma) = (self.params.alpha, self.params.gamma);
        if let Some(p) = self.pending[m] {
            let table = &mut self.tables[m];
            let best = table[o].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let r = (x - p.x) as f64;
            let q = &mut table[p.observation as usize][p.action as usize];
            *q += alpha * (r + gamma * best - *q);
        }
        let allowed = match self.mask {
            Mask::None => ActionSet::ALL,
            Mask::Illegal => decision.legal_actions(),
        };
        let row = self.tables[m][o];
        let a = self.explore(&row, allowed, rng);
        self.visits[m][o] += 1;
        self.pending[m] = Some(Pending { observation: o as u32, action: a.index() as u8, x });
        a
    }

    fn end_episode(&mut self, outcome: &EpisodeOutcome<'_>) {
        let alpha = self.params.alpha;
        for m in 0..self.tables.len() {
            if let Some(p) = self.pending[m].take() {
                let x_end = self.start_score[m] + outcome.local_rewards[m] as i64;
                let r = (x_end - p.x) as f64;
                let q = &mut self.tables[m][p.observation as usize][p.action as usize];
                *q += alpha * (r - *q);
            }
        }
    }
}
