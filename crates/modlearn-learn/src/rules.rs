//! Rule extraction: the deterministic rules `o ↦ argmax_a θ[o][a]` of a learned table.

use modlearn_sim::{Action, ActionSet, Observation, RuleTable};
use serde::{Deserialize, Serialize};

use crate::error::LearnError;
use crate::policy::{argmax, softmax};
use crate::policy_file::PolicyFile;

/// One extracted rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExtractedRule {
    /// The observation.
    pub observation: Observation,
    /// `argmax_a θ[o][a]` (ties: NOP if it is among them, else the lowest index).
    pub action: Action,
    /// `π(action|o)` under the unmasked Boltzmann policy at the file's `τ`.
    pub probability: f64,
    /// How often `o` was visited in training.
    pub visits: u64,
    /// `visits / Σ_o visits` (0 if nothing was visited).
    pub visit_share: f64,
}

/// The rules of table `table_index` of `policy` (0 for a shared table; the
/// module id for a per-module policy), for every visited observation, most
/// visited first (ties: by observation index).
pub fn extract_rules(policy: &PolicyFile, table_index: usize) -> Result<Vec<ExtractedRule>, LearnError> {
    policy.validate()?;
    let table = policy.tables.get(table_index).ok_or_else(|| {
        LearnError::BadPolicy(format!("no table {table_index}: the policy has {}", policy.tables.len()))
    })?;
    let total: u64 = table.visits.iter().sum();
    let mut rules: Vec<ExtractedRule> = table
        .theta
        .iter()
        .zip(&table.visits)
        .enumerate()
        .filter(|(_, (_, v))| **v > 0)
        .map(|(o, (theta, &visits))| {
            let a = argmax(theta, ActionSet::ALL);
            ExtractedRule {
                observation: Observation(o as u32),
                action: Action::ALL[a],
                probability: softmax(theta, policy.tau)[a],
                visits,
                visit_share: if total > 0 { visits as f64 / total as f64 } else { 0.0 },
            }
        })
        .collect();
    rules.sort_by(|a, b| b.visits.cmp(&a.visits).then(a.observation.cmp(&b.observation)));
    Ok(rules)
}

/// The deterministic controller of extracted rules (observations without a rule do `Nop`).
pub fn rules_to_table(policy: &PolicyFile, rules: &[ExtractedRule]) -> RuleTable {
    let mut table = RuleTable::new(policy.observation);
    for r in rules {
        table.set(r.observation, r.action);
    }
    table
}
