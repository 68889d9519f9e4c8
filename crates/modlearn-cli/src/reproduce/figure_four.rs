//! Figure 4: reward against robot size, from 4 modules to the profile's
//! largest robot: hand-fast, the paper's IGAPS (each stage, and its
//! 10-module policy run unchanged at every size), IGAPS best, and the `best`
//! GAPS learned afresh at each size.

use super::Profile;
use super::context::{Ctx, csv_num, fmt_num, stage_reward, thousands, world_spec};
use super::figure_three::Ladders;
use super::generalists::size_family;
use super::table_one::best;
use crate::output::mean_std;
use crate::plot::{Plot, Series};
use anyhow::Result;
use modlearn_gaits::Gait;
use modlearn_learn::SeedRun;
use modlearn_learn::{Algo, LearnConfig, PolicyFile};
use modlearn_sim::MotionModel;
use plotters::chart::SeriesLabelPosition;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// `(mean, std)` over seeds (or evaluation episodes, for a gait), per size.
type Curve = BTreeMap<usize, (f64, f64)>;

/// The per-size learner's episode budget: the 9-module run's, or above 9
/// modules the same number of module decisions (a larger robot's episode
/// gives every shared rule more samples), rounded up to whole blocks of 100.
pub(super) fn episodes_at(episodes: u64, modules: usize) -> u64 {
    if modules <= 9 { episodes } else { (episodes * 9).div_ceil(modules as u64 * 100) * 100 }
}

/// Evaluation episodes at a size: the profile's, or fewer above 9 modules
/// (the same number of module decisions, at least 50 episodes).
fn eval_episodes_at(episodes: usize, modules: usize) -> usize {
    if modules <= 9 { episodes } else { (episodes * 9 / modules).max(50) }
}

pub(super) struct FigureFour {
    pub per_size: BTreeMap<usize, Vec<SeedRun>>,
    pub fast: Curve,
    pub learned: Curve,
    /// The θ learned at `from` modules, run unchanged at `from` and every larger size.
    pub transfer: Curve,
    /// The size generalist, trained over flat ground with 4 to `from` modules, at every size.
    pub generalist: Curve,
    /// The size whose θ starts the larger robots' learners.
    pub from: usize,
}

/// A warm-started learner goes on where its start ended: at the sharpened
/// temperature of the `best` preset, without the temperature schedule and
/// late sharpening that take a run from θ = 0 from soft to sharp (applied to
/// a learned θ they would first blur it).
fn continue_config(episodes: u64) -> LearnConfig {
    let mut learn = best(Algo::Gaps, episodes);
    if learn.tau_end > 0.0 {
        learn.tau = learn.tau_end;
    }
    learn.tau_start = 0.0;
    learn.tau_episodes = 0;
    learn.tau_end = 0.0;
    learn.tau_end_start = 0;
    learn.tau_end_episodes = 0;
    learn
}

/// Every size the figure evaluates at.
fn sizes(ctx: &Ctx) -> Vec<usize> {
    let p = ctx.profile;
    let mut all: Vec<usize> =
        (4..=p.largest).chain(p.zero_sizes.iter().copied()).chain(p.warm_sizes.iter().copied()).collect();
    all.sort_unstable();
    all.dedup();
    all
}

/// The sizes Figure 4 labels on its log axis: the smallest and largest of
/// the dense range and every size a learner was trained at.
fn ticks(p: &Profile) -> Vec<f64> {
    let mut at: Vec<usize> =
        [4, p.largest].into_iter().chain(p.zero_sizes.iter().copied()).chain(p.warm_sizes.iter().copied()).collect();
    at.sort_unstable();
    at.dedup();
    at.into_iter().map(|n| n as f64).collect()
}

fn policy_curve(
    ctx: &Ctx,
    name: &str,
    at: &[usize],
    policies: &(dyn Fn(usize) -> Vec<PolicyFile> + Sync),
) -> Result<Curve> {
    at.par_iter()
        .map(|&n| {
            let spec = world_spec(MotionModel::Free, n, 50);
            let episodes = eval_episodes_at(ctx.profile.eval_episodes, n);
            ctx.write_eval_config(&format!("eval-{name}-free-{n}"), name, &spec, 7, episodes)?;
            let pols = policies(n);
            let refs: Vec<&PolicyFile> = pols.iter().collect();
            let means = ctx.policy_means_for(&refs, &spec, 7, episodes)?;
            Ok((n, mean_std(&means)))
        })
        .collect()
}

/// Whether the per-size learner at `n` modules is Table I's run (9 modules,
/// the same budget) rather than a run of its own.
fn reuses_table_one(p: &Profile, n: usize) -> bool {
    n == 9 && episodes_at(p.episodes, n) == p.episodes
}

/// The progress steps of [`run`]: a run per size of `zero_sizes` that is not
/// Table I's, one per `warm_sizes`, the evaluation at every size and the size
/// generalist.
pub(super) fn steps(p: &Profile) -> usize {
    p.zero_sizes.iter().filter(|&&n| !reuses_table_one(p, n)).count() + p.warm_sizes.len() + 2
}

/// Trains the per-size learner: from θ = 0 at the profile's `zero_sizes`
/// (9 is Table I's run), and at each of its `warm_sizes` from the θ the same
/// seed learned at the largest of the `zero_sizes`; then evaluates it and
/// hand-fast at every size.
pub(super) fn run(ctx: &mut Ctx, nine: &[SeedRun], seeds: u64) -> Result<FigureFour> {
    let p = ctx.profile;
    let mut per_size = BTreeMap::new();
    for &n in p.zero_sizes {
        let k = episodes_at(p.episodes, n);
        let spec = world_spec(MotionModel::Free, n, 50);
        let runs = if reuses_table_one(p, n) {
            nine.iter().take(seeds as usize).cloned().collect()
        } else {
            ctx.train(&format!("fig4-free-gaps-best-{n}"), &spec, &best(Algo::Gaps, k), seeds, k)?
        };
        per_size.insert(n, runs);
    }
    let from = *p.zero_sizes.iter().max().expect("a size");
    let sources: Vec<(u64, PolicyFile)> =
        per_size[&from].iter().filter_map(|r| Some((r.seed, r.policy.clone()?))).collect();
    let starts: Vec<(u64, &PolicyFile)> = sources.iter().map(|(s, pol)| (*s, pol)).collect();
    for &n in p.warm_sizes {
        let k = episodes_at(p.episodes, n);
        let spec = world_spec(MotionModel::Free, n, 50);
        let what = format!("θ of the {from}-module run (same seed) after its episodes");
        let runs = ctx.train_from(
            &format!("fig4-free-gaps-best-{n}-from-{from}"),
            &spec,
            &continue_config(k),
            &starts,
            k,
            &what,
        )?;
        per_size.insert(n, runs);
    }
    ctx.announce("Figure 4: hand-fast and the learned policies at every size");
    let all = sizes(ctx);
    let fast: Result<Curve> = all
        .par_iter()
        .map(|&n| {
            let spec = world_spec(MotionModel::Free, n, 50);
            let episodes = eval_episodes_at(p.eval_episodes, n);
            ctx.write_eval_config(&format!("eval-hand-fast-free-{n}"), "hand-fast", &spec, 1, episodes)?;
            let r = ctx.gait_rewards_for(Gait::HandFast, &spec, episodes)?;
            Ok((n, mean_std(&r)))
        })
        .collect();
    let larger: Vec<usize> = all.iter().copied().filter(|&n| n >= from && per_size.contains_key(&n)).collect();
    let source_policies: Vec<PolicyFile> = sources.into_iter().map(|(_, pol)| pol).collect();
    let transfer = policy_curve(ctx, &format!("gaps-best-{from}-unchanged"), &larger, &|_| source_policies.clone())?;
    let members = size_family(&format!("4..{from}"))?;
    let name = format!("fig4-size-generalist-4-to-{from}");
    let runs = ctx.train_family(&name, &members, &best(Algo::Gaps, p.episodes), seeds, p.episodes)?;
    let general: Vec<PolicyFile> = runs.iter().filter_map(|r| r.policy.clone()).collect();
    let generalist = policy_curve(ctx, &format!("size-generalist-4-to-{from}"), &all, &|_| general.clone())?;
    let trained: Vec<usize> = per_size.keys().copied().collect();
    let learned = policy_curve(ctx, "gaps-best-same-size", &trained, &|n| {
        per_size[&n].iter().filter_map(|r| r.policy.clone()).collect()
    })?;
    Ok(FigureFour { per_size, fast: fast?, learned, transfer, generalist, from })
}

/// Figure 4's data, plot and paragraph; `ten` is the paper's 10-module policy curve.
pub(super) fn section(ctx: &Ctx, fig: &FigureFour, ladders: &Ladders) -> Result<String> {
    let p = ctx.profile;
    let window = 1000;
    let stage_curve = |runs: &[SeedRun]| -> Curve {
        (4..=p.largest)
            .map(|n| (n, mean_std(&runs.iter().filter_map(|r| stage_reward(r, n, window)).collect::<Vec<_>>())))
            .collect()
    };
    let igaps = stage_curve(&ladders.paper);
    let igaps_best = stage_curve(&ladders.best);
    let (from, big) = (fig.from, sizes(ctx).last().copied().unwrap_or(p.largest));
    let ten = policy_curve(ctx, "igaps-policy-of-10", &(4..=p.largest).collect::<Vec<_>>(), &|_| ladders.ten.clone())?;
    let curves: [(&str, &Curve); 7] = [
        ("hand_fast", &fig.fast),
        ("gaps_best_same_size", &fig.learned),
        ("gaps_best_transfer", &fig.transfer),
        ("size_generalist", &fig.generalist),
        ("igaps_stage", &igaps),
        ("igaps_best_stage", &igaps_best),
        ("igaps_policy10", &ten),
    ];
    let mut csv = String::from("modules");
    for (name, _) in &curves {
        let _ = write!(csv, ",{name}_mean,{name}_std");
    }
    csv.push('\n');
    for n in sizes(ctx) {
        csv.push_str(&n.to_string());
        for (_, c) in &curves {
            let (m, s) = c.get(&n).copied().unwrap_or((f64::NAN, f64::NAN));
            let _ = write!(csv, ",{},{}", csv_num(m), csv_num(s));
        }
        csv.push('\n');
    }
    ctx.write_data("fig4_reward_vs_modules.csv", &csv)?;
    let points = |c: &Curve| c.iter().map(|(&n, &(m, s))| (n as f64, m, s)).collect::<Vec<_>>();
    crate::plot::write(
        &Plot {
            title: "Figure 4: mean reward against robot size (free, T = 50)",
            x_label: "modules (log scale)",
            y_label: "mean reward per episode",
            series: vec![
                Series { name: "hand-fast".into(), points: points(&fig.fast) },
                Series { name: "GAPS best, learned at each size".into(), points: points(&fig.learned) },
                Series { name: format!("GAPS best of {from} modules, unchanged"), points: points(&fig.transfer) },
                Series { name: format!("size generalist (4–{from} modules)"), points: points(&fig.generalist) },
                Series { name: "IGAPS (each stage)".into(), points: points(&igaps) },
                Series { name: "IGAPS best (each stage)".into(), points: points(&igaps_best) },
                Series { name: "IGAPS policy of 10 modules".into(), points: points(&ten) },
            ],
            log_y: false,
            log_x: true,
            x_ticks: ticks(p),
            legend: SeriesLabelPosition::LowerRight,
        },
        &ctx.plot("fig4_reward_vs_modules"),
    )?;
    Ok(format!(
        "Paper: rewards decrease with size because locomotion over a substrate of peers takes longer; the best \
         hand-designed policy does only as well as the learned one. Ours: hand-fast; the `best` GAPS learned at each \
         size, from θ = 0 at {} modules and from the θ the same seed learned at {from} modules at {} modules ({} \
         episodes up to 9 modules, above that the same {} module decisions, rounded up to whole blocks of 100 episodes, so {} episodes at {} modules; a \
         warm-started run goes on at the sharpened temperature its start ended at, without the temperature \
         schedules of a run from θ = 0); the {from}-module θ run unchanged at every larger size; the size generalist (one policy per seed trained over \
         flat ground with 4–{from} modules, the robot drawn anew each episode, as many episodes as at 9 modules); each IGAPS stage of Figure 3 (mean of its last {window} episodes); and the paper's IGAPS \
         policy of the 10-module stage run unchanged at 4–{} modules. Fixed policies are evaluated over {} episodes \
         (above 9 modules, the same module decisions, at least 50 episodes). Data: `data/fig4_reward_vs_modules.csv`.\n\n\
         ![Figure 4](plots/fig4_reward_vs_modules.png)\n\n{}\n\n{}\n\n",
        list(p.zero_sizes.iter()),
        list(p.warm_sizes.iter()),
        thousands(p.episodes),
        thousands(p.episodes * 9 * 50),
        thousands(episodes_at(p.episodes, big)),
        thousands(big as u64),
        p.largest,
        thousands(p.eval_episodes as u64),
        size_table(fig),
        describe(fig, &igaps, p.largest),
    ))
}

fn list<'a>(xs: impl Iterator<Item = &'a usize>) -> String {
    let v: Vec<String> = xs.map(|x| thousands(*x as u64)).collect();
    match v.len() {
        0 => String::new(),
        1 => v[0].clone(),
        n => format!("{} and {}", v[..n - 1].join(", "), v[n - 1]),
    }
}

/// The per-size learner against hand-fast, one row per trained size.
fn size_table(fig: &FigureFour) -> String {
    let mut md = format!(
        "| modules | hand-fast | GAPS best, learned at that size (± std over seeds) | ratio | its θ of {} modules, unchanged | ratio | size generalist | ratio |\n|---|---|---|---|---|---|---|---|\n",
        fig.from
    );
    for (&n, &(lm, ls)) in &fig.learned {
        let (fm, _) = fig.fast.get(&n).copied().unwrap_or((f64::NAN, f64::NAN));
        let seeds = fig.per_size.get(&n).map_or(0, Vec::len);
        let _ = writeln!(
            md,
            "| {} | {} | {} ± {} ({seeds} seeds) | {} | {} | {} | {} | {} |",
            thousands(n as u64),
            fmt_num(fm, 1),
            fmt_num(lm, 1),
            fmt_num(ls, 1),
            fmt_num(lm / fm, 2),
            fig.transfer.get(&n).map_or("–".to_string(), |t| format!("{} ± {}", fmt_num(t.0, 1), fmt_num(t.1, 1))),
            fig.transfer.get(&n).map_or("–".to_string(), |t| fmt_num(t.0 / fm, 2)),
            fig.generalist.get(&n).map_or("–".to_string(), |t| format!("{} ± {}", fmt_num(t.0, 1), fmt_num(t.1, 1))),
            fig.generalist.get(&n).map_or("–".to_string(), |t| fmt_num(t.0 / fm, 2)),
        );
    }
    md
}

/// The summary's line: the per-size learner and the size generalist against hand-fast.
pub(super) fn headline(fig: &FigureFour) -> String {
    let at = |c: &Curve, n: usize| c.get(&n).map_or(f64::NAN, |x| x.0);
    let ratios: Vec<String> = fig
        .learned
        .keys()
        .map(|&n| format!("{}× at {}", fmt_num(at(&fig.learned, n) / at(&fig.fast, n), 2), thousands(n as u64)))
        .collect();
    let general: Vec<String> = fig
        .learned
        .keys()
        .map(|&n| format!("{}× at {}", fmt_num(at(&fig.generalist, n) / at(&fig.fast, n), 2), thousands(n as u64)))
        .collect();
    format!(
        "Against hand-fast by robot size (Figure 4), GAPS best learned at each size: {}; the size generalist \
         (4–{} modules): {}.",
        ratios.join(", "),
        fig.from,
        general.join(", ")
    )
}

fn describe(fig: &FigureFour, igaps: &Curve, largest: usize) -> String {
    let at = |c: &Curve, n: usize| c.get(&n).map_or(f64::NAN, |x| x.0);
    let first = *fig.fast.keys().next().unwrap_or(&4);
    let last = *fig.fast.keys().last().unwrap_or(&4);
    let falls = at(&fig.fast, last) < at(&fig.fast, first);
    let wins = fig.learned.iter().filter(|(n, l)| l.0 >= at(&fig.fast, **n)).count();
    let best_of = |n: &usize| at(&fig.learned, *n).max(at(&fig.transfer, *n));
    let either = fig.learned.keys().filter(|n| best_of(n) >= at(&fig.fast, **n)).count();
    let ratio = at(igaps, 9) / at(&fig.fast, 9);
    let general_wins: Vec<String> = fig
        .generalist
        .iter()
        .filter(|(n, g)| fig.learned.contains_key(n) && g.0 >= at(&fig.fast, **n))
        .map(|(n, _)| thousands(*n as u64))
        .collect();
    let general = format!(
        "The size generalist, one policy trained over flat ground with 4–{} modules, matches or beats hand-fast at {} of those sizes{}, and keeps {}% of hand-fast's reward at 9 modules.",
        fig.from,
        general_wins.len(),
        if general_wins.is_empty() { String::new() } else { format!(" ({})", general_wins.join(", ")) },
        fmt_num(100.0 * at(&fig.generalist, 9) / at(&fig.fast, 9), 0),
    );
    format!(
        "From {first} to {} modules hand-fast's reward goes from {} to {}: {} The `best` GAPS learned at each size \
         matches or beats hand-fast at {wins} of the {} sizes it was trained at; with the {}-module θ run unchanged \
         counted too, at {either}. {general} At 9 modules the paper's IGAPS stage \
         reaches {}% of hand-fast's reward (stages run to {largest} modules), {} the paper, where the best \
         hand-designed policy did only as well as the learned one.",
        thousands(last as u64),
        fmt_num(at(&fig.fast, first), 1),
        fmt_num(at(&fig.fast, last), 1),
        if falls { "as in the paper, reward falls as the robot grows." } else { "unlike the paper, it does not fall." },
        fig.learned.len(),
        fig.from,
        fmt_num(100.0 * ratio, 0),
        if ratio >= 0.95 { "as in" } else { "unlike" },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_axis_labels_every_trained_size() {
        assert_eq!(ticks(&super::super::FULL), [4.0, 9.0, 16.0, 20.0, 25.0, 50.0, 100.0, 1000.0]);
        assert_eq!(ticks(&super::super::QUICK), [4.0, 9.0, 10.0, 25.0]);
    }
}
