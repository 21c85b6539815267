//! The pulse-speed prediction from the exact solitary waves (PHYSICS.md §4) as a point of
//! the chain's work-precision plot: its error against the converged simulation, its cost
//! (the wall time of one prediction from the scene, no chain integrated).

use super::accuracy::Row;
use crate::run::chain_wave;
use crate::scene::Scene;
use std::time::Instant;

/// The `prediction` row, or None for a scene that is not a chain or has no prediction.
pub fn prediction_row(scene: &Scene, c_ref: f64) -> Option<Row> {
    let setup = scene.chain()?;
    let reps = 5;
    let t0 = Instant::now();
    let mut value = None;
    for _ in 0..reps {
        value = std::hint::black_box(chain_wave::predicted_speed(setup));
    }
    let wall_s = t0.elapsed().as_secs_f64() / reps as f64;
    let value = value?;
    Some(Row {
        method: "prediction".into(),
        dt: None,
        tolerance: None,
        quantity: "pulse_speed".into(),
        value,
        error: ((value - c_ref) / c_ref).abs(),
        error_stderr: None,
        energy_drift: None,
        max_energy_drift: None,
        balance_error: None,
        temperature_error: None,
        steps: 0,
        wall_s,
        grain_steps_per_s: None,
        unstable: None,
    })
}
