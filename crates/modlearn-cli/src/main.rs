//! `modlearn`: learn distributed controllers for modular robots.

mod bench;
mod output;
mod run;
mod setup;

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
    /// Run episodes of a controller and report the reward (mean, std, % of T).
    Run(run::RunArgs),
    /// Measure simulator speed: module-actions per second under the random controller.
    Bench(bench::BenchArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::main(args),
        Command::Bench(args) => bench::main(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
