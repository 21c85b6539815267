//! `grainline bca --dissipation MODEL --gamma G`: the dissipative binary collision
//! approximation (sonic vacuum): each grain's predicted peak velocity, arrival time, local
//! pulse speed and pulse energy, with the two-body collision that carries it on.

use super::bca::BcaArgs;
use super::{CliResult, Failure};
use crate::physics::bca::dissipative;
use crate::physics::chain::params::DampingModel;
use crate::scene::schema::CHAIN_GAMMA_MAX;

/// Most grains of a damped BCA chain (one two-body integration a grain, ~1 ms each).
const MAX_GRAINS: usize = 100_000;

pub fn main(a: &BcaArgs, model: &str) -> CliResult {
    let model = DampingModel::parse(model).ok_or_else(|| {
        Failure::Input(anyhow::anyhow!(
            "--dissipation {model}: expected one of: viscous, kuwabara-kono"
        ))
    })?;
    let gamma = a.gamma.unwrap_or(f64::NAN);
    if !gamma.is_finite() || !(0.0..=CHAIN_GAMMA_MAX).contains(&gamma) {
        return Err(Failure::Input(anyhow::anyhow!(
            "--gamma {gamma}: expected a number in [0, {CHAIN_GAMMA_MAX:e}]"
        )));
    }
    let n = a.grains.unwrap_or(100);
    if !(2..=MAX_GRAINS).contains(&n) {
        return Err(Failure::Input(anyhow::anyhow!(
            "--grains {n}: expected a whole number in [2, 1e5]"
        )));
    }
    let v0 = a.speed.unwrap_or(1.0);
    if !v0.is_finite() || v0 <= 0.0 || v0 > 1e3 {
        return Err(Failure::Input(anyhow::anyhow!(
            "--speed {v0}: expected a number in (0, 1e3]"
        )));
    }
    let r = dissipative::chain_from(a.b, model, gamma, n, v0);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r).expect("json"));
        return Ok(());
    }
    println!(
        "dissipative binary collision approximation: B̃ = {}, {} damping, γ = {gamma}, N = {n}",
        a.b,
        model.name()
    );
    println!(
        "{:>6} {:>14} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "grain", "peak velocity", "arrival", "residence", "speed", "energy", "restitution"
    );
    // The last grain hits nothing: no residence, speed or restitution of its own.
    let or_dash = |x: Option<f64>, digits: usize| match x.filter(|x| x.is_finite()) {
        Some(x) => format!("{x:.digits$}"),
        None => "–".into(),
    };
    for g in &r.grains {
        let c = g.collision;
        println!(
            "{:>6} {:>14.9} {:>12.6} {:>12} {:>12} {:>12.5e} {:>12}",
            g.grain,
            g.velocity,
            g.arrival,
            or_dash(c.map(|c| c.residence), 8),
            or_dash(Some(g.speed), 8),
            g.energy,
            or_dash(c.map(|c| c.restitution), 9)
        );
    }
    Ok(())
}
