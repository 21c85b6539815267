//! A damped chain's run next to its dissipative binary collision approximation (sonic
//! vacuum): the BCA's peak velocities and arrival times, computed once per run, the live
//! numbers (dissipated energy, balance, the BCA's peak velocity at the pulse grain) and the
//! summary's comparison table.

use crate::physics::bca::dissipative::{self, DissipativeBca};
use crate::physics::chain::observe::speed_fit;
use crate::physics::chain::{ChainSim, ChainSummary};
use crate::scene::ChainSetup;

/// Grains the BCA predicts (one two-body integration, ~1 ms, a grain); longer chains get
/// the prediction for their first `MAX_GRAINS` grains.
pub const MAX_GRAINS: usize = 2000;

/// Grains (1-based) the summary's table compares at.
pub const TABLE_GRAINS: [usize; 5] = [5, 10, 20, 40, 80];

pub struct DampedBca {
    /// None: the dissipative BCA covers sonic vacuum only (precompression or gravity on).
    pub bca: Option<DissipativeBca>,
    /// Its arrivals fitted over the simulation's fit window.
    pub speed: Option<f64>,
}

impl DampedBca {
    /// Some for a damped chain (None for a conservative one); the BCA is carried as far
    /// as the first grain it reaches after `t_end` (the run's end).
    pub fn of(setup: &ChainSetup, t_end: f64) -> Option<DampedBca> {
        let c = &setup.chain;
        let d = c.dissipation?;
        let vacuum = c.precompression.is_none() && c.gravity.is_none();
        let n = c.grains.min(MAX_GRAINS);
        let bca = vacuum.then(|| dissipative::chain_until(c.b, d.model, d.gamma, n, 1.0, t_end));
        let (lo, hi) = setup.observe.fit_window(c.grains);
        let speed = bca.as_ref().and_then(|b| {
            let pts: Vec<(f64, f64)> = (lo..hi.min(b.grains.len()))
                .map(|k| (b.grains[k].arrival, k as f64))
                .collect();
            speed_fit(&pts)
        });
        Some(DampedBca { bca, speed })
    }

    pub fn live(&self, sim: &ChainSim, e: f64) -> Vec<(&'static str, f64)> {
        let e0 = sim.initial_energy();
        let dis = sim.dissipated();
        let mut out = vec![("e_dis", dis), ("balance", (e0 - e - dis) / e0)];
        if let Some(b) = &self.bca {
            let p = sim.pulse_grain();
            out.push(("bca_peak", b.grains.get(p).map_or(f64::NAN, |g| g.velocity)));
        }
        out
    }

    pub fn summary(&self, s: &ChainSummary) -> serde_json::Value {
        let Some(b) = &self.bca else {
            return serde_json::json!({"available": false,
                "why": "the dissipative BCA covers sonic vacuum (no precompression, no gravity)"});
        };
        let peaks = s.decay.as_ref().map(|d| &d.peak_velocities);
        let rel = |bca: f64, sim: Option<f64>| sim.map(|x| ((bca - x) / x).abs());
        let table: Vec<serde_json::Value> = TABLE_GRAINS
            .iter()
            .filter(|&&k| k <= b.grains.len())
            .map(|&k| {
                let g = &b.grains[k - 1];
                let sim_peak = peaks.and_then(|p| p[k - 1]);
                let sim_arr = s.arrival_times[k - 1];
                serde_json::json!({"grain": k,
                    "sim_peak_velocity": sim_peak, "bca_peak_velocity": g.velocity,
                    "peak_rel_error": rel(g.velocity, sim_peak),
                    "sim_arrival": sim_arr, "bca_arrival": g.arrival,
                    "arrival_rel_error": rel(g.arrival, sim_arr)})
            })
            .collect();
        serde_json::json!({"available": true, "model": b.model, "gamma": b.gamma,
            "grains_predicted": b.grains.len(),
            "peak_velocities": b.grains.iter().map(|g| g.velocity).collect::<Vec<_>>(),
            "arrival_times": b.grains.iter().map(|g| g.arrival).collect::<Vec<_>>(),
            "speeds": b.grains.iter().map(|g| g.speed).collect::<Vec<_>>(),
            "energies": b.grains.iter().map(|g| g.energy).collect::<Vec<_>>(),
            "table": table})
    }
}
