//! Publishing a run's status for views: the latest state, and a decimated snapshot only as
//! often as keeps it cheap.

use super::Status;
use crate::run::frame::{Snapshot, VIEW_POINTS};
use crate::run::simulation::Simulation;
use crate::run::sink::RunEnd;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// When the last view snapshot was taken and what it cost.
pub(super) struct ViewCost {
    pub last: Instant,
    pub cost: Duration,
}

#[allow(clippy::too_many_arguments)]
pub(super) fn publish(
    st: &Arc<Mutex<Status>>,
    sim: &dyn Simulation,
    snapshots: Option<&mut ViewCost>,
    paused: bool,
    recording: bool,
    steps_per_s: f64,
    errors: &[String],
    end: Option<RunEnd>,
) {
    // Decimated by the engine (a status is copied again by every reader, 30 times a
    // second), and only as often as keeps it under 2 % of the simulation thread: a view of
    // the front of a 10^6-grain chain reads its 8 MB of velocities.
    let snapshot = match snapshots {
        Some(v) if v.last.elapsed() >= v.cost * 50 || end.is_some() => {
            let t0 = Instant::now();
            let snap = sim.view(VIEW_POINTS);
            (v.last, v.cost) = (Instant::now(), t0.elapsed());
            Some(snap)
        }
        Some(_) => None,
        None => Some(Snapshot::default()),
    };
    let live = sim.live();
    let mut s = st.lock().expect("status lock");
    if let Some(snapshot) = snapshot {
        s.snapshot = snapshot;
    }
    s.index = sim.index();
    s.t = sim.time();
    s.paused = paused;
    s.recording = recording;
    s.steps_per_s = steps_per_s;
    s.grain_steps_per_s = steps_per_s * sim.grains() as f64;
    s.live = live;
    s.sink_errors = errors.to_vec();
    if end.is_some() {
        s.end = end;
    }
}
