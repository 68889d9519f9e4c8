//! Checkpoints on disk, in two generations: `checkpoints/seed-S.json` (the
//! newest) and `checkpoints/seed-S.prev.json` (the one before). A new
//! checkpoint is written to a temporary file and synced first; only then does
//! the newest become the previous one and the new one the newest. So a full
//! disk, a file-size limit or a crash at any moment leaves at least one
//! whole checkpoint, and `--resume` falls back to the previous generation
//! (and says so) when the newest is missing, truncated or corrupt.

use anyhow::{Context, Result, bail};
use modlearn_learn::Trainer;
use modlearn_run::{CheckpointStore, ResolvedTrain, SeedCheckpoint, read_text, resume_trainer};
use std::path::{Path, PathBuf};

/// A run folder as the seed loop's checkpoint store.
pub struct RunFolder {
    dir: PathBuf,
}

impl RunFolder {
    /// The run folder `dir`.
    pub fn new(dir: &Path) -> RunFolder {
        RunFolder { dir: dir.to_path_buf() }
    }
}

impl CheckpointStore for RunFolder {
    fn load(&self, cfg: &ResolvedTrain, seed: u64) -> Result<Option<(Trainer, f64)>> {
        load(cfg, &self.dir, seed)
    }

    fn save(&self, seed: u64, checkpoint: &SeedCheckpoint) -> Result<()> {
        write(&self.dir, seed, checkpoint)
    }

    fn kept(&self, seed: u64, last: u64) -> String {
        match Some(path(&self.dir, seed)).filter(|p| p.exists()) {
            Some(p) => format!("the last good checkpoint, {} (episode {last}), is kept", p.display()),
            None => "no checkpoint had been written yet".to_string(),
        }
    }
}

/// The newest checkpoint of `seed` in the run folder `dir`.
pub fn path(dir: &Path, seed: u64) -> PathBuf {
    dir.join("checkpoints").join(format!("seed-{seed}.json"))
}

/// The generation before it.
pub fn previous_path(dir: &Path, seed: u64) -> PathBuf {
    dir.join("checkpoints").join(format!("seed-{seed}.prev.json"))
}

/// Writes a new newest checkpoint; the newest so far becomes the previous one.
pub fn write(dir: &Path, seed: u64, checkpoint: &SeedCheckpoint) -> Result<()> {
    let bytes = serde_json::to_vec(checkpoint)?;
    crate::output::write_rotating(&path(dir, seed), &previous_path(dir, seed), &bytes)
}

/// The trainer of a finished `seed` from its newest checkpoint in `dir`
/// (for `merge`, which reads shard folders and changes nothing in them: no
/// fallback to an older generation, whose results would be a shorter run's).
pub fn load_finished(cfg: &ResolvedTrain, dir: &Path, seed: u64) -> Result<Trainer> {
    let file = path(dir, seed);
    let (trainer, _) = load_one(cfg, &file)?;
    let (done, total) = (trainer.episodes_done(), cfg.run.episodes);
    if done < total && !trainer.is_finished() {
        bail!("{} holds seed {seed} at episode {done} of {total}: it has not finished", file.display());
    }
    Ok(trainer)
}

/// Reads one checkpoint file and resumes a trainer from it.
fn load_one(cfg: &ResolvedTrain, file: &Path) -> Result<(Trainer, f64)> {
    let text = read_text(file, "checkpoint")?;
    let ck: SeedCheckpoint = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!("{}:{}:{}: corrupt or truncated checkpoint: {e}", file.display(), e.line(), e.column())
    })?;
    let trainer = resume_trainer(cfg, ck.trainer).with_context(|| format!("cannot resume from {}", file.display()))?;
    Ok((trainer, ck.wall_seconds))
}

/// The trainer of `seed` resumed from its newest usable checkpoint in `dir`,
/// with its wall time so far; `None` if the seed has no checkpoint yet. A
/// newest checkpoint that is missing or unusable is passed over for the
/// previous generation, with a warning that names both files; if neither is
/// usable, the error names both.
pub fn load(cfg: &ResolvedTrain, dir: &Path, seed: u64) -> Result<Option<(Trainer, f64)>> {
    let (newest, previous) = (path(dir, seed), previous_path(dir, seed));
    let first = if newest.exists() {
        match load_one(cfg, &newest) {
            Ok(t) => return Ok(Some(t)),
            Err(e) => Some(e),
        }
    } else {
        None
    };
    if !previous.exists() {
        return match first {
            Some(e) => Err(e.context(format!("seed {seed} cannot resume, and it has no previous checkpoint"))),
            None => Ok(None),
        };
    }
    match load_one(cfg, &previous) {
        Ok((trainer, wall)) => {
            let why = match &first {
                Some(e) => {
                    // Set the unusable file aside, so that the next checkpoint
                    // does not rotate it over the good previous one.
                    let aside = dir.join("checkpoints").join(format!("seed-{seed}.unusable.json"));
                    let kept = match std::fs::rename(&newest, &aside) {
                        Ok(()) => format!(", set aside as {}", aside.display()),
                        Err(_) => String::new(),
                    };
                    format!("{} is unusable ({e:#}){kept}", newest.display())
                }
                None => format!("{} is missing", newest.display()),
            };
            eprintln!(
                "warning: {why}; seed {seed} resumes from the previous checkpoint {} (episode {})",
                previous.display(),
                trainer.episodes_done()
            );
            Ok(Some((trainer, wall)))
        }
        Err(e2) => match first {
            Some(e1) => bail!("seed {seed} cannot resume: {e1:#}; and the previous checkpoint is unusable too: {e2:#}"),
            None => Err(e2.context(format!("seed {seed} cannot resume"))),
        },
    }
}
