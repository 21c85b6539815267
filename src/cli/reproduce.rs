//! `grainline reproduce [--quick] [--out DIR] [--jobs J]`: every figure of the thesis' results
//! chapter as SVG + CSV, and REPORT.md with a computed verdict per figure.

use super::{CliResult, Failure};
use crate::study::thesis::{self, Options, Status};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Scaled-down runs (smaller N, fewer seeds, shorter runs): a few minutes at most.
    #[arg(long)]
    pub quick: bool,
    /// Results folder (default results/thesis, or results/thesis-quick with --quick).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "J", default_value_t = 0)]
    pub jobs: usize,
}

pub fn main(args: &ReproduceArgs) -> CliResult {
    super::signals::install_process()
        .map_err(|e| anyhow::anyhow!("cannot install signal handlers: {e}"))?;
    let opts = Options {
        quick: args.quick,
        out: args
            .out
            .clone()
            .unwrap_or_else(|| Options::default_out(args.quick)),
        jobs: args.jobs,
    };
    eprintln!(
        "reproduce: {} mode into {}",
        if opts.quick { "quick" } else { "full" },
        opts.out.display()
    );
    let progress = |msg: &str| eprintln!("reproduce: {msg}");
    let out = thesis::run(&opts, &progress).map_err(|e| Failure::Check(anyhow::anyhow!(e)))?;
    if super::signals::stopping() {
        eprintln!(
            "interrupted: the report in {} is incomplete (rerun to redo it)",
            opts.out.display()
        );
        return Ok(());
    }
    for v in &out.verdicts {
        println!("{:<14} {:<18} {}", v.figure, v.status.as_str(), v.claim);
    }
    for v in &out.finite {
        println!(
            "{:<14} {:<18} {} (contacts lasting t0)",
            v.figure,
            thesis::finite_contacts::survives(v.status),
            v.claim
        );
    }
    let n = |s: Status| out.verdicts.iter().filter(|v| v.status == s).count();
    println!(
        "{} reproduced, {} partly, {} not reproduced, {} not run; report: {} ({:.1} s)",
        n(Status::Reproduced),
        n(Status::Partly),
        n(Status::NotReproduced),
        n(Status::NotRun),
        out.report.display(),
        out.wall_s
    );
    Ok(())
}
