//! Why the paper's GAPS falls short here: its result against every choice
//! the paper leaves unstated (step size with the temperature folded in,
//! episode length, turn order, ground, decision timing, episode budget, θ's
//! start), one factor at a time around SPEC's defaults, then the best level
//! of every factor together; and the closest reproduction of Table I.

use super::context::{Ctx, block_curve, csv_num, csv_text, fmt_int, fmt_num, learner_stats, thousands, world_spec};
use super::statistics::iqm_ci;
use crate::plot::{Plot, Series};
use anyhow::Result;
use modlearn_learn::SeedRun;
use modlearn_learn::{Algo, Init, LearnConfig, WorldSpec};
use modlearn_sim::{DecisionTiming, GroundMode, ModuleOrder, MotionModel, percent_of_t};
use plotters::chart::SeriesLabelPosition;
use std::fmt::Write as _;

/// One setting: the factor it varies, its level, and the world and learner.
#[derive(Clone)]
struct Setting {
    factor: &'static str,
    level: String,
    spec: WorldSpec,
    learn: LearnConfig,
}

/// A measured setting.
struct Outcome {
    setting: Setting,
    runs: Vec<SeedRun>,
}

impl Outcome {
    fn turns(&self) -> u32 {
        self.setting.spec.config.turns
    }

    /// Mean final reward in % of T.
    fn percent(&self) -> f64 {
        percent_of_t(learner_stats(&self.runs).reward_mean, self.turns())
    }
}

/// The step-size levels (α/τ; τ = 1): the paper states neither.
const STEPS: [f64; 6] = [0.002, 0.005, 0.01, 0.02, 0.05, 0.1];

fn base(algo: Algo) -> (WorldSpec, LearnConfig) {
    (world_spec(MotionModel::Free, 9, 50), LearnConfig { algo, ..LearnConfig::default() })
}

/// The one-factor-at-a-time settings of `algo` (the default itself is not among them).
fn settings(algo: Algo) -> Vec<Setting> {
    let (spec, learn) = base(algo);
    let mut out = Vec::new();
    let mut add = |factor, level: String, f: &dyn Fn(&mut WorldSpec, &mut LearnConfig)| {
        let (mut s, mut l) = (spec.clone(), learn.clone());
        f(&mut s, &mut l);
        out.push(Setting { factor, level, spec: s, learn: l });
    };
    for a in STEPS.into_iter().filter(|&a| a != learn.alpha) {
        add("alpha/tau", format!("{a}"), &|_, l| l.alpha = a);
    }
    if algo == Algo::Dgaps {
        add("order", "fixed".into(), &|s, _| s.config.order = ModuleOrder::Fixed);
        return out;
    }
    for t in [20u32, 40, 100] {
        add("T", t.to_string(), &|s, _| s.config.turns = t);
    }
    add("order", "fixed".into(), &|s, _| s.config.order = ModuleOrder::Fixed);
    add("order", "per-episode".into(), &|s, _| s.config.order = ModuleOrder::PerEpisode);
    add("ground", "hidden".into(), &|s, _| s.config.ground = GroundMode::Hidden);
    add("timing", "turn-start".into(), &|s, _| s.config.timing = DecisionTiming::TurnStart);
    add("init", "hand-shape".into(), &|_, l| l.init = Init::HandShape);
    add("init", "hand-fast".into(), &|_, l| l.init = Init::HandFast);
    out
}

/// The factors measured for `algo`: all for GAPS; for DGAPS the step size
/// and the order, the two that move GAPS most.
fn factors(algo: Algo) -> &'static [&'static str] {
    if algo == Algo::Dgaps { &["alpha/tau", "order"] } else { &["alpha/tau", "T", "order", "ground", "timing", "init"] }
}

/// The default's level name for a factor.
fn default_level(factor: &str, spec: &WorldSpec, learn: &LearnConfig) -> String {
    match factor {
        "alpha/tau" => format!("{}", learn.alpha / learn.tau),
        "T" => spec.config.turns.to_string(),
        "order" => spec.config.order.name().to_string(),
        "ground" => spec.config.ground.name().to_string(),
        "timing" => spec.config.timing.name().to_string(),
        _ => learn.init.name(),
    }
}

pub(super) struct Sensitivity {
    gaps: Vec<Outcome>,
    dgaps: Vec<Outcome>,
    /// The paper's GAPS over the long budget.
    long: Vec<SeedRun>,
    /// The α/τ invariance check: two settings with the same α/τ, their curves identical.
    invariant: bool,
}

fn measure(ctx: &mut Ctx, algo: Algo, default: &[SeedRun], combine: bool) -> Result<Vec<Outcome>> {
    let p = ctx.profile;
    let (spec, learn) = base(algo);
    let tag = algo.name();
    let mut outcomes = Vec::new();
    for &factor in factors(algo) {
        let level = default_level(factor, &spec, &learn);
        let setting = Setting { factor, level, spec: spec.clone(), learn: learn.clone() };
        outcomes.push(Outcome { setting, runs: default.to_vec() });
    }
    for s in settings(algo) {
        let name = format!("sensitivity-{tag}-{}-{}", s.factor.replace('/', "-"), s.level);
        let runs = ctx.train(&name, &s.spec, &s.learn, p.sensitivity_seeds, p.sensitivity_episodes)?;
        outcomes.push(Outcome { setting: s, runs });
    }
    if combine {
        let s = combined(&outcomes);
        let name = format!("sensitivity-{tag}-combined");
        let runs = ctx.train(&name, &s.spec, &s.learn, p.sensitivity_seeds, p.sensitivity_episodes)?;
        outcomes.push(Outcome { setting: s, runs });
    }
    Ok(outcomes)
}

/// Every factor at its best level (by mean % of T), other than θ's start
/// (a hand-designed start is not learning from scratch).
fn combined(outcomes: &[Outcome]) -> Setting {
    let (mut spec, mut learn) = base(outcomes[0].setting.learn.algo);
    let mut levels = Vec::new();
    for factor in ["alpha/tau", "T", "order", "ground", "timing"] {
        let best =
            outcomes.iter().filter(|o| o.setting.factor == factor).max_by(|a, b| a.percent().total_cmp(&b.percent()));
        let Some(best) = best else { continue };
        let (s, l) = (&best.setting.spec.config, &best.setting.learn);
        match factor {
            "alpha/tau" => learn.alpha = l.alpha / l.tau,
            "T" => spec.config.turns = s.turns,
            "order" => spec.config.order = s.order,
            "ground" => spec.config.ground = s.ground,
            _ => spec.config.timing = s.timing,
        }
        levels.push(format!("{factor} = {}", best.setting.level));
    }
    Setting { factor: "combined", level: levels.join(", "), spec, learn }
}

/// The progress steps of [`run`]: a run per setting of GAPS and DGAPS,
/// GAPS's combined setting, the long budget and the invariance pair.
pub(super) fn steps() -> usize {
    settings(Algo::Gaps).len() + 1 + settings(Algo::Dgaps).len() + 1 + 2
}

pub(super) fn run(ctx: &mut Ctx, gaps: &[SeedRun], dgaps: &[SeedRun]) -> Result<Sensitivity> {
    let p = ctx.profile;
    let s = p.sensitivity_seeds as usize;
    let gaps = measure(ctx, Algo::Gaps, &gaps[..s.min(gaps.len())], true)?;
    let dgaps = measure(ctx, Algo::Dgaps, &dgaps[..s.min(dgaps.len())], false)?;
    let (spec, learn) = base(Algo::Gaps);
    let long = ctx.train("sensitivity-gaps-budget", &spec, &learn, p.sensitivity_seeds, p.long_episodes)?;
    // α/τ invariance: the update has no 1/τ (SPEC section 8), so θ/τ moves by
    // α/τ; two settings with the same α/τ and τ a power of two apart make
    // the same floating-point steps.
    let a = LearnConfig { alpha: 0.02, tau: 2.0, ..learn.clone() };
    let b = LearnConfig { alpha: 0.005, tau: 0.5, ..learn };
    let k = p.sensitivity_episodes.min(2000);
    let ra = ctx.train("sensitivity-invariance-alpha-0.02-tau-2", &spec, &a, 2, k)?;
    let rb = ctx.train("sensitivity-invariance-alpha-0.005-tau-0.5", &spec, &b, 2, k)?;
    let invariant = ra.iter().zip(&rb).all(|(x, y)| x.rewards == y.rewards);
    Ok(Sensitivity { gaps, dgaps, long, invariant })
}

/// The reward of a run over the `window` episodes before episode `at`.
fn reward_at(run: &SeedRun, at: usize, window: usize) -> Option<f64> {
    let end = at.min(run.rewards.len());
    let tail = &run.rewards[end.saturating_sub(window)..end];
    (end == at && !tail.is_empty()).then(|| tail.iter().sum::<f64>() / tail.len() as f64)
}

/// The table rows: SPEC's defaults once (the first `defaults` outcomes are
/// that one setting, repeated so that every factor's spread includes it),
/// then every other setting.
fn rows(algo: Algo, outcomes: &[Outcome], md: &mut String, csv: &mut String) {
    let defaults = factors(algo).len();
    let spec_levels: Vec<String> =
        outcomes[..defaults].iter().map(|o| format!("{} {}", o.setting.factor, o.setting.level)).collect();
    let algo = algo.name();
    for (i, o) in outcomes.iter().enumerate() {
        if i > 0 && i < defaults {
            continue;
        }
        let (factor, level) =
            if i == 0 { ("SPEC default", spec_levels.join(", ")) } else { (o.setting.factor, o.setting.level.clone()) };
        let st = learner_stats(&o.runs);
        let t = o.turns();
        let pct: Vec<f64> = o.runs.iter().map(|r| percent_of_t(r.final_mean_reward, t)).collect();
        let (q, lo, hi) = iqm_ci(&pct);
        let top = pct.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (mean_p, std_p) = crate::output::mean_std(&pct);
        let _ = writeln!(
            md,
            "| {} | {} | {}/{} | {} | {} ± {} | {} [{}, {}] | {} |",
            factor,
            level,
            st.converged,
            st.seeds,
            fmt_int(st.conv_mean),
            fmt_num(mean_p, 1),
            fmt_num(std_p, 1),
            fmt_num(q, 1),
            fmt_num(lo, 1),
            fmt_num(hi, 1),
            fmt_num(top, 1)
        );
        let _ = writeln!(
            csv,
            "{algo},{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_text(factor),
            csv_text(&level),
            st.seeds,
            st.converged,
            csv_num(st.conv_mean),
            csv_num(st.conv_std),
            csv_num(mean_p),
            csv_num(std_p),
            csv_num(q),
            csv_num(lo),
            csv_num(hi),
            csv_num(top)
        );
    }
}

const HEADER: &str = "| factor | level | converged / seeds | episodes to convergence | final reward, % of T (mean ± std) | IQM [95% CI] | best seed |\n|---|---|---|---|---|---|---|\n";
const CSV_HEADER: &str = "algo,factor,level,seeds,converged,episodes_to_convergence_mean,episodes_to_convergence_std,percent_of_t_mean,percent_of_t_std,percent_of_t_iqm,iqm_ci_low,iqm_ci_high,best_seed_percent_of_t\n";

/// The closest setting to a paper number (in % of T), and whether it is
/// within 5 points of it.
fn closest(outcomes: &[Outcome], paper: f64) -> Option<&Outcome> {
    // θ's start is not a choice the paper leaves open (it starts at 0).
    outcomes
        .iter()
        .filter(|o| o.setting.factor != "init")
        .min_by(|a, b| (a.percent() - paper).abs().total_cmp(&(b.percent() - paper).abs()))
}

fn verdict(who: &str, outcomes: &[Outcome], paper: f64) -> String {
    let Some(c) = closest(outcomes, paper) else { return String::new() };
    let top = outcomes
        .iter()
        .flat_map(|o| o.runs.iter().map(move |r| (o, percent_of_t(r.final_mean_reward, o.turns()))))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let reproduced = (c.percent() - paper).abs() <= 5.0;
    format!(
        "{who}: the closest setting to the paper's {paper:.0}% of T (θ's start aside) is {} = {} at {}% (mean over {} \
         seeds, within the budget above), so {}. The best single seed of any setting reached {}%{}.",
        c.setting.factor,
        c.setting.level,
        fmt_num(c.percent(), 1),
        c.runs.len(),
        if reproduced {
            "this setting reproduces Table I within 5 points"
        } else {
            "no setting reproduces Table I within 5 points"
        },
        top.map_or("–".to_string(), |t| fmt_num(t.1, 1)),
        top.map_or(String::new(), |t| format!(" ({} = {})", t.0.setting.factor, t.0.setting.level)),
    )
}

/// The most a factor moves the mean: `(factor, spread in points of % of T)`, largest first.
/// The summary's line: what moves the paper's GAPS most, and its closest reproduction.
pub(super) fn headline(s: &Sensitivity) -> String {
    let moved = movers(&s.gaps);
    let top: Vec<String> = moved.iter().take(2).map(|(f, d)| format!("{f} ({} points of T)", fmt_num(*d, 1))).collect();
    let Some(c) = closest(&s.gaps, 94.0) else { return String::new() };
    format!(
        "Of the choices the paper leaves unstated, {} move the paper's GAPS most; its closest setting to Table I's 94% \
         of T is {} = {} at {}% ({} seeds, within the section's budget), so {}.",
        top.join(" and "),
        c.setting.factor,
        c.setting.level,
        fmt_num(c.percent(), 1),
        c.runs.len(),
        if (c.percent() - 94.0).abs() <= 5.0 { "that setting reproduces Table I" } else { "none reproduces Table I" },
    )
}

fn movers(outcomes: &[Outcome]) -> Vec<(&'static str, f64)> {
    let mut out: Vec<(&'static str, f64)> = Vec::new();
    for o in outcomes {
        if matches!(o.setting.factor, "combined" | "init") || out.iter().any(|x| x.0 == o.setting.factor) {
            continue;
        }
        let ps: Vec<f64> =
            outcomes.iter().filter(|x| x.setting.factor == o.setting.factor).map(Outcome::percent).collect();
        let spread =
            ps.iter().copied().fold(f64::NEG_INFINITY, f64::max) - ps.iter().copied().fold(f64::INFINITY, f64::min);
        out.push((o.setting.factor, spread));
    }
    out.sort_by(|a, b| b.1.total_cmp(&a.1));
    out
}

/// The paper's GAPS at the sensitivity budget, half the long budget and the
/// long budget: its data, and the phrases of the report.
fn budget(ctx: &Ctx, s: &Sensitivity) -> Result<Vec<String>> {
    let p = ctx.profile;
    let mut marks: Vec<usize> =
        [p.sensitivity_episodes, p.long_episodes / 2, p.long_episodes].iter().map(|&k| k as usize).collect();
    marks.sort_unstable();
    marks.dedup();
    let mut budget = String::from("episodes,seeds,mean_reward,std_reward,percent_of_t\n");
    let mut bmd = Vec::new();
    for &m in &marks {
        let at: Vec<f64> = s.long.iter().filter_map(|r| reward_at(r, m, 1000)).collect();
        let (mean, std) = crate::output::mean_std(&at);
        let _ =
            writeln!(budget, "{m},{},{},{},{}", at.len(), csv_num(mean), csv_num(std), csv_num(percent_of_t(mean, 50)));
        bmd.push(format!("{}% of T after {} episodes", fmt_num(percent_of_t(mean, 50), 1), thousands(m as u64)));
    }
    ctx.write_data("sensitivity_budget.csv", &budget)?;
    Ok(bmd)
}

pub(super) fn section(ctx: &Ctx, s: &Sensitivity) -> Result<String> {
    let p = ctx.profile;
    let mut csv = String::from(CSV_HEADER);
    let (mut gmd, mut dmd) = (String::from(HEADER), String::from(HEADER));
    rows(Algo::Gaps, &s.gaps, &mut gmd, &mut csv);
    rows(Algo::Dgaps, &s.dgaps, &mut dmd, &mut csv);
    ctx.write_data("sensitivity_factors.csv", &csv)?;
    let step_points = |o: &[Outcome]| {
        let mut v: Vec<(f64, f64, f64)> = o
            .iter()
            .filter(|x| x.setting.factor == "alpha/tau")
            .map(|x| {
                (
                    x.setting.learn.alpha / x.setting.learn.tau,
                    x.percent(),
                    crate::output::mean_std(
                        &x.runs.iter().map(|r| percent_of_t(r.final_mean_reward, x.turns())).collect::<Vec<_>>(),
                    )
                    .1,
                )
            })
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    crate::plot::write(
        &Plot {
            title: "Sensitivity: the paper's learners against the step size α/τ (free, 9 modules)",
            x_label: "α/τ (log scale)",
            y_label: "final reward (% of T)",
            series: vec![
                Series { name: "GAPS".into(), points: step_points(&s.gaps) },
                Series { name: "DGAPS".into(), points: step_points(&s.dgaps) },
            ],
            log_y: false,
            log_x: true,
            x_ticks: Vec::new(),
            legend: SeriesLabelPosition::UpperRight,
        },
        &ctx.plot("sensitivity_step"),
    )?;
    crate::plot::write(
        &Plot {
            title: "Sensitivity: the paper's GAPS over a long budget (free, 9 modules)",
            x_label: "episode",
            y_label: "mean reward (block of 1,000)",
            series: vec![Series { name: "GAPS".into(), points: block_curve(&s.long, 1000) }],
            log_y: false,
            log_x: false,
            x_ticks: Vec::new(),
            legend: SeriesLabelPosition::LowerRight,
        },
        &ctx.plot("sensitivity_budget"),
    )?;
    let moved: Vec<String> = movers(&s.gaps).iter().map(|(f, d)| format!("{f} ({} points)", fmt_num(*d, 1))).collect();
    Ok(format!(
        "## Sensitivity — why the paper's GAPS falls short here\n\n\
         The paper leaves `T`, `α`, `τ`, the turn order, what a module feels of the ground, when it decides and how \
         long it learns unstated. Here the paper's GAPS (and DGAPS) is run with each of them changed alone from SPEC's \
         defaults (`α = 0.02`, `τ = 1`, `T = 50`, random order every turn, solid ground, sequential timing, θ = 0; \
         {} seeds, {} episodes), then with every factor at its best level together (`combined`). \
         `init` starts θ at a hand-designed gait's rules (strength 4) instead of 0: not a choice the paper leaves open \
         (it starts at 0) but a test of whether its GAPS keeps a good gait once it has one.\n\n\
         **Step size and temperature are one factor.** SPEC's update `θ += α·R·(C − π·N)` has no `1/τ`, so the \
         policy, which reads `θ/τ`, moves by `α/τ`: runs with the same `α/τ` are the same run. Checked in this \
         report: `α = 0.02, τ = 2` and `α = 0.005, τ = 0.5` gave {} reward sequences. (The invariant is `α/τ`, not \
         `α/τ²`, which holds for the textbook gradient with its `1/τ`.)\n\n\
         GAPS:\n\n{gmd}\nDGAPS:\n\n{dmd}\n\
         Over a longer budget the paper's GAPS reaches {} ({} seeds). Data: `data/sensitivity_factors.csv`, \
         `data/sensitivity_budget.csv`.\n\n![step size](plots/sensitivity_step.png)\n\n\
         ![budget](plots/sensitivity_budget.png)\n\n\
         **What moves it.** The factors by how far they move GAPS's mean reward: {}. {} {}\n\n",
        p.sensitivity_seeds,
        thousands(p.sensitivity_episodes),
        if s.invariant { "identical" } else { "different (the invariance does not hold: a defect)" },
        budget(ctx, s)?.join(", "),
        s.long.len(),
        moved.join(", "),
        verdict("GAPS", &s.gaps, 94.0),
        verdict("DGAPS", &s.dgaps, 89.0),
    ))
}
