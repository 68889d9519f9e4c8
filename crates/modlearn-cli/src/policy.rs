//! Reading policy files and building controllers by name.

use crate::setup::WorldArgs;
use anyhow::{Context, Result, bail};
use modlearn_gaits::RuleSet;
use modlearn_learn::{EvalMode, PolicyFile};
use modlearn_sim::{Controller, RandomController, RuleTable, World};
use std::path::Path;

/// Reads and validates a policy file (JSON, as `modlearn train` writes it).
pub fn load_policy(path: &Path) -> Result<PolicyFile> {
    let text = crate::limits::read_text(path, "policy")?;
    let policy: PolicyFile = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!("{}:{}:{}: not a modlearn policy file: {e}", path.display(), e.line(), e.column())
    })?;
    policy.validate().with_context(|| format!("{} is not a usable policy", path.display()))?;
    Ok(policy)
}

/// The controller names `modlearn run` and `show` accept.
pub const CONTROLLERS: &str = "random, hand-fast, hand-shape, rules:FILE, policy:FILE, greedy:FILE";

/// Reads a rule file (`docs/rules.md`); errors name the file, line and column.
pub fn load_rules(path: &Path) -> Result<RuleSet> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read rule file {}", path.display()))?;
    RuleSet::parse(&text).map_err(|e| anyhow::anyhow!("{}:{}:{}: {}", path.display(), e.line, e.column, e.problem))
}

/// Fills the world flags a rule-file controller (`rules:FILE`) leaves open
/// from the file's `motion` and `observation` header lines.
pub fn rules_world_defaults(name: &str, world: &mut WorldArgs) -> Result<()> {
    if let Some(path) = name.strip_prefix("rules:") {
        let set = load_rules(Path::new(path))?;
        if world.scenario.is_empty() {
            world.motion = world.motion.or(set.motion);
            world.observation = world.observation.or(set.observation);
        }
    }
    Ok(())
}

/// The rule table of a rule file for `world`'s observation mode, with a note
/// on stderr when the file was written for another world.
pub fn rules_table(path: &Path, world: &World) -> Result<RuleTable> {
    let set = load_rules(path)?;
    let cfg = world.config();
    if let Some(m) = set.motion.filter(|&m| m != cfg.motion) {
        eprintln!("note: {} was written for {m} motion; running it with {} motion", path.display(), cfg.motion);
    }
    if let Some(o) = set.observation.filter(|&o| o != cfg.observation) {
        eprintln!(
            "note: {} was written for {o} observations; in {} mode its `o` and `#` cells read differently",
            path.display(),
            cfg.observation
        );
    }
    Ok(set.table(cfg.observation))
}

/// Builds a controller by name for `world`.
pub fn controller(name: &str, world: &World) -> Result<Box<dyn Controller>> {
    let cfg = world.config();
    if let Some(path) = name.strip_prefix("policy:") {
        let p = load_policy(Path::new(path))?;
        return Ok(Box::new(p.controller(world, EvalMode::Stochastic)?));
    }
    if let Some(path) = name.strip_prefix("rules:") {
        return Ok(Box::new(rules_table(Path::new(path), world)?));
    }
    if let Some(path) = name.strip_prefix("greedy:") {
        let p = load_policy(Path::new(path))?;
        return Ok(Box::new(p.controller(world, EvalMode::Greedy)?));
    }
    match name {
        "random" => Ok(Box::new(RandomController)),
        "hand-fast" => Ok(Box::new(modlearn_gaits::hand_fast(cfg.motion, cfg.observation))),
        "hand-shape" => Ok(Box::new(modlearn_gaits::hand_shape(cfg.motion, cfg.observation))),
        other => bail!("unknown controller `{other}` (expected one of: {CONTROLLERS})"),
    }
}
