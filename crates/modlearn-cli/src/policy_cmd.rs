//! `modlearn policy`: operations on policy files (`convert`).

use crate::output::write_atomic;
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use modlearn_learn::convert_policy;
use modlearn_run::load_policy;
use modlearn_sim::ObservationMode;
use std::path::PathBuf;

/// Flags of `modlearn policy`.
#[derive(Args, Debug)]
pub struct PolicyArgs {
    #[command(subcommand)]
    pub command: PolicyCommand,
}

/// The `modlearn policy` operations.
#[derive(Subcommand, Debug)]
pub enum PolicyCommand {
    /// Convert a binary-observation policy to ternary observations. Each
    /// ternary observation takes the row of the binary observation that binary
    /// mode reads in the same situation (obstacle and ground cells read as
    /// occupied), so the converted policy acts exactly as the binary one in
    /// every world, with or without obstacles; it can then be evaluated on
    /// courses and in mixed families, or continue learning there
    /// (docs/families.md).
    Convert(ConvertArgs),
}

/// Flags of `modlearn policy convert`.
#[derive(Args, Debug)]
pub struct ConvertArgs {
    /// The observation encoding to convert to (only ternary: binary would merge
    /// up to 256 ternary observations into one)
    #[arg(long)]
    pub to: ObservationMode,
    /// The policy file to read
    pub input: PathBuf,
    /// The policy file to write
    pub output: PathBuf,
}

pub fn main(args: PolicyArgs) -> Result<()> {
    match args.command {
        PolicyCommand::Convert(c) => convert(c),
    }
}

fn convert(args: ConvertArgs) -> Result<()> {
    let policy = load_policy(&args.input)?;
    anyhow::ensure!(
        policy.observation != args.to,
        "{} already reads {} observations: nothing to convert",
        args.input.display(),
        args.to
    );
    let converted =
        convert_policy(&policy, args.to).with_context(|| format!("cannot convert {}", args.input.display()))?;
    write_atomic(&args.output, &serde_json::to_vec(&converted)?)?;
    eprintln!(
        "wrote {}: the {} policy of {} as {} ({} rows per table)",
        args.output.display(),
        policy.algo,
        args.input.display(),
        args.to,
        converted.obs_size
    );
    Ok(())
}
