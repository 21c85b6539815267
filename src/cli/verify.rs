//! `grainline verify FILE.mcap`: re-simulate the recording and compare every frame.

use super::{CliResult, Failure};
use crate::record::Recording;
use crate::replay::{self, VerifyOptions};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct VerifyArgs {
    /// A recording written by `grainline run`.
    pub file: PathBuf,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// One straight re-simulation from the seed instead of keyframe segments in parallel.
    #[arg(long)]
    pub straight: bool,
    /// Worker threads for the segments (default: one per core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
}

pub fn main(args: &VerifyArgs) -> CliResult {
    let rec = Recording::open(&args.file).map_err(|e| Failure::Input(e.into()))?;
    let opts = VerifyOptions {
        straight: args.straight,
        jobs: args.jobs.filter(|n| *n > 0),
    };
    let report = replay::verify(&rec, &opts).map_err(|e| Failure::Input(e.into()))?;
    let steps_per_s = report.steps_simulated as f64 / report.wall_s.max(1e-9);
    if args.json {
        let mut v = serde_json::to_value(&report).expect("report serialises");
        v["ok"] = report.mismatch.is_none().into();
        v["steps_per_s"] = steps_per_s.into();
        v["path"] = rec.path.display().to_string().into();
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("json values serialise")
        );
    } else if report.mismatch.is_none() {
        let note = if rec.finished() {
            ""
        } else {
            " (unfinished file: checked what it holds)"
        };
        println!(
            "ok: {} frames and {} keyframes match the re-simulation up to step {}{note}; {:.2} s, {} segments",
            report.frames_checked,
            report.keyframes_checked,
            report.last_step,
            report.wall_s,
            report.segments
        );
    }
    match &report.mismatch {
        None => Ok(()),
        Some(m) => Err(Failure::Check(anyhow::anyhow!(
            "mismatch at step {}: {} recorded {}, re-simulated {} ({} frames matched before it)",
            m.step,
            m.field,
            m.recorded,
            m.simulated,
            report.frames_checked.saturating_sub(1)
        ))),
    }
}
