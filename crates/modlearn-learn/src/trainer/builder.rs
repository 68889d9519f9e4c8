//! The one way to make a [`Trainer`]: `Trainer::builder(worlds, config)`,
//! then an optional warm-start policy, then a fresh run from a seed or a
//! resumed one from a checkpoint.

use super::Trainer;
use crate::config::LearnConfig;
use crate::error::LearnError;
use crate::family::WorldFamily;
use crate::policy_file::PolicyFile;
use crate::trainer::Checkpoint;
use crate::world_spec::WorldSpec;

/// What a run trains on: one world, or a family of worlds (SPEC v2 section 8).
#[derive(Clone, Copy, Debug)]
pub enum TrainWorlds<'a> {
    /// One world.
    One(&'a WorldSpec),
    /// A family: each episode's world is drawn from it.
    Family(&'a WorldFamily),
}

impl<'a> From<&'a WorldSpec> for TrainWorlds<'a> {
    fn from(spec: &'a WorldSpec) -> TrainWorlds<'a> {
        TrainWorlds::One(spec)
    }
}

impl<'a> From<&'a WorldFamily> for TrainWorlds<'a> {
    fn from(family: &'a WorldFamily) -> TrainWorlds<'a> {
        TrainWorlds::Family(family)
    }
}

/// A trainer being set up (see [`Trainer::builder`]).
#[derive(Clone, Copy, Debug)]
pub struct TrainerBuilder<'a> {
    worlds: TrainWorlds<'a>,
    config: &'a LearnConfig,
    start: Option<&'a PolicyFile>,
}

impl Trainer {
    /// Sets up a run of `config` on one world (`&WorldSpec`) or a family
    /// (`&WorldFamily`):
    ///
    /// ```
    /// use modlearn_learn::{LearnConfig, Trainer, WorldSpec};
    /// use modlearn_sim::WorldConfig;
    ///
    /// let spec = WorldSpec::default_with(WorldConfig::default(), 4);
    /// let config = LearnConfig::default();
    /// let mut trainer = Trainer::builder(&spec, &config).start(7)?;
    /// trainer.run(100, |_| {});
    /// let resumed = Trainer::builder(&spec, &config).resume(trainer.checkpoint())?;
    /// assert_eq!(resumed.episodes_done(), 100);
    /// # Ok::<(), modlearn_learn::LearnError>(())
    /// ```
    pub fn builder<'a>(worlds: impl Into<TrainWorlds<'a>>, config: &'a LearnConfig) -> TrainerBuilder<'a> {
        TrainerBuilder { worlds: worlds.into(), config, start: None }
    }
}

impl<'a> TrainerBuilder<'a> {
    /// The saved policy of `init = policy:FILE` (warm start; this crate reads
    /// no files, so the caller gives it). A policy that does not fit the
    /// learner or the world is refused with the reason when the run starts.
    pub fn start_policy(mut self, policy: Option<&'a PolicyFile>) -> TrainerBuilder<'a> {
        self.start = policy;
        self
    }

    /// A fresh run: a pure function of the worlds, the config and `seed`.
    /// Fails with a clear error on a bad configuration or world.
    pub fn start(self, seed: u64) -> Result<Trainer, LearnError> {
        match self.worlds {
            TrainWorlds::One(spec) => Trainer::start_one(spec, self.config, seed, self.start),
            TrainWorlds::Family(family) => Trainer::start_family(family, self.config, seed, self.start),
        }
    }

    /// Continues a run from `checkpoint`, exactly as if it had never stopped.
    /// The worlds must be the checkpoint's and the config the same
    /// (floating-point values may differ by rounding, as after a text round
    /// trip); else a [`LearnError::BadCheckpoint`] says what differs.
    pub fn resume(self, checkpoint: Checkpoint) -> Result<Trainer, LearnError> {
        match self.worlds {
            TrainWorlds::One(spec) => Trainer::resume_one(spec, self.config, checkpoint),
            TrainWorlds::Family(family) => Trainer::resume_family(family, self.config, checkpoint),
        }
    }
}
