//! What the diluteness costs at the thesis' scale: the event-driven engine, the soft engine at
//! the thesis' t0 and at a dilute one (t0/τ_free ≈ 0.02), on `gas-m-3-6` (N = L = 1000, model
//! M, γ = 1e-4, walls 3 | 6), one run each on one core; optionally the C event-driven peer
//! (`shared/peers/gas_event.c`, compiled) on 2e6 collisions of the same gas, timed from outside.

use crate::physics::gas::GasSim;
use crate::physics::gas::params::GasEngine;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

pub const SCENE: &str = "gas-m-3-6";
/// The dilute contact duration (t0/τ_free ≈ 0.02 at density 1, T ≈ 3-6).
pub const DILUTE_T0: f64 = 0.0111;
const STEPS_PER_CONTACT: f64 = 20.0;
const PEER_COLLISIONS: u64 = 2_000_000;

#[derive(Clone, Debug, Serialize)]
pub struct SpeedRow {
    pub what: String,
    /// Simulated time (None for the peer, which stops at a collision count).
    pub sim_time: Option<f64>,
    pub collisions: u64,
    pub wall_s: f64,
    pub collisions_per_s: f64,
    pub wall_per_time: Option<f64>,
}

fn engine_row(what: &str, engine: GasEngine, t0: Option<f64>, t: f64) -> Result<SpeedRow, String> {
    let loaded = crate::scene::load(SCENE, &[]).map_err(|e| e.to_string())?;
    let setup = loaded.scene.gas().ok_or("not a gas scene")?;
    let mut g = setup.gas.clone();
    g.engine = engine;
    g.t0 = t0;
    g.dt = g.contact_time() / STEPS_PER_CONTACT;
    let start = Instant::now();
    let mut sim = GasSim::new(&g, &setup.observe, 1, Some(t));
    for k in 1..=20 {
        if crate::run::interrupted() {
            return Err("interrupted".into());
        }
        sim.run_until(Some(t * k as f64 / 20.0), None);
    }
    let wall = start.elapsed().as_secs_f64();
    let c = sim.collisions();
    Ok(SpeedRow {
        what: what.into(),
        sim_time: Some(t),
        collisions: c,
        wall_s: wall,
        collisions_per_s: c as f64 / wall,
        wall_per_time: Some(wall / t),
    })
}

fn peer_row(peer: &Path) -> Result<SpeedRow, String> {
    let start = Instant::now();
    let out = std::process::Command::new(peer)
        .args(["1000", &PEER_COLLISIONS.to_string(), "--seed", "1"])
        .output()
        .map_err(|e| format!("cannot run the peer {}: {e}", peer.display()))?;
    let wall = start.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(format!(
            "the peer {} failed ({}): {}",
            peer.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(SpeedRow {
        what: format!("C peer (event), {PEER_COLLISIONS} collisions"),
        sim_time: None,
        collisions: PEER_COLLISIONS,
        wall_s: wall,
        collisions_per_s: PEER_COLLISIONS as f64 / wall,
        wall_per_time: None,
    })
}

/// The rows: event (t = 2000), soft at t0 = 2.22 (t = 400), soft at DILUTE_T0 (t = 8), peer.
pub fn measure(peer: Option<&Path>) -> Result<Vec<SpeedRow>, String> {
    let mut rows = vec![
        engine_row("event-driven, t = 2000", GasEngine::Event, None, 2000.0)?,
        engine_row(
            "soft, t0 = 2.22 (thesis), t = 400",
            GasEngine::Soft,
            None,
            400.0,
        )?,
        engine_row(
            &format!("soft, t0 = {DILUTE_T0} (dilute), t = 8"),
            GasEngine::Soft,
            Some(DILUTE_T0),
            8.0,
        )?,
    ];
    if let Some(p) = peer {
        rows.push(peer_row(p)?);
    }
    Ok(rows)
}
