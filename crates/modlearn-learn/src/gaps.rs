//! GAPS and distributed GAPS (SPEC section 8; the paper's Algorithms 1 and 2).

use modlearn_sim::{Action, Controller, Decision, EpisodeOutcome, NUM_ACTIONS, SimRng};

use crate::policy::{BoltzmannTable, Mask};

/// One episode's experience of one learner: `N[o]`, `C[o][a]` and, with
/// masking, `Σ_t π_t(a|o)`; plus the list of visited observations, so that
/// the update touches only those rows (no sweep of the whole table).
#[derive(Clone, Debug)]
pub(crate) struct EpisodeCounts {
    n: Vec<u32>,
    c: Vec<[u32; NUM_ACTIONS]>,
    expected: Vec<[f64; NUM_ACTIONS]>,
    visited: Vec<u32>,
}

impl EpisodeCounts {
    pub(crate) fn new(obs_size: usize, mask: Mask) -> EpisodeCounts {
        let expected = match mask {
            Mask::None => Vec::new(),
            Mask::Illegal => vec![[0.0; NUM_ACTIONS]; obs_size],
        };
        EpisodeCounts { n: vec![0; obs_size], c: vec![[0; NUM_ACTIONS]; obs_size], expected, visited: Vec::new() }
    }

    #[inline]
    pub(crate) fn record(&mut self, o: usize, a: Action) {
        if self.n[o] == 0 {
            self.visited.push(o as u32);
        }
        self.n[o] += 1;
        self.c[o][a.index()] += 1;
    }

    #[inline]
    pub(crate) fn record_expected(&mut self, o: usize, p: &[f64; NUM_ACTIONS]) {
        let e = &mut self.expected[o];
        for a in 0..NUM_ACTIONS {
            e[a] += p[a];
        }
    }

    /// Applies `θ[o][a] += step · (C[o][a] − π(a|o)·N[o])` (or, with masking,
    /// `step · (C[o][a] − Σ_t π_t(a|o))`) to every visited row, adds the
    /// visits to `visits`, and clears the counts for the next episode.
    pub(crate) fn apply(&mut self, table: &mut BoltzmannTable, step: f64, visits: &mut [u64]) {
        let masked = !self.expected.is_empty();
        for &o in &self.visited {
            let o = o as usize;
            let n = self.n[o];
            visits[o] += n as u64;
            // A zero step leaves θ unchanged, so the row's cache stays valid.
            if step != 0.0 {
                let c = &self.c[o];
                let mut delta = [0.0; NUM_ACTIONS];
                if masked {
                    let e = &self.expected[o];
                    for a in 0..NUM_ACTIONS {
                        delta[a] = step * (c[a] as f64 - e[a]);
                    }
                } else {
                    let p = table.probabilities(o);
                    let n = n as f64;
                    for a in 0..NUM_ACTIONS {
                        delta[a] = step * (c[a] as f64 - p[a] * n);
                    }
                }
                table.add_row(o, &delta);
            }
            self.n[o] = 0;
            self.c[o] = [0; NUM_ACTIONS];
            if masked {
                self.expected[o] = [0.0; NUM_ACTIONS];
            }
        }
        self.visited.clear();
    }
}

/// Chooses one action from a table, recording the experience.
#[inline]
fn choose(
    table: &mut BoltzmannTable,
    counts: &mut EpisodeCounts,
    mask: Mask,
    decision: &mut Decision<'_>,
    rng: &mut SimRng,
) -> Action {
    let o = decision.observation().index();
    let a = match mask {
        Mask::None => table.sample(o, rng),
        Mask::Illegal => {
            let legal = decision.legal_actions();
            let (a, p) = table.sample_masked(o, legal, rng);
            counts.record_expected(o, &p);
            a
        }
    };
    counts.record(o, a);
    a
}

/// Centralised GAPS: one Boltzmann table shared by all modules; counts over
/// all modules and turns; after each episode
/// `θ[o][a] += α · R · (C[o][a] − π(a|o) · N[o])` with the global reward `R`
/// (with `mask = illegal`, the masked policy's gradient, SPEC section 8).
///
/// As a [`Controller`] it learns from the episodes it is run in: the update
/// happens in [`Controller::end_episode`].
#[derive(Clone, Debug)]
pub struct Gaps {
    table: BoltzmannTable,
    alpha: f64,
    mask: Mask,
    counts: EpisodeCounts,
    visits: Vec<u64>,
}

impl Gaps {
    /// A learner starting from `θ = 0`.
    pub fn new(obs_size: usize, alpha: f64, tau: f64, mask: Mask) -> Gaps {
        Gaps::with_table(BoltzmannTable::new(obs_size, tau), alpha, mask)
    }

    /// A learner starting from the given table (IGAPS stages, resumed runs).
    pub fn with_table(table: BoltzmannTable, alpha: f64, mask: Mask) -> Gaps {
        let n = table.obs_size();
        Gaps { counts: EpisodeCounts::new(n, mask), visits: vec![0; n], table, alpha, mask }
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

    /// Applies the update for the episode just run with global reward `reward`.
    pub fn update(&mut self, reward: f64) {
        self.counts.apply(&mut self.table, self.alpha * reward, &mut self.visits);
    }
}

impl Controller for Gaps {
    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        choose(&mut self.table, &mut self.counts, self.mask, decision, rng)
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

/// Distributed GAPS: module `m` keeps its own table `θ_m` (across episodes,
/// whatever its start cell), counts only its own experience and updates with
/// its own reward `R_m`.
#[derive(Clone, Debug)]
pub struct Dgaps {
    tables: Vec<BoltzmannTable>,
    counts: Vec<EpisodeCounts>,
    visits: Vec<Vec<u64>>,
    alpha: f64,
    mask: Mask,
    reward: DgapsReward,
}

impl Dgaps {
    /// `modules` learners, each starting from `θ = 0`.
    pub fn new(modules: usize, obs_size: usize, alpha: f64, tau: f64, mask: Mask) -> Dgaps {
        Dgaps::with_tables(vec![BoltzmannTable::new(obs_size, tau); modules], alpha, mask)
    }

    /// One learner per given table (module `m` gets `tables[m]`).
    pub fn with_tables(tables: Vec<BoltzmannTable>, alpha: f64, mask: Mask) -> Dgaps {
        let counts = tables.iter().map(|t| EpisodeCounts::new(t.obs_size(), mask)).collect();
        let visits = tables.iter().map(|t| vec![0; t.obs_size()]).collect();
        Dgaps { tables, counts, visits, alpha, mask, reward: DgapsReward::Local }
    }

    /// Chooses the reward the modules learn from (default [`DgapsReward::Local`]).
    pub fn with_reward(mut self, reward: DgapsReward) -> Dgaps {
        self.reward = reward;
        self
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

    /// Applies every module's update for the episode just run.
    pub fn update(&mut self, reward: f64, local_rewards: &[i32]) {
        for m in 0..self.tables.len() {
            let r = match self.reward {
                DgapsReward::Local => local_rewards[m] as f64,
                DgapsReward::Global => reward,
            };
            self.counts[m].apply(&mut self.tables[m], self.alpha * r, &mut self.visits[m]);
        }
    }
}

impl Controller for Dgaps {
    #[inline]
    fn act(&mut self, decision: &mut Decision<'_>, rng: &mut SimRng) -> Action {
        let m = decision.module().index();
        choose(&mut self.tables[m], &mut self.counts[m], self.mask, decision, rng)
    }

    fn end_episode(&mut self, outcome: &EpisodeOutcome<'_>) {
        self.update(outcome.reward, outcome.local_rewards);
    }
}
