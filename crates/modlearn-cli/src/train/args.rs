//! The flags of `modlearn train`: the world options and the learning options
//! (both declared once, in `modlearn-run` and `LearnConfig`), and the run's.

use clap::Args;
use modlearn_learn::Preset;
use modlearn_run::{LearnFlags, RunFlags, TrainRequest, WorldOptions};
use std::path::PathBuf;

/// Flags of `modlearn train`. Flags override `--config`, which overrides the defaults.
#[derive(Args, Debug, Default)]
pub struct TrainArgs {
    #[command(flatten)]
    pub world: WorldOptions,
    /// Episodes per seed (for igaps: a cap on all stages together) [default: 20000]
    #[arg(long, short = 'k', allow_negative_numbers = true, value_parser = parse_count)]
    pub episodes: Option<u64>,
    /// A named set of ingredients: paper (the paper's algorithm) or best (see
    /// docs/learning.md); the config file's [learn] values and the flags
    /// below override it [default: paper]
    #[arg(long)]
    pub preset: Option<Preset>,
    #[command(flatten)]
    pub learn: LearnFlags,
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
    #[arg(long, allow_negative_numbers = true, value_parser = parse_count)]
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

/// A count of episodes (negative numbers reach this check, not the flag parser).
fn parse_count(s: &str) -> Result<u64, String> {
    s.trim().parse::<u64>().map_err(|_| format!("`{s}` is not a whole number of episodes"))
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
        modlearn_run::checks::check_seeds((b - a).saturating_add(1)).map_err(|e| e.to_string())?;
        return Ok(Seeds((a..=b).collect()));
    }
    let v: Result<Vec<u64>, _> = s.split(',').map(|x| x.trim().parse::<u64>()).collect();
    let v = v.map_err(|_| bad())?;
    if v.is_empty() {
        return Err(bad());
    }
    Ok(Seeds(v))
}

impl TrainArgs {
    /// The flags that change what is trained (all but --threads, --quiet and --resume).
    pub fn settings_given(&self) -> Vec<String> {
        let w = &self.world;
        let world = [
            ("--modules", w.modules.is_some()),
            ("--turns", w.turns.is_some()),
            ("--motion", w.motion.is_some()),
            ("--order", w.order.is_some()),
            ("--observation", w.observation.is_some()),
            ("--ground", w.ground.is_some()),
            ("--timing", w.timing.is_some()),
            ("--scenario", !w.scenario.is_empty()),
            ("--episodes", self.episodes.is_some()),
            ("--preset", self.preset.is_some()),
        ];
        let run = [
            ("--seed", self.seed.is_some()),
            ("--seeds", self.seeds.is_some()),
            ("--checkpoint-every", self.checkpoint_every.is_some()),
            ("--shard", self.shard.is_some()),
        ];
        let mut given: Vec<String> = world.iter().filter(|f| f.1).map(|f| f.0.to_string()).collect();
        given.extend(self.learn.flag_names());
        given.extend(run.iter().filter(|f| f.1).map(|f| f.0.to_string()));
        given
    }

    /// What the flags ask to train.
    pub fn request(&self) -> TrainRequest<'_> {
        TrainRequest {
            config_file: self.config.as_deref(),
            preset: self.preset,
            learn: self.learn.clone(),
            world: self.world.clone(),
            scenarios: None,
            run: RunFlags {
                episodes: self.episodes,
                seeds: self.seed.map(|s| vec![s]).or_else(|| self.seeds.clone().map(|s| s.0)),
                threads: self.threads,
                checkpoint_every: self.checkpoint_every,
                shard: self.shard,
            },
        }
    }
}
