//! `modlearn train`: learn a controller over one or many seeds, in parallel,
//! with checkpoints, resume, and results written atomically into `--out DIR`.

use crate::checkpoint::{self, SeedCheckpoint};
use crate::family::{Scenarios, new_trainer, relative_to, world_family};
use crate::limits;
use crate::output::{mean_std, write_atomic};
use crate::setup::{Sizes, WorldArgs};
use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use modlearn_learn::{Algo, Exploration, LearnConfig, Mask, Normalize, Preset, Trainer, WorldFamily, WorldSpec};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Set by Ctrl-C: every seed writes a checkpoint at its next block and stops.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Flags of `modlearn train`. Flags override `--config`, which overrides the defaults.
#[derive(Args, Debug, Default)]
pub struct TrainArgs {
    #[command(flatten)]
    pub world: WorldArgs,
    /// Learning algorithm: gaps (centralised), dgaps (distributed), igaps
    /// (incremental GAPS over --schedule), qlearn (distributed Q-learning) [default: gaps]
    #[arg(long)]
    pub algo: Option<Algo>,
    /// Episodes per seed (for igaps: a cap on all stages together) [default: 20000]
    #[arg(long, short = 'k')]
    pub episodes: Option<u64>,
    /// A named set of ingredients: paper (the paper's algorithm) or best (see
    /// docs/learning.md); the config file's [learn] values and the flags
    /// below override it [default: paper]
    #[arg(long)]
    pub preset: Option<Preset>,
    /// GAPS learning rate α [default: 0.02, chosen by the sweep in docs/learning-defaults.md]
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: Option<f64>,
    /// Boltzmann temperature τ [default: 1]
    #[arg(long, allow_negative_numbers = true)]
    pub tau: Option<f64>,
    /// Action masking: none (the paper's) or illegal (softmax over possible moves) [default: none]
    #[arg(long)]
    pub mask: Option<Mask>,
    /// Reward baseline rate β: update with R − b, b the running mean of past
    /// rewards (0 = off) [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub baseline: Option<f64>,
    /// Step-size schedule α_t = α / (1 + t/T0), T0 in episodes (0 = constant α) [default: 0]
    #[arg(long, value_name = "T0")]
    pub alpha_decay: Option<u64>,
    /// Temperature schedule: start at this τ and reach --tau after --tau-episodes,
    /// linearly in 1/τ (0 = constant τ) [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub tau_start: Option<f64>,
    /// Length of the temperature schedule, in episodes [default: 0]
    #[arg(long)]
    pub tau_episodes: Option<u64>,
    /// Step normalisation by visits: none (the paper's), episode (×450/(N·T)) or
    /// row (each row's step ÷ its visits) [default: none]
    #[arg(long)]
    pub normalize: Option<Normalize>,
    /// DGAPS: rounds of neighbour gossip of the local rewards before each update (0 = off) [default: 0]
    #[arg(long, value_name = "ROUNDS")]
    pub share_reward: Option<u32>,
    /// DGAPS: neighbour parameter mixing μ in [0, 1] after each update (0 = off) [default: 0]
    #[arg(long, value_name = "MU", allow_negative_numbers = true)]
    pub share_params: Option<f64>,
    /// On a world family: the reward baseline over the run's episodes (run)
    /// or one per world (world; --preset best) [default: run]
    #[arg(long)]
    pub baseline_scope: Option<modlearn_learn::BaselineScope>,
    /// What the reward baseline is kept per: run (one b per learner, the
    /// default) or observation (each observation o its own b_o, learned at
    /// rate β from the returns credited to o's visits; needs --baseline > 0,
    /// which --preset best sets) [default: run]
    #[arg(long)]
    pub baseline_per: Option<modlearn_learn::BaselinePer>,
    /// Q-learning: exploration rate ε of ε-greedy [default: 0.1]
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Q-learning: discount γ [default: 0.9]
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: Option<f64>,
    /// Q-learning: learning rate [default: 0.1]
    #[arg(long, allow_negative_numbers = true)]
    pub q_alpha: Option<f64>,
    /// Q-learning: exploration rule, epsilon-greedy or boltzmann (at --tau) [default: epsilon-greedy]
    #[arg(long)]
    pub exploration: Option<Exploration>,
    /// Which reward each visit is credited with: episode (the paper's: the
    /// episode's reward) or to-go (the progress made after the visit, less the
    /// baseline's share still to come) [default: episode]
    #[arg(long)]
    pub credit: Option<modlearn_learn::Credit>,
    /// Late sharpening: from --tau-end-start on, the temperature goes to this
    /// τ over --tau-end-episodes (linearly in 1/τ), α following it so the step
    /// in θ/τ keeps its size (0 = off) [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub tau_end: Option<f64>,
    /// The episode at which late sharpening starts [default: 0]
    #[arg(long)]
    pub tau_end_start: Option<u64>,
    /// The length of the late sharpening, in episodes [default: 0]
    #[arg(long)]
    pub tau_end_episodes: Option<u64>,
    /// Where θ starts: zero (the paper's), hand-fast or hand-shape (those
    /// rules at --init-strength), or policy:FILE (a saved policy's tables;
    /// a one-table policy starts every module of dgaps/qlearn) [default: zero]
    #[arg(long, value_name = "INIT")]
    pub init: Option<modlearn_learn::Init>,
    /// The strength s of a rule start: θ[o][rule(o)] = s, every other entry 0
    /// [default: 4]
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub init_strength: Option<f64>,
    /// IGAPS: robot sizes, strictly increasing, ending at --modules [default: 2,3,...,N]
    #[arg(long, value_delimiter = ',')]
    pub schedule: Option<Vec<usize>>,
    /// IGAPS: episode budget of each stage [default: 10000]
    #[arg(long)]
    pub stage_budget: Option<u64>,
    /// IGAPS: no stage ends before this many episodes (0 = the paper's rule) [default: 0]
    #[arg(long, value_name = "EPISODES")]
    pub stage_min_episodes: Option<u64>,
    /// IGAPS: which plateau ends a stage: plateau (the first, the paper's) or
    /// learned (the first above the stage's first block by more than ε) [default: plateau]
    #[arg(long)]
    pub stage_end: Option<modlearn_learn::StageEnd>,
    /// IGAPS: what a new stage resets: none or schedules (the learner's
    /// clock and baseline: τ and α schedules start again) [default: none]
    #[arg(long)]
    pub stage_restart: Option<modlearn_learn::StageRestart>,
    /// IGAPS: the last stage, once converged: stop (the run ends) or run-on
    /// (it learns on until --episodes) [default: stop]
    #[arg(long)]
    pub last_stage: Option<modlearn_learn::LastStage>,
    /// IGAPS: each new stage starts from the last θ times this factor in
    /// (0, 1] (1 = the paper's; less softens the policy so the larger robot
    /// explores again) [default: 1]
    #[arg(long, value_name = "FACTOR")]
    pub stage_soften: Option<f64>,
    /// Convergence: block length W in episodes [default: 100]
    #[arg(long)]
    pub block: Option<usize>,
    /// One seed [default: 1]
    #[arg(long, conflicts_with = "seeds")]
    pub seed: Option<u64>,
    /// Several seeds, run in parallel: `1..20` (inclusive), `1..=20`, or `1,5,9`
    #[arg(long, value_parser = parse_seeds)]
    pub seeds: Option<Seeds>,
    /// Worker threads for the seeds (0 = one per core) [default: 0]
    #[arg(long)]
    pub threads: Option<usize>,
    /// Write a checkpoint every K episodes [default: 1000]
    #[arg(long)]
    pub checkpoint_every: Option<u64>,
    /// TOML config file (sections [world], [learn], [run]); flags override it
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Output folder [default: results/train-<algo>]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the stopped run in DIR (its config.toml and checkpoints); other flags are ignored
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "out"])]
    pub resume: Option<PathBuf>,
    /// Run only slice I of N of the seed list (0 ≤ I < N; seed k of the list
    /// goes to slice k mod N), e.g. one Slurm array task each; `modlearn merge`
    /// joins the slices' folders
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// No progress bar
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Testing aid: behave as if Ctrl-C came once a seed reaches this many episodes
    #[arg(long, hide = true)]
    pub stop_after: Option<u64>,
}

pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}` is not a shard (write I/N with 0 ≤ I < N, e.g. 0/4)");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// A list of seeds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Seeds(pub Vec<u64>);

pub fn parse_seeds(s: &str) -> Result<Seeds, String> {
    let bad = || format!("`{s}` is not a seed list (write `1..20`, `1..=20` or `1,5,9`)");
    let s = s.trim();
    if let Some((a, b)) = s.split_once("..") {
        let b = b.strip_prefix('=').unwrap_or(b);
        let a: u64 = a.trim().parse().map_err(|_| bad())?;
        let b: u64 = b.trim().parse().map_err(|_| bad())?;
        if b < a {
            return Err(format!("empty seed range `{s}`"));
        }
        limits::check_seeds((b - a).saturating_add(1)).map_err(|e| e.to_string())?;
        return Ok(Seeds((a..=b).collect()));
    }
    let v: Result<Vec<u64>, _> = s.split(',').map(|x| x.trim().parse::<u64>()).collect();
    let v = v.map_err(|_| bad())?;
    if v.is_empty() {
        return Err(bad());
    }
    Ok(Seeds(v))
}

/// The `[world]` section: the settings, resolved, and where the robot came from.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct WorldSection {
    /// One size, or a family's sizes (`"4..25"`, `[4, 9]`).
    pub modules: Option<Sizes>,
    pub turns: Option<u32>,
    pub motion: Option<modlearn_sim::MotionModel>,
    pub order: Option<modlearn_sim::ModuleOrder>,
    pub observation: Option<modlearn_sim::ObservationMode>,
    pub ground: Option<modlearn_sim::GroundMode>,
    pub timing: Option<modlearn_sim::DecisionTiming>,
    /// One scenario file, or a family's files and folders.
    pub scenario: Option<Scenarios>,
}

/// The `[run]` section.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct RunSection {
    pub episodes: u64,
    pub seeds: Vec<u64>,
    pub threads: usize,
    pub checkpoint_every: u64,
    /// `"I/N"` when this folder holds one slice of a sharded seed list.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
    /// The whole seed list of a sharded run (so `merge` can restore its order).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub all_seeds: Option<Vec<u64>>,
}

impl Default for RunSection {
    fn default() -> RunSection {
        RunSection {
            episodes: 20_000,
            seeds: vec![1],
            threads: 0,
            checkpoint_every: 1000,
            shard: None,
            all_seeds: None,
        }
    }
}

/// A config file as the user writes it.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainFile {
    pub world: WorldSection,
    pub learn: LearnConfig,
    pub run: RunSection,
    /// The exact world of a written `config.toml`. Accepted so that a run's
    /// config can be given back to `--config`; the world is rebuilt from
    /// `[world]`, which is what a user edits.
    #[serde(skip_serializing)]
    pub spec: Option<toml::Value>,
    /// The exact worlds of a written family run; accepted and rebuilt from `[world]`, as `spec`.
    #[serde(skip_serializing)]
    pub family: Option<toml::Value>,
}

/// The resolved configuration written to `DIR/config.toml`: every value, with
/// the exact world (obstacles, start cells) so that a resume needs nothing else.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedTrain {
    pub world: WorldSection,
    pub learn: LearnConfig,
    pub run: RunSection,
    /// The world (of a family: its largest robot's).
    pub spec: WorldSpec,
    /// The worlds of a family run, in order (absent for one world).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub family: Option<WorldFamily>,
}

pub fn load_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = limits::read_text(path, "config")?;
    toml::from_str(&text).map_err(|e| {
        let (line, col) = e
            .span()
            .map(|s| {
                let before = &text[..s.start.min(text.len())];
                (before.matches('\n').count() + 1, s.start - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1)
            })
            .unwrap_or((0, 0));
        anyhow::anyhow!("{}:{line}:{col}: {}", path.display(), e.message())
    })
}

impl TrainArgs {
    /// The flags that change what is trained (all but --threads, --quiet and --resume).
    fn settings_given(&self) -> Vec<&'static str> {
        let w = &self.world;
        let flags = [
            ("--modules", w.modules.is_some()),
            ("--turns", w.turns.is_some()),
            ("--motion", w.motion.is_some()),
            ("--order", w.order.is_some()),
            ("--observation", w.observation.is_some()),
            ("--ground", w.ground.is_some()),
            ("--timing", w.timing.is_some()),
            ("--scenario", !w.scenario.is_empty()),
            ("--algo", self.algo.is_some()),
            ("--episodes", self.episodes.is_some()),
            ("--preset", self.preset.is_some()),
            ("--alpha", self.alpha.is_some()),
            ("--tau", self.tau.is_some()),
            ("--mask", self.mask.is_some()),
            ("--baseline", self.baseline.is_some()),
            ("--alpha-decay", self.alpha_decay.is_some()),
            ("--tau-start", self.tau_start.is_some()),
            ("--tau-episodes", self.tau_episodes.is_some()),
            ("--normalize", self.normalize.is_some()),
            ("--share-reward", self.share_reward.is_some()),
            ("--share-params", self.share_params.is_some()),
            ("--baseline-scope", self.baseline_scope.is_some()),
            ("--baseline-per", self.baseline_per.is_some()),
            ("--epsilon", self.epsilon.is_some()),
            ("--gamma", self.gamma.is_some()),
            ("--q-alpha", self.q_alpha.is_some()),
            ("--exploration", self.exploration.is_some()),
            ("--credit", self.credit.is_some()),
            ("--tau-end", self.tau_end.is_some()),
            ("--tau-end-start", self.tau_end_start.is_some()),
            ("--tau-end-episodes", self.tau_end_episodes.is_some()),
            ("--init", self.init.is_some()),
            ("--init-strength", self.init_strength.is_some()),
            ("--schedule", self.schedule.is_some()),
            ("--stage-budget", self.stage_budget.is_some()),
            ("--stage-min-episodes", self.stage_min_episodes.is_some()),
            ("--stage-end", self.stage_end.is_some()),
            ("--stage-restart", self.stage_restart.is_some()),
            ("--last-stage", self.last_stage.is_some()),
            ("--stage-soften", self.stage_soften.is_some()),
            ("--block", self.block.is_some()),
            ("--seed", self.seed.is_some()),
            ("--seeds", self.seeds.is_some()),
            ("--checkpoint-every", self.checkpoint_every.is_some()),
            ("--shard", self.shard.is_some()),
        ];
        flags.iter().filter(|f| f.1).map(|f| f.0).collect()
    }

    /// Flags over file over defaults, then every default made explicit.
    pub fn resolve(&self) -> Result<ResolvedTrain> {
        let mut file: TrainFile = match &self.config {
            Some(p) => load_toml(p)?,
            None => TrainFile::default(),
        };
        if let Some(preset) = self.preset {
            // Defaults < preset < the file's [learn] keys < flags.
            let keys: toml::Table = match &self.config {
                Some(p) => {
                    load_toml::<toml::Table>(p)?.get("learn").and_then(|l| l.as_table().cloned()).unwrap_or_default()
                }
                None => toml::Table::new(),
            };
            let algo = self.algo.unwrap_or(file.learn.algo);
            file.learn = overlay(LearnConfig::preset(preset, algo), &keys)?;
        }
        let w = &self.world;
        let fw = &mut file.world;
        let world_args = WorldArgs {
            modules: w.modules.clone().or(fw.modules.clone()),
            turns: w.turns.or(fw.turns),
            motion: w.motion.or(fw.motion),
            order: w.order.or(fw.order),
            observation: w.observation.or(fw.observation),
            ground: w.ground.or(fw.ground),
            timing: w.timing.or(fw.timing),
            // A scenario named in a config file is relative to that file's folder.
            scenario: if w.scenario.is_empty() {
                let listed = fw.scenario.iter().flat_map(|s| s.0.iter());
                listed
                    .map(|sc| match &self.config {
                        Some(cfg) if sc.is_relative() => {
                            crate::family::lexical(&cfg.parent().unwrap_or(Path::new("")).join(sc))
                        }
                        _ => sc.clone(),
                    })
                    .collect()
            } else {
                w.scenario.clone()
            },
        };
        let from = |what: &str| match &self.config {
            Some(p) => format!("{what} (flags, then {})", p.display()),
            None => what.to_string(),
        };
        let members = world_args.resolve_family().with_context(|| from("in the world settings"))?;
        let family = if members.len() > 1 {
            Some(world_family(&members).with_context(|| from("in the world settings"))?)
        } else {
            None
        };
        let home = family.as_ref().map_or(0, |f| f.largest());
        let resolved = &members[home].resolved;
        modlearn_learn::LearnOverrides {
            algo: self.algo,
            alpha: self.alpha,
            tau: self.tau,
            mask: self.mask,
            baseline: self.baseline,
            alpha_decay: self.alpha_decay,
            tau_start: self.tau_start,
            tau_episodes: self.tau_episodes,
            normalize: self.normalize,
            share_reward: self.share_reward,
            share_params: self.share_params,
            baseline_scope: self.baseline_scope,
            baseline_per: self.baseline_per,
            epsilon: self.epsilon,
            gamma: self.gamma,
            q_alpha: self.q_alpha,
            exploration: self.exploration,
            schedule: self.schedule.clone(),
            stage_budget: self.stage_budget,
            stage_min_episodes: self.stage_min_episodes,
            stage_end: self.stage_end,
            stage_restart: self.stage_restart,
            last_stage: self.last_stage,
            stage_soften: self.stage_soften,
            block: self.block,
            credit: self.credit,
            tau_end: self.tau_end,
            tau_end_start: self.tau_end_start,
            tau_end_episodes: self.tau_end_episodes,
            init: None,
            init_strength: self.init_strength,
        }
        .apply(&mut file.learn);
        // A policy named in a config file is relative to that file's folder;
        // config.toml records it absolute, so that it trains again anywhere.
        if let Some(init) = &self.init {
            file.learn.init = init.clone();
        } else if let (modlearn_learn::Init::Policy(p), Some(cfg)) = (&file.learn.init, &self.config)
            && Path::new(p).is_relative()
        {
            file.learn.init =
                modlearn_learn::Init::Policy(cfg.parent().unwrap_or(Path::new("")).join(p).display().to_string());
        }
        if let modlearn_learn::Init::Policy(p) = &file.learn.init {
            let abs = std::fs::canonicalize(p).with_context(|| format!("init = policy:{p}: cannot find the policy"))?;
            file.learn.init = modlearn_learn::Init::Policy(abs.display().to_string());
        }
        let l = &mut file.learn;
        let r = &mut file.run;
        if let Some(v) = self.episodes {
            r.episodes = v;
        }
        if let Some(v) = self.seed {
            r.seeds = vec![v];
        }
        if let Some(Seeds(v)) = &self.seeds {
            r.seeds = v.clone();
        }
        if let Some(v) = self.threads {
            r.threads = v;
        }
        if let Some(v) = self.checkpoint_every {
            r.checkpoint_every = v;
        }
        if let Some((i, n)) = self.shard {
            let all = std::mem::take(&mut r.seeds);
            r.seeds = all.iter().enumerate().filter(|(k, _)| k % n == i).map(|(_, &s)| s).collect();
            anyhow::ensure!(!r.seeds.is_empty(), "shard {i}/{n} of {} seeds is empty", all.len());
            r.shard = Some(format!("{i}/{n}"));
            r.all_seeds = Some(all);
        }
        anyhow::ensure!(r.episodes > 0, "episodes must be at least 1");
        anyhow::ensure!(!r.seeds.is_empty(), "no seeds");
        anyhow::ensure!(r.checkpoint_every > 0, "checkpoint_every must be at least 1");
        let n = resolved.shape.len();
        let turns = resolved.config.turns;
        // Make every default explicit, so config.toml says exactly what ran.
        l.convergence.epsilon = Some(l.convergence.resolve(turns).epsilon);
        if l.algo == Algo::Igaps {
            l.schedule = Some(l.schedule_for(n));
        }
        l.validate(n, turns).with_context(|| from("in the learning settings"))?;
        let spec = members[home].spec();
        spec.build(None)?;
        if let Some(f) = &family {
            // Builds every world, and refuses what a family cannot do (IGAPS over sizes).
            // The start policy is checked against the family when each seed starts.
            let check = LearnConfig { init: modlearn_learn::Init::Zero, ..l.clone() };
            Trainer::new_family(f, &check, 0).with_context(|| from("in the world family"))?;
        }
        let world = WorldSection {
            modules: if family.is_some() { world_args.modules.clone() } else { Some(Sizes::one(n)) },
            turns: Some(turns),
            motion: Some(resolved.config.motion),
            order: Some(resolved.config.order),
            observation: Some(resolved.config.observation),
            ground: Some(resolved.config.ground),
            timing: Some(resolved.config.timing),
            scenario: Some(Scenarios(world_args.scenario_files()?)).filter(|s| !s.0.is_empty()),
        };
        Ok(ResolvedTrain { world, learn: file.learn, run: file.run, spec, family })
    }
}

/// `base` with the keys of a `[learn]` table written over it (nested tables
/// such as `[learn.q]` key by key).
fn overlay(base: LearnConfig, keys: &toml::Table) -> Result<LearnConfig> {
    let mut v = toml::Table::try_from(&base)?;
    for (k, x) in keys {
        match (v.get_mut(k), x) {
            (Some(toml::Value::Table(t)), toml::Value::Table(sub)) => {
                for (k2, x2) in sub {
                    t.insert(k2.clone(), x2.clone());
                }
            }
            _ => {
                v.insert(k.clone(), x.clone());
            }
        }
    }
    Ok(v.try_into()?)
}

impl ResolvedTrain {
    /// A run of `learn` on `spec` over `seeds`, with every default made
    /// explicit and checked, as `modlearn train` would resolve it.
    pub fn of(
        spec: &WorldSpec,
        learn: &LearnConfig,
        seeds: Vec<u64>,
        episodes: u64,
        threads: usize,
    ) -> Result<ResolvedTrain> {
        let mut learn = learn.clone();
        let turns = spec.config.turns;
        learn.convergence.epsilon = Some(learn.convergence.resolve(turns).epsilon);
        if learn.algo == Algo::Igaps {
            learn.schedule = Some(learn.schedule_for(spec.modules()));
        }
        learn.validate(spec.modules(), turns)?;
        Ok(ResolvedTrain {
            world: WorldSection {
                modules: Some(Sizes::one(spec.modules())),
                turns: Some(turns),
                motion: Some(spec.config.motion),
                order: Some(spec.config.order),
                observation: Some(spec.config.observation),
                ground: Some(spec.config.ground),
                timing: Some(spec.config.timing),
                scenario: None,
            },
            learn,
            run: RunSection { episodes, seeds, threads, ..RunSection::default() },
            spec: spec.clone(),
            family: None,
        })
    }

    /// A run of `learn` on a world family (SPEC v2 section 8), resolved as
    /// `modlearn train --scenario … --modules …` would resolve it: `spec` is
    /// the largest robot's world, `[world]` lists the family's sizes and
    /// scenarios, and [`train_seeds`] then draws each episode's world. A family
    /// of one world is [`ResolvedTrain::of`] that world. Refused as `train`
    /// refuses it (IGAPS over several sizes, a world that cannot be built).
    // For the report's generalisation experiments (reproduce/), which call it.
    #[allow(dead_code)]
    pub fn of_family(
        family: &WorldFamily,
        learn: &LearnConfig,
        seeds: Vec<u64>,
        episodes: u64,
        threads: usize,
    ) -> Result<ResolvedTrain> {
        let home = &family.worlds()[family.largest()].spec;
        let mut cfg = ResolvedTrain::of(home, learn, seeds, episodes, threads)?;
        if family.len() == 1 {
            return Ok(cfg);
        }
        let check = LearnConfig { init: modlearn_learn::Init::Zero, ..cfg.learn.clone() };
        Trainer::new_family(family, &check, 0).context("in the world family")?;
        let sizes: Vec<String> = family.sizes().iter().map(usize::to_string).collect();
        let sizes = crate::setup::parse_sizes_arg(&sizes.join(",")).map_err(anyhow::Error::msg)?;
        let scenarios: Vec<PathBuf> =
            family.worlds().iter().filter_map(|w| w.scenario.as_ref().map(PathBuf::from)).collect();
        cfg.world.modules = Some(sizes);
        cfg.world.scenario = Some(Scenarios(scenarios)).filter(|s| !s.0.is_empty());
        cfg.family = Some(family.clone());
        Ok(cfg)
    }
}

/// The SPEC default world: `modules` modules in the default shape, no obstacles.
pub fn default_world(motion: modlearn_sim::MotionModel, modules: usize, turns: u32) -> WorldSpec {
    WorldSpec::default_with(
        modlearn_sim::WorldConfig { motion, turns, ..modlearn_sim::WorldConfig::default() },
        modules,
    )
}

pub use modlearn_learn::SeedRun;

enum SeedOutcome {
    Done(Box<SeedRun>),
    Interrupted,
}

/// The saved policy a run starts from (`init = policy:FILE`), checked
/// against the run's learner and world.
pub fn start_policy(cfg: &ResolvedTrain) -> Result<Option<modlearn_learn::PolicyFile>> {
    let modlearn_learn::Init::Policy(path) = &cfg.learn.init else { return Ok(None) };
    let policy = crate::policy::load_policy(Path::new(path))?;
    modlearn_learn::start_from_policy(&policy, cfg.learn.algo, cfg.spec.modules(), cfg.spec.config.observation)
        .with_context(|| format!("init = policy:{path}"))?;
    Ok(Some(policy))
}

fn run_seed(
    cfg: &ResolvedTrain,
    start: Option<&modlearn_learn::PolicyFile>,
    dir: Option<&Path>,
    seed: u64,
    bar: &ProgressBar,
    stop_after: Option<u64>,
) -> Result<SeedOutcome> {
    let resumed = match dir {
        Some(d) => checkpoint::load(cfg, d, seed)?,
        None => None,
    };
    let (mut trainer, mut wall) = match resumed {
        Some(t) => t,
        None => (new_trainer(&cfg.spec, cfg.family.as_ref(), &cfg.learn, seed, start)?, 0.0),
    };
    bar.inc(trainer.episodes_done());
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
        bar.inc(count);
        if count > 0 {
            bar.set_message(format!("seed {seed}: block mean reward {:.2}", sum / count as f64));
        }
        if stop_after.is_some_and(|k| trainer.episodes_done() >= k) {
            STOP.store(true, Ordering::Relaxed);
        }
        let stop = STOP.load(Ordering::Relaxed);
        let done = trainer.episodes_done() >= total || trainer.is_finished();
        let write = dir.is_some() && (stop || done || trainer.episodes_done() - last_checkpoint >= every);
        // No checkpoint or policy is written from a diverged learner (the
        // full scan of the tables only where a file is written).
        let healthy = match trainer.diverged() {
            Some(e) => Err(e),
            None if write || done => trainer.check_finite(),
            None => Ok(()),
        };
        if let Err(e) = healthy {
            STOP.store(true, Ordering::Relaxed);
            let kept = match dir.map(|d| checkpoint::path(d, seed)).filter(|p| p.exists()) {
                Some(p) => format!("the last good checkpoint, {} (episode {last_checkpoint}), is kept", p.display()),
                None => "no checkpoint had been written yet".to_string(),
            };
            bail!("{e}; {kept}, and no policy was written");
        }
        if let Some(d) = dir
            && write
        {
            let ck = SeedCheckpoint { wall_seconds: wall, trainer: trainer.checkpoint() };
            if let Err(e) = checkpoint::write(d, seed, &ck) {
                // The other seeds stop at their next block, with their checkpoints.
                STOP.store(true, Ordering::Relaxed);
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

pub fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::new(total);
    if quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {human_pos}/{human_len} episodes (eta {eta}) {msg}")
            .expect("template")
            .progress_chars("=> "),
    );
    bar
}

pub fn main(args: TrainArgs) -> Result<()> {
    let (cfg, dir) = match &args.resume {
        Some(dir) => {
            let given = args.settings_given();
            if !given.is_empty() {
                bail!(
                    "--resume continues the run exactly as it was configured; it takes no {} (only --threads and --quiet)",
                    given.join(", ")
                );
            }
            let mut cfg: ResolvedTrain = load_toml(&dir.join("config.toml"))
                .with_context(|| format!("{} holds no run to resume", dir.display()))?;
            if let Some(t) = args.threads {
                // The thread count never changes results.
                cfg.run.threads = t;
            }
            (cfg, dir.clone())
        }
        None => {
            let mut cfg = args.resolve()?;
            let dir = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("results/train-{}", cfg.learn.algo)));
            // config.toml names its scenarios relative to its own folder.
            if let Some(sc) = &mut cfg.world.scenario {
                sc.0 = sc.0.iter().map(|p| relative_to(p, &dir)).collect();
            }
            if dir.join("config.toml").exists() {
                bail!(
                    "{} already holds a run: continue it with `modlearn train --resume {}`, or choose another --out",
                    dir.display(),
                    dir.display()
                );
            }
            limits::check_run(&cfg)?;
            // A start policy that does not fit is refused before anything is written.
            start_policy(&cfg)?;
            write_atomic(&dir.join("config.toml"), toml::to_string(&cfg)?.as_bytes())?;
            (cfg, dir)
        }
    };
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: writing checkpoints (Ctrl-C again to quit at once)");
    });
    let runs = train_seeds(
        &cfg,
        Some(&dir),
        progress_bar(cfg.run.episodes.saturating_mul(cfg.run.seeds.len() as u64), args.quiet),
        args.stop_after,
    )?;
    let Some(runs) = runs else {
        eprintln!("stopped; continue with `modlearn train --resume {}`", dir.display());
        std::process::exit(130);
    };
    write_results(&cfg, &dir, &runs)?;
    let summary = summary_json(&cfg, &runs);
    let agg = &summary["aggregate"];
    let (mean, percent) =
        (agg["final_mean_reward"].as_f64().unwrap_or_default(), agg["percent_of_t"].as_f64().unwrap_or_default());
    let reward = match agg["final_std_reward"].as_f64() {
        Some(s) => format!("{mean:.2} ± {s:.2} ({percent:.1}% of T)"),
        None => format!("{mean:.2} ({percent:.1}% of T; one seed, so no spread)"),
    };
    println!(
        "{} {} seed(s), {} timing: {}/{} converged; final reward {reward}; results in {}",
        cfg.learn.algo,
        runs.len(),
        cfg.spec.config.timing,
        agg["converged"],
        runs.len(),
        dir.display()
    );
    Ok(())
}

/// Runs every seed (in parallel), resuming from checkpoints in `dir` where they
/// exist and writing new ones there (no checkpoints without a `dir`).
pub fn train_seeds(
    cfg: &ResolvedTrain,
    dir: Option<&Path>,
    bar: ProgressBar,
    stop_after: Option<u64>,
) -> Result<Option<Vec<SeedRun>>> {
    limits::check_run(cfg)?;
    let start = start_policy(cfg)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(cfg.run.threads).build()?;
    let outcomes: Vec<Result<SeedOutcome>> = pool.install(|| {
        cfg.run.seeds.par_iter().map(|&seed| run_seed(cfg, start.as_ref(), dir, seed, &bar, stop_after)).collect()
    });
    bar.finish_and_clear();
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

/// `curve.csv` rows: per block of `W` episodes, statistics over every episode
/// of that block in every given seed.
pub fn curve_csv(runs: &[&SeedRun], block: usize) -> String {
    let mut out = String::from("episode,mean,std,min,max,seeds\n");
    let longest = runs.iter().map(|r| r.rewards.len()).max().unwrap_or(0);
    let mut start = 0;
    while start < longest {
        let end = (start + block).min(longest);
        let mut xs = Vec::new();
        let mut seeds = 0;
        for r in runs {
            if r.rewards.len() > start {
                xs.extend_from_slice(&r.rewards[start..end.min(r.rewards.len())]);
                seeds += 1;
            }
        }
        let (m, s) = mean_std(&xs);
        let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // A block of one episode has no spread: an empty field, not NaN.
        let s = if s.is_finite() { s.to_string() } else { String::new() };
        out.push_str(&format!("{end},{m},{s},{min},{max},{seeds}\n"));
        start = end;
    }
    out
}

pub fn summary_json(cfg: &ResolvedTrain, runs: &[SeedRun]) -> serde_json::Value {
    let summary = modlearn_learn::TrainSummary::new(&cfg.spec, &cfg.learn, cfg.run.episodes, runs)
        .with_family(cfg.family.as_ref());
    serde_json::to_value(summary).expect("a summary is plain data")
}

fn write_results(cfg: &ResolvedTrain, dir: &Path, runs: &[SeedRun]) -> Result<()> {
    let block = cfg.learn.convergence.block.max(1);
    let all: Vec<&SeedRun> = runs.iter().collect();
    write_atomic(&dir.join("curve.csv"), curve_csv(&all, block).as_bytes())?;
    for r in runs {
        write_atomic(&dir.join("curves").join(format!("seed-{}.csv", r.seed)), curve_csv(&[r], block).as_bytes())?;
        if let Some(p) = &r.policy {
            write_atomic(&dir.join("policies").join(format!("seed-{}.json", r.seed)), &serde_json::to_vec(p)?)?;
        }
    }
    // The top-level policy is the seed with the best final reward.
    if let Some(best) = runs.iter().max_by(|a, b| a.final_mean_reward.total_cmp(&b.final_mean_reward))
        && let Some(p) = &best.policy
    {
        write_atomic(&dir.join("policy.json"), &serde_json::to_vec(p)?)?;
    }
    let summary = summary_json(cfg, runs);
    write_atomic(&dir.join("summary.json"), serde_json::to_string_pretty(&summary)?.as_bytes())?;
    Ok(())
}

/// Flags of `modlearn merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The output folders of the shards (`modlearn train --shard I/N --out DIR`)
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the merged results
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Reads a finished seed back from its folder: rewards from the checkpoint,
/// the rest from summary.json.
fn load_seed(dir: &Path, seed: u64, cfg: &ResolvedTrain, summary: &serde_json::Value) -> Result<SeedRun> {
    let trainer = checkpoint::load_finished(cfg, dir, seed)?;
    let run = summary["runs"]
        .as_array()
        .and_then(|runs| runs.iter().find(|r| r["seed"].as_u64() == Some(seed)))
        .with_context(|| format!("{}/summary.json has no run for seed {seed}", dir.display()))?;
    let policy_path = dir.join("policies").join(format!("seed-{seed}.json"));
    let policy = crate::policy::load_policy(&policy_path)?;
    let f = |k: &str| run[k].as_f64().unwrap_or(f64::NAN);
    let mut seed_run = SeedRun::of(&trainer, f("wall_seconds"), f("actions_per_sec"));
    seed_run.policy = Some(policy);
    Ok(seed_run)
}

pub fn merge(args: MergeArgs) -> Result<()> {
    let mut base: Option<ResolvedTrain> = None;
    let mut runs = Vec::new();
    for dir in &args.dirs {
        let cfg: ResolvedTrain =
            load_toml(&dir.join("config.toml")).with_context(|| format!("{} holds no run", dir.display()))?;
        let summary_path = dir.join("summary.json");
        let text = limits::read_text(&summary_path, "summary")
            .with_context(|| format!("{} has not finished", dir.display()))?;
        let summary: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}:{}:{}: {e}", summary_path.display(), e.line(), e.column()))?;
        if let Some(b) = &base {
            let same = b.spec == cfg.spec
                && toml::to_string(&b.learn)? == toml::to_string(&cfg.learn)?
                && b.run.episodes == cfg.run.episodes
                && b.run.all_seeds == cfg.run.all_seeds;
            anyhow::ensure!(
                same,
                "{} was trained with another configuration than {}",
                dir.display(),
                args.dirs[0].display()
            );
        }
        for &seed in &cfg.run.seeds {
            anyhow::ensure!(!runs.iter().any(|r: &SeedRun| r.seed == seed), "seed {seed} appears in two shards");
            runs.push(load_seed(dir, seed, &cfg, &summary)?);
        }
        base.get_or_insert(cfg);
    }
    let mut cfg = base.context("no folders")?;
    let order = cfg.run.all_seeds.clone().unwrap_or_else(|| runs.iter().map(|r| r.seed).collect());
    runs.sort_by_key(|r| order.iter().position(|&s| s == r.seed).unwrap_or(usize::MAX));
    if let Some(all) = &cfg.run.all_seeds {
        let have: Vec<u64> = runs.iter().map(|r| r.seed).collect();
        let missing: Vec<_> = all.iter().filter(|s| !have.contains(s)).collect();
        if !missing.is_empty() {
            eprintln!(
                "warning: seeds {missing:?} are in no shard given; the merge covers {} of {} seeds",
                have.len(),
                all.len()
            );
        }
    }
    cfg.run.seeds = runs.iter().map(|r| r.seed).collect();
    if let Some(sc) = &mut cfg.world.scenario {
        // Relative to the first shard's folder, as it was written; now relative to the merged folder.
        let first = &args.dirs[0];
        sc.0 =
            sc.0.iter()
                .map(|p| relative_to(&if p.is_relative() { first.join(p) } else { p.clone() }, &args.out))
                .collect();
    }
    cfg.run.shard = None;
    cfg.run.all_seeds = None;
    write_atomic(&args.out.join("config.toml"), toml::to_string(&cfg)?.as_bytes())?;
    write_results(&cfg, &args.out, &runs)?;
    println!("merged {} seeds from {} folders into {}", runs.len(), args.dirs.len(), args.out.display());
    Ok(())
}
