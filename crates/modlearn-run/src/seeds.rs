//! The seed loop every front end runs: each seed of a [`ResolvedTrain`] in
//! parallel (the same results at any thread count), in blocks of `W`
//! episodes so that a stop request and a checkpoint happen at block
//! boundaries; a learner whose numbers stop being finite stops the run with
//! the reason. Where checkpoints go is the front end's business
//! ([`CheckpointStore`]), as is how progress is shown ([`SeedWatcher`]).

use anyhow::{Result, bail};
use modlearn_learn::{Checkpoint, PolicyFile, SeedRun, TrainSummary, Trainer};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::checks::{check_seeds, check_threads, workers};
use crate::train::ResolvedTrain;

/// A seed's saved state: the trainer's checkpoint and the wall time so far.
#[derive(Serialize, Deserialize)]
pub struct SeedCheckpoint {
    /// Seconds of training so far.
    pub wall_seconds: f64,
    /// The trainer.
    pub trainer: Checkpoint,
}

/// Where a run's checkpoints live (the command line's run folder).
pub trait CheckpointStore: Sync {
    /// The trainer of `seed` resumed from its newest usable checkpoint, with
    /// its wall time so far; `None` if it has none yet.
    fn load(&self, cfg: &ResolvedTrain, seed: u64) -> Result<Option<(Trainer, f64)>>;
    /// Saves `seed`'s checkpoint.
    fn save(&self, seed: u64, checkpoint: &SeedCheckpoint) -> Result<()>;
    /// What is kept of `seed` when it fails after its checkpoint of episode `last`.
    fn kept(&self, seed: u64, last: u64) -> String;
}

/// Watches the seeds run (a progress bar, or nothing).
pub trait SeedWatcher: Sync {
    /// `episodes` more episodes of `seed` are done, whose mean reward is `mean`
    /// (`None` for episodes done before a resume).
    fn advanced(&self, seed: u64, episodes: u64, mean: Option<f64>);
}

impl SeedWatcher for () {
    fn advanced(&self, _seed: u64, _episodes: u64, _mean: Option<f64>) {}
}

/// How one seed ended.
enum SeedOutcome {
    Done(Box<SeedRun>),
    Interrupted,
}

/// What runs the seeds: where checkpoints go, who watches, what stops them.
pub struct SeedLoop<'a> {
    /// Where checkpoints go (none: no checkpoints, no resume).
    pub store: Option<&'a dyn CheckpointStore>,
    /// Who watches.
    pub watcher: &'a dyn SeedWatcher,
    /// Raised to stop every seed at its next block (Ctrl-C); each writes a
    /// checkpoint first. A seed that fails raises it too.
    pub stop: &'a AtomicBool,
    /// Testing aid: behave as if `stop` were raised once a seed reaches this many episodes.
    pub stop_after: Option<u64>,
}

impl SeedLoop<'_> {
    /// Runs every seed (in parallel), resuming from the store's checkpoints
    /// where they exist and writing new ones there. `None` if the run was
    /// stopped before every seed finished.
    pub fn run(&self, cfg: &ResolvedTrain) -> Result<Option<Vec<SeedRun>>> {
        check_run(cfg)?;
        let start = cfg.start_policy()?;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(cfg.run.threads).build()?;
        let outcomes: Vec<Result<SeedOutcome>> =
            pool.install(|| cfg.run.seeds.par_iter().map(|&seed| self.seed(cfg, start.as_ref(), seed)).collect());
        // An error (a diverged seed, a failed write) stops the others at their
        // next block: report it, not the interruption it caused.
        let outcomes = outcomes.into_iter().collect::<Result<Vec<_>>>()?;
        let mut runs = Vec::new();
        for o in outcomes {
            match o {
                SeedOutcome::Done(r) => runs.push(*r),
                SeedOutcome::Interrupted => return Ok(None),
            }
        }
        Ok(Some(runs))
    }

    fn seed(&self, cfg: &ResolvedTrain, start: Option<&PolicyFile>, seed: u64) -> Result<SeedOutcome> {
        let resumed = match self.store {
            Some(s) => s.load(cfg, seed)?,
            None => None,
        };
        let (mut trainer, mut wall) = match resumed {
            Some(t) => t,
            None => (new_trainer(cfg, seed, start)?, 0.0),
        };
        self.watcher.advanced(seed, trainer.episodes_done(), None);
        let total = cfg.run.episodes;
        let every = cfg.run.checkpoint_every;
        let block = cfg.learn.convergence.block.max(1) as u64;
        let mut last_checkpoint = trainer.episodes_done();
        let actions_before = trainer.actions();
        let mut compute = 0.0;
        while trainer.episodes_done() < total && !trainer.is_finished() {
            let next = (trainer.episodes_done() / block).saturating_add(1).saturating_mul(block);
            let t = Instant::now();
            let mut sum = 0.0;
            let mut count = 0u64;
            trainer.run_until(next.min(total), |p| {
                sum += p.reward;
                count += 1;
            });
            let dt = t.elapsed().as_secs_f64();
            wall += dt;
            compute += dt;
            self.watcher.advanced(seed, count, (count > 0).then(|| sum / count as f64));
            if self.stop_after.is_some_and(|k| trainer.episodes_done() >= k) {
                self.stop.store(true, Ordering::Relaxed);
            }
            let stop = self.stop.load(Ordering::Relaxed);
            let done = trainer.episodes_done() >= total || trainer.is_finished();
            let write = self.store.is_some() && (stop || done || trainer.episodes_done() - last_checkpoint >= every);
            // No checkpoint or policy is written from a diverged learner (the
            // full scan of the tables only where a file is written).
            let healthy = match trainer.diverged() {
                Some(e) => Err(e),
                None if write || done => trainer.check_finite(),
                None => Ok(()),
            };
            if let Err(e) = healthy {
                self.stop.store(true, Ordering::Relaxed);
                match self.store {
                    Some(s) => bail!("{e}; {}, and no policy was written", s.kept(seed, last_checkpoint)),
                    None => bail!("{e}"),
                }
            }
            if let Some(s) = self.store
                && write
            {
                let ck = SeedCheckpoint { wall_seconds: wall, trainer: trainer.checkpoint() };
                if let Err(e) = s.save(seed, &ck) {
                    // The other seeds stop at their next block, with their checkpoints.
                    self.stop.store(true, Ordering::Relaxed);
                    return Err(e);
                }
                last_checkpoint = trainer.episodes_done();
            }
            if stop && !done {
                return Ok(SeedOutcome::Interrupted);
            }
        }
        let actions = trainer.actions() - actions_before;
        let speed = if compute > 0.0 { actions as f64 / compute } else { 0.0 };
        Ok(SeedOutcome::Done(Box::new(SeedRun::of(&trainer, wall, speed))))
    }
}

/// A fresh trainer of `cfg` for `seed`; `start` is the policy of
/// `init = policy:FILE` (warm start), if any.
pub fn new_trainer(cfg: &ResolvedTrain, seed: u64, start: Option<&PolicyFile>) -> Result<Trainer> {
    Ok(match &cfg.family {
        Some(f) => Trainer::builder(f, &cfg.learn).start_policy(start).start(seed)?,
        None => Trainer::builder(&cfg.spec, &cfg.learn).start_policy(start).start(seed)?,
    })
}

/// The trainer of `cfg` resumed from `checkpoint`.
pub fn resume_trainer(cfg: &ResolvedTrain, checkpoint: Checkpoint) -> Result<Trainer> {
    Ok(match &cfg.family {
        Some(f) => Trainer::builder(f, &cfg.learn).resume(checkpoint)?,
        None => Trainer::builder(&cfg.spec, &cfg.learn).resume(checkpoint)?,
    })
}

/// Refuses a training run whose threads, seeds or memory are past the limits.
pub fn check_run(cfg: &ResolvedTrain) -> Result<()> {
    check_threads(cfg.run.threads)?;
    check_seeds(cfg.run.seeds.len() as u64)?;
    let seeds = cfg.run.seeds.len();
    let f =
        modlearn_learn::limits::run_footprint(&cfg.spec, &cfg.learn, cfg.run.episodes, seeds, workers(cfg.run.threads));
    crate::budget::check(&format!("training {seeds} seed(s) of {} episodes", cfg.run.episodes), &f)
}

/// `summary.json` of a run: per seed and the aggregate.
pub fn summary_json(cfg: &ResolvedTrain, runs: &[SeedRun]) -> serde_json::Value {
    let summary = TrainSummary::new(&cfg.spec, &cfg.learn, cfg.run.episodes, runs).with_family(cfg.family.as_ref());
    serde_json::to_value(summary).expect("a summary is plain data")
}
