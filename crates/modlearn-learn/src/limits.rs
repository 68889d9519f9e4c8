//! What training costs in memory, estimated before anything is allocated, so
//! that a front end (the `modlearn` command, the Python package) can refuse a
//! run that cannot fit with the number it would need and the limit, instead
//! of aborting on a failed allocation part way through. This crate does not
//! know the machine: the front end gives the limit ([`MemoryBudget`]).
//!
//! Every estimate is an upper bound on the large allocations (tables, reward
//! histories, checkpoints and their JSON text, the world's lattice window),
//! and saturates instead of overflowing; `docs/limits.md` lists the figures.

use std::fmt;

use modlearn_sim::limits::{RobotBox, world_bytes_in};

pub use crate::bytes::format_bytes;
use crate::config::LearnConfig;
use crate::error::LearnError;
use crate::options::Algo;
use crate::options::Mask;
use crate::world_spec::{ShapeSpec, WorldSpec};

/// One part of a [`Footprint`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    /// What it is, for messages ("DGAPS tables: 1000 modules × 256 rows").
    pub what: String,
    /// Its size in bytes.
    pub bytes: u64,
}

/// An estimate of memory, part by part.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Footprint {
    /// The parts.
    pub parts: Vec<Part>,
}

impl Footprint {
    /// Adds a part.
    pub fn add(&mut self, what: impl Into<String>, bytes: u64) -> &mut Footprint {
        self.parts.push(Part { what: what.into(), bytes });
        self
    }

    /// Adds every part of `other`, each `times` times (saturating).
    pub fn add_times(&mut self, other: &Footprint, times: u64, prefix: &str) -> &mut Footprint {
        for p in &other.parts {
            let what = if times == 1 { p.what.clone() } else { format!("{prefix}{times} × {}", p.what) };
            self.parts.push(Part { what, bytes: p.bytes.saturating_mul(times) });
        }
        self
    }

    /// The total, in bytes (saturating).
    pub fn total(&self) -> u64 {
        self.parts.iter().fold(0u64, |t, p| t.saturating_add(p.bytes))
    }

    /// The largest part.
    pub fn largest(&self) -> Option<&Part> {
        self.parts.iter().max_by_key(|p| p.bytes)
    }
}

impl fmt::Display for Footprint {
    /// `about 1.2 GiB (DGAPS tables …: 1.1 GiB; …)`: the total and its
    /// largest parts (up to three, each at least a tenth of the total).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let total = self.total();
        write!(f, "about {}", format_bytes(total))?;
        let mut parts: Vec<&Part> = self.parts.iter().filter(|p| p.bytes >= total / 10).collect();
        parts.sort_by_key(|p| std::cmp::Reverse(p.bytes));
        let shown: Vec<String> =
            parts.iter().take(3).map(|p| format!("{}: {}", p.what, format_bytes(p.bytes))).collect();
        if !shown.is_empty() {
            write!(f, " ({})", shown.join("; "))?;
        }
        Ok(())
    }
}

/// How much memory a front end allows, and where the number came from (for messages).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryBudget {
    /// The limit in bytes.
    pub bytes: u64,
    /// Where it came from: "--max-memory", "the available memory (MemAvailable)", ...
    pub source: String,
}

/// Parses a memory size as the front ends take it (`--max-memory`,
/// `MODLEARN_MAX_MEMORY`): `8G`, `512MiB`, `1.5GB`, `100000` (bytes); K, M,
/// G, T, P are powers of 1024, with or without `i` and `B`. `None` for
/// anything else, or a size under a byte or past `u64`.
pub fn parse_size(s: &str) -> Option<u64> {
    let t = s.trim();
    let split = t.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let x: f64 = num.parse().ok()?;
    let shift = match unit.trim().to_ascii_lowercase().trim_end_matches('b').trim_end_matches('i') {
        "" => 0,
        "k" => 10,
        "m" => 20,
        "g" => 30,
        "t" => 40,
        "p" => 50,
        _ => return None,
    };
    let bytes = x * (1u64 << shift) as f64;
    (bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

/// Refuses a footprint larger than the budget.
pub fn check_budget(footprint: &Footprint, budget: &MemoryBudget) -> Result<(), LearnError> {
    if footprint.total() <= budget.bytes {
        return Ok(());
    }
    Err(LearnError::OverBudget {
        needed: footprint.total(),
        limit: budget.bytes,
        detail: footprint.to_string(),
        limit_source: budget.source.clone(),
    })
}

/// Bytes per row of a Boltzmann table (θ, its cached weights and running
/// sums, the dirty flag), its episode counts and its cumulative visits.
const GAPS_ROW: u64 = 3 * 72 + 1 + 44 + 8;
/// Extra bytes per row with masking (the expected-probability sums).
const MASK_ROW: u64 = 72;
/// Bytes per row of a Q table and its visits.
const Q_ROW: u64 = 72 + 8;
/// Bytes per row of a table in a checkpoint: its bits and visits, and their
/// JSON text (up to 20 digits a number).
const CHECKPOINT_ROW: u64 = 80 + 10 * 21 + 4;
/// Bytes per row of a table in a policy: θ and visits.
const POLICY_ROW: u64 = 80;
/// Bytes per row of a policy's JSON text (up to 25 characters a number).
const POLICY_TEXT_ROW: u64 = 10 * 25 + 4;
/// Bytes per episode of a reward history, in the trainer and in a
/// checkpoint (bits and text).
const REWARD_IN_TRAINER: u64 = 8;
const REWARD_IN_CHECKPOINT: u64 = 8 + 21;

/// The box of a spec's start shape, without building a default shape.
pub fn robot_box(spec: &WorldSpec) -> RobotBox {
    match &spec.shape {
        ShapeSpec::Default { modules, origin } => RobotBox::of_default_shape(*modules, *origin),
        ShapeSpec::Cells(cells) => RobotBox::of(cells),
    }
}

/// The number of tables a learner keeps for a robot of `modules` modules.
pub fn tables_of(algo: Algo, modules: usize) -> u64 {
    if algo.per_module() { modules as u64 } else { 1 }
}

/// An upper bound on one seed's memory while it trains for `episodes`
/// episodes: the world, the learner's tables, the reward history, and a
/// checkpoint with its JSON text.
pub fn seed_footprint(spec: &WorldSpec, config: &LearnConfig, episodes: u64) -> Footprint {
    let n = spec.modules();
    let rows = spec.config.observation_size() as u64;
    let tables = tables_of(config.algo, n);
    let mut f = Footprint::default();
    // IGAPS builds every stage's world; the last is the largest.
    f.add(
        format!("the world of {n} modules, T = {}", spec.config.turns),
        world_bytes_in(&spec.config, &spec.obstacles, robot_box(spec)),
    );
    let per_row = match config.algo {
        Algo::QLearning => Q_ROW,
        _ => GAPS_ROW + if config.mask == Mask::Illegal { MASK_ROW } else { 0 },
    };
    let name = match config.algo {
        Algo::Gaps | Algo::Igaps => "the GAPS table".to_string(),
        Algo::Dgaps => format!("DGAPS's one table per module: {n} tables"),
        Algo::QLearning => format!("Q-learning's one table per module: {n} tables"),
    };
    f.add(format!("{name} of {rows} rows"), tables.saturating_mul(rows).saturating_mul(per_row));
    if config.algo == Algo::Dgaps && config.share_params > 0.0 {
        f.add(format!("DGAPS parameter mixing's copy of {n} tables"), tables.saturating_mul(rows).saturating_mul(72));
    }
    if config.algo.per_module() {
        // States, pending actions, neighbour weights.
        f.add(format!("per-module state of {n} modules"), (n as u64).saturating_mul(256));
    }
    f.add(format!("the reward history of {episodes} episodes"), episodes.saturating_mul(2 * REWARD_IN_TRAINER));
    f.add(
        "a checkpoint and its JSON text",
        tables
            .saturating_mul(rows)
            .saturating_mul(CHECKPOINT_ROW)
            .saturating_add(episodes.saturating_mul(REWARD_IN_CHECKPOINT)),
    );
    f
}

/// An upper bound on what one finished seed keeps until the run's results
/// are written: its reward history and its policy (with the policy's JSON text).
pub fn result_footprint(spec: &WorldSpec, config: &LearnConfig, episodes: u64) -> Footprint {
    let rows = spec.config.observation_size() as u64;
    let tables = tables_of(config.algo, spec.modules());
    let mut f = Footprint::default();
    f.add(format!("the reward history of {episodes} episodes"), episodes.saturating_mul(REWARD_IN_TRAINER));
    f.add(
        format!("a policy of {tables} table(s) of {rows} rows"),
        tables.saturating_mul(rows).saturating_mul(POLICY_ROW),
    );
    f
}

/// An upper bound on a whole run: `workers` seeds training at once (the
/// smaller of the thread count and the number of seeds), and every seed's
/// result kept until the end.
pub fn run_footprint(spec: &WorldSpec, config: &LearnConfig, episodes: u64, seeds: usize, workers: usize) -> Footprint {
    let workers = workers.clamp(1, seeds.max(1)) as u64;
    let mut f = Footprint::default();
    f.add_times(&seed_footprint(spec, config, episodes), workers, "");
    f.add_times(&result_footprint(spec, config, episodes), seeds as u64, "");
    let rows = spec.config.observation_size() as u64;
    let tables = tables_of(config.algo, spec.modules());
    f.add("one policy's JSON text", tables.saturating_mul(rows).saturating_mul(POLICY_TEXT_ROW));
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use modlearn_sim::WorldConfig;

    #[test]
    fn bytes_read_well() {
        assert_eq!(format_bytes(0), "0 B");
        assert_eq!(format_bytes(1536), "1.5 KiB");
        assert_eq!(format_bytes(3 << 30), "3.0 GiB");
        assert_eq!(format_bytes(u64::MAX), "16.0 EiB");
    }

    #[test]
    fn dgaps_tables_dominate_a_large_robot() {
        let spec = WorldSpec::default_with(WorldConfig::default(), 1_000_000);
        let config = LearnConfig { algo: Algo::Dgaps, ..LearnConfig::default() };
        let f = run_footprint(&spec, &config, 20_000, 1, 1);
        assert!(f.total() > 60 << 30, "{f}");
        assert!(f.to_string().contains("DGAPS's one table per module: 1000000 tables of 256 rows"), "{f}");
        let budget = MemoryBudget { bytes: 8 << 30, source: "a test".into() };
        let err = check_budget(&f, &budget).unwrap_err().to_string();
        assert!(err.contains("GiB") && err.contains("8.0 GiB") && err.contains("a test"), "{err}");
        // The paper's run fits in a few megabytes.
        let small =
            run_footprint(&WorldSpec::default_with(WorldConfig::default(), 9), &LearnConfig::default(), 20_000, 20, 2);
        assert!(small.total() < 16 << 20, "{small}");
        assert!(check_budget(&small, &budget).is_ok());
    }

    #[test]
    fn huge_numbers_saturate() {
        let spec = WorldSpec::default_with(WorldConfig { turns: u32::MAX, ..WorldConfig::default() }, usize::MAX);
        let config = LearnConfig { algo: Algo::QLearning, ..LearnConfig::default() };
        assert_eq!(run_footprint(&spec, &config, u64::MAX, usize::MAX, usize::MAX).total(), u64::MAX);
    }
}
