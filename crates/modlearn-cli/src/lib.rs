//! `modlearn`: learn distributed controllers for modular robots. The binary
//! (`src/main.rs`) only calls [`main`]; the commands live here so that the
//! fuzz targets (`fuzz/`) and the corpus replay test can call the same
//! readers ([`fuzz`]).

mod ablate;
mod bench;
mod checkpoint;
mod course;
mod eval;
pub mod fuzz;
mod merge;
mod output;
mod plot;
mod policy_cmd;
mod reproduce;
mod rules;
mod run;
mod show;
mod train;
mod verify;

use clap::{Parser, Subcommand};

/// Learn distributed controllers for 2D lattice modular robots (after
/// Varshavskaya, Kaelbling and Rus, IROS 2004).
#[derive(Parser, Debug)]
#[command(name = "modlearn", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// The most memory a command may use: it refuses, before it allocates,
    /// work estimated to need more (e.g. 8G, 512M) [default: the
    /// MODLEARN_MAX_MEMORY environment variable, else the available memory]
    #[arg(long, global = true, value_name = "SIZE", value_parser = modlearn_run::budget::parse_size)]
    max_memory: Option<u64>,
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
    Merge(merge::MergeArgs),
    /// Evaluate a learned policy over fresh episodes.
    Eval(eval::EvalArgs),
    /// Print the deterministic rules (argmax θ) of a learned policy as 3×3 pictures or a rule file.
    Rules(rules::RulesArgs),
    /// Analyse a deterministic controller exactly: E[R], speeds, stalls, worst case (SPEC section 12).
    Verify(verify::VerifyArgs),
    /// Generate an obstacle course (steps, walls, overhangs, ramps), or a reach course (a goal on a ledge, a step, behind a wall), as a scenario file.
    Course(course::CourseArgs),
    /// Operations on policy files: `convert --to ternary IN OUT`.
    Policy(policy_cmd::PolicyArgs),
}

/// Runs the command line: parses the arguments, runs the command, and exits
/// with status 1 and one `error:` line if it fails.
pub fn main() {
    restore_broken_pipe_signal();
    ignore_file_size_signal();
    let cli = Cli::parse();
    modlearn_run::set_front_end(modlearn_run::FrontEnd::Cli { max_memory: cli.max_memory });
    let result = match cli.command {
        Command::Ablate(args) => ablate::main(args),
        Command::Reproduce(args) => reproduce::main(args),
        Command::Run(args) => run::main(args),
        Command::Bench(args) => bench::main(args),
        Command::Train(args) => train::main(*args),
        Command::Eval(args) => eval::main(args),
        Command::Merge(args) => merge::merge(args),
        Command::Show(args) => show::main(args),
        Command::Rules(args) => rules::main(args),
        Command::Verify(args) => verify::main(args),
        Command::Course(args) => course::main(args),
        Command::Policy(args) => policy_cmd::main(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// Makes a write past the file-size limit (`ulimit -f`) fail with an error
/// (EFBIG) instead of killing the process with SIGXFSZ, so that the command
/// says which file it could not write and the previous files stay.
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_IGN at start-up, before
    // any thread exists, has no other effect.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// Gives SIGPIPE back its default action, as every Unix tool has it: the
/// Rust runtime ignores it, so a write to a closed pipe (`modlearn rules P
/// --json | head -1`) would fail and `println!` panic; with the default the
/// process ends quietly at that write (status 141 in a shell). Files are
/// written to a temporary name and renamed, so an ended process leaves no
/// half-written result.
fn restore_broken_pipe_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_DFL at start-up, before
    // any thread exists and before any handler is installed, has no other
    // effect.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
