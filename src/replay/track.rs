//! The live numbers of a recorded run along its length: one deterministic re-simulation from
//! the start, reading `Simulation::live()` at chosen steps. It is the same function of the
//! same state the live view read while the run went on (and `replay --headless --at`
//! reads), so a replay's charts and readouts are the live ones, digit for digit.

use super::seek::{seek_with, steers_after};
use super::{Engine, ReplayError};
use crate::record::Recording;
use crate::run::Live;
use std::sync::atomic::{AtomicBool, Ordering};

/// `Simulation::live()` at one step.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackPoint {
    pub index: u64,
    pub t: f64,
    pub live: Live,
}

/// Re-simulate from step 0 and read the live numbers at each of `steps` (ascending; steps
/// past the recording's end are left out), applying the recorded changes where they
/// happened. Stops early (with what it has) when `stop` is set.
pub fn track(
    rec: &Recording,
    engine: &dyn Engine,
    steps: &[u64],
    stop: &AtomicBool,
) -> Result<Vec<TrackPoint>, ReplayError> {
    let mut sim = seek_with(rec, engine, 0)?;
    let mut steers = steers_after(rec, 0, u64::MAX).into_iter().peekable();
    let mut out = Vec::with_capacity(steps.len());
    for &want in steps {
        while sim.index() < want && !sim.finished() {
            if stop.load(Ordering::Relaxed) {
                return Ok(out);
            }
            let next_steer = steers.peek().map_or(u64::MAX, |s| s.index);
            let to = want.min(next_steer).max(sim.index() + 1);
            // Whole stretches without a change: the engine's frameless loop (same states).
            let taken = sim.advance(to - sim.index());
            while let Some(s) = steers.next_if(|s| s.index == sim.index()) {
                sim.steer(&s.change).map_err(|e| {
                    ReplayError::Diverged(format!("steer at step {}: {e}", s.index))
                })?;
            }
            if taken == 0 {
                break;
            }
        }
        if sim.index() != want {
            break;
        }
        out.push(TrackPoint {
            index: want,
            t: sim.time(),
            live: sim.live(),
        });
    }
    Ok(out)
}

/// Up to `k` steps spread evenly over the recorded frames' indices (each one a frame's).
pub fn spread(indices: &[u64], k: usize) -> Vec<u64> {
    let n = indices.len();
    if n == 0 || k == 0 {
        return Vec::new();
    }
    let k = k.min(n);
    let mut v: Vec<u64> = (0..k)
        .map(|j| indices[if k == 1 { n - 1 } else { j * (n - 1) / (k - 1) }])
        .collect();
    v.dedup();
    v
}
