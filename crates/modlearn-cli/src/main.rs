//! `modlearn`: learn distributed controllers for modular robots.

mod ablate;
mod bench;
mod course;
mod eval;
mod family;
mod output;
mod per_world;
mod plot;
mod policy;
mod policy_cmd;
mod reproduce;
mod rules;
mod run;
mod setup;
mod show;
mod train;

use clap::{Parser, Subcommand};

/// Learn distributed controllers for 2D lattice modular robots (after
/// Varshavskaya, Kaelbling and Rus, IROS 2004).
#[derive(Parser, Debug)]
#[command(name = "modlearn", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Ablate the `best` preset: each ingredient removed from it, and alone on the paper's GAPS.
    Ablate(ablate::AblateArgs),
    /// Reproduce the paper's tables and figures: REPORT.md, plots, CSV (quick or full profile).
    Reproduce(reproduce::ReproduceArgs),
    /// Run episodes of a controller and report the reward (mean, std, % of T).
    Run(run::RunArgs),
    /// Measure simulator speed: module-actions per second under the random controller.
    Bench(bench::BenchArgs),
    /// Learn a controller (GAPS, DGAPS, IGAPS or Q-learning) over one or many seeds.
    Train(Box<train::TrainArgs>),
    /// Render an episode (of any controller, or a trace file) as SVG, GIF or an HTML viewer.
    Show(show::ShowArgs),
    /// Merge the output folders of a sharded `train --shard I/N` into one.
    Merge(train::MergeArgs),
    /// Evaluate a learned policy over fresh episodes.
    Eval(eval::EvalArgs),
    /// Print the deterministic rules (argmax θ) of a learned policy as 3×3 pictures.
    Rules(rules::RulesArgs),
    /// Generate an obstacle course (steps, walls, overhangs, ramps) as a scenario file.
    Course(course::CourseArgs),
    /// Operations on policy files: `convert --to ternary IN OUT`.
    Policy(policy_cmd::PolicyArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Ablate(args) => ablate::main(args),
        Command::Reproduce(args) => reproduce::main(args),
        Command::Run(args) => run::main(args),
        Command::Bench(args) => bench::main(args),
        Command::Train(args) => train::main(*args),
        Command::Eval(args) => eval::main(args),
        Command::Merge(args) => train::merge(args),
        Command::Show(args) => show::main(args),
        Command::Rules(args) => rules::main(args),
        Command::Course(args) => course::main(args),
        Command::Policy(args) => policy_cmd::main(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
