//! `grainline bca`: the binary collision approximation alone — pulse speed, residence time,
//! maximum compression, and under gravity the arrival time at each grain. No simulation.

use super::{CliResult, Failure};
use crate::physics::bca;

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
    /// Number of grains of the column (with --g) or of the damped chain (with
    /// --dissipation; default 100).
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
    if a.grains.is_some() && a.g.is_none() {
        return Err(Failure::Input(anyhow::anyhow!(
            "--grains needs --g (a column) or --dissipation (a damped chain)"
        )));
    }
    if let Some(d) = a.delta
        && (!d.is_finite() || d <= 0.0 || d > 1.0)
    {
        return Err(bad("delta", d, "a number in (0, 1]"));
    }
    if let Some(g) = a.g {
        if !g.is_finite() || g <= 0.0 {
            return Err(bad("g", g, "a number > 0"));
        }
        let n = a.grains.unwrap_or(0);
        // One result (56 bytes, one output line) a grain: bounded before it is allocated.
        if !(2..=MAX_BCA_GRAINS).contains(&n) {
            return Err(Failure::Input(anyhow::anyhow!(
                "--grains {n}: expected a whole number in [2, 1e7]"
            )));
        }
        let col = bca::gravity(a.b, g, n);
        if a.json {
            println!("{}", serde_json::to_string_pretty(&col).expect("json"));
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
        }
        return Ok(());
    }
    let r = match a.delta {
        Some(d) => bca::precompressed(a.b, d),
        None => bca::sonic(a.b),
    };
    if a.json {
        let v = serde_json::json!({"b": a.b, "delta": a.delta.unwrap_or(0.0), "speed": r.speed, "residence_time": r.time, "z_max": r.z_max});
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
    }
    Ok(())
}
