//! The memory a front end may use, and reading input files within it
//! (`docs/limits.md`). The limit is, in order: the front end's own setting
//! (`--max-memory`), the `MODLEARN_MAX_MEMORY` environment variable, the
//! machine's available memory (`MemAvailable` in /proc/meminfo), else 8 GiB.
//! A refusal says how to raise the limit in the words of the front end that
//! set it ([`FrontEnd`]).

use anyhow::{Context, Result, bail};
use modlearn_learn::limits::{Footprint, MemoryBudget, check_budget, format_bytes};
use std::io::Read;
use std::path::Path;
use std::sync::OnceLock;

/// The limit when neither the front end, `MODLEARN_MAX_MEMORY` nor
/// `/proc/meminfo` says one.
pub const FALLBACK_MEMORY: u64 = 8 << 30;

/// The most a front end reads from a file that is not a regular file (a
/// pipe, a device), whose size cannot be known before reading.
pub const MAX_STREAM_BYTES: u64 = 64 << 20;

/// Which front end is running, for how a refusal says to raise the limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrontEnd {
    /// The `modlearn` command, with its `--max-memory` (if given).
    Cli {
        /// `--max-memory`, in bytes.
        max_memory: Option<u64>,
    },
    /// The Python package (the environment variable only).
    Python,
}

static FRONT_END: OnceLock<FrontEnd> = OnceLock::new();

/// Records the front end (once, at start-up; later calls change nothing).
/// Without it the layer acts as the Python package: no flag, the
/// environment variable and the machine.
pub fn set_front_end(front_end: FrontEnd) {
    let _ = FRONT_END.set(front_end);
}

fn front_end() -> FrontEnd {
    *FRONT_END.get().unwrap_or(&FrontEnd::Python)
}

/// Parses a size: `8G`, `512MiB`, `1.5GB`, `100000` (bytes); K, M, G, T
/// are powers of 1024 with or without `i`/`B`.
pub fn parse_size(s: &str) -> Result<u64, String> {
    modlearn_learn::limits::parse_size(s)
        .ok_or_else(|| format!("`{s}` is not a size (write e.g. 8G, 512M, 1.5GiB or a number of bytes)"))
}

/// `MemAvailable` of `/proc/meminfo`, in bytes.
fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The memory the front end may use, and where the number came from.
pub fn budget() -> MemoryBudget {
    if let FrontEnd::Cli { max_memory: Some(bytes) } = front_end() {
        return MemoryBudget { bytes, source: "--max-memory".into() };
    }
    if let Ok(v) = std::env::var("MODLEARN_MAX_MEMORY")
        && let Ok(bytes) = parse_size(&v)
    {
        return MemoryBudget { bytes, source: "MODLEARN_MAX_MEMORY".into() };
    }
    match mem_available() {
        Some(bytes) => MemoryBudget { bytes, source: "the available memory, MemAvailable in /proc/meminfo".into() },
        None => {
            MemoryBudget { bytes: FALLBACK_MEMORY, source: "the default limit; /proc/meminfo is unreadable".into() }
        }
    }
}

/// How to raise the limit, in the front end's words.
fn raise_hint() -> &'static str {
    match front_end() {
        FrontEnd::Cli { .. } => "raise the limit with --max-memory SIZE (e.g. --max-memory 64G)",
        FrontEnd::Python => "raise the limit with the MODLEARN_MAX_MEMORY environment variable (e.g. 64G)",
    }
}

/// Refuses `footprint` (of `what`, e.g. "this run") if it exceeds the budget.
pub fn check(what: &str, footprint: &Footprint) -> Result<()> {
    check_budget(footprint, &budget()).map_err(|e| anyhow::anyhow!("{what}: {e}; make it smaller, or {}", raise_hint()))
}

/// Reads a text file of `what` (a scenario, a policy, a trace, a config),
/// refusing one larger than a quarter of the memory budget (its text and
/// what it parses into must fit; a pipe or a device, at most
/// [`MAX_STREAM_BYTES`]) and naming the file in every error.
pub fn read_text(path: &Path, what: &str) -> Result<String> {
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {what} {}", path.display()))?;
    let regular = file.metadata().map(|m| m.is_file()).unwrap_or(false);
    let limit = if regular { budget().bytes / 4 } else { (budget().bytes / 4).min(MAX_STREAM_BYTES) };
    let raise = match front_end() {
        FrontEnd::Cli { .. } => "raise it with --max-memory SIZE",
        FrontEnd::Python => "raise it with MODLEARN_MAX_MEMORY",
    };
    if regular && file.metadata().is_ok_and(|m| m.len() > limit) {
        bail!(
            "{what} {} is larger than {}, a quarter of the memory limit ({}); {raise}",
            path.display(),
            format_bytes(limit),
            format_bytes(budget().bytes)
        );
    }
    let mut text = String::new();
    file.take(limit.saturating_add(1))
        .read_to_string(&mut text)
        .with_context(|| format!("cannot read {what} {}", path.display()))?;
    if text.len() as u64 > limit {
        bail!(
            "{what} {} holds more than {} (not a regular file, or growing); a file of it would be read up to a quarter of the memory limit ({})",
            path.display(),
            format_bytes(limit),
            format_bytes(budget().bytes)
        );
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("8G"), Ok(8 << 30));
        assert_eq!(parse_size("512MiB"), Ok(512 << 20));
        assert_eq!(parse_size("1.5gb"), Ok(3 << 29));
        assert_eq!(parse_size("1000"), Ok(1000));
        assert!(parse_size("-1G").is_err() && parse_size("lots").is_err() && parse_size("0").is_err());
        assert!(parse_size("1e30").is_err() && parse_size("99999999999P").is_err());
    }
}
