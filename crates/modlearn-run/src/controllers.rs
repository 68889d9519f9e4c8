//! Controllers by name (`random`, `hand-fast`, `hand-shape`, `rules:FILE`,
//! `policy:FILE`, `greedy:FILE`, or a table of actions), and reading the
//! policy and rule files they name, with file, line and column in errors.

use anyhow::{Context, Result, bail};
use modlearn_gaits::RuleSet;
use modlearn_learn::{EvalMode, PolicyFile};
use modlearn_sim::{Action, Controller, Observation, ObservationMode, RandomController, RuleTable, World};
use std::path::Path;

use crate::world::WorldOptions;

/// The controller names `run` and `show` accept.
pub const CONTROLLERS: &str = "random, hand-fast, hand-shape, rules:FILE, policy:FILE, greedy:FILE";

/// Parses a policy file's text (JSON, as `modlearn train` writes it); `name`
/// names it in errors.
pub fn parse_policy(name: &str, text: &str) -> Result<PolicyFile> {
    let policy: PolicyFile = serde_json::from_str(text)
        .map_err(|e| anyhow::anyhow!("{name}:{}:{}: not a modlearn policy file: {e}", e.line(), e.column()))?;
    policy.validate().with_context(|| format!("{name} is not a usable policy"))?;
    Ok(policy)
}

/// Reads and validates a policy file.
pub fn load_policy(path: &Path) -> Result<PolicyFile> {
    let text = crate::budget::read_text(path, "policy")?;
    parse_policy(&path.display().to_string(), &text)
}

/// Reads a rule file (`docs/rules.md`); errors name the file, line and column.
pub fn load_rules(path: &Path) -> Result<RuleSet> {
    let text = crate::budget::read_text(path, "rule file")?;
    RuleSet::parse(&text).map_err(|e| anyhow::anyhow!("{}:{}:{}: {}", path.display(), e.line, e.column, e.problem))
}

/// Fills the world options a rule-file controller (`rules:FILE`) leaves
/// open from the file's `motion` and `observation` header lines.
pub fn rules_world_defaults(name: &str, world: &mut WorldOptions) -> Result<()> {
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

/// A hand-designed gait by name, for `world`'s motion model and observations.
pub fn gait(name: &str, world: &World) -> Option<RuleTable> {
    let cfg = world.config();
    match name {
        "hand-fast" => Some(modlearn_gaits::hand_fast(cfg.motion, cfg.observation)),
        "hand-shape" => Some(modlearn_gaits::hand_shape(cfg.motion, cfg.observation)),
        _ => None,
    }
}

/// A policy's controller for `world`, sampled or greedy.
pub fn policy_controller(policy: &PolicyFile, world: &World, greedy: bool) -> Result<Box<dyn Controller + Send>> {
    let mode = if greedy { EvalMode::Greedy } else { EvalMode::Stochastic };
    Ok(Box::new(policy.controller(world, mode)?))
}

/// Builds a controller by name for `world`.
pub fn controller(name: &str, world: &World) -> Result<Box<dyn Controller + Send>> {
    if let Some(path) = name.strip_prefix("policy:") {
        return policy_controller(&load_policy(Path::new(path))?, world, false);
    }
    if let Some(path) = name.strip_prefix("greedy:") {
        return policy_controller(&load_policy(Path::new(path))?, world, true);
    }
    if let Some(path) = name.strip_prefix("rules:") {
        return Ok(Box::new(rules_table(Path::new(path), world)?));
    }
    if name == "random" {
        return Ok(Box::new(RandomController));
    }
    match gait(name, world) {
        Some(t) => Ok(Box::new(t)),
        None => bail!("unknown controller `{name}` (expected one of: {CONTROLLERS})"),
    }
}

/// A rule table from a list of actions indexed by observation.
pub fn action_table(actions: &[i64], mode: ObservationMode) -> Result<RuleTable> {
    anyhow::ensure!(
        actions.len() == mode.size(),
        "a controller table needs one action per observation: {} for {} observations, got {}",
        mode.size(),
        mode,
        actions.len()
    );
    let mut t = RuleTable::new(mode);
    for (o, &a) in actions.iter().enumerate() {
        t.set(Observation(o as u32), action(a)?);
    }
    Ok(t)
}

/// The names of the nine actions, for messages.
pub const ACTION_NAMES: &str = "0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW, 8 NOP";

/// Checks an action index.
#[inline]
pub fn action(a: i64) -> Result<Action> {
    if (0..9).contains(&a) {
        Ok(Action::ALL[a as usize])
    } else {
        bail!("action {a} is outside 0..=8 ({ACTION_NAMES})")
    }
}

/// The actions of a hand-designed gait, indexed by observation.
pub fn gait_table(name: &str, motion: &str, observation: &str) -> Result<Vec<u8>> {
    let motion = motion.parse()?;
    let mode: ObservationMode = observation.parse()?;
    let t = match name {
        "hand-fast" => modlearn_gaits::hand_fast(motion, mode),
        "hand-shape" => modlearn_gaits::hand_shape(motion, mode),
        other => bail!("unknown gait `{other}` (expected hand-fast or hand-shape)"),
    };
    Ok((0..mode.size()).map(|o| t.action(Observation(o as u32)).index() as u8).collect())
}
