//! `modlearn rules`: the deterministic rules of a learned table, as 3×3 pictures.

use anyhow::Context;
use anyhow::Result;
use clap::Args;
use modlearn_gaits::{Gait, Rule, RuleSet, exact_pattern};
use modlearn_learn::{BoltzmannTable, Mask, PolicyFile, extract_rules};
use modlearn_run::load_policy;
use modlearn_sim::{Action, Observation, observation_picture};
use std::path::PathBuf;

/// Flags of `modlearn rules`.
#[derive(Args, Debug)]
pub struct RulesArgs {
    /// The policy file (`policy.json` of a `modlearn train` output folder), or
    /// `hand-fast` / `hand-shape` for a hand-designed gait's rule file
    pub policy: PathBuf,
    /// Output: `pictures` (3×3 pictures with probabilities and visits), `json`,
    /// or `rules` (a rule file, docs/rules.md, that `rules:FILE` reads back:
    /// every observation whose argmax is not NOP, visited ones first)
    #[arg(long, default_value = "pictures", value_parser = ["pictures", "json", "rules"])]
    pub format: String,
    /// The motion model of a hand-designed gait's rules (hand-fast, hand-shape)
    #[arg(long, default_value_t = modlearn_sim::MotionModel::Free)]
    pub motion: modlearn_sim::MotionModel,
    /// Only rules whose action has at least this probability (pictures and
    /// json only: a rule file must hold every rule)
    #[arg(long, default_value_t = 0.0)]
    pub min_prob: f64,
    /// Only rules whose action is a move (not NOP)
    #[arg(long)]
    pub moving_only: bool,
    /// Which table of a per-module policy (DGAPS, Q-learning): the module id
    #[arg(long, default_value_t = 0)]
    pub table: usize,
    /// At most this many rules, 0 = all (pictures and json only: a rule file
    /// must hold every rule)
    #[arg(long, default_value_t = 0)]
    pub limit: usize,
    /// Print the rules as a JSON array (the same as `--format json`)
    #[arg(long)]
    pub json: bool,
}

pub fn main(args: RulesArgs) -> Result<()> {
    anyhow::ensure!(
        (0.0..=1.0).contains(&args.min_prob),
        "--min-prob must be a probability in [0, 1], not {}",
        args.min_prob
    );
    if let Ok(gait) = args.policy.to_string_lossy().parse::<Gait>()
        && !args.policy.exists()
    {
        refuse_partial_rule_file(&args, &format!("`{}` is printed as a rule file", args.policy.display()))?;
        print!("{}", gait.rule_file(args.motion));
        return Ok(());
    }
    let policy = load_policy(&args.policy)?;
    if args.format == "rules" {
        refuse_partial_rule_file(&args, "--format rules")?;
        return print_rule_file(&args, &policy);
    }
    let mut rules = extract_rules(&policy, args.table)?;
    rules.retain(|r| r.probability >= args.min_prob && !(args.moving_only && r.action == Action::Nop));
    if args.limit > 0 {
        rules.truncate(args.limit);
    }
    if args.json || args.format == "json" {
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

/// Refuses the filters that would leave rules out of a rule file (`what`
/// says why the output is one): in a rule file an observation without a
/// rule means NOP, so a filtered file is a different controller, not a
/// view of the policy.
fn refuse_partial_rule_file(args: &RulesArgs, what: &str) -> Result<()> {
    let mut filters = Vec::new();
    if args.min_prob > 0.0 {
        filters.push(format!("--min-prob {}", args.min_prob));
    }
    if args.limit > 0 {
        filters.push(format!("--limit {}", args.limit));
    }
    if !filters.is_empty() {
        anyhow::bail!(
            "{what}, and {} would leave rules out of it: in a rule file an observation without a rule means NOP, so the file would be another controller; filter the `pictures` or `json` output of a policy instead",
            filters.join(" and ")
        );
    }
    if args.json {
        anyhow::bail!(
            "{what}: --json asks for the JSON list instead; give one of them (--format json is the same as --json)"
        );
    }
    Ok(())
}

/// `--format rules`: the policy's argmax rules as a rule file on stdout.
fn print_rule_file(args: &RulesArgs, policy: &PolicyFile) -> Result<()> {
    let table = policy
        .tables
        .get(args.table)
        .with_context(|| format!("no table {}: the policy has {}", args.table, policy.tables.len()))?;
    let greedy =
        modlearn_verify::greedy_table(&BoltzmannTable::from_theta(table.theta.clone(), policy.tau), policy.observation);
    let extracted = extract_rules(policy, args.table)?;
    let mut rules: Vec<Rule> = Vec::new();
    let mut listed = vec![false; policy.observation.size()];
    // Visited observations, most visited first, then the rest whose argmax is a move.
    for r in &extracted {
        listed[r.observation.index()] = true;
        if r.action != Action::Nop {
            let note = format!("o={} p={:.2} {:.2}% of visits", r.observation.0, r.probability, 100.0 * r.visit_share);
            rules.push(Rule { pattern: exact_pattern(r.observation, policy.observation), action: r.action, note });
        }
    }
    for (o, action) in greedy.rules() {
        if !listed[o.index()] && action != Action::Nop {
            let p = modlearn_learn::softmax(&table.theta[o.index()], policy.tau)[action.index()];
            let note = format!("o={} p={p:.2} never visited in training", o.0);
            rules.push(Rule { pattern: exact_pattern(Observation(o.0), policy.observation), action, note });
        }
    }
    if policy.mask == Mask::Illegal {
        eprintln!(
            "note: the policy was trained with mask = illegal: its greedy controller takes the best legal action, \
             which a rule file cannot say; the file holds the argmax over all nine actions"
        );
    }
    let per =
        if policy.per_module() { format!(", table {} of {}", args.table, policy.tables.len()) } else { String::new() };
    let trained =
        policy.trained_in.map_or(String::new(), |t| format!(", trained with {} motion and T = {}", t.motion, t.turns));
    let title = format!(
        "The argmax rules of {}{per}: {} policy, {} modules{trained}.\n\
         Every observation whose argmax θ is not NOP, visited ones first (p: its probability at τ = {}).",
        args.policy.display(),
        policy.algo,
        policy.modules,
        policy.tau
    );
    let set = RuleSet { motion: policy.trained_in.map(|t| t.motion), observation: Some(policy.observation), rules };
    print!("{}", set.to_text(&title));
    Ok(())
}
