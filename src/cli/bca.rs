//! `grainline bca`: the binary collision approximation alone — pulse speed, residence time,
//! maximum compression, and under gravity the arrival time at each grain. No simulation.

use super::{CliResult, Failure};
use crate::physics::bca;
use crate::physics::wave::predict;

#[derive(Debug, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  grainline bca --b 1e-5\n  grainline bca --b 4 --delta 0.05 --json\n  grainline bca --b 20 --g 1e-3 --grains 100"
)]
pub struct BcaArgs {
    /// B̃, the weight of the d^6 term (≥ 0).
    #[arg(long)]
    pub b: f64,
    /// Constant precompression δ (> 0); omit for sonic vacuum.
    #[arg(long, conflicts_with = "g")]
    pub delta: Option<f64>,
    /// Gravity g (> 0): a vertical column; needs --grains.
    #[arg(long, requires = "grains")]
    pub g: Option<f64>,
    /// Number of grains: of the column (with --g), of the damped chain (with
    /// --dissipation; default 100), or the chain the prediction fits (default 200).
    #[arg(long)]
    pub grains: Option<usize>,
    /// Damped contacts: the dissipative BCA (sonic vacuum) for this model.
    #[arg(long, value_parser = ["viscous", "kuwabara-kono"], requires = "gamma", conflicts_with_all = ["delta", "g"])]
    pub dissipation: Option<String>,
    /// Damping γ ≥ 0 (with --dissipation).
    #[arg(long, requires = "dissipation")]
    pub gamma: Option<f64>,
    /// Impact speed of grain 1 (with --dissipation; default 1, the scenes' unit kick).
    #[arg(long, requires = "dissipation")]
    pub speed: Option<f64>,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Chain length the prediction assumes without --grains (sonic or precompressed).
const DEFAULT_GRAINS: usize = 200;

/// Most grains of a BCA column (a result line each; 10^7 is ~0.6 GB of output).
const MAX_BCA_GRAINS: usize = 10_000_000;

fn bad(what: &str, v: f64, accepted: &str) -> Failure {
    Failure::Input(anyhow::anyhow!("--{what} {v}: expected {accepted}"))
}

pub fn main(a: &BcaArgs) -> CliResult {
    if !a.b.is_finite() || a.b < 0.0 {
        return Err(bad("b", a.b, "a number ≥ 0"));
    }
    if let Some(model) = &a.dissipation {
        return super::bca_damped::main(a, model);
    }
    let grains = a.grains.unwrap_or(DEFAULT_GRAINS);
    if a.g.is_none() && !(6..=MAX_BCA_GRAINS).contains(&grains) {
        return Err(Failure::Input(anyhow::anyhow!(
            "--grains {grains}: expected a whole number in [6, 1e7]"
        )));
    }
    if let Some(d) = a.delta
        && (!d.is_finite() || d <= 0.0 || d > crate::scene::schema::MAX_DELTA)
    {
        return Err(bad("delta", d, "a number in (0, 100]"));
    }
    if let Some(g) = a.g {
        if !g.is_finite() || g <= 0.0 {
            return Err(bad("g", g, "a number > 0"));
        }
        let n = a.grains.unwrap_or(0);
        // One result (56 bytes, one output line) a grain: bounded before it is allocated.
        if !(6..=MAX_BCA_GRAINS).contains(&n) {
            return Err(Failure::Input(anyhow::anyhow!(
                "--grains {n}: expected a whole number in [6, 1e7]"
            )));
        }
        let col = bca::gravity(a.b, g, n);
        let t0 = std::time::Instant::now();
        let pred =
            predict::column(a.b, g, n).map_err(|e| Failure::Input(anyhow::anyhow!("{e}")))?;
        let w = 10usize.min(n);
        let local: Vec<serde_json::Value> = (0..=n - w)
            .map(|lo| serde_json::json!({"first": lo, "speed": pred.speed(lo, lo + w)}))
            .collect();
        let cost_ms = t0.elapsed().as_secs_f64() * 1e3;
        if a.json {
            let mut v = serde_json::to_value(&col).expect("json");
            v["prediction"] = serde_json::json!({
                "method": crate::run::chain_wave::METHOD_COLUMN,
                "window": w, "local": local, "arrival": pred.arrival,
                "steps": pred.steps, "cost_ms": cost_ms});
            println!("{}", serde_json::to_string_pretty(&v).expect("json"));
        } else {
            println!(
                "binary collision approximation, column under gravity: B̃ = {}, g = {g}, N = {n}",
                a.b
            );
            println!(
                "{:>6} {:>12} {:>12} {:>12} {:>12} {:>12}",
                "grain", "load k·g", "δ_k", "residence", "arrival", "speed"
            );
            for r in &col.grains {
                println!(
                    "{:>6} {:>12.5e} {:>12.5e} {:>12.6} {:>12.5} {:>12.6}",
                    r.grain, r.load, r.delta, r.residence, r.arrival, r.speed
                );
            }
            println!("total time {:.6}", col.total_time);
            println!(
                "prediction ({}), {w}-grain windows, {cost_ms:.1} ms:",
                crate::run::chain_wave::METHOD_COLUMN
            );
            let cell =
                |x: Option<f64>| x.map_or(format!("{:>12}", "–"), |v| format!("{v:>12.6}"));
            let mut cut = false;
            for lo in (0..=n - w).step_by(w) {
                let p = pred.speed(lo, lo + w);
                cut |= p.is_none();
                println!(
                    "  grains {:>6}..{:<6} predicted {}   BCA {}",
                    lo + 1,
                    lo + w,
                    cell(p),
                    cell(col_speed(&col, lo, lo + w))
                );
            }
            if cut {
                println!(
                    "  (–: the window reaches the column's last four grains, where the prediction's formation run stops)"
                );
            }
        }
        return Ok(());
    }
    let r = match a.delta {
        Some(d) => bca::precompressed(a.b, d),
        None => bca::sonic(a.b),
    };
    let t0 = std::time::Instant::now();
    let p = predict::kicked(a.b, a.delta.unwrap_or(0.0), grains)
        .map_err(|e| Failure::Input(anyhow::anyhow!("{e}")))?;
    let cost_ms = t0.elapsed().as_secs_f64() * 1e3;
    if a.json {
        let mut pv = serde_json::to_value(&p).expect("json");
        pv["cost_ms"] = cost_ms.into();
        pv["method"] = crate::run::chain_wave::METHOD.into();
        let v = serde_json::json!({"b": a.b, "delta": a.delta.unwrap_or(0.0), "speed": r.speed, "residence_time": r.time, "z_max": r.z_max, "prediction": pv});
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "binary collision approximation: B̃ = {}, δ = {}",
            a.b,
            a.delta.unwrap_or(0.0)
        );
        println!("  pulse speed      {:.12} grains per unit time", r.speed);
        println!("  residence time   {:.12}", r.time);
        println!("  max compression  {:.12}", r.z_max);
        println!(
            "prediction for N = {grains} ({}, {cost_ms:.1} ms)",
            crate::run::chain_wave::METHOD
        );
        println!("  pulse speed      {:.12} grains per unit time", p.speed);
        println!("  amplitude        {:.12}", p.amplitude);
        match (p.settled_at, p.wave_speed) {
            (Some(k), Some(c)) => {
                println!("  settled by grain {k}: exact wave speed {c:.12}")
            }
            _ => println!("  still forming at the end of the fit window"),
        }
        if p.delta > 0.0 {
            println!("  sound speed      {:.12}", p.sound_speed);
        }
    }
    Ok(())
}

/// The BCA's speed over grains [lo, hi) of a column: the fit of grain index against the BCA
/// arrival times (0-based grains), as the simulation's local speeds are fitted.
fn col_speed(col: &bca::GravityBca, lo: usize, hi: usize) -> Option<f64> {
    let pts: Vec<(f64, f64)> = col.grains[lo..hi.min(col.grains.len())]
        .iter()
        .map(|r| (r.arrival, (r.grain - 1) as f64))
        .collect();
    crate::physics::chain::observe::speed_fit(&pts)
}
