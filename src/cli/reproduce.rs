//! `rotcal reproduce`: the paper's experiments and their report.

use std::path::PathBuf;

use clap::Args;

use super::output::print_line;

use crate::reproduce::{self, ReproduceOptions};

/// Arguments of `rotcal reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output directory of the report.
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
    /// Trials per randomised experiment (default: each experiment's own).
    #[arg(long)]
    trials: Option<usize>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// A short run (well under a minute).
    #[arg(long)]
    quick: bool,
    /// Overwrite an existing, non-empty output directory.
    #[arg(long)]
    force: bool,
}

/// Runs `rotcal reproduce`.
pub fn run(args: ReproduceArgs) -> Result<(), String> {
    if args.trials == Some(0) {
        return Err("--trials must be at least 1".into());
    }
    let options = ReproduceOptions {
        out: args.out,
        trials: args.trials,
        seed: args.seed,
        quick: args.quick,
        force: args.force,
    };
    let report = reproduce::run(&options)?;
    print_line(&format!("report written to {}", report.display()))?;
    Ok(())
}
