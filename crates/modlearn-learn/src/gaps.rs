//! GAPS and distributed GAPS (SPEC section 8; the paper's Algorithms 1 and 2).

use modlearn_sim::{Action, Controller, Decision, EpisodeOutcome, MotionModel, NUM_ACTIONS, Pos, SimRng, World};
use serde::{Deserialize, Serialize};

use crate::counts::{Credit, EpisodeCounts, Step, choose};
use crate::error::LearnError;
use crate::obs_baseline::{BaselinePer, ObservationBaselines};
use crate::policy::{BoltzmannTable, Mask};

/// How the GAPS step is scaled by the episode's visits (option `normalize`).
///
/// The paper's step `α R (C − π N)` grows with the number of visits, about
/// `N · T`, so a good `α` depends on the robot's size and the episode's length.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Normalize {
    /// The paper's step (the default).
    #[default]
    None,
    /// The step times `450 / Σ_o N[o]` (450 = 9 modules × 50 turns): the same
    /// as `none` at `N = 9, T = 50`, and `α` keeps its meaning at other sizes
    /// (IGAPS stages, warm starts).
    Episode,
    /// Each visited row's step divided by its visits `N[o]`:
    /// `θ[o][a] += α R (C[o][a]/N[o] − π(a|o))`, so that a rarely seen
    /// observation learns as fast as a common one.
    Row,
}

impl Normalize {
    /// The config name (`none`, `episode`, `row`).
    pub const fn name(self) -> &'static str {
        match self {
            Normalize::None => "none",
            Normalize::Episode => "episode",
            Normalize::Row => "row",
        }
    }
}

impl std::fmt::Display for Normalize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Normalize {
    type Err = LearnError;
    fn from_str(s: &str) -> Result<Normalize, LearnError> {
        match s {
            "none" => Ok(Normalize::None),
            "episode" => Ok(Normalize::Episode),
            "row" => Ok(Normalize::Row),
            _ => {
                Err(LearnError::UnknownName { what: "normalize", value: s.to_string(), expected: "none, episode, row" })
            }
        }
    }
}

/// The visits of one episode at `N = 9, T = 50`, the reference of [`Normalize::Episode`].
pub const REFERENCE_VISITS: f64 = 450.0;

/// The ingredients of a GAPS-family update beyond the paper's (every one off
/// in [`GapsOptions::default`], which is the paper's algorithm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GapsOptions {
    /// Reward baseline rate `β` (0 = off): the update uses `R − b`, where `b`
    /// is the running mean of the learner's past rewards (exact mean over the
    /// first `1/β` episodes, then exponential with rate `β`).
    pub baseline: f64,
    /// Step-size schedule `t0` (0 = off): `α_t = α / (1 + t / t0)` at the
    /// learner's episode `t` (from 0).
    pub alpha_decay: u64,
    /// Temperature schedule (0 = off): the episode-`t` temperature goes from
    /// `tau_start` to the final `τ` over `tau_episodes` episodes, linearly in
    /// `1/τ`, then stays at `τ`.
    pub tau_start: f64,
    /// The length of the temperature schedule, in episodes.
    pub tau_episodes: u64,
    /// Step normalisation by visits.
    pub normalize: Normalize,
    /// Which reward each visit is credited with.
    pub credit: Credit,
    /// Late sharpening (0 = off): from episode `tau_end_start` on, the
    /// temperature goes from the final `τ` to `tau_end` over
    /// `tau_end_episodes` episodes, linearly in `1/τ`, and `α` follows it
    /// (`α τ_t / τ`), so that the policy sharpens towards its best actions
    /// while the step in `θ/τ` stays the same size.
    pub tau_end: f64,
    /// The episode at which sharpening starts.
    pub tau_end_start: u64,
    /// The length of the sharpening, in episodes.
    pub tau_end_episodes: u64,
    /// One baseline per learner, or one per observation of each table
    /// (`crate::obs_baseline`; needs `baseline > 0`).
    pub baseline_per: BaselinePer,
}

impl GapsOptions {
    /// The step size of the learner's episode `t` (from 0).
    pub fn alpha_at(&self, alpha: f64, t: u64) -> f64 {
        if self.alpha_decay == 0 { alpha } else { alpha / (1.0 + t as f64 / self.alpha_decay as f64) }
    }

    /// The step size of episode `t` with late sharpening applied (`α τ_t / τ`).
    pub fn sharpened_alpha_at(&self, alpha: f64, tau: f64, t: u64) -> f64 {
        let a = self.alpha_at(alpha, t);
        match self.sharpening(tau, t) {
            Some(ratio) => a / ratio,
            None => a,
        }
    }

    /// The temperature of episode `t` (from 0) for a final temperature `tau`.
    pub fn tau_at(&self, tau: f64, t: u64) -> f64 {
        if let Some(ratio) = self.sharpening(tau, t) {
            return tau / ratio;
        }
        if self.tau_start <= 0.0 || t >= self.tau_episodes {
            return tau;
        }
        let f = t as f64 / self.tau_episodes as f64;
        let inv = (1.0 - f) / self.tau_start + f / tau;
        1.0 / inv
    }

    /// During late sharpening, `τ / τ_t` at episode `t` (`1/τ_t` linear from
    /// `1/τ` to `1/τ_end`).
    fn sharpening(&self, tau: f64, t: u64) -> Option<f64> {
        if self.tau_end <= 0.0 || t < self.tau_end_start {
            return None;
        }
        let f = ((t - self.tau_end_start) as f64 / self.tau_end_episodes.max(1) as f64).min(1.0);
        Some((1.0 - f) + f * tau / self.tau_end)
    }

    /// Whether each observation keeps its own baseline (or offset).
    pub fn per_observation(&self) -> bool {
        self.baseline > 0.0 && self.baseline_per != BaselinePer::Run
    }

    /// Per-observation baselines for a table of `obs_size` rows, if they are on.
    pub(crate) fn observation_baselines(&self, obs_size: usize) -> Option<ObservationBaselines> {
        let offset = self.baseline_per == BaselinePer::ObservationOffset;
        self.per_observation().then(|| ObservationBaselines::new(obs_size, self.baseline, offset))
    }

    fn tau_scheduled(&self) -> bool {
        (self.tau_start > 0.0 && self.tau_episodes > 0) || self.tau_end > 0.0
    }
}

/// A running mean of past rewards (the baseline `b`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// The current `b` (0 before any episode).
    pub mean: f64,
    /// Rewards seen.
    pub count: u64,
}

impl Baseline {
    /// Takes in one reward with rate `β`: `b += max(β, 1/count) · (R − b)`.
    pub fn push(&mut self, reward: f64, rate: f64) {
        self.count += 1;
        let r = rate.max(1.0 / self.count as f64);
        self.mean += r * (reward - self.mean);
    }
}

/// A learner's state beyond its table: episodes learned from (the clock of
/// the schedules) and its baseline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LearnerState {
    /// Episodes this learner has updated from.
    pub episodes: u64,
    /// Its reward baseline.
    pub baseline: Baseline,
}

impl LearnerState {
    /// The step `α_t · (R − b)` of the episode just run; then advances the
    /// clock and takes `reward` into the baseline.
    pub fn step(&mut self, options: &GapsOptions, alpha: f64, reward: f64) -> f64 {
        let s = self.take_episode(options, alpha, 1.0, reward);
        s.alpha * s.advantage
    }

    /// The step of the episode just run (`α_t`, `R − b`, `R`); then advances
    /// the clock and takes `reward` into the baseline.
    pub(crate) fn take_episode(&mut self, options: &GapsOptions, alpha: f64, tau: f64, reward: f64) -> Step {
        let a = options.sharpened_alpha_at(alpha, tau, self.episodes);
        let advantage = if options.baseline > 0.0 {
            let adv = reward - self.baseline.mean;
            self.baseline.push(reward, options.baseline);
            adv
        } else {
            reward
        };
        self.episodes += 1;
        Step { alpha: a, advantage, reward }
    }

    /// The baseline credited to an episode about to run (0 when off, or
    /// when each observation has its own in place of the run's).
    fn baseline_now(&self, options: &GapsOptions) -> f64 {
        if options.baseline > 0.0 && options.baseline_per != BaselinePer::Observation {
            self.baseline.mean
        } else {
            0.0
        }
    }
}

/// Where an episode stands, for `credit = to-go`: a visit's `Y_t` is the
/// progress so far plus the share of the baseline still to come.
#[derive(Clone, Copy, Debug, Default)]
struct Progress {
    /// `Σ x` (GAPS) or the module's `x` (DGAPS) at the episode's start.
    start: i64,
    /// Divides `Σ x` into the centre of mass (`N`; 1 for one module).
    per: f64,
    /// The baseline of this episode.
    baseline: f64,
    /// Decisions so far this episode, and in all.
    decisions: u64,
    total: f64,
}

impl Progress {
    fn begin(start: i64, per: f64, baseline: f64, total: u64) -> Progress {
        Progress { start, per, baseline, decisions: 0, total: total as f64 }
    }

    /// `Y_t` of the next decision, whose own `x` (or `Σ x`) is `now`.
    #[inline]
    fn next(&mut self, now: i64) -> f64 {
        let y = (now - self.start) as f64 / self.per + self.baseline * (1.0 - self.decisions as f64 / self.total);
        self.decisions += 1;
        y
    }
}

/// Centralised GAPS: one Boltzmann table shared by all modules; counts over
/// all modules and turns; after each episode
/// `θ[o][a] += α · R · (C[o][a] − π(a|o) · N[o])` with the global reward `R`
/// (with `mask = illegal`, the masked policy's gradient, SPEC section 8).
/// [`GapsOptions`] add a baseline, schedules and normalisation (all off by default).
///
/// As a [`Controller`] it learns from the episodes it is run in: the update
/// happens in [`Controller::end_episode`].
#[derive(Clone, Debug)]
pub struct Gaps {
    table: BoltzmannTable,
    alpha: f64,
    tau: f64,
    mask: Mask,
    counts: EpisodeCounts,
    visits: Vec<u64>,
    options: GapsOptions,
    state: LearnerState,
    progress: Progress,
    /// With `baseline_per = observation`: `b_o` for every row.
    obs_baselines: Option<ObservationBaselines>,
}

impl Gaps {
    /// A learner starting from `θ = 0`.
    pub fn new(obs_size: usize, alpha: f64, tau: f64, mask: Mask) -> Gaps {
        Gaps::with_table(BoltzmannTable::new(obs_size, tau), alpha, mask)
    }

    /// A learner starting from the given table (IGAPS stages, resumed runs);
    /// its temperature is the final `τ` of any temperature schedule.
    pub fn with_table(table: BoltzmannTable, alpha: f64, mask: Mask) -> Gaps {
        let n = table.obs_size();
        Gaps {
            counts: EpisodeCounts::new(n, mask, Credit::Episode, false),
            visits: vec![0; n],
            tau: table.tau(),
            table,
            alpha,
            mask,
            options: GapsOptions::default(),
            state: LearnerState::default(),
            progress: Progress::default(),
            obs_baselines: None,
        }
    }

    /// The same learner with the given options.
    pub fn with_options(mut self, options: GapsOptions) -> Gaps {
        let n = self.table.obs_size();
        if options.credit != self.options.credit || options.per_observation() != self.options.per_observation() {
            self.counts = EpisodeCounts::new(n, self.mask, options.credit, options.per_observation());
        }
        self.obs_baselines = options.observation_baselines(n);
        self.options = options;
        self.sync_tau();
        self
    }

    /// The options.
    pub fn options(&self) -> &GapsOptions {
        &self.options
    }

    /// The state beyond the table (clock, baseline).
    pub fn state(&self) -> LearnerState {
        self.state
    }

    /// The state, in place (a world family's per-world baseline is swapped in here).
    pub(crate) fn state_mut(&mut self) -> &mut LearnerState {
        &mut self.state
    }

    /// Sets the baseline's rate `β` (a world family's per-world baselines).
    pub(crate) fn set_baseline_rate(&mut self, rate: f64) {
        self.options.baseline = rate;
    }

    /// With `baseline_per = observation`: every row's baseline `b_o`.
    pub fn observation_baselines(&self) -> Option<&[Baseline]> {
        self.obs_baselines.as_ref().map(|b| b.rows.as_slice())
    }

    pub(crate) fn observation_baselines_ref(&self) -> Option<&ObservationBaselines> {
        self.obs_baselines.as_ref()
    }

    pub(crate) fn observation_baselines_mut(&mut self) -> Option<&mut ObservationBaselines> {
        self.obs_baselines.as_mut()
    }

    /// Restores the state beyond the table (resume).
    pub fn set_state(&mut self, state: LearnerState) {
        self.state = state;
        self.sync_tau();
    }

    /// Sets the table's temperature to the schedule's at the current clock.
    fn sync_tau(&mut self) {
        if self.options.tau_scheduled() {
            let tau = self.options.tau_at(self.tau, self.state.episodes);
            if tau != self.table.tau() {
                self.table.set_tau(tau);
            }
        }
    }

    /// The table.
    pub fn table(&self) -> &BoltzmannTable {
        &self.table
    }

    /// The table, by value.
    pub fn into_table(self) -> BoltzmannTable {
        self.table
    }

    /// The learning rate `α`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// The mask.
    pub fn mask(&self) -> Mask {
        self.mask
    }

    /// Cumulative visits of each observation, over all updates so far.
    pub fn visits(&self) -> &[u64] {
        &self.visits
    }

    pub(crate) fn visits_mut(&mut self) -> &mut Vec<u64> {
        &mut self.visits
    }

    /// A new IGAPS stage: same parameters and options, visits from zero;
    /// with `restart`, also the clock and baseline (the schedules start again).
    pub(crate) fn next_stage(&mut self, restart: bool, soften: f64) {
        self.visits.iter_mut().for_each(|v| *v = 0);
        if soften != 1.0 {
            for o in 0..self.table.obs_size() {
                let row = self.table.row(o).map(|t| t * soften);
                self.table.set_row(o, row);
            }
        }
        if restart {
            self.state = LearnerState::default();
            if let Some(b) = &mut self.obs_baselines {
                b.reset();
            }
            self.sync_tau();
        }
    }

    /// Applies the update for the episode just run with global reward `reward`.
    pub fn update(&mut self, reward: f64) {
        let step = self.state.take_episode(&self.options, self.alpha, self.tau, reward);
        let per_obs = self.obs_baselines.as_mut();
        self.counts.apply_normalized(&mut self.table, step, self.options.normalize, &mut self.visits, per_obs);
        self.sync_tau();
    }
}

impl Controller for Gaps {
    fn begin_episode(&mut self, world: &World) {
        if self.options.credit == Credit::ToGo {
            let n = world.len();
            let total = n as u64 * u64::from(world.config().turns);
            self.progress = Progress::begin(world.sum_x(), n as f64, self.state.baseline_now(&self.options), total);
        }
    }

    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let progress = &mut self.progress;
        choose(&mut self.table, &mut self.counts, self.mask, decision, rng, |d| progress.next(d.world().sum_x()))
    }

    fn end_episode(&mut self, outcome: &EpisodeOutcome<'_>) {
        self.update(outcome.reward);
    }
}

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
    progress: Vec<Progress>,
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
                    let x = world.positions()[m].x as i64;
                    Progress::begin(x, 1.0, self.states[m].baseline_now(&self.options), turns)
                })
                .collect();
        }
    }

    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let m = decision.module().index();
        let progress = &mut self.progress;
        choose(&mut self.tables[m], &mut self.counts[m], self.mask, decision, rng, |d| {
            progress[m].next(d.position().x as i64)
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
