//! Where the parameters start (SPEC v2 section 8, warm start): at zero (the
//! paper's), at a rule table with a strength `s` (`θ[o][r(o)] = s`, every
//! other entry 0, and an observation no rule matches maps to `Nop`), or at a
//! saved policy's tables.

use modlearn_sim::{NUM_ACTIONS, ObservationMode, RuleTable};

use crate::error::LearnError;
use crate::options::Algo;
use crate::policy_file::{PolicyFile, TableKind};

/// The starting tables of a learner: one (shared) or one per module.
pub type StartTables = Vec<Vec<[f64; NUM_ACTIONS]>>;

/// One table that puts `strength` on each observation's rule (or `Nop`).
pub fn table_from_rules(rules: &RuleTable, strength: f64) -> Vec<[f64; NUM_ACTIONS]> {
    (0..rules.mode().size())
        .map(|o| {
            let mut row = [0.0; NUM_ACTIONS];
            row[rules.action(modlearn_sim::Observation(o as u32)).index()] = strength;
            row
        })
        .collect()
}

/// The starting tables of `algo` on a robot of `modules` modules reading
/// `observation`, from a rule table: the same table for every learner.
pub fn start_from_rules(rules: &RuleTable, strength: f64, algo: Algo, modules: usize) -> StartTables {
    let table = table_from_rules(rules, strength);
    vec![table; if algo.per_module() { modules } else { 1 }]
}

/// The starting tables of `algo` on a robot of `modules` modules reading
/// `observation`, from a saved policy, or why it does not fit: another
/// observation space; Q-values for a GAPS-family learner or preferences for
/// Q-learning; one table per module for a learner with one shared table; or
/// per-module tables for another number of modules. A shared table starts
/// every module of a per-module learner.
pub fn start_from_policy(
    policy: &PolicyFile,
    algo: Algo,
    modules: usize,
    observation: ObservationMode,
) -> Result<StartTables, LearnError> {
    policy.validate()?;
    let refuse = |why: String| Err(LearnError::BadPolicy(format!("cannot start from this policy: {why}")));
    if policy.observation != observation {
        return refuse(format!(
            "it is for {} observations and this world reads {observation} ones{}",
            policy.observation,
            if observation == ObservationMode::Ternary { " (convert it first: modlearn policy convert)" } else { "" }
        ));
    }
    let wanted = if algo == Algo::QLearning { TableKind::QValues } else { TableKind::Preferences };
    if policy.kind != wanted {
        return refuse(format!("its tables are {} and {algo} learns {}", kind_name(policy.kind), kind_name(wanted)));
    }
    let tables: Vec<_> = policy.tables.iter().map(|t| t.theta.clone()).collect();
    match (algo.per_module(), tables.len()) {
        (false, 1) => Ok(tables),
        (false, k) => refuse(format!("it has one table per module ({k}) and {algo} learns one shared table")),
        (true, 1) => Ok(vec![tables[0].clone(); modules]),
        (true, k) if k == modules => Ok(tables),
        (true, k) => refuse(format!("it has {k} per-module tables and this robot has {modules} modules")),
    }
}

fn kind_name(kind: TableKind) -> &'static str {
    match kind {
        TableKind::Preferences => "Boltzmann preferences",
        TableKind::QValues => "Q-values",
    }
}
