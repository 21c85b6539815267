//! `grainline verify FILE.mcap`: re-simulate the recording and compare every frame.

use super::{CliResult, Failure};
use crate::record::Recording;
use crate::replay::{self, ReplayError, VerifyOptions};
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
    super::signals::install_process()
        .map_err(|e| anyhow::anyhow!("cannot install signal handlers: {e}"))?;
    let mut rec = Recording::open(&args.file).map_err(|e| Failure::Input(e.into()))?;
    let opts = VerifyOptions {
        straight: args.straight,
        jobs: args.jobs.filter(|n| *n > 0),
    };
    let report = match replay::verify(&rec, &opts) {
        Err(ReplayError::Record(_)) if rec.indexed => {
            // A chunk the frame index let through unread is damaged (a file without a
            // data-section CRC): read the file tolerantly, which skips it, and check again.
            rec = Recording::open_checked(&args.file).map_err(|e| Failure::Input(e.into()))?;
            replay::verify(&rec, &opts)
        }
        r => r,
    }
    .map_err(|e| Failure::Input(e.into()))?;
    if super::signals::stopping() {
        // No verdict: the check stopped part-way (main exits 130 / 143).
        if args.json {
            println!(
                "{}",
                serde_json::json!({"end": "interrupted", "ok": null,
                    "frames_checked": report.frames_checked,
                    "path": rec.path.display().to_string()})
            );
        }
        eprintln!(
            "interrupted: {} frames checked before the signal; no verdict",
            report.frames_checked
        );
        return Ok(());
    }
    super::inspect::warn_damage(&rec);
    let unchecked = unchecked(&rec);
    let steps_per_s = report.steps_simulated as f64 / report.wall_s.max(1e-9);
    if args.json {
        let mut v = serde_json::to_value(&report).expect("report serialises");
        v["ok"] = (report.mismatch.is_none() && !rec.lost_anything()).into();
        v["damage"] = serde_json::to_value(rec.damage()).expect("damage serialises");
        v["unchecked"] = serde_json::to_value(&unchecked).expect("ranges serialise");
        v["steps_per_s"] = steps_per_s.into();
        v["path"] = rec.path.display().to_string().into();
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("json values serialise")
        );
    } else if report.mismatch.is_none() {
        let note = match (rec.lost_anything(), rec.finished()) {
            (true, _) => " (a damaged file: checked every frame that could be read)",
            (false, true) => "",
            (false, false) => " (unfinished file: checked what it holds)",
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
        None if rec.lost_anything() => Err(Failure::Check(anyhow::anyhow!(
            "the recording is damaged: {} could not be checked (every other frame matches; \
             `grainline recover` writes a clean copy of the rest)",
            describe_unchecked(&rec, &unchecked)
        ))),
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

/// The step ranges a damaged file could not give frames for, merged (`None`: to the end).
fn unchecked(rec: &Recording) -> Vec<(u64, Option<u64>)> {
    let mut r: Vec<(u64, Option<u64>)> = rec
        .damage()
        .iter()
        .filter_map(|d| d.frames.map(|h| h.range()))
        .collect();
    r.sort_unstable();
    let mut out: Vec<(u64, Option<u64>)> = Vec::with_capacity(r.len());
    for (a, b) in r {
        if let Some(last) = out.last_mut()
            && last.1.is_none_or(|l| a <= l.saturating_add(1))
        {
            last.1 = last.1.zip(b).map(|(l, b)| l.max(b));
            continue;
        }
        out.push((a, b));
    }
    out
}

fn describe_unchecked(rec: &Recording, ranges: &[(u64, Option<u64>)]) -> String {
    let mut parts: Vec<String> = ranges
        .iter()
        .map(|(a, b)| match b {
            Some(b) => format!("steps {a}..={b}"),
            None => format!("the steps from {a} on"),
        })
        .collect();
    let other = rec
        .damage()
        .iter()
        .filter(|d| d.lost && d.frames.is_none())
        .count();
    if other > 0 {
        parts.push(format!(
            "{other} damaged part{} that held no frames (keyframes, steers, the end?)",
            if other == 1 { "" } else { "s" }
        ));
    }
    parts.join(", ")
}
