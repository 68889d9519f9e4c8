//! What every experiment of the report shares: the run's context (output
//! folder, profile, progress), training and evaluation, the figures of a
//! learner row, and number formatting that reads right whatever the numbers.

use super::Profile;
use crate::output::{mean_std, write_atomic};
use crate::train::{curve_csv, progress_bar, train_seeds};
use anyhow::{Context, Result};
use modlearn_gaits::Gait;
use modlearn_learn::SeedRun;
use modlearn_learn::{EvalMode, Init, LearnConfig, PolicyFile, Trainer, WorldSpec};
use modlearn_run::ResolvedTrain;
use modlearn_sim::{Controller, MotionModel, World, rng_from_seed};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

pub(super) struct Ctx {
    pub out: PathBuf,
    pub profile: &'static Profile,
    pub quiet: bool,
    pub step: usize,
    /// How many steps the run announces, counted before it starts ([`super::steps`]).
    pub steps: usize,
    pub started: Instant,
    pub threads: usize,
}

impl Ctx {
    pub fn announce(&mut self, what: &str) {
        self.step += 1;
        debug_assert!(self.step <= self.steps, "step {} of {}: reproduce's step count is short", self.step, self.steps);
        if !self.quiet {
            eprintln!("[{}/{}] {what} ({:.0} s so far)", self.step, self.steps, self.started.elapsed().as_secs_f64());
        }
    }

    pub fn data(&self, name: &str) -> PathBuf {
        self.out.join("data").join(name)
    }

    pub fn plot(&self, name: &str) -> PathBuf {
        self.out.join("plots").join(name)
    }

    pub fn write_data(&self, name: &str, text: &str) -> Result<()> {
        write_atomic(&self.data(name), text.as_bytes())
    }

    /// Writes `value` as `configs/{name}.toml`.
    pub fn write_config<T: serde::Serialize>(&self, name: &str, value: &T) -> Result<()> {
        write_atomic(&self.out.join("configs").join(format!("{name}.toml")), toml::to_string(value)?.as_bytes())
    }

    /// Trains `seeds` seeds of `learn` on `spec` for `episodes` episodes,
    /// writing the resolved config and the curve under `name`.
    pub fn train(
        &mut self,
        name: &str,
        spec: &WorldSpec,
        learn: &LearnConfig,
        seeds: u64,
        episodes: u64,
    ) -> Result<Vec<SeedRun>> {
        self.announce(&format!("{name}: {} × {seeds} seeds × up to {episodes} episodes", learn.algo));
        // The config says threads = 0 (all cores): the thread count never changes a result.
        let cfg = ResolvedTrain::of(spec, learn, (1..=seeds).collect(), episodes, 0)?;
        self.run_resolved(name, cfg, seeds, episodes)
    }

    /// Writes the resolved run's config as `name`, trains it on this
    /// report's threads, and writes its curve.
    pub fn run_resolved(
        &mut self,
        name: &str,
        mut cfg: ResolvedTrain,
        seeds: u64,
        episodes: u64,
    ) -> Result<Vec<SeedRun>> {
        self.write_config(name, &cfg)?;
        cfg.run.threads = self.threads;
        let bar = progress_bar(episodes * seeds, self.quiet);
        let runs = train_seeds(&cfg, None, bar, None)?.context("interrupted")?;
        let all: Vec<&SeedRun> = runs.iter().collect();
        let block = cfg.learn.convergence.block;
        write_atomic(&self.out.join("curves").join(format!("{name}.csv")), curve_csv(&all, block).as_bytes())?;
        Ok(runs)
    }

    /// Trains one run per `(seed, θ)` of `starts`, each from its own saved
    /// policy (SPEC section 8's warm start, `init = policy`), writing the
    /// config (with `start` saying where the policies came from) and the curve.
    pub fn train_from(
        &mut self,
        name: &str,
        spec: &WorldSpec,
        learn: &LearnConfig,
        starts: &[(u64, &PolicyFile)],
        episodes: u64,
        start: &str,
    ) -> Result<Vec<SeedRun>> {
        self.announce(&format!("{name}: {} × {} seeds × {episodes} episodes, from {start}", learn.algo, starts.len()));
        let mut learn = learn.clone();
        learn.init = Init::Policy(format!("({start})"));
        learn.convergence.epsilon = Some(learn.convergence.resolve(spec.config.turns).epsilon);
        #[derive(serde::Serialize)]
        struct Warm<'a> {
            start: &'a str,
            episodes: u64,
            seeds: Vec<u64>,
            learn: &'a LearnConfig,
            spec: &'a WorldSpec,
        }
        let seeds = starts.iter().map(|s| s.0).collect();
        self.write_config(name, &Warm { start, episodes, seeds, learn: &learn, spec })?;
        let bar = progress_bar(episodes * starts.len() as u64, self.quiet);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(self.threads).build()?;
        let runs: Result<Vec<SeedRun>> = pool.install(|| {
            starts
                .par_iter()
                .map(|&(seed, policy)| {
                    let mut t = Trainer::builder(spec, &learn).start_policy(Some(policy)).start(seed)?;
                    let started = Instant::now();
                    t.run_until(episodes, |_| bar.inc(1));
                    Ok(SeedRun::of(&t, started.elapsed().as_secs_f64(), 0.0))
                })
                .collect()
        });
        bar.finish_and_clear();
        let runs = runs?;
        let all: Vec<&SeedRun> = runs.iter().collect();
        let block = learn.convergence.block;
        write_atomic(&self.out.join("curves").join(format!("{name}.csv")), curve_csv(&all, block).as_bytes())?;
        Ok(runs)
    }

    /// Per-episode rewards of a fixed controller over `episodes` episodes.
    pub fn evaluate<C: Controller + ?Sized>(
        &self,
        world: &mut World,
        ctrl: &mut C,
        seed: u64,
        episodes: usize,
    ) -> Vec<f64> {
        let mut rng = rng_from_seed(seed);
        (0..episodes).map(|_| world.run_episode(ctrl, &mut rng, &mut ()).reward).collect()
    }

    /// Records the configuration of an evaluation of a fixed controller.
    pub fn write_eval_config(
        &self,
        name: &str,
        controller: &str,
        spec: &WorldSpec,
        seed: u64,
        episodes: usize,
    ) -> Result<()> {
        #[derive(serde::Serialize)]
        struct Eval<'a> {
            controller: &'a str,
            episodes: usize,
            seed: u64,
            spec: &'a WorldSpec,
        }
        self.write_config(name, &Eval { controller, episodes, seed, spec })
    }

    /// Per-episode rewards of a hand-designed gait on `spec` (evaluation seed 1).
    pub fn gait_rewards_for(&self, gait: Gait, spec: &WorldSpec, episodes: usize) -> Result<Vec<f64>> {
        let mut world = spec.build(None)?;
        let mut table = gait.table(spec.config.motion, spec.config.observation);
        Ok(self.evaluate(&mut world, &mut table, 1, episodes))
    }

    /// [`Ctx::gait_rewards_for`] over the profile's evaluation episodes, its config written as `name`.
    pub fn gait_rewards_on(&self, name: &str, gait: Gait, spec: &WorldSpec) -> Result<Vec<f64>> {
        let episodes = self.profile.eval_episodes;
        self.write_eval_config(name, gait.name(), spec, 1, episodes)?;
        self.gait_rewards_for(gait, spec, episodes)
    }

    /// Per-episode rewards of a hand-designed gait in the default world.
    pub fn gait_rewards(&self, gait: Gait, motion: MotionModel, modules: usize, turns: u32) -> Result<Vec<f64>> {
        let spec = world_spec(motion, modules, turns);
        self.gait_rewards_on(&format!("eval-{}-{}-{modules}", gait.name(), motion.name()), gait, &spec)
    }

    /// The mean reward of each policy on `spec` over `episodes` episodes
    /// (sampling its distribution, as it was learned), one per policy.
    pub fn policy_means_for(
        &self,
        policies: &[&PolicyFile],
        spec: &WorldSpec,
        seed: u64,
        episodes: usize,
    ) -> Result<Vec<f64>> {
        policies
            .iter()
            .map(|pol| {
                let mut world = spec.build(None)?;
                let mut c = pol.controller(&world, EvalMode::Stochastic)?;
                Ok(mean_std(&self.evaluate(&mut world, &mut c, seed, episodes)).0)
            })
            .collect()
    }
}

pub(super) fn world_spec(motion: MotionModel, modules: usize, turns: u32) -> WorldSpec {
    modlearn_run::default_world(motion, modules, turns)
}

/// One learner row's figures.
pub(super) struct LearnerStats {
    pub seeds: usize,
    pub converged: usize,
    pub conv_mean: f64,
    pub conv_std: f64,
    pub reward_mean: f64,
    pub reward_std: f64,
}

pub(super) fn learner_stats(runs: &[SeedRun]) -> LearnerStats {
    let conv: Vec<f64> = runs.iter().filter_map(|r| r.episodes_to_convergence).map(|e| e as f64).collect();
    let (cm, cs) = mean_std(&conv);
    let rewards: Vec<f64> = runs.iter().map(|r| r.final_mean_reward).collect();
    let (rm, rs) = mean_std(&rewards);
    LearnerStats {
        seeds: runs.len(),
        converged: conv.len(),
        conv_mean: cm,
        conv_std: cs,
        reward_mean: rm,
        reward_std: rs,
    }
}

impl LearnerStats {
    /// "7/10 seeds converged, after 8,400 ± 600 episodes on average" or
    /// "none of 10 seeds converged within 20,000 episodes".
    pub fn convergence_phrase(&self, budget: u64) -> String {
        match self.converged {
            0 => format!("none of {} seeds converged within {} episodes", self.seeds, thousands(budget)),
            1 => format!("1/{} seeds converged, after {} episodes", self.seeds, fmt_int(self.conv_mean)),
            c if self.conv_std.is_finite() => format!(
                "{c}/{} seeds converged, after {} ± {} episodes on average",
                self.seeds,
                fmt_int(self.conv_mean),
                fmt_int(self.conv_std)
            ),
            c => format!("{c}/{} seeds converged, after {} episodes on average", self.seeds, fmt_int(self.conv_mean)),
        }
    }
}

/// Episodes to convergence by the online rule that ends an IGAPS stage
/// (the start of the first plateau of `K` blocks, SPEC section 9's
/// parameters), so that a run from θ = 0 and an IGAPS stage are measured
/// alike: `(seeds with a plateau, mean, std)`.
pub(super) fn online_convergence(runs: &[SeedRun], turns: u32) -> (usize, f64, f64) {
    let params = modlearn_learn::ConvergenceParams::for_turns(turns);
    let (w, k) = (params.block, params.plateau_blocks);
    let firsts: Vec<f64> = runs
        .iter()
        .filter_map(|r| {
            let b = modlearn_learn::block_means(&r.rewards, w);
            (0..(b.len() + 1).saturating_sub(k))
                .find(|&i| modlearn_learn::is_plateau(&b[i..i + k], params.epsilon))
                .map(|i| (i * w) as f64)
        })
        .collect();
    let (m, s) = mean_std(&firsts);
    (firsts.len(), m, s)
}

/// Per-stage statistics of IGAPS runs: `(converged, conv mean, conv std, cumulative mean, cumulative std)`.
pub(super) fn stage_stats(runs: &[SeedRun], modules: usize) -> (usize, f64, f64, f64, f64) {
    let stages: Vec<_> = runs.iter().filter_map(|r| r.stages.iter().find(|s| s.modules == modules)).collect();
    let conv: Vec<f64> = stages.iter().filter_map(|s| s.episodes_to_convergence).map(|e| e as f64).collect();
    let cum: Vec<f64> = stages.iter().filter_map(|s| s.cumulative_episodes_to_convergence).map(|e| e as f64).collect();
    let (cm, cs) = mean_std(&conv);
    let (um, us) = mean_std(&cum);
    (conv.len(), cm, cs, um, us)
}

/// The reward an IGAPS run reached at a stage: the mean of the stage's last
/// `window` episodes (or all of it, if shorter).
pub(super) fn stage_reward(run: &SeedRun, modules: usize, window: usize) -> Option<f64> {
    let s = run.stages.iter().find(|s| s.modules == modules)?;
    let start = s.start_episode as usize;
    let end = (start + s.episodes as usize).min(run.rewards.len());
    let tail = &run.rewards[end.saturating_sub(window).max(start)..end];
    (!tail.is_empty()).then(|| tail.iter().sum::<f64>() / tail.len() as f64)
}

/// Mean (± std over seeds) of each block of `block` episodes.
pub(super) fn block_curve(runs: &[SeedRun], block: usize) -> Vec<(f64, f64, f64)> {
    let n = runs.iter().map(|r| r.rewards.len()).min().unwrap_or(0) / block;
    (0..n)
        .map(|b| {
            let per_seed: Vec<f64> =
                runs.iter().map(|r| r.rewards[b * block..(b + 1) * block].iter().sum::<f64>() / block as f64).collect();
            let (m, s) = mean_std(&per_seed);
            (((b + 1) * block) as f64, m, s)
        })
        .collect()
}

pub(super) fn best_run(runs: &[SeedRun]) -> Option<&SeedRun> {
    runs.iter().max_by(|a, b| a.final_mean_reward.total_cmp(&b.final_mean_reward))
}

pub(super) fn final_rewards(runs: &[SeedRun]) -> Vec<f64> {
    runs.iter().map(|r| r.final_mean_reward).collect()
}

pub(super) fn mean_of(xs: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = xs.filter(|x| x.is_finite()).collect();
    mean_std(&v).0
}

/// A number, or `–` when there is none (no seed converged, one seed: no spread).
pub(super) fn fmt_num(x: f64, digits: usize) -> String {
    if x.is_finite() { format!("{x:.digits$}") } else { "–".to_string() }
}

/// A whole number with thousands separators, or `–`.
pub(super) fn fmt_int(x: f64) -> String {
    if x.is_finite() { thousands(x.round() as u64) } else { "–".to_string() }
}

pub(super) fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A CSV text field, quoted.
pub(super) fn csv_text(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

pub(super) fn csv_num(x: f64) -> String {
    if x.is_finite() { format!("{x}") } else { String::new() }
}

/// The commit of the source tree this binary was built from, with `-dirty`
/// if tracked files other than those under `out` (the report's own folder)
/// had uncommitted changes when the report was made; or `unknown`.
pub(super) fn git_commit(out: &std::path::Path) -> String {
    let dir = env!("CARGO_MANIFEST_DIR");
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(dir)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let Some(hash) = git(&["rev-parse", "--short", "HEAD"]) else { return "unknown".to_string() };
    let top = git(&["rev-parse", "--show-toplevel"]).map(PathBuf::from);
    let inside = |line: &str| {
        let (Some(top), Ok(out)) = (&top, out.canonicalize()) else { return false };
        // `XY path` (or `R old -> new`): the path is the last word.
        let path = top.join(line.split_whitespace().last().unwrap_or(""));
        path.starts_with(&out)
    };
    let changes = git(&["status", "--porcelain", "--untracked-files=no"]).unwrap_or_default();
    if changes.lines().any(|l| !l.trim().is_empty() && !inside(l)) { format!("{hash}-dirty") } else { hash }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_right_whatever_they_are() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(1_234_567), "1,234,567");
        assert_eq!(fmt_int(f64::NAN), "–");
        let none = LearnerStats {
            seeds: 4,
            converged: 0,
            conv_mean: f64::NAN,
            conv_std: f64::NAN,
            reward_mean: 1.0,
            reward_std: 0.0,
        };
        assert_eq!(none.convergence_phrase(5000), "none of 4 seeds converged within 5,000 episodes");
        let one = LearnerStats { converged: 1, conv_mean: 4200.0, ..none };
        assert_eq!(one.convergence_phrase(5000), "1/4 seeds converged, after 4,200 episodes");
        let some = LearnerStats { converged: 3, conv_std: 100.0, ..one };
        assert_eq!(some.convergence_phrase(5000), "3/4 seeds converged, after 4,200 ± 100 episodes on average");
        assert!(!some.convergence_phrase(5000).contains('–'));
    }
}
