//! `modlearn rules`: the deterministic rules of a learned table, as 3×3 pictures.

use crate::policy::load_policy;
use anyhow::Result;
use clap::Args;
use modlearn_learn::extract_rules;
use modlearn_sim::{Action, observation_picture};
use std::path::PathBuf;

/// Flags of `modlearn rules`.
#[derive(Args, Debug)]
pub struct RulesArgs {
    /// The policy file (`policy.json` of a `modlearn train` output folder)
    pub policy: PathBuf,
    /// Only rules whose action has at least this probability
    #[arg(long, default_value_t = 0.0)]
    pub min_prob: f64,
    /// Only rules whose action is a move (not NOP)
    #[arg(long)]
    pub moving_only: bool,
    /// Which table of a per-module policy (DGAPS, Q-learning): the module id
    #[arg(long, default_value_t = 0)]
    pub table: usize,
    /// At most this many rules (0 = all)
    #[arg(long, default_value_t = 0)]
    pub limit: usize,
    /// Print the rules as a JSON array
    #[arg(long)]
    pub json: bool,
}

pub fn main(args: RulesArgs) -> Result<()> {
    anyhow::ensure!(
        (0.0..=1.0).contains(&args.min_prob),
        "--min-prob must be a probability in [0, 1], not {}",
        args.min_prob
    );
    let policy = load_policy(&args.policy)?;
    let mut rules = extract_rules(&policy, args.table)?;
    rules.retain(|r| r.probability >= args.min_prob && !(args.moving_only && r.action == Action::Nop));
    if args.limit > 0 {
        rules.truncate(args.limit);
    }
    if args.json {
        let v: Vec<_> = rules
            .iter()
            .map(|r| {
                serde_json::json!({
                    "observation": r.observation.0,
                    "neighbours": r.observation.digits(policy.observation),
                    "action": r.action.name(),
                    "action_index": r.action.index(),
                    "probability": r.probability,
                    "visits": r.visits,
                    "visit_share": r.visit_share,
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    let legend = match policy.observation {
        modlearn_sim::ObservationMode::Binary => "`x` occupied (module, obstacle or ground), `.` empty",
        modlearn_sim::ObservationMode::Ternary => "`o` module, `#` obstacle or ground, `.` empty",
    };
    println!(
        "{} rule{} of {} ({} observations; {legend}; the centre shows the action)",
        rules.len(),
        if rules.len() == 1 { "" } else { "s" },
        args.policy.display(),
        policy.observation
    );
    print!("{}", format_rules(&rules, policy.observation));
    Ok(())
}

/// Rules as 3×3 pictures, six to a row, each with its action's probability
/// and its observation's share of visits.
pub fn format_rules(rules: &[modlearn_learn::ExtractedRule], mode: modlearn_sim::ObservationMode) -> String {
    let mut out = String::new();
    let policy_observation = mode;
    for chunk in rules.chunks(6) {
        let pics: Vec<[String; 3]> =
            chunk.iter().map(|r| observation_picture(r.observation, policy_observation, Some(r.action))).collect();
        let mut lines = vec![String::new(); 6];
        for (r, pic) in chunk.iter().zip(&pics) {
            let head = format!("o={:<5}", r.observation.0);
            let tail = [
                format!("{:<3} p={:.2}", r.action.name(), r.probability),
                format!("{:.1}% visits", 100.0 * r.visit_share),
            ];
            lines[0].push_str(&format!("{head:<14}"));
            for i in 0..3 {
                lines[i + 1].push_str(&format!("  {}       ", pic[i]));
            }
            lines[4].push_str(&format!("{:<14}", tail[0]));
            lines[5].push_str(&format!("{:<14}", tail[1]));
        }
        for l in lines {
            out.push_str(l.trim_end());
            out.push('\n');
        }
        out.push('\n');
    }
    out
}
