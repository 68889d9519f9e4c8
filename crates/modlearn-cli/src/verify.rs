//! `modlearn verify`: the exact analysis of a deterministic controller
//! (SPEC section 12, `modlearn-verify`).

use crate::output::write_atomic;
use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use modlearn_run::WorldOptions;
use modlearn_run::{load_policy, load_rules, rules_world_defaults};
use modlearn_sim::{DecisionTiming, World};
use modlearn_verify::{Analysis, Deterministic, Options, Problem, verify};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Flags of `modlearn verify`.
#[derive(Args, Debug)]
pub struct VerifyArgs {
    #[command(flatten)]
    pub world: WorldOptions,
    /// The deterministic controller: hand-fast, hand-shape, rules:FILE (a rule
    /// file, docs/rules.md), policy:FILE or greedy:FILE (a learned policy,
    /// taken as its argmax θ; one table per module for DGAPS and Q-learning)
    #[arg(long, default_value = "hand-fast")]
    pub controller: String,
    /// Stop with an error beyond this many turn-boundary states (under random
    /// order 2–5 KB of memory each, with the turn transitions and the shapes;
    /// about 200 bytes under fixed order)
    #[arg(long, default_value_t = 2_000_000)]
    pub max_states: usize,
    /// Skip the worst case (the adversary's graph; for per-module tables it
    /// holds which module is where, N! times larger)
    #[arg(long)]
    pub no_worst_case: bool,
    /// Write a witness trace (SPEC section 11) here: a shortest schedule into
    /// a stall and once around its cycle, or, without a stall, into the
    /// worst-case cycle and once around it; `modlearn show --trace FILE` renders it
    #[arg(long, value_name = "FILE")]
    pub witness: Option<PathBuf>,
    /// Print the result as one JSON object
    #[arg(long)]
    pub json: bool,
    /// No progress on stderr (a bar on a terminal, else a line every few seconds)
    #[arg(long)]
    pub quiet: bool,
    /// Worker threads for the random-order exploration (0 = one per core);
    /// the result is the same at any thread count
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// How often a progress line is written when stderr is not a terminal.
const LINE_EVERY: Duration = Duration::from_secs(5);

/// The analysis's progress on stderr: a bar on a terminal; elsewhere (a log
/// file, CI) a line when a stage starts and then every [`LINE_EVERY`], so a
/// long analysis is seen to be alive; nothing with `--quiet`.
enum Progress {
    Quiet,
    Bar(ProgressBar),
    Lines { started: Instant, last: Option<(Instant, &'static str)> },
}

impl Progress {
    fn new(quiet: bool) -> Progress {
        if quiet {
            return Progress::Quiet;
        }
        if !std::io::stderr().is_terminal() {
            return Progress::Lines { started: Instant::now(), last: None };
        }
        let bar = ProgressBar::new(0);
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} {msg} [{bar:30}] {human_pos}/{human_len} turn states")
                .expect("template")
                .progress_chars("=> "),
        );
        Progress::Bar(bar)
    }

    fn update(&mut self, p: modlearn_verify::Progress) {
        match self {
            Progress::Quiet => {}
            Progress::Bar(bar) => {
                bar.set_message(p.stage);
                bar.set_length(p.known);
                bar.set_position(p.done);
            }
            Progress::Lines { started, last } => {
                // A line per stage, and within one at most every LINE_EVERY.
                if last.is_some_and(|(t, stage)| stage == p.stage && t.elapsed() < LINE_EVERY) {
                    return;
                }
                *last = Some((Instant::now(), p.stage));
                let secs = started.elapsed().as_secs_f64();
                if p.stage == "exploring" {
                    eprintln!(
                        "verify: exploring, {} of the {} turn-boundary states found so far expanded ({secs:.0} s)",
                        p.done, p.known
                    );
                } else {
                    eprintln!("verify: {} over {} states ({secs:.0} s)", p.stage, p.states);
                }
            }
        }
    }

    fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}

/// Builds the deterministic controller named `name` for `world`.
fn deterministic(name: &str, world: &World) -> Result<Deterministic> {
    let cfg = world.config();
    if let Some(path) = name.strip_prefix("rules:") {
        let set = load_rules(Path::new(path))?;
        return Ok(Deterministic::shared(set.table(cfg.observation)));
    }
    if let Some(path) = name.strip_prefix("policy:").or_else(|| name.strip_prefix("greedy:")) {
        let policy = load_policy(Path::new(path))?;
        return Deterministic::from_policy(&policy).with_context(|| format!("cannot analyse {path}"));
    }
    match name {
        "hand-fast" => Ok(Deterministic::shared(modlearn_gaits::hand_fast(cfg.motion, cfg.observation))),
        "hand-shape" => Ok(Deterministic::shared(modlearn_gaits::hand_shape(cfg.motion, cfg.observation))),
        "random" => bail!(
            "`random` is stochastic: the exact analysis needs a deterministic controller (rules, or a policy's argmax)"
        ),
        other => bail!(
            "unknown controller `{other}` (expected one of: hand-fast, hand-shape, rules:FILE, policy:FILE, greedy:FILE)"
        ),
    }
}

/// A policy's analysis defaults to the world it was trained in (as `eval`
/// does): its observation mode, motion, `T`, decision timing and robot size
/// (a shared table runs at any size, but the one it learned at is the one a
/// user means unless `--modules` says otherwise). Returns what the policy set, for the
/// report. A policy trained with turn-start timing is refused unless
/// `--timing` says otherwise: the analysis models sequential turns only, and
/// analysing it silently under other timing would prove nothing about the
/// run it came from.
fn policy_world_defaults(controller: &str, world_args: &mut WorldOptions) -> Result<Option<String>> {
    let Some(path) = controller.strip_prefix("policy:").or_else(|| controller.strip_prefix("greedy:")) else {
        return Ok(None);
    };
    let policy = load_policy(Path::new(path))?;
    world_args.observation = world_args.observation.or(Some(policy.observation));
    if world_args.scenario.is_empty() {
        world_args.modules.get_or_insert_with(|| modlearn_run::Sizes::one(policy.modules));
    }
    let Some(t) = policy.trained_in else {
        return Ok(Some(format!("{path} does not say the world it was trained in (an older file): the flags' world")));
    };
    if t.timing == DecisionTiming::TurnStart && world_args.timing.is_none() {
        bail!(
            "{path} was trained with decision timing turn-start, which the exact analysis does not model (SPEC section 12 analyses sequential turns: each module observes just before it acts); pass --timing sequential to analyse its rules under sequential turns instead, knowingly"
        );
    }
    let (mut taken, mut overridden) = (Vec::new(), Vec::new());
    let mut note = |flag: Option<String>, trained: String| match flag {
        None => taken.push(trained),
        Some(f) if f != trained => overridden.push(format!("{trained} (analysed with {f})")),
        Some(_) => {}
    };
    note(world_args.motion.map(|m| format!("{m} motion")), format!("{} motion", t.motion));
    note(world_args.turns.map(|n| format!("T = {n}")), format!("T = {}", t.turns));
    note(world_args.timing.map(|x| format!("{x} timing")), format!("{} timing", t.timing));
    world_args.motion = world_args.motion.or(Some(t.motion));
    world_args.turns = world_args.turns.or(Some(t.turns));
    world_args.timing = world_args.timing.or(Some(t.timing));
    let mut parts = Vec::new();
    if !taken.is_empty() {
        parts.push(format!("{} as {path} was trained", taken.join(", ")));
    }
    if !overridden.is_empty() {
        parts.push(format!("trained with {}", overridden.join(", ")));
    }
    Ok(Some(if parts.is_empty() { format!("as {path} was trained") } else { parts.join("; ") }))
}

pub fn main(args: VerifyArgs) -> Result<()> {
    let mut world_args = args.world.clone();
    rules_world_defaults(&args.controller, &mut world_args)?;
    let policy_world = policy_world_defaults(&args.controller, &mut world_args)?;
    let resolved = world_args.resolve()?;
    anyhow::ensure!(
        resolved.config.task.is_locomotion() && resolved.config.sensors.is_empty(),
        "the exact analysis is of locomotion without sensors (SPEC section 12): it uses that the world is the same \
         shifted east or west, which a goal, target cells or sensed fields break; this world has the `{}` task{}",
        resolved.config.task,
        if resolved.config.sensors.is_empty() {
            String::new()
        } else {
            format!(" and sensors {}", resolved.config.sensors)
        }
    );
    let world = resolved.world()?;
    let controller = deterministic(&args.controller, &world)?;
    let problem = Problem {
        config: resolved.config,
        obstacles: &resolved.obstacles,
        start: world.start_cells(),
        controller: &controller,
    };
    let options =
        Options { max_states: args.max_states, worst_case: !args.no_worst_case, witness: args.witness.is_some() };
    let mut progress = Progress::new(args.quiet);
    let started = std::time::Instant::now();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(args.threads).build()?;
    let result = pool.install(|| verify(&problem, &options, &mut |p| progress.update(p)));
    progress.finish();
    let analysis = result.map_err(|e| anyhow::anyhow!("{e}"))?;
    let wall = started.elapsed().as_secs_f64();
    if let Some(path) = &args.witness {
        match &analysis.witness {
            Some(w) => write_atomic(path, w.trace.as_bytes())?,
            None => bail!(
                "no witness to write to {}: {}",
                path.display(),
                analysis.witness_note.as_deref().unwrap_or("no stall, and the worst case was skipped")
            ),
        }
    }
    if args.json {
        println!("{}", json(&args, &resolved, &analysis, policy_world.as_deref(), wall));
    } else {
        print!("{}", text(&args, &resolved, &analysis, policy_world.as_deref(), wall));
    }
    Ok(())
}

fn json(
    args: &VerifyArgs,
    resolved: &modlearn_run::ResolvedWorld,
    a: &Analysis,
    policy_world: Option<&str>,
    wall: f64,
) -> serde_json::Value {
    let c = &resolved.config;
    serde_json::json!({
        "controller": args.controller,
        "modules": a.modules,
        "turns": a.turns,
        "motion": c.motion.name(),
        "order": a.order.name(),
        "observation": c.observation.name(),
        "ground": c.ground.name(),
        "timing": c.timing.name(),
        "world_from_policy": policy_world,
        "per_module": a.per_module,
        "states": a.states,
        "shapes": a.shapes,
        "intra_states": a.intra_states,
        "starts": a.starts,
        "expected_reward": a.expected_reward,
        "percent_of_t": a.percent_of_t,
        "asymptotic_speed": a.asymptotic_speed,
        "classes": a.speeds.iter().map(|s| serde_json::json!({
            "speed": s.speed,
            "classes": s.classes,
            "states": s.states,
            "probability_at_t": s.probability_at_t,
            "probability": s.probability,
            "stall": s.stall,
        })).collect::<Vec<_>>(),
        "unsettled": a.unsettled,
        "mean_turns_to_class": a.mean_turns_to_class,
        "stall": a.stall,
        "stall_probability": a.stall_probability,
        "worst_case_speed": a.worst_case.map(|w| w.speed),
        "worst_case_cycle_turns": a.worst_case.map(|w| w.cycle_turns),
        "worst_case_states": a.worst_case.map(|w| w.states),
        "witness": a.witness.as_ref().map(|w| serde_json::json!({
            "kind": w.kind.name(),
            "file": args.witness.as_ref().map(|p| p.display().to_string()),
            "prefix_turns": w.prefix_turns,
            "cycle_turns": w.cycle_turns,
            "cycle_displacement": w.cycle_displacement,
        })),
        "wall_seconds": wall,
    })
}

fn text(
    args: &VerifyArgs,
    resolved: &modlearn_run::ResolvedWorld,
    a: &Analysis,
    policy_world: Option<&str>,
    wall: f64,
) -> String {
    use std::fmt::Write as _;
    let c = &resolved.config;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "verify `{}`: {} modules, {} motion, {} order, T = {}, {} observations, {} ground{}",
        args.controller,
        a.modules,
        c.motion,
        a.order,
        a.turns,
        c.observation,
        c.ground,
        if a.per_module { ", one table per module" } else { "" }
    );
    if let Some(note) = policy_world {
        let _ = writeln!(s, "  world       {note}");
    }
    let _ = writeln!(
        s,
        "  states      {} at turn boundaries, {} shapes, {} start{}{}",
        a.states,
        a.shapes,
        a.starts,
        if a.starts == 1 { "" } else { "s" },
        if a.intra_states > 0 {
            format!(", {} (shape, acted set) states visited", a.intra_states)
        } else {
            String::new()
        }
    );
    let _ = writeln!(s, "  E[R]        {:.6} ({:.3}% of T), exact", a.expected_reward, a.percent_of_t);
    let classes: usize = a.speeds.iter().map(|g| g.classes).sum();
    let _ = writeln!(
        s,
        "  long run    {:.6} columns/turn expected; {classes} recurrent class{}:",
        a.asymptotic_speed,
        if classes == 1 { "" } else { "es" }
    );
    for g in &a.speeds {
        let _ = writeln!(
            s,
            "              speed {:.6}{}: {} class{} ({} states), probability {:.6} (in it after T turns: {:.6})",
            g.speed,
            if g.stall { " (STALL)" } else { "" },
            g.classes,
            if g.classes == 1 { "" } else { "es" },
            g.states,
            g.probability,
            g.probability_at_t
        );
    }
    if let Some(t) = a.mean_turns_to_class {
        let _ = writeln!(s, "              expected turns until in a recurrent class: {t:.6}");
    }
    if a.unsettled > 1e-9 {
        let _ = writeln!(
            s,
            "              ({:.2e} of the probability was still outside every class when these were taken)",
            a.unsettled
        );
    }
    if a.stall {
        let _ = writeln!(
            s,
            "  stall       YES: reachable; in a stall after T turns with probability {:.3e}",
            a.stall_probability
        );
    } else {
        let _ = writeln!(s, "  stall       none: no reachable recurrent class has speed 0");
    }
    match a.worst_case {
        Some(w) => {
            let _ = writeln!(
                s,
                "  worst case  {:.6} columns/turn under an adversarial turn order (a cycle of {} turn{}; {} states)",
                w.speed,
                w.cycle_turns,
                if w.cycle_turns == 1 { "" } else { "s" },
                w.states
            );
        }
        None => {
            let _ = writeln!(s, "  worst case  not computed (--no-worst-case)");
        }
    }
    if let (Some(w), Some(path)) = (&a.witness, &args.witness) {
        let _ = writeln!(
            s,
            "  witness     {} ({}: {} turn{} into the cycle, {} around it, net displacement {}); render it with `modlearn show --trace {} --svg OUT.svg`",
            path.display(),
            w.kind.name(),
            w.prefix_turns,
            if w.prefix_turns == 1 { "" } else { "s" },
            w.cycle_turns,
            w.cycle_displacement,
            path.display()
        );
    }
    let _ = writeln!(s, "  time        {wall:.2} s");
    s
}
