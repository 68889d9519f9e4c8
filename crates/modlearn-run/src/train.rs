//! A training run's configuration: the config file as a user writes it
//! ([`TrainFile`]), and resolved, every default explicit, into what runs and
//! what `config.toml` records ([`ResolvedTrain`]): options over the config
//! file over the preset over the defaults.

use anyhow::{Context, Result};
use modlearn_learn::{Algo, Init, LearnConfig, PolicyFile, Preset, Trainer, WorldFamily, WorldSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::family::{lexical, world_family};
use crate::learn_flags::LearnFlags;
use crate::world::{ScenarioSource, Sizes, WorldOptions, parse_sizes_arg};

/// The `[run]` section.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct RunSection {
    /// Episodes per seed (for IGAPS: a cap on all stages together).
    pub episodes: u64,
    /// The seeds, run in parallel.
    pub seeds: Vec<u64>,
    /// Worker threads (0 = one per core); results do not depend on it.
    pub threads: usize,
    /// A checkpoint every this many episodes.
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
    /// The world options.
    pub world: WorldOptions,
    /// The learning options.
    pub learn: LearnConfig,
    /// The run options.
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
    /// The world options, every setting explicit.
    pub world: WorldOptions,
    /// The learning options, every default explicit.
    pub learn: LearnConfig,
    /// The run options.
    pub run: RunSection,
    /// The world (of a family: its largest robot's).
    pub spec: WorldSpec,
    /// The worlds of a family run, in order (absent for one world).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub family: Option<WorldFamily>,
}

/// The run options a front end gives explicitly (each replaces the file's).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RunFlags {
    /// Episodes per seed.
    pub episodes: Option<u64>,
    /// The seeds.
    pub seeds: Option<Vec<u64>>,
    /// Worker threads.
    pub threads: Option<usize>,
    /// Checkpoint interval.
    pub checkpoint_every: Option<u64>,
    /// Slice `I` of `N` of the seed list.
    pub shard: Option<(usize, usize)>,
}

/// What a front end asks to train: options over a config file over a
/// preset over the defaults.
#[derive(Clone, Debug, Default)]
pub struct TrainRequest<'a> {
    /// The config file (`--config`), if any.
    pub config_file: Option<&'a Path>,
    /// The preset, if any.
    pub preset: Option<Preset>,
    /// The learning options given.
    pub learn: LearnFlags,
    /// The world options given.
    pub world: WorldOptions,
    /// Scenarios given as text, in place of the world options' files (the
    /// Python package's maps).
    pub scenarios: Option<Vec<ScenarioSource>>,
    /// The run options given.
    pub run: RunFlags,
}

/// Reads a TOML file; errors name the file, line and column.
pub fn load_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = crate::budget::read_text(path, "config")?;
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

impl TrainRequest<'_> {
    /// Options over file over preset over defaults, then every default made
    /// explicit and every value checked.
    pub fn resolve(&self) -> Result<ResolvedTrain> {
        let mut file: TrainFile = match self.config_file {
            Some(p) => load_toml(p)?,
            None => TrainFile::default(),
        };
        let given_algo: Option<Algo> = match self.learn.get("algo") {
            Some(a) => Some(a.parse()?),
            None => None,
        };
        if let Some(preset) = self.preset {
            // Defaults < preset < the file's [learn] keys < options.
            let keys: toml::Table = match self.config_file {
                Some(p) => {
                    load_toml::<toml::Table>(p)?.get("learn").and_then(|l| l.as_table().cloned()).unwrap_or_default()
                }
                None => toml::Table::new(),
            };
            let algo = given_algo.unwrap_or(file.learn.algo);
            file.learn = overlay(LearnConfig::preset(preset, algo), &keys)?;
        }
        let mut world_opts = self.world.over(&file.world);
        if self.world.scenario.is_empty() {
            // A scenario named in a config file is relative to that file's folder.
            world_opts.scenario = file
                .world
                .scenario
                .iter()
                .map(|sc| match self.config_file {
                    Some(cfg) if sc.is_relative() => lexical(&cfg.parent().unwrap_or(Path::new("")).join(sc)),
                    _ => sc.clone(),
                })
                .collect();
        }
        let from = |what: &str| match self.config_file {
            Some(p) => format!("{what} (flags, then {})", p.display()),
            None => what.to_string(),
        };
        let members = match &self.scenarios {
            Some(sources) => world_opts.resolve_family_of(sources),
            None => world_opts.resolve_family(),
        }
        .with_context(|| from("in the world settings"))?;
        let family = if members.len() > 1 {
            Some(world_family(&members).with_context(|| from("in the world settings"))?)
        } else {
            None
        };
        let home = family.as_ref().map_or(0, |f| f.largest());
        let resolved = &members[home].resolved;
        // The simulator's caps first: a world it refuses is the first thing wrong.
        crate::checks::check_world(&resolved.config, &resolved.obstacles, &resolved.shape)
            .with_context(|| from("in the world settings"))?;
        self.learn.apply(&mut file.learn, &["init"])?;
        // A policy named in a config file is relative to that file's folder;
        // config.toml records it absolute, so that it trains again anywhere.
        if let Some(init) = self.learn.get("init") {
            file.learn.init = init.parse()?;
        } else if let (Init::Policy(p), Some(cfg)) = (&file.learn.init, self.config_file)
            && Path::new(p).is_relative()
        {
            file.learn.init = Init::Policy(cfg.parent().unwrap_or(Path::new("")).join(p).display().to_string());
        }
        if let Init::Policy(p) = &file.learn.init {
            let abs = std::fs::canonicalize(p).with_context(|| format!("init = policy:{p}: cannot find the policy"))?;
            file.learn.init = Init::Policy(abs.display().to_string());
        }
        let l = &mut file.learn;
        let r = &mut file.run;
        let f = &self.run;
        if let Some(v) = f.episodes {
            r.episodes = v;
        }
        if let Some(v) = &f.seeds {
            r.seeds = v.clone();
        }
        if let Some(v) = f.threads {
            r.threads = v;
        }
        if let Some(v) = f.checkpoint_every {
            r.checkpoint_every = v;
        }
        if let Some((i, n)) = f.shard {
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
        make_explicit(l, n, turns);
        l.validate(n, turns).with_context(|| from("in the learning settings"))?;
        let spec = members[home].spec();
        spec.build(None)?;
        if let Some(f) = &family {
            // Builds every world, and refuses what a family cannot do (IGAPS over sizes).
            // The start policy is checked against the family when each seed starts.
            let check = LearnConfig { init: Init::Zero, ..l.clone() };
            Trainer::builder(f, &check).start(0).with_context(|| from("in the world family"))?;
        }
        let scenario = match &self.scenarios {
            Some(sources) => sources.iter().map(|s| PathBuf::from(&s.name)).collect(),
            None => world_opts.scenario_files()?,
        };
        let modules = if family.is_some() { world_opts.modules.clone() } else { Some(Sizes::one(n)) };
        let world = WorldOptions::explicit(&resolved.config, modules, scenario);
        Ok(ResolvedTrain { world, learn: file.learn, run: file.run, spec, family })
    }
}

/// Every default of `learn` made explicit for a robot of `modules` modules
/// and episodes of `turns` turns, so that a written config says exactly what
/// ran (this changes no number).
fn make_explicit(learn: &mut LearnConfig, modules: usize, turns: u32) {
    learn.convergence.epsilon = Some(learn.convergence.resolve(turns).epsilon);
    if learn.algo == Algo::Igaps {
        learn.schedule = Some(learn.schedule_for(modules));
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
        make_explicit(&mut learn, spec.modules(), turns);
        learn.validate(spec.modules(), turns)?;
        Ok(ResolvedTrain {
            world: WorldOptions::explicit(&spec.config, Some(Sizes::one(spec.modules())), Vec::new()),
            learn,
            run: RunSection { episodes, seeds, threads, ..RunSection::default() },
            spec: spec.clone(),
            family: None,
        })
    }

    /// A run of `learn` on a world family (SPEC v2 section 8), resolved as
    /// `modlearn train --scenario … --modules …` would resolve it: `spec` is
    /// the largest robot's world, `[world]` lists the family's sizes and
    /// scenarios, and the seed loop then draws each episode's world. A family
    /// of one world is [`ResolvedTrain::of`] that world. Refused as `train`
    /// refuses it (IGAPS over several sizes, a world that cannot be built).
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
        let check = LearnConfig { init: Init::Zero, ..cfg.learn.clone() };
        Trainer::builder(family, &check).start(0).context("in the world family")?;
        let sizes: Vec<String> = family.sizes().iter().map(usize::to_string).collect();
        let sizes = parse_sizes_arg(&sizes.join(",")).map_err(anyhow::Error::msg)?;
        cfg.world.modules = Some(sizes);
        cfg.world.scenario = family.worlds().iter().filter_map(|w| w.scenario.as_ref().map(PathBuf::from)).collect();
        cfg.family = Some(family.clone());
        Ok(cfg)
    }

    /// The saved policy the run starts from (`init = policy:FILE`), checked
    /// against the run's learner and world.
    pub fn start_policy(&self) -> Result<Option<PolicyFile>> {
        let Init::Policy(path) = &self.learn.init else { return Ok(None) };
        let policy = crate::controllers::load_policy(Path::new(path))?;
        modlearn_learn::start_from_policy(&policy, self.learn.algo, self.spec.modules(), self.spec.config.observation)
            .with_context(|| format!("init = policy:{path}"))?;
        Ok(Some(policy))
    }
}

/// The SPEC default world: `modules` modules in the default shape, no obstacles.
pub fn default_world(motion: modlearn_sim::MotionModel, modules: usize, turns: u32) -> WorldSpec {
    WorldSpec::default_with(
        modlearn_sim::WorldConfig { motion, turns, ..modlearn_sim::WorldConfig::default() },
        modules,
    )
}
