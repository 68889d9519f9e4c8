//! Tables II and III: the best hand-designed rules, and the rules a learner
//! found (the best seed of the paper's GAPS and of GAPS best).

use super::context::{Ctx, best_run};
use super::table_one::TableOne;
use crate::output::write_atomic;
use crate::rules::format_rules;
use anyhow::{Context, Result};
use modlearn_gaits::Gait;
use modlearn_learn::{PolicyFile, extract_rules};
use modlearn_sim::{Action, MotionModel, ObservationMode};

fn learned_rules(policy: &PolicyFile, limit: usize) -> Result<String> {
    let mut rules = extract_rules(policy, 0)?;
    rules.retain(|r| r.action != Action::Nop);
    rules.truncate(limit);
    Ok(format_rules(&rules, policy.observation))
}

/// Writes both tables' data and policies; returns their report sections.
pub(super) fn section(ctx: &Ctx, free: &TableOne) -> Result<String> {
    let hand = modlearn_gaits::draw_rules(&Gait::HandFast.rules(MotionModel::Free, ObservationMode::Binary), 6);
    ctx.write_data("table2_hand_rules.txt", &hand)?;
    let mut out = format!(
        "## Table II — the best hand-designed rules (hand-fast, `free`)\n\n\
         Each rule: the acting module in the centre with its action's arrow; `x` occupied (module or ground), `.` \
         empty, `?` either. First match wins; no match does NOP. See `docs/gaits.md`.\n\n```text\n{hand}```\n\n\
         ## Table III — learned rules\n\n"
    );
    for (who, runs, file) in
        [("the paper's GAPS", &free.gaps, "best-gaps-free-9"), ("GAPS best", &free.gaps_best, "best-gaps-best-free-9")]
    {
        let best = best_run(runs).context("no run")?;
        let policy = best.policy.as_ref().context("no policy")?;
        let learned = learned_rules(policy, 12)?;
        let data = if file == "best-gaps-free-9" {
            "table3_learned_rules.txt".to_string()
        } else {
            format!("table3_{file}.txt")
        };
        ctx.write_data(&data, &learned)?;
        write_atomic(&ctx.out.join("policies").join(format!("{file}.json")), &serde_json::to_vec(policy)?)?;
        out.push_str(&format!(
            "The best seed ({}) of {who}: the 12 most visited observations whose most likely action is a move, \
             with that action's probability and the observation's share of visits (`modlearn rules \
             policies/{file}.json`).\n\n```text\n{learned}```\n\n",
            best.seed
        ));
    }
    Ok(out)
}
