//! Deterministic controllers: what the analysis can take, and how a module's
//! action is decided (the one function the analysis, the Monte Carlo tests and
//! the witness traces share).

use crate::VerifyError;
use modlearn_learn::{BoltzmannTable, Mask, PolicyFile};
use modlearn_sim::{Action, Controller, Decision, ModuleId, ObservationMode, RuleTable, SimRng, World};

/// How one table decides.
#[derive(Clone, Debug)]
enum Table {
    /// A rule table: the observation's rule, or NOP.
    Rules(RuleTable),
    /// A masked policy's greedy choice: the legal action of largest `θ`
    /// (as `modlearn eval --greedy` acts for a policy trained with `mask = illegal`).
    MaskedGreedy(BoltzmannTable),
}

/// A deterministic controller: one table shared by every module, or one per
/// module id. A module's action is a function of what the world holds around
/// it (its observation, and for a masked policy its legal actions), so the
/// robot's future is a function of its cells and, with per-module tables, of
/// which module stands where.
///
/// It is also a [`Controller`], so that the simulator runs exactly what is analysed.
#[derive(Clone, Debug)]
pub struct Deterministic {
    tables: Vec<Table>,
    per_module: bool,
    observation: ObservationMode,
}

impl Deterministic {
    /// Every module acts by `table`.
    pub fn shared(table: RuleTable) -> Deterministic {
        let observation = table.mode();
        Deterministic { tables: vec![Table::Rules(table)], per_module: false, observation }
    }

    /// Module `i` acts by `tables[i]`. The tables must share one observation mode.
    pub fn per_module(tables: Vec<RuleTable>) -> Result<Deterministic, VerifyError> {
        let Some(first) = tables.first() else {
            return Err(VerifyError::Controller("a per-module controller needs at least one table".into()));
        };
        let observation = first.mode();
        if tables.iter().any(|t| t.mode() != observation) {
            return Err(VerifyError::Controller("the per-module tables mix observation modes".into()));
        }
        Ok(Deterministic { tables: tables.into_iter().map(Table::Rules).collect(), per_module: true, observation })
    }

    /// A learned policy taken as its `argmax θ` (or `argmax Q`), exactly as
    /// `modlearn eval --greedy` runs it: ties go to NOP if it is among them,
    /// else to the lowest action index; a policy trained with `mask = illegal`
    /// takes the legal action of largest value. One table per module for
    /// DGAPS and Q-learning policies.
    pub fn from_policy(policy: &PolicyFile) -> Result<Deterministic, VerifyError> {
        policy.validate().map_err(|e| VerifyError::Controller(e.to_string()))?;
        let tables = policy
            .tables
            .iter()
            .map(|t| {
                let b = BoltzmannTable::from_theta(t.theta.clone(), policy.tau);
                match policy.mask {
                    Mask::None => Table::Rules(greedy_table(&b, policy.observation)),
                    Mask::Illegal => Table::MaskedGreedy(b),
                }
            })
            .collect();
        Ok(Deterministic { tables, per_module: policy.per_module(), observation: policy.observation })
    }

    /// Whether each module has its own table.
    pub fn is_per_module(&self) -> bool {
        self.per_module
    }

    /// The number of tables (1, or one per module).
    pub fn table_count(&self) -> usize {
        self.tables.len()
    }

    /// The observation mode the tables are indexed by.
    pub fn observation(&self) -> ObservationMode {
        self.observation
    }

    /// The rule table of table `i`, if it is one (not a masked policy).
    pub fn rule_table(&self, i: usize) -> Option<&RuleTable> {
        match self.tables.get(i)? {
            Table::Rules(t) => Some(t),
            Table::MaskedGreedy(_) => None,
        }
    }

    /// The action module `m` takes now by table `table`.
    pub fn decide(&self, world: &mut World, m: ModuleId, table: usize) -> Action {
        let o = world.observe(m);
        match &self.tables[table] {
            Table::Rules(t) => t.action(o),
            Table::MaskedGreedy(b) => b.greedy_masked(o.index(), world.legal_actions(m)),
        }
    }

    /// The table module `m` acts by.
    pub fn table_of(&self, m: ModuleId) -> usize {
        if self.per_module { m.index() } else { 0 }
    }
}

impl Controller for Deterministic {
    fn act(&mut self, decision: &mut Decision<'_>, _rng: &mut SimRng) -> Action {
        let t = self.table_of(decision.module());
        let o = decision.observation();
        match &self.tables[t] {
            Table::Rules(table) => table.action(o),
            Table::MaskedGreedy(b) => b.greedy_masked(o.index(), decision.legal_actions()),
        }
    }
}

/// The greedy rule table of a Boltzmann table: `o ↦ argmax θ[o]` for every
/// observation whose argmax is not NOP (ties as [`BoltzmannTable::greedy`]).
pub fn greedy_table(table: &BoltzmannTable, mode: ObservationMode) -> RuleTable {
    let mut out = RuleTable::new(mode);
    for o in 0..table.obs_size().min(mode.size()) {
        let a = table.greedy(o);
        if a != Action::Nop {
            out.set(modlearn_sim::Observation(o as u32), a);
        }
    }
    out
}
