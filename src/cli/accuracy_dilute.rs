//! `grainline accuracy GAS-SCENE`: the diluteness study (soft engine at shrinking contact
//! durations against the event-driven engine, both models) as a table, JSON and a plot.

use super::accuracy::AccuracyArgs;
use super::progress::Progress;
use super::{CliResult, Failure};
use crate::study::{accuracy_dilute, dilute_report};
use std::cell::RefCell;

/// The thesis' gas presets, whose t0/τ_free the study reports.
const PRESETS: &[&str] = &[
    "gas-m-3-6",
    "gas-m-3-21",
    "gas-d-3-6",
    "gas-d-3-21",
    "gas-profile",
    "gas-m-length-100",
    "gas-d-length-100",
];

pub fn main(
    args: &AccuracyArgs,
    report: &dyn Fn(usize, usize, &str),
    progress: &RefCell<Progress>,
) -> CliResult {
    let opts = accuracy_dilute::Options {
        full: args.full,
        presets: PRESETS.iter().map(|s| s.to_string()).collect(),
        peer: args.peer.clone(),
    };
    let study = accuracy_dilute::study(&args.scene, &args.sets, &opts, report)
        .map_err(|e| Failure::Input(anyhow::anyhow!(e)))?;
    progress.borrow_mut().done();
    if study.interrupted {
        eprintln!("interrupted: the study is incomplete");
    }
    if let Some(p) = &args.plot {
        std::fs::write(p, dilute_report::svg(&study))
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
        eprintln!("plot: {}", p.display());
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&study).expect("json"));
    } else {
        print!("{}", dilute_report::text(&study));
    }
    Ok(())
}
