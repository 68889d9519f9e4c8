//! Centralised GAPS (SPEC section 8; the paper's Algorithm 1).

use modlearn_sim::{Action, Controller, Decision, EpisodeOutcome, SimRng, World};

use super::options::GapsOptions;
use super::state::{LearnerState, RewardSoFar};
use crate::baseline::Baseline;
use crate::counts::{EpisodeCounts, choose};
use crate::obs_baseline::ObservationBaselines;
use crate::options::{Credit, Mask, RewardOrigin};
use crate::policy::BoltzmannTable;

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
    progress: RewardSoFar,
    /// With `baseline_per = observation`: `b_o` for every row.
    obs_baselines: Option<ObservationBaselines>,
    /// With `reward_origin = zero`: the episode's `X(0)`.
    origin: f64,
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
            progress: RewardSoFar::default(),
            obs_baselines: None,
            origin: 0.0,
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
        if self.options.reward_origin == RewardOrigin::Zero && world.config().task.is_locomotion() {
            self.origin = world.center_of_mass_x();
        }
        if self.options.credit == Credit::ToGo {
            let n = world.len();
            let total = n as u64 * u64::from(world.config().turns);
            let (score, per) = (world.task_score(), world.task_score_divisor());
            self.progress = RewardSoFar::begin(score, per, self.state.baseline_now(&self.options), total);
        }
    }

    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let progress = &mut self.progress;
        choose(&mut self.table, &mut self.counts, self.mask, decision, rng, |d| progress.next(d.world().task_score()))
    }

    fn end_episode(&mut self, outcome: &EpisodeOutcome<'_>) {
        let extra = match outcome.success_turn {
            Some(t) if self.options.success_bonus != 0.0 => {
                let turns = outcome.turns as f64;
                self.options.success_bonus * (turns - t as f64) / turns
            }
            _ => 0.0,
        };
        // `reward_origin = zero`: X(T) = (X(T) − X(0)) + X(0).
        let origin = if self.options.reward_origin == RewardOrigin::Zero { self.origin } else { 0.0 };
        self.update(outcome.reward + extra + origin);
    }
}
