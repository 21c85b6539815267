//! What the exact solitary waves add to a chain run's JSON (PHYSICS.md §4): the prediction
//! from the scene alone next to the simulated pulse speed, and the simulated pulse against the
//! exact wave of the same energy.

use crate::physics::chain::ChainSim;
use crate::physics::chain::observe::speed_fit;
use crate::physics::wave::{compare, predict};
use crate::scene::ChainSetup;
use serde_json::{Map, Value, json};

/// How the prediction is made (`predict.rs`).
pub const METHOD: &str =
    "formation run in a co-moving window, then the exact solitary wave of the settled amplitude";
pub const METHOD_COLUMN: &str = "formation run in a co-moving window down the column (local δ_k)";

/// First grain of the speed fit compared with the exact wave: the pulse has formed by then.
pub const FORMED: usize = 30;

/// The pulse speed predicted from the scene alone (`predict.rs`: a formation run in a
/// co-moving window, then the exact wave of the settled amplitude), fitted over the same
/// grains as `pulse_speed`. None where no prediction could be made.
pub fn predicted_speed(setup: &ChainSetup) -> Option<f64> {
    let c = &setup.chain;
    match c.gravity {
        Some(g) => {
            let (lo, hi) = setup.observe.fit_window(c.grains);
            predict::column(c.b, g, c.grains).ok()?.speed(lo, hi)
        }
        None => {
            let (lo, hi) = setup.observe.fit_window(c.grains);
            predict::kicked_fit(c.b, c.precompression.unwrap_or(0.0), c.grains, lo, hi)
                .ok()
                .map(|p| p.speed)
        }
    }
}

/// Adds `prediction` (and `predicted_speed` in each `local_speed_table` row under gravity)
/// and, without gravity, `pulse_vs_wave` to the summary object.
pub fn add(setup: &ChainSetup, sim: &ChainSim, o: &mut Map<String, Value>) {
    let c = &setup.chain;
    let pulse_speed = o.get("pulse_speed").and_then(Value::as_f64);
    let rel = |p: f64| pulse_speed.map(|s| ((p - s) / s).abs());
    if let Some(g) = c.gravity {
        match predict::column(c.b, g, c.grains) {
            Ok(col) => {
                let (lo, hi) = setup.observe.fit_window(c.grains);
                let w = setup.observe.local_window.max(2);
                if let Some(Value::Array(rows)) = o.get_mut("local_speed_table") {
                    for r in rows.iter_mut() {
                        let centre = r.get("grain").and_then(Value::as_f64).unwrap_or(0.0);
                        let first = (centre - 0.5 * (w - 1) as f64).round().max(0.0) as usize;
                        let p = col.speed(first, first + w);
                        let s = r.get("speed").and_then(Value::as_f64);
                        r["predicted_speed"] = json!(p);
                        r["predicted_rel_error"] = json!(match (p, s) {
                            (Some(p), Some(s)) => Some(((p - s) / s).abs()),
                            _ => None,
                        });
                    }
                }
                let p = col.speed(lo, hi);
                o.insert(
                    "prediction".into(),
                    json!({"method": METHOD_COLUMN,
                           "speed": p, "rel_error": p.and_then(rel)}),
                );
            }
            Err(e) => {
                o.insert("prediction".into(), json!({"error": e.to_string()}));
            }
        }
        return;
    }
    let delta = c.precompression.unwrap_or(0.0);
    let (lo, hi) = setup.observe.fit_window(c.grains);
    let pred = match predict::kicked_fit(c.b, delta, c.grains, lo, hi) {
        Ok(p) => json!({"method": METHOD,
                        "speed": p.speed, "amplitude": p.amplitude, "rel_error": rel(p.speed),
                        "settled_at": p.settled_at, "wave_speed": p.wave_speed}),
        Err(e) => json!({"error": e.to_string()}),
    };
    o.insert("prediction".into(), pred);
    let pulse = sim.pulse_grain();
    // The exact wave of the pulse's amplitude only for a formed pulse (a weak precompressed
    // wave costs ~0.1 s, which short runs would pay for nothing).
    let found = if pulse >= FORMED {
        let (u, v) = (sim.positions(), sim.velocities());
        compare::compare(c.b, delta, &u, &v, pulse)
    } else {
        Ok(None)
    };
    let cmp = match found {
        Ok(Some(p)) => {
            let s = sim.summary();
            let last = setup.observe.fit_window(c.grains).1;
            let pts: Vec<(f64, f64)> = (FORMED..last.min(s.arrival_times.len()))
                .filter_map(|k| s.arrival_times[k].map(|t| (t, k as f64)))
                .collect();
            let formed = speed_fit(&pts);
            let mut v = serde_json::to_value(&p).expect("json");
            v["formed_from_grain"] = json!(FORMED);
            v["pulse_speed"] = json!(formed);
            v["speed_rel_diff"] = json!(formed.map(|f| ((f - p.wave_speed) / p.wave_speed).abs()));
            v
        }
        Ok(None) => {
            json!({"note": format!("the pulse (grain {pulse}) is not yet formed (grain ≥ {FORMED}) or too near the end")})
        }
        Err(e) => json!({"error": e.to_string()}),
    };
    o.insert("pulse_vs_wave".into(), cmp);
}
