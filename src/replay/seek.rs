//! Seeking: restore the latest keyframe at or before the step, then step forward,
//! applying the recorded steers where they happened.

use super::{Engine, Engines, ReplayError};
use crate::record::{Recording, SteerEntry};
use crate::run::Simulation;

/// The simulation in the state after frame `step` (and after any steer recorded there).
pub fn seek(rec: &Recording, step: u64) -> Result<Box<dyn Simulation>, ReplayError> {
    seek_with(rec, &Engines, step)
}

/// The last step a seek can reach: the furthest frame, keyframe or end the file records.
pub fn last_step(rec: &Recording) -> u64 {
    let kf = rec.keyframes.iter().map(|k| k.index).max().unwrap_or(0);
    let end = rec.end.as_ref().map_or(0, |e| e.index);
    rec.frames.last_index.max(kf).max(end)
}

/// Where a replay goes: a step (gas: event) number, or the first frame at or after a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    Step(u64),
    Time(f64),
}

/// "1234" = step/event 1234; "t=12.5" or "12.5s" = the frame at that simulated time.
pub fn parse_target(text: &str) -> Result<Target, String> {
    let s = text.trim();
    let time = s
        .strip_prefix("t=")
        .or_else(|| s.strip_suffix('s'))
        .map(str::trim);
    match time {
        Some(t) => match t.parse::<f64>() {
            Ok(t) if t.is_finite() => Ok(Target::Time(t)),
            _ => Err(format!("`{s}`: expected a time like t=12.5")),
        },
        None => s
            .parse()
            .map(Target::Step)
            .map_err(|_| format!("`{s}`: expected a step number, or t=TIME")),
    }
}

pub fn seek_with(
    rec: &Recording,
    engine: &dyn Engine,
    step: u64,
) -> Result<Box<dyn Simulation>, ReplayError> {
    let last = last_step(rec);
    if step > last {
        return Err(ReplayError::OutOfRange { step, last });
    }
    let scene = rec.scene()?;
    let (mut sim, after) = match rec.keyframe_before(step) {
        Some(k) => {
            let sim = engine
                .restore(&scene, &k.state)
                .map_err(ReplayError::Engine)?;
            if sim.index() != k.index {
                return Err(ReplayError::Diverged(format!(
                    "keyframe {} restores to step {}",
                    k.index,
                    sim.index()
                )));
            }
            (sim, (k.index, k.order))
        }
        None => (engine.build(&scene).map_err(ReplayError::Engine)?, (0, 0)),
    };
    let mut steers = steers_after(rec, after.0, after.1).into_iter().peekable();
    loop {
        while let Some(s) = steers.next_if(|s| s.index == sim.index()) {
            sim.steer(&s.change)
                .map_err(|e| ReplayError::Diverged(format!("steer at step {}: {e}", s.index)))?;
        }
        if sim.index() >= step {
            return Ok(sim);
        }
        if sim.finished() {
            return Err(ReplayError::Diverged(format!(
                "the scene ends at step {} before step {step}",
                sim.index()
            )));
        }
        sim.step();
    }
}

/// Steers recorded after the message at (`index`, `order`), in the order they happened.
pub fn steers_after(rec: &Recording, index: u64, order: u64) -> Vec<&SteerEntry> {
    let mut v: Vec<&SteerEntry> = rec
        .steers
        .iter()
        .filter(|s| s.index > index || (s.index == index && s.order > order))
        .collect();
    v.sort_by_key(|s| (s.index, s.order));
    v
}
