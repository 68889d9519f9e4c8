//! Training on a world family (SPEC v2 section 8): the trainer of a family
//! is the trainer of its largest robot's world, with the family's worlds
//! (`FamilyWorlds`) installed; each episode then draws its world (see
//! `Trainer::episode`).

use super::{Learner, Trainer};
use crate::config::{Algo, LearnConfig};
use crate::error::LearnError;
use crate::family::{FamilyWorlds, WorldFamily};
use crate::gaps::LearnerState;
use crate::options::BaselineScope;
use crate::policy_file::PolicyFile;
use crate::trainer::{Checkpoint, bad};

impl Trainer {
    /// A fresh run on a family of worlds (SPEC v2 section 8): before each
    /// episode its world is drawn uniformly from `family` with the run's
    /// generator. A family of one world is a run on that world (no draw).
    /// DGAPS and Q-learning keep one table per module of the largest robot,
    /// and a smaller world uses the first `N` tables. IGAPS grows the robot
    /// itself, so its family must have one robot size (scenarios only): each
    /// stage then trains on every scenario at the stage's size. A warm start
    /// starts from the tables of the family's largest robot.
    pub(super) fn start_family(
        family: &WorldFamily,
        config: &LearnConfig,
        seed: u64,
        policy: Option<&PolicyFile>,
    ) -> Result<Trainer, LearnError> {
        if family.len() == 1 {
            return Trainer::start_one(&family.worlds()[0].spec, config, seed, policy);
        }
        let home = family.largest();
        if config.algo == Algo::Igaps {
            let sizes = family.sizes();
            if sizes.len() > 1 {
                return Err(LearnError::BadFamily(format!(
                    "IGAPS grows the robot through its own size schedule, so its family cannot list robot sizes \
                     ({sizes:?}); give one size (a family of scenarios), or use gaps"
                )));
            }
            for &m in &config.schedule_for(sizes[0]) {
                family.build_all(Some(m))?;
            }
        }
        let mut t = Trainer::start_one(&family.worlds()[home].spec, config, seed, policy)?;
        t.install_family(family)?;
        Ok(t)
    }

    /// Builds the family's worlds into this trainer (of the current IGAPS
    /// stage's size) and, with `baseline_scope = world`, its per-world baselines.
    fn install_family(&mut self, family: &WorldFamily) -> Result<(), LearnError> {
        let stage = self.igaps.as_ref().map(|_| self.world.len());
        let mut f = FamilyWorlds::new(family.clone(), family.largest(), &mut self.world, stage)?;
        let tables = states_mut(&mut self.learner).len();
        if self.config.baseline_scope == BaselineScope::World && self.config.baseline > 0.0 && tables > 0 {
            f = f.with_world_baselines(tables);
            // A world is drawn once in `len` episodes: its baseline forgets at
            // `len` times the rate, as fast per episode of the run as one baseline would.
            let rate = (self.config.baseline * family.len() as f64).min(1.0);
            match &mut self.learner {
                Learner::Gaps(l) => l.set_baseline_rate(rate),
                Learner::Dgaps(l) => l.set_baseline_rate(rate),
                Learner::Q(_) => {}
            }
        }
        self.family = Some(f);
        Ok(())
    }

    /// Continues a run on a family from `checkpoint`, as for one world; the
    /// family must be the checkpoint's.
    pub(super) fn resume_family(
        family: &WorldFamily,
        config: &LearnConfig,
        checkpoint: Checkpoint,
    ) -> Result<Trainer, LearnError> {
        if family.len() == 1 {
            return Trainer::resume_one(&family.worlds()[0].spec, config, checkpoint);
        }
        let mut c = checkpoint;
        let Some(state) = c.family.take() else {
            return Err(bad("it was made for one world, not a family"));
        };
        if &state.worlds != family {
            return Err(bad("it was made for another family of worlds"));
        }
        if state.current >= family.len() {
            return Err(bad(format!("its current world {} is not in a family of {}", state.current, family.len())));
        }
        let mut t = Trainer::resume_one(&family.worlds()[family.largest()].spec, config, c)?;
        t.install_family(family)?;
        let f = t.family.as_mut().expect("installed");
        f.set_baseline_bits(&state.baselines)?;
        f.enter(state.current, &mut t.world);
        Ok(t)
    }
}

/// The learner's states beyond its tables (one per table; none for Q-learning).
pub(super) fn states_mut(learner: &mut Learner) -> &mut [LearnerState] {
    match learner {
        Learner::Gaps(l) => std::slice::from_mut(l.state_mut()),
        Learner::Dgaps(l) => l.states_mut(),
        Learner::Q(_) => &mut [],
    }
}
