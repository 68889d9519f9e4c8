//! Distributed GAPS (SPEC section 8; the paper's Algorithm 2), with
//! optional near-neighbour communication.

use modlearn_sim::{Action, Controller, Decision, EpisodeOutcome, MotionModel, NUM_ACTIONS, Pos, SimRng, World};

use super::options::GapsOptions;
use super::state::{LearnerState, RewardSoFar};
use crate::baseline::Baseline;
use crate::counts::{EpisodeCounts, choose};
use crate::obs_baseline::ObservationBaselines;
use crate::options::{Credit, Mask};
use crate::policy::BoltzmannTable;

/// Which reward distributed GAPS modules learn from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DgapsReward {
    /// Each module its own `R_m = x_m(T) − x_m(0)` (SPEC section 8; the default).
    #[default]
    Local,
    /// Every module the global `R` (the cooperative setting in which DGAPS
    /// provably makes GAPS's updates; for tests and ablations).
    Global,
}

/// Near-neighbour communication of distributed GAPS (all off by default):
/// after an episode each module talks only with the modules touching it in
/// the final configuration (the motion model's connectivity: 8-neighbours in
/// `free`, 4-neighbours in `sliding`). Both use Metropolis weights
/// `w_mn = 1 / (1 + max(deg m, deg n))`, which every pair of neighbours can
/// compute from each other's degree, and whose repeated averaging converges
/// to the plain mean over the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Comm {
    /// Rounds of gossip averaging of the local rewards before the update
    /// (0 = off: each module its own `R_m`). Each round,
    /// `r_m ← r_m + Σ_n w_mn (r_n − r_m)`; many rounds tend to the global `R`.
    pub reward_rounds: u32,
    /// Parameter mixing `μ ∈ [0, 1]` after the update (0 = off):
    /// `θ_m ← θ_m + μ Σ_n w_mn (θ_n − θ_m)`, every row.
    pub mix: f64,
}

impl Comm {
    /// Whether any communication is on.
    pub fn is_on(&self) -> bool {
        self.reward_rounds > 0 || self.mix > 0.0
    }
}

/// The Metropolis weights of the contact graph of `positions`: for each
/// module, its neighbours and their weights.
pub(crate) fn metropolis(positions: &[Pos], motion: MotionModel) -> Vec<Vec<(usize, f64)>> {
    let n = positions.len();
    let touch = |a: Pos, b: Pos| {
        let (dx, dy) = ((a.x - b.x).abs(), (a.y - b.y).abs());
        match motion {
            MotionModel::Free => dx <= 1 && dy <= 1 && dx + dy > 0,
            MotionModel::Sliding => dx + dy == 1,
        }
    };
    let nbrs: Vec<Vec<usize>> =
        (0..n).map(|m| (0..n).filter(|&k| k != m && touch(positions[m], positions[k])).collect()).collect();
    (0..n)
        .map(|m| nbrs[m].iter().map(|&k| (k, 1.0 / (1 + nbrs[m].len().max(nbrs[k].len())) as f64)).collect())
        .collect()
}

/// Distributed GAPS: module `m` keeps its own table `θ_m` (across episodes,
/// whatever its start cell), counts only its own experience and updates with
/// its own reward `R_m`, with its own clock and baseline; optionally it talks
/// with its neighbours ([`Comm`]).
#[derive(Clone, Debug)]
pub struct Dgaps {
    tables: Vec<BoltzmannTable>,
    counts: Vec<EpisodeCounts>,
    visits: Vec<Vec<u64>>,
    alpha: f64,
    tau: f64,
    mask: Mask,
    reward: DgapsReward,
    options: GapsOptions,
    states: Vec<LearnerState>,
    comm: Comm,
    motion: MotionModel,
    pending: Option<(f64, Vec<i32>)>,
    progress: Vec<RewardSoFar>,
    /// With `baseline_per = observation`: each module's `b_o` for every row.
    obs_baselines: Vec<ObservationBaselines>,
}

impl Dgaps {
    /// `modules` learners, each starting from `θ = 0`.
    pub fn new(modules: usize, obs_size: usize, alpha: f64, tau: f64, mask: Mask) -> Dgaps {
        Dgaps::with_tables(vec![BoltzmannTable::new(obs_size, tau); modules], alpha, mask)
    }

    /// One learner per given table (module `m` gets `tables[m]`).
    pub fn with_tables(tables: Vec<BoltzmannTable>, alpha: f64, mask: Mask) -> Dgaps {
        let counts = tables.iter().map(|t| EpisodeCounts::new(t.obs_size(), mask, Credit::Episode, false)).collect();
        let visits = tables.iter().map(|t| vec![0; t.obs_size()]).collect();
        let states = vec![LearnerState::default(); tables.len()];
        let tau = tables.first().map_or(1.0, |t| t.tau());
        Dgaps {
            tables,
            counts,
            visits,
            alpha,
            tau,
            mask,
            reward: DgapsReward::Local,
            options: GapsOptions::default(),
            states,
            comm: Comm::default(),
            motion: MotionModel::Free,
            pending: None,
            progress: Vec::new(),
            obs_baselines: Vec::new(),
        }
    }

    /// Chooses the reward the modules learn from (default [`DgapsReward::Local`]).
    pub fn with_reward(mut self, reward: DgapsReward) -> Dgaps {
        self.reward = reward;
        self
    }

    /// The same learners with the given options.
    pub fn with_options(mut self, options: GapsOptions) -> Dgaps {
        let per_obs = options.per_observation();
        if options.credit != self.options.credit || per_obs != self.options.per_observation() {
            self.counts = self
                .tables
                .iter()
                .map(|t| EpisodeCounts::new(t.obs_size(), self.mask, options.credit, per_obs))
                .collect();
        }
        self.obs_baselines = self.tables.iter().filter_map(|t| options.observation_baselines(t.obs_size())).collect();
        self.options = options;
        self.sync_tau();
        self
    }

    /// The same learners talking with their neighbours in a world of the
    /// given motion model (whose connectivity says who touches whom). With
    /// communication on, the update needs the final configuration: call
    /// [`Dgaps::finish_episode`] after every episode (the [`crate::Trainer`] does).
    pub fn with_comm(mut self, comm: Comm, motion: MotionModel) -> Dgaps {
        self.comm = comm;
        self.motion = motion;
        self
    }

    /// The communication settings.
    pub fn comm(&self) -> &Comm {
        &self.comm
    }

    /// Every module's state beyond its table.
    pub fn states(&self) -> &[LearnerState] {
        &self.states
    }

    /// The modules' states, in place (a world family's per-world baselines are swapped in here).
    pub(crate) fn states_mut(&mut self) -> &mut [LearnerState] {
        &mut self.states
    }

    /// Sets the baselines' rate `β` (a world family's per-world baselines).
    pub(crate) fn set_baseline_rate(&mut self, rate: f64) {
        self.options.baseline = rate;
    }

    /// With `baseline_per = observation`: each module's row baselines `b_o`
    /// (empty when off).
    pub fn observation_baselines(&self) -> Vec<&[Baseline]> {
        self.obs_baselines.iter().map(|b| b.rows.as_slice()).collect()
    }

    pub(crate) fn observation_baselines_ref(&self) -> &[ObservationBaselines] {
        &self.obs_baselines
    }

    pub(crate) fn observation_baselines_mut(&mut self) -> &mut [ObservationBaselines] {
        &mut self.obs_baselines
    }

    /// Restores the modules' states (resume).
    pub fn set_states(&mut self, states: Vec<LearnerState>) {
        assert_eq!(states.len(), self.tables.len(), "one state per module");
        self.states = states;
        self.sync_tau();
    }

    fn sync_tau(&mut self) {
        if self.options.tau_scheduled() {
            for (t, s) in self.tables.iter_mut().zip(&self.states) {
                let tau = self.options.tau_at(self.tau, s.episodes);
                if tau != t.tau() {
                    t.set_tau(tau);
                }
            }
        }
    }

    /// The tables, by module id.
    pub fn tables(&self) -> &[BoltzmannTable] {
        &self.tables
    }

    /// Replaces module `m`'s table (its size must stay the same).
    pub fn set_table(&mut self, m: usize, table: BoltzmannTable) {
        assert_eq!(table.obs_size(), self.tables[m].obs_size(), "table size changed");
        self.tables[m] = table;
    }

    /// Cumulative visits of each observation, by module.
    pub fn visits(&self) -> &[Vec<u64>] {
        &self.visits
    }

    pub(crate) fn visits_mut(&mut self) -> &mut Vec<Vec<u64>> {
        &mut self.visits
    }

    /// Applies every module's update for the episode just run (without
    /// communication). A robot smaller than the table count (a world family's
    /// smaller member) updates the first `N` tables; the others sat the episode out.
    pub fn update(&mut self, reward: f64, local_rewards: &[i32]) {
        let rewards: Vec<f64> = (0..local_rewards.len().min(self.tables.len()))
            .map(|m| match self.reward {
                DgapsReward::Local => local_rewards[m] as f64,
                DgapsReward::Global => reward,
            })
            .collect();
        self.apply(&rewards);
    }

    fn apply(&mut self, rewards: &[f64]) {
        for m in 0..rewards.len() {
            let step = self.states[m].take_episode(&self.options, self.alpha, self.tau, rewards[m]);
            let per_obs = self.obs_baselines.get_mut(m);
            self.counts[m].apply_normalized(
                &mut self.tables[m],
                step,
                self.options.normalize,
                &mut self.visits[m],
                per_obs,
            );
        }
        self.sync_tau();
    }

    /// With communication on: the update of the episode just run, after its
    /// neighbours' exchanges in `world`'s final configuration. Does nothing
    /// if no update is pending (communication off, or already done).
    pub fn finish_episode(&mut self, world: &World) {
        let Some((reward, local)) = self.pending.take() else { return };
        let w = metropolis(world.positions(), self.motion);
        let mut r: Vec<f64> = (0..local.len().min(self.tables.len()))
            .map(|m| match self.reward {
                DgapsReward::Local => local[m] as f64,
                DgapsReward::Global => reward,
            })
            .collect();
        for _ in 0..self.comm.reward_rounds {
            let prev = r.clone();
            for m in 0..r.len() {
                for &(k, wk) in &w[m] {
                    r[m] += wk * (prev[k] - prev[m]);
                }
            }
        }
        self.apply(&r);
        if self.comm.mix > 0.0 {
            let mu = self.comm.mix;
            let snapshot: Vec<Vec<[f64; NUM_ACTIONS]>> = self.tables.iter().map(|t| t.theta().to_vec()).collect();
            for m in 0..w.len().min(self.tables.len()) {
                if w[m].is_empty() {
                    continue;
                }
                for o in 0..snapshot[m].len() {
                    let own = &snapshot[m][o];
                    let mut row = *own;
                    let mut changed = false;
                    for &(k, wk) in &w[m] {
                        let other = &snapshot[k][o];
                        if other != own {
                            changed = true;
                            for a in 0..NUM_ACTIONS {
                                row[a] += mu * wk * (other[a] - own[a]);
                            }
                        }
                    }
                    if changed {
                        self.tables[m].set_row(o, row);
                    }
                }
            }
        }
    }
}

impl Controller for Dgaps {
    fn begin_episode(&mut self, world: &World) {
        if self.options.credit == Credit::ToGo {
            let turns = u64::from(world.config().turns);
            self.progress = (0..world.len())
                .map(|m| {
                    let score = world.module_score(modlearn_sim::ModuleId(m as u32));
                    RewardSoFar::begin(score, 1.0, self.states[m].baseline_now(&self.options), turns)
                })
                .collect();
        }
    }

    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let m = decision.module().index();
        let progress = &mut self.progress;
        choose(&mut self.tables[m], &mut self.counts[m], self.mask, decision, rng, |d| {
            progress[m].next(d.module_score())
        })
    }

    fn end_episode(&mut self, outcome: &EpisodeOutcome<'_>) {
        if self.comm.is_on() {
            self.pending = Some((outcome.reward, outcome.local_rewards.to_vec()));
        } else {
            self.update(outcome.reward, outcome.local_rewards);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use modlearn_sim::default_shape;

    /// Metropolis weights are symmetric and leave a non-negative self weight,
    /// so repeated gossip converges to the plain mean over the robot.
    #[test]
    fn gossip_converges_to_the_mean() {
        for motion in [MotionModel::Free, MotionModel::Sliding] {
            let cells = default_shape(9, Pos::new(0, 0));
            let w = metropolis(&cells, motion);
            for (m, nbrs) in w.iter().enumerate() {
                assert!(nbrs.iter().map(|x| x.1).sum::<f64>() < 1.0);
                for &(k, wk) in nbrs {
                    assert!(w[k].iter().any(|&(j, wj)| j == m && wj == wk), "asymmetric");
                }
            }
            let mut r: Vec<f64> = (0..9).map(|m| m as f64).collect();
            for _ in 0..200 {
                let prev = r.clone();
                for m in 0..9 {
                    for &(k, wk) in &w[m] {
                        r[m] += wk * (prev[k] - prev[m]);
                    }
                }
            }
            assert!(r.iter().all(|x| (x - 4.0).abs() < 1e-9), "{motion:?}: {r:?}");
        }
    }
}
