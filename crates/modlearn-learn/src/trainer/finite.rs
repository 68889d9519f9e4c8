//! Numbers stay finite: a learner whose parameters or baseline overflow (a
//! step size far too large) stops with an error that names the seed, the
//! episode and the likely cause, instead of writing `null`s into its policy.
//!
//! The check after every episode reads one flag per table (each table notes
//! a non-finite value on the row written, see `BoltzmannTable::is_finite`)
//! and one baseline per learner, so it costs nothing measurable; the full
//! scan, [`Trainer::check_finite`], is for the moments a front end writes a
//! checkpoint or a policy.

use super::{Learner, Trainer};
use crate::config::Algo;
use crate::error::LearnError;

impl Trainer {
    /// The cheap check after each episode: which table or baseline, if any,
    /// is no longer finite (Q-learning's tables are covered by the full scan).
    pub(super) fn non_finite_flag(&self) -> Option<String> {
        match &self.learner {
            Learner::Gaps(l) => {
                if !l.table().is_finite() {
                    Some(self.first_non_finite_row(0).unwrap_or_else(|| "θ".to_string()))
                } else if !l.state().baseline.mean.is_finite() {
                    Some("the reward baseline".to_string())
                } else {
                    None
                }
            }
            Learner::Dgaps(l) => {
                if let Some(m) = l.tables().iter().position(|t| !t.is_finite()) {
                    Some(self.first_non_finite_row(m).unwrap_or_else(|| format!("θ of module {m}")))
                } else {
                    let m = l.states().iter().position(|s| !s.baseline.mean.is_finite())?;
                    Some(format!("the reward baseline of module {m}"))
                }
            }
            Learner::Q(_) => None,
        }
    }

    /// The first non-finite value of table `t`, named by table, row and action.
    fn first_non_finite_row(&self, t: usize) -> Option<String> {
        let (tables, _) = self.tables();
        let table = tables.get(t)?;
        let (o, a) =
            table.iter().enumerate().find_map(|(o, row)| row.iter().position(|x| !x.is_finite()).map(|a| (o, a)))?;
        let name = if matches!(self.learner, Learner::Q(_)) { "Q" } else { "θ" };
        let whose = if tables.len() > 1 { format!(" of module {t}") } else { String::new() };
        Some(format!("{name}{whose} at observation {o}, action {a} (= {})", table[o][a]))
    }

    /// The likely cause of a divergence, for the message.
    fn divergence_cause(&self) -> String {
        match self.config.algo {
            Algo::QLearning => format!("the learning rate q.alpha = {:?} is likely too large", self.config.q.alpha),
            _ => format!("the step size alpha = {:?} is likely too large: try a smaller alpha", self.config.alpha),
        }
    }

    /// Why this run cannot go on, if a parameter or baseline stopped being a
    /// finite number: checked after every episode, and training stops at the
    /// episode that did it ([`Trainer::run`] runs no further). The trainer's
    /// tables are then unusable: keep the last checkpoint taken before.
    pub fn diverged(&self) -> Option<LearnError> {
        let (episode, what) = self.diverged.clone()?;
        Some(LearnError::Diverged { seed: self.seed, episode, what, cause: self.divergence_cause() })
    }

    /// [`Trainer::diverged`], and for Q-learning a scan of every table (the
    /// Boltzmann tables of the GAPS family note every non-finite value as it
    /// is written): call it before writing a checkpoint or a policy, so that
    /// no file holds a value that is not finite.
    pub fn check_finite(&self) -> Result<(), LearnError> {
        if let Some(e) = self.diverged() {
            return Err(e);
        }
        if !matches!(self.learner, Learner::Q(_)) {
            // Every write to a Boltzmann table notes a non-finite value.
            return Ok(());
        }
        let (tables, _) = self.tables();
        for t in 0..tables.len() {
            if tables[t].iter().flatten().any(|x| !x.is_finite()) {
                let what = self.first_non_finite_row(t).unwrap_or_default();
                let episode = self.episodes_done();
                return Err(LearnError::Diverged { seed: self.seed, episode, what, cause: self.divergence_cause() });
            }
        }
        Ok(())
    }
}
