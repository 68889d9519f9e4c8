//! Table I: 9 modules, the hand-designed gaits against every learner, the
//! paper's algorithms (with the paper's numbers beside them) and the
//! `best` presets, trained on the same seeds for the same episodes.

use super::context::{
    Ctx, LearnerStats, csv_num, csv_text, final_rewards, fmt_int, fmt_num, learner_stats, online_convergence,
    stage_stats, world_spec,
};
use super::statistics::{Scores, how_sure, improvement};
use crate::output::mean_std;
use anyhow::Result;
use modlearn_gaits::Gait;
use modlearn_learn::SeedRun;
use modlearn_learn::{Algo, LearnConfig, Preset};
use modlearn_sim::{MotionModel, percent_of_t};
use std::fmt::Write as _;

/// Everything Table I needs, for one motion model.
pub(super) struct TableOne {
    pub motion: MotionModel,
    pub turns: u32,
    pub episodes: u64,
    pub shape: Vec<f64>,
    pub fast: Vec<f64>,
    /// Hand-fast's score per evaluation run (one per seed, each the mean of
    /// the profile's evaluation episodes): its row in the run statistics.
    pub fast_runs: Vec<f64>,
    pub q: Vec<SeedRun>,
    pub gaps: Vec<SeedRun>,
    pub dgaps: Vec<SeedRun>,
    pub igaps: Vec<SeedRun>,
    /// `--preset best` of each algorithm (docs/learning.md), same seeds and episodes.
    pub gaps_best: Vec<SeedRun>,
    pub dgaps_best: Vec<SeedRun>,
    pub igaps_best: Vec<SeedRun>,
    /// IGAPS best with one small stage first ([`LATE_SCHEDULE`]): the learner
    /// that beats hand-fast at 9 modules (`docs/learning.md`, issue 11).
    pub igaps_best_late: Vec<SeedRun>,
}

/// The incremental schedule of Table I.
pub(super) const SCHEDULE: [usize; 5] = [2, 3, 4, 6, 9];

/// IGAPS best's schedule of one stage of 8 modules before the 9.
pub(super) const LATE_SCHEDULE: [usize; 2] = [8, 9];

/// One learner row: its name, the paper's convergence, std and reward (or `–`), and its runs.
pub(super) struct Row<'a> {
    pub name: &'static str,
    pub paper: [&'static str; 3],
    pub runs: &'a [SeedRun],
}

impl TableOne {
    /// The learner rows whose number is the final reward of a run, the paper's algorithms first.
    pub fn learners(&self) -> Vec<Row<'_>> {
        vec![
            Row { name: "distributed Q-learning", paper: ["oscillates", "–", "*32.9 (82%)"], runs: &self.q },
            Row { name: "GAPS", paper: ["10,000", "1,500", "37.7 (94%)"], runs: &self.gaps },
            Row { name: "distributed GAPS", paper: ["16,000", "2,200", "35.5 (89%)"], runs: &self.dgaps },
            Row { name: "IGAPS (2,3,4,6,9)", paper: ["5,000", "1,100", "37.6 (94%)"], runs: &self.igaps },
            Row { name: "GAPS (preset best)", paper: ["–", "–", "–"], runs: &self.gaps_best },
            Row { name: "DGAPS (preset best)", paper: ["–", "–", "–"], runs: &self.dgaps_best },
            Row { name: "IGAPS (preset best, 2,3,4,6,9)", paper: ["–", "–", "–"], runs: &self.igaps_best },
            Row { name: "IGAPS (preset best, 8,9)", paper: ["–", "–", "–"], runs: &self.igaps_best_late },
        ]
    }
}

/// `--preset best` of `algo`, its schedules fit to a run of `episodes` (the
/// identity at the full profile's 20,000).
pub(super) fn best(algo: Algo, episodes: u64) -> LearnConfig {
    LearnConfig::preset(Preset::Best, algo).fit_to(episodes)
}

/// The progress steps of one [`run`] (each [`Ctx::announce`], [`Ctx::train`]):
/// the hand-designed gaits, then the eight learners.
pub(super) fn steps() -> usize {
    1 + 8
}

pub(super) fn run(ctx: &mut Ctx, motion: MotionModel, seeds: u64) -> Result<TableOne> {
    let turns = 50;
    let spec = world_spec(motion, 9, turns);
    let p = ctx.profile;
    let tag = motion.name();
    ctx.announce(&format!("{tag}: hand-designed gaits at 9 modules"));
    let shape = ctx.gait_rewards(Gait::HandShape, motion, 9, turns)?;
    let fast = ctx.gait_rewards(Gait::HandFast, motion, 9, turns)?;
    let fast_runs = fast_runs(ctx, &spec, seeds)?;
    let base = LearnConfig::default();
    let with = |algo| LearnConfig { algo, ..base.clone() };
    let q = ctx.train(&format!("{tag}-qlearn-9"), &spec, &with(Algo::QLearning), seeds, p.episodes)?;
    let gaps = ctx.train(&format!("{tag}-gaps-9"), &spec, &base, seeds, p.episodes)?;
    let dgaps = ctx.train(&format!("{tag}-dgaps-9"), &spec, &with(Algo::Dgaps), seeds, p.episodes)?;
    let igaps_cfg = LearnConfig {
        algo: Algo::Igaps,
        schedule: Some(SCHEDULE.to_vec()),
        stage_budget: p.stage_budget,
        ..base.clone()
    };
    let igaps = ctx.train(&format!("{tag}-igaps-2-3-4-6-9"), &spec, &igaps_cfg, seeds, p.stage_budget * 5)?;
    let gaps_best =
        ctx.train(&format!("{tag}-gaps-best-9"), &spec, &best(Algo::Gaps, p.episodes), seeds, p.episodes)?;
    let dgaps_best =
        ctx.train(&format!("{tag}-dgaps-best-9"), &spec, &best(Algo::Dgaps, p.episodes), seeds, p.episodes)?;
    let igaps_best_cfg = LearnConfig { schedule: Some(SCHEDULE.to_vec()), ..best(Algo::Igaps, p.episodes) };
    let igaps_best = ctx.train(&format!("{tag}-igaps-best-2-3-4-6-9"), &spec, &igaps_best_cfg, seeds, p.episodes)?;
    let late_cfg = LearnConfig { schedule: Some(LATE_SCHEDULE.to_vec()), ..best(Algo::Igaps, p.episodes) };
    let igaps_best_late = ctx.train(&format!("{tag}-igaps-best-8-9"), &spec, &late_cfg, seeds, p.episodes)?;
    Ok(TableOne {
        motion,
        turns,
        episodes: p.episodes,
        shape,
        fast,
        fast_runs,
        q,
        gaps,
        dgaps,
        igaps,
        gaps_best,
        dgaps_best,
        igaps_best,
        igaps_best_late,
    })
}

/// Hand-fast evaluated as a learner's runs are scored: per seed, the mean
/// reward over the profile's evaluation episodes from that seed.
fn fast_runs(ctx: &Ctx, spec: &modlearn_learn::WorldSpec, seeds: u64) -> Result<Vec<f64>> {
    let episodes = ctx.profile.eval_episodes;
    let name = format!("eval-hand-fast-{}-9-runs", spec.config.motion.name());
    ctx.write_eval_config(&name, &format!("hand-fast, one run per evaluation seed 1..={seeds}"), spec, 1, episodes)?;
    (1..=seeds)
        .map(|seed| {
            let mut world = spec.build(None)?;
            let mut table = Gait::HandFast.table(spec.config.motion, spec.config.observation);
            Ok(mean_std(&ctx.evaluate(&mut world, &mut table, seed, episodes)).0)
        })
        .collect()
}

/// The run statistics' rows: every learner, then hand-fast's evaluation runs.
pub(super) fn scores(t: &TableOne) -> Vec<Scores> {
    let mut rows: Vec<Scores> = t.learners().iter().map(|r| Scores::new(r.name, final_rewards(r.runs))).collect();
    rows.push(Scores::new("hand-fast (evaluation runs)", t.fast_runs.clone()));
    rows
}

/// Table I as Markdown (with the paper's columns if `with_paper`) and as CSV.
pub(super) fn markdown(t: &TableOne, with_paper: bool) -> (String, String) {
    let mut table = Table { turns: t.turns, with_paper, md: String::new(), csv: String::new() };
    table.header();
    let (sm, ss) = mean_std(&t.shape);
    table.row("shape-keeping gait (hand-shape, for [2])", ["–", "–", "13.1 (33%)"], None, sm, ss);
    let (fm, fs) = mean_std(&t.fast);
    table.row("best hand-designed (hand-fast)", ["–", "–", "37.3 (93%)"], None, fm, fs);
    for row in t.learners() {
        let s = learner_stats(row.runs);
        let (rm, rs) = (s.reward_mean, s.reward_std);
        table.row(row.name, row.paper, Some(Convergence::of_runs(&s)), rm, rs);
        if row.name.starts_with("IGAPS (2") {
            // The paper's other IGAPS number: the last stage alone.
            let (c9, m9, s9, _, _) = stage_stats(row.runs, 9);
            let stage = Convergence { converged: c9, seeds: row.runs.len(), mean: m9, std: s9 };
            table.row("IGAPS (6 → 9 stage alone)", ["90", "80", "37.6 (94%)"], Some(stage), rm, rs);
        }
    }
    table.md.push_str(
        "\nFor the two gaits, ± is the standard deviation over the evaluation episodes; for the learners, over seeds \
         (the paper's IGAPS may run its five stages for up to 5 × the stage budget in all, more than the other learners' episodes).\n",
    );
    (table.md, table.csv)
}

/// A row's convergence columns. For IGAPS the episodes are cumulative (all
/// stages, as the paper counts them) unless the row says "stage alone".
struct Convergence {
    converged: usize,
    seeds: usize,
    mean: f64,
    std: f64,
}

impl Convergence {
    fn of_runs(s: &LearnerStats) -> Convergence {
        Convergence { converged: s.converged, seeds: s.seeds, mean: s.conv_mean, std: s.conv_std }
    }
}

struct Table {
    turns: u32,
    with_paper: bool,
    md: String,
    csv: String,
}

impl Table {
    fn header(&mut self) {
        self.csv.push_str("policy,seeds,converged,episodes_to_convergence_mean,episodes_to_convergence_std,mean_reward,std_reward,percent_of_t\n");
        self.md.push_str(if self.with_paper {
            "| policy | paper: convergence | paper: std | paper: mean reward | ours: converged / seeds | ours: episodes to convergence | ours: std | ours: mean reward (± std) |\n|---|---|---|---|---|---|---|---|\n"
        } else {
            "| policy | converged / seeds | episodes to convergence | std | mean reward (± std) |\n|---|---|---|---|---|\n"
        });
    }

    fn row(&mut self, name: &str, paper: [&str; 3], conv: Option<Convergence>, r_mean: f64, r_std: f64) {
        let pct = fmt_num(percent_of_t(r_mean, self.turns), 0);
        let reward = format!("{} ± {} ({pct}%)", fmt_num(r_mean, 1), fmt_num(r_std, 1));
        let (count, cm, cs) = match &conv {
            Some(c) => (format!("{}/{}", c.converged, c.seeds), fmt_int(c.mean), fmt_int(c.std)),
            None => ("–".to_string(), "–".to_string(), "–".to_string()),
        };
        if self.with_paper {
            let [pc, ps, pr] = paper;
            let _ = writeln!(self.md, "| {name} | {pc} | {ps} | {pr} | {count} | {cm} | {cs} | {reward} |");
        } else {
            let _ = writeln!(self.md, "| {name} | {count} | {cm} | {cs} | {reward} |");
        }
        let (seeds, converged, mean, std) = match conv {
            Some(c) => (c.seeds, c.converged.to_string(), c.mean, c.std),
            None => (0, String::new(), f64::NAN, f64::NAN),
        };
        let _ = writeln!(
            self.csv,
            "{},{seeds},{converged},{},{},{},{},{}",
            csv_text(name),
            csv_num(mean),
            csv_num(std),
            csv_num(r_mean),
            csv_num(r_std),
            csv_num(percent_of_t(r_mean, self.turns))
        );
    }
}

/// The Q-learning oscillation: per seed, the spread of block means over the
/// last 20% of the run, averaged over seeds: `(std, range)`.
pub(super) fn q_spread(runs: &[SeedRun], block: usize) -> (f64, f64) {
    let spreads: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| {
            let blocks = modlearn_learn::block_means(&r.rewards, block);
            let tail = &blocks[blocks.len() - (blocks.len() / 5).max(2).min(blocks.len())..];
            let (_, sd) = mean_std(tail);
            let range = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - tail.iter().copied().fold(f64::INFINITY, f64::min);
            (sd, range)
        })
        .collect();
    let sd = spreads.iter().map(|s| s.0).sum::<f64>() / spreads.len().max(1) as f64;
    let range = spreads.iter().map(|s| s.1).sum::<f64>() / spreads.len().max(1) as f64;
    (sd, range)
}

/// The statistics paragraph of a table: IQM with intervals for every row, the
/// performance profiles, and how sure it is that each `best` learner beats hand-fast.
pub(super) fn statistics(ctx: &Ctx, t: &TableOne) -> Result<String> {
    let tag = t.motion.name();
    let rows = scores(t);
    let table = super::statistics::table(ctx, &format!("table1_{tag}_statistics"), &rows)?;
    let name = format!("profiles_table1_{tag}");
    let title = format!("Performance profiles, 9 modules ({tag}, T = 50)");
    super::statistics::profiles(ctx, &name, &title, &rows, t.turns)?;
    let mut sure = Vec::new();
    for (who, runs) in [
        ("GAPS best", &t.gaps_best),
        ("IGAPS best", &t.igaps_best),
        ("IGAPS best (8,9)", &t.igaps_best_late),
        ("the paper's GAPS", &t.gaps),
    ] {
        let (p, lo, hi) = improvement(&final_rewards(runs), &t.fast_runs);
        sure.push(format!(
            "P({who} > hand-fast) = {} [{}, {}]: {}",
            fmt_num(p, 2),
            fmt_num(lo, 2),
            fmt_num(hi, 2),
            how_sure(lo, hi)
        ));
    }
    Ok(format!(
        "**Over the runs** (Agarwal et al. 2021, `docs/statistics.md`): a run's score is its final reward; hand-fast's \
         runs are {} evaluations of {} episodes, one per seed. IQM is the mean of the middle half of the runs; its \
         interval is a 95% bootstrap interval (10,000 resamples, fixed seed). Data: \
         `data/table1_{tag}_statistics.csv`, `data/{name}.csv`.\n\n{table}\n\
         Probability of improvement (a random run of the first beats a random run of the second; 95% interval): \
         {}.\n\n![performance profiles]({})\n",
        t.fast_runs.len(),
        crate::reproduce::context::thousands(ctx.profile.eval_episodes as u64),
        sure.join("; "),
        format_args!("plots/{name}.png"),
    ))
}

/// Table I's paragraph on what agrees with the paper and what does not.
pub(super) fn agreement(t: &TableOne) -> String {
    let g = learner_stats(&t.gaps);
    let d = learner_stats(&t.dgaps);
    let q = learner_stats(&t.q);
    let (fast, _) = mean_std(&t.fast);
    let (shape, _) = mean_std(&t.shape);
    let pct = |x: f64| fmt_num(percent_of_t(x, t.turns), 0);
    let stage9 = stage_stats(&t.igaps, 9);
    let gaits = if fast > shape {
        format!(
            "As in the paper, the fast hand-designed gait ({}% of T) beats the shape-keeping one ({}%; the paper's [2]: 33%).",
            pct(fast),
            pct(shape)
        )
    } else {
        format!(
            "Unlike the paper, the shape-keeping gait ({}%) is not slower than the fast one ({}%).",
            pct(shape),
            pct(fast)
        )
    };
    // Both by the online rule that ends an IGAPS stage, so that the rule is not the difference.
    let zero = online_convergence(&t.gaps, t.turns);
    let igaps = if stage9.0 == 0 || zero.0 == 0 {
        "The paper's last IGAPS stage (6 → 9) and GAPS from θ = 0 cannot be compared on convergence: one of them converged in no seed.".to_string()
    } else {
        format!(
            "The paper's last IGAPS stage (6 → 9) reached its first plateau after {} episodes on average against {} for GAPS from θ = 0 by the same online rule, {} (the paper: 90 against 10,000; the table's GAPS column uses SPEC's whole-run rule).",
            fmt_int(stage9.1),
            fmt_int(zero.1),
            if stage9.1 < zero.1 { "faster, as in the paper" } else { "not faster, unlike the paper" }
        )
    };
    let close = if g.reward_mean >= 0.9 * fast {
        "close to hand-fast, as in the paper".to_string()
    } else {
        format!("far below hand-fast's {}%", pct(fast))
    };
    format!(
        "**Where we agree and differ.** {gaits} {igaps} The paper's GAPS ends at {}% of T (the paper: 94%), {close}; \
         {}. DGAPS ends at {}% (the paper: 89%); {}. The paper's `*` marks Q-learning's reward as not converged (it \
         oscillated); by SPEC's rule {}.",
        pct(g.reward_mean),
        g.convergence_phrase(t.episodes),
        pct(d.reward_mean),
        d.convergence_phrase(t.episodes),
        q.convergence_phrase(t.episodes),
    )
}

/// The `best` presets' sentence.
pub(super) fn presets(t: &TableOne) -> String {
    let (fast, _) = mean_std(&t.fast);
    let one = |who: &str, runs: &[SeedRun]| {
        let s = learner_stats(runs);
        format!(
            "{who} ends at {} ({}% of hand-fast's {}; {})",
            fmt_num(s.reward_mean, 1),
            fmt_num(100.0 * s.reward_mean / fast, 0),
            fmt_num(fast, 1),
            s.convergence_phrase(t.episodes)
        )
    };
    let late = &t.igaps_best_late;
    let above = final_rewards(late).iter().filter(|&&l| l >= fast).count();
    format!(
        "With `--preset best` (`docs/learning.md`: action masking, a reward baseline, a temperature schedule, \
         reward-to-go credit and late sharpening; for IGAPS also per-observation baseline offsets), {}; {}; with one \
         stage of 8 modules before the 9, {}, {above}/{} seeds at or above hand-fast's mean; and DGAPS, still fully \
         distributed, {}.",
        one("GAPS", &t.gaps_best),
        one("IGAPS", &t.igaps_best),
        one("IGAPS", late),
        late.len(),
        one("", &t.dgaps_best).trim_start(),
    )
}
