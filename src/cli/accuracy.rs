//! `grainline accuracy SCENE`: the work-precision study — error against wall time for each
//! method and step, with the measured convergence orders, as a table, JSON and a plot.

use super::progress::Progress;
use super::{CliResult, Failure};
use crate::study::accuracy;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct AccuracyArgs {
    /// Scene file or preset name (chain: integrators and steps; gas: event vs soft engine).
    pub scene: String,
    /// Override a scene key. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Fewer rows (three settings per method).
    #[arg(long)]
    pub quick: bool,
    /// Write a log-log plot of error against wall time (SVG).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// One JSON object on stdout: {"rows": [...], "reference": ..., "orders": [...]}.
    #[arg(long)]
    pub json: bool,
    /// Gas: the long study (4× the scene's t_end, 32 seeds) instead of the quick one (8 seeds).
    #[arg(long)]
    pub full: bool,
    /// Gas: a compiled C event-driven peer (shared/peers/gas_event.c) to time at N = L = 1000
    /// beside the engines.
    #[arg(long, value_name = "BIN")]
    pub peer: Option<PathBuf>,
}

pub fn main(args: &AccuracyArgs) -> CliResult {
    let loaded =
        crate::scene::load(&args.scene, &args.sets).map_err(|e| Failure::Input(e.into()))?;
    super::signals::install_process()
        .map_err(|e| anyhow::anyhow!("cannot install signal handlers: {e}"))?;
    let progress = std::cell::RefCell::new(Progress::new("accuracy"));
    let report =
        |i: usize, n: usize, what: &str| progress.borrow_mut().update(i as f64 / n as f64, what);
    if loaded.scene.kind() == "gas" {
        return super::accuracy_dilute::main(args, &report, &progress);
    }
    let study = accuracy::chain(&args.scene, &args.sets, args.quick, &report)
        .map_err(|e| Failure::Input(e.into()))?;
    progress.borrow_mut().done();
    if super::signals::stopping() {
        eprintln!("interrupted: the study is incomplete; nothing written");
        return Ok(());
    }
    if let Some(p) = &args.plot {
        std::fs::write(p, accuracy::plot(&study).to_svg())
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
        eprintln!("plot: {}", p.display());
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&study).expect("json"));
        return Ok(());
    }
    let r = &study.reference;
    println!(
        "reference: {} {} → {} = {:.12} (self-error {:.1e}, {:.2} s)",
        r.method, r.setting, r.quantity, r.value, r.self_error, r.wall_s
    );
    let gas = study.rows.iter().any(|r| r.temperature_error.is_some());
    let (d1, d2) = if gas {
        ("balance", "⟨T⟩ error")
    } else {
        ("drift", "max drift")
    };
    println!(
        "{:<24} {:>10} {:>10} {:>15} {:>11} {:>11} {:>10} {:>10} {:>11}",
        "method", "dt", "tolerance", "error", d1, d2, "steps", "wall s", "grain-st/s"
    );
    let o = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.2e}"));
    for row in &study.rows {
        let err = match row.error_stderr {
            Some(s) => format!("{:.2e}±{:.1e}", row.error, s),
            None => format!("{:.3e}", row.error),
        };
        let (c1, c2) = if gas {
            (row.balance_error, row.temperature_error)
        } else {
            (row.energy_drift, row.max_energy_drift)
        };
        println!(
            "{:<24} {:>10} {:>10} {:>15} {:>11} {:>11} {:>10} {:>10.3e} {:>11}{}",
            row.method,
            o(row.dt),
            o(row.tolerance),
            err,
            o(c1),
            o(c2),
            row.steps,
            row.wall_s,
            o(row.grain_steps_per_s),
            row.unstable
                .as_ref()
                .map_or(String::new(), |m| format!("  UNSTABLE: {m}"))
        );
    }
    println!("measured convergence orders (slope of log error vs log dt, or vs log tolerance):");
    let mut notes: Vec<&str> = Vec::new();
    for ord in &study.orders {
        let tb = ord
            .textbook
            .map_or(String::new(), |t| format!(", textbook {t}"));
        let mark = ord.note.as_deref().map_or(String::new(), |n| {
            let k = notes.iter().position(|m| *m == n).unwrap_or_else(|| {
                notes.push(n);
                notes.len() - 1
            });
            format!("  [{}]", k + 1)
        });
        println!(
            "  {:<24} {:>6.2}  ({} points{tb}){mark}",
            ord.method, ord.order, ord.points
        );
    }
    for (k, n) in notes.iter().enumerate() {
        println!("  [{}] {n}", k + 1);
    }
    Ok(())
}
