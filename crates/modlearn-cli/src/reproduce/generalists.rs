//! The generalists of world families (SPEC v2 section 8): one policy trained
//! over many worlds (robot sizes, or generated courses and flat ground) and
//! evaluated on worlds it never saw, for Figure 4 and section V.C.

use super::context::Ctx;
use crate::output::{mean_std, write_atomic};
use anyhow::Result;
use modlearn_gaits::Gait;
use modlearn_learn::SeedRun;
use modlearn_learn::{EvalMode, LearnConfig, PolicyFile};
use modlearn_run::ResolvedTrain;
use modlearn_run::{Member, relative_to, world_family};
use modlearn_run::{WorldOptions, parse_sizes_arg};
use modlearn_sim::{CourseKind, CourseOptions, ObservationMode, generate_course};
use std::path::PathBuf;

/// A generated course: its file name (without `.txt`) and its scenario text.
pub(super) type CourseText = (String, String);

/// `seeds` courses of `kind` with steps `step` rows high, named `kind-SEED`.
pub(super) fn generated(kind: CourseKind, step: (u32, u32), seeds: &[u64]) -> Result<Vec<CourseText>> {
    let options = CourseOptions { kind, step, ..CourseOptions::default() };
    seeds
        .iter()
        .map(|&seed| Ok((format!("{kind}-{seed:03}"), generate_course(&options, seed)?.to_scenario())))
        .collect()
}

/// Writes `courses` as `configs/courses/{folder}/NAME.txt` and reads them back
/// as one family in ternary observations (every world with obstacles reads
/// so). Each world is named by its path relative to `configs/`, so the
/// configs the runs write load from there and name no machine's folders.
pub(super) fn course_family(ctx: &Ctx, folder: &str, courses: &[CourseText]) -> Result<Vec<Member>> {
    let configs = ctx.out.join("configs");
    let dir = configs.join("courses").join(folder);
    for (name, text) in courses {
        write_atomic(&dir.join(format!("{name}.txt")), text.as_bytes())?;
    }
    let files: Vec<PathBuf> = courses.iter().map(|(name, _)| dir.join(format!("{name}.txt"))).collect();
    let args = WorldOptions { scenario: files, observation: Some(ObservationMode::Ternary), ..WorldOptions::default() };
    let mut members = args.resolve_family()?;
    for m in &mut members {
        m.scenario = m.scenario.as_ref().map(|p| relative_to(std::path::Path::new(p), &configs).display().to_string());
    }
    Ok(members)
}

/// Flat ground with every robot size of `sizes` (`A..B` or `A,B,C`).
pub(super) fn size_family(sizes: &str) -> Result<Vec<Member>> {
    let sizes = parse_sizes_arg(sizes).map_err(anyhow::Error::msg)?;
    WorldOptions { modules: Some(sizes), ..WorldOptions::default() }.resolve_family()
}

/// A world's label in the report: its scenario's file name, or flat ground with its size.
pub(super) fn label(m: &Member) -> String {
    match &m.scenario {
        Some(p) => std::path::Path::new(p).file_stem().map_or_else(|| p.clone(), |s| s.to_string_lossy().into_owned()),
        None => format!("flat ground, {} modules", m.resolved.shape.len()),
    }
}

impl Ctx {
    /// Trains `seeds` seeds of `learn` over the family, each episode's world
    /// drawn from it; writes the config and the curve under `name`.
    pub fn train_family(
        &mut self,
        name: &str,
        members: &[Member],
        learn: &LearnConfig,
        seeds: u64,
        episodes: u64,
    ) -> Result<Vec<SeedRun>> {
        self.announce(&format!(
            "{name}: {} over {} worlds × {seeds} seeds × up to {episodes} episodes",
            learn.algo,
            members.len()
        ));
        let family = world_family(members)?;
        let cfg = ResolvedTrain::of_family(&family, learn, (1..=seeds).collect(), episodes, 0)?;
        self.run_resolved(name, cfg, seeds, episodes)
    }
}

/// One world's evaluation: its label, and the mean and std over the
/// controllers (one per seed) of each one's mean reward there.
pub(super) struct WorldScore {
    pub label: String,
    pub mean: f64,
    pub std: f64,
}

/// Every policy on every world, `episodes` episodes from evaluation seed 7,
/// sampling its distribution as it learned.
pub(super) fn policy_scores(members: &[Member], policies: &[PolicyFile], episodes: usize) -> Result<Vec<WorldScore>> {
    let per_policy: Vec<Vec<modlearn_run::FamilyRow>> = policies
        .iter()
        .map(|pol| {
            modlearn_run::family_rows(members, episodes, 7, |world| {
                Ok(Box::new(pol.controller(world, EvalMode::Stochastic)?))
            })
        })
        .collect::<Result<_>>()?;
    Ok(members
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let means: Vec<f64> = per_policy.iter().map(|rows| mean_std(&rows[i].rewards).0).collect();
            let (mean, std) = mean_std(&means);
            WorldScore { label: label(m), mean, std }
        })
        .collect())
}

/// A hand-designed gait on every world (evaluation seed 7), in the family's encoding.
pub(super) fn gait_scores(members: &[Member], gait: Gait, episodes: usize) -> Result<Vec<WorldScore>> {
    let rows = modlearn_run::family_rows(members, episodes, 7, |world| {
        let cfg = world.config();
        Ok(Box::new(gait.table(cfg.motion, cfg.observation)))
    })?;
    Ok(members
        .iter()
        .zip(rows)
        .map(|(m, r)| {
            let (mean, std) = mean_std(&r.rewards);
            WorldScore { label: label(m), mean, std }
        })
        .collect())
}
