//! Reading policy files and building controllers by name.

use anyhow::{Context, Result, bail};
use modlearn_learn::{EvalMode, PolicyFile};
use modlearn_sim::{Controller, RandomController, World};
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
pub const CONTROLLERS: &str = "random, hand-fast, hand-shape, policy:FILE, greedy:FILE";

/// Builds a controller by name for `world`.
pub fn controller(name: &str, world: &World) -> Result<Box<dyn Controller>> {
    let cfg = world.config();
    if let Some(path) = name.strip_prefix("policy:") {
        let p = load_policy(Path::new(path))?;
        return Ok(Box::new(p.controller(world, EvalMode::Stochastic)?));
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
