//! Feeding the sinks: the steps of a batch with their frames and keyframes, each at its
//! cadence, and the helpers that hand them to every sink that takes them.

use super::{SinkRole, Slot};
use crate::run::frame::Frame;
use crate::run::simulation::Simulation;
use crate::run::sink::{Sink, SinkError};
use std::time::{Duration, Instant};

/// Where a batch's frames go.
pub(super) struct Out<'a> {
    pub slots: &'a mut [Slot],
    pub errors: &'a mut Vec<String>,
    pub recording: bool,
    pub pending: &'a mut Vec<Frame>,
}

/// A batch holds commands for at most this long (steps can grow dearer as a run goes on).
const HOLD: Duration = Duration::from_millis(20);

/// `n` steps (fewer once the run finishes or after [`HOLD`]), each frame kept when `every`
/// hits its index and handed over [`FRAME_BATCH`] at a time, a keyframe after every step
/// `kf` hits. With every step kept, the engine takes the steps in runs of up to 64 that end
/// at the next keyframe (`Simulation::step_frames`: one call into the engine per run, not
/// per step); the frames, keyframes and their order are those of the step-by-step loop.
pub(super) fn steps(
    sim: &mut dyn Simulation,
    out: &mut Out,
    (every, kf): (&mut Stride, &mut Stride),
    listening: bool,
    n: u64,
    t0: Instant,
) {
    if listening && every.every == 1 {
        let mut left = n;
        while left > 0 {
            let room = (FRAME_BATCH - out.pending.len()) as u64;
            let m = left.min(kf.to_next(sim.index())).min(room).min(64);
            let took = sim.step_frames(m, out.pending);
            left = left.saturating_sub(took);
            if out.pending.len() >= FRAME_BATCH {
                each_frames(out.slots, out.errors, out.recording, out.pending);
            }
            let i = sim.index();
            if took > 0 && kf.hit(i) {
                keyframe(sim, out, i);
            }
            if took < m || sim.finished() || t0.elapsed() > HOLD {
                break;
            }
        }
        return;
    }
    for _ in 0..n {
        let frame = sim.step();
        let i = frame.index();
        if listening && every.hit(i) {
            out.pending.push(frame);
            if out.pending.len() == FRAME_BATCH {
                each_frames(out.slots, out.errors, out.recording, out.pending);
            }
        }
        if listening && kf.hit(i) {
            keyframe(sim, out, i);
        }
        if sim.finished() {
            break;
        }
        if (i & 63) == 0 && t0.elapsed() > HOLD {
            break;
        }
    }
}

/// The frames so far, then a keyframe of the state after step `i`.
fn keyframe(sim: &dyn Simulation, out: &mut Out, i: u64) {
    each_frames(out.slots, out.errors, out.recording, out.pending);
    let (kf, t) = (sim.keyframe(), sim.time());
    each_sink_rec(out.slots, out.errors, out.recording, |s| {
        s.keyframe(i, t, &kf)
    });
}

/// Frames handed to the sinks at once (the simulation thread buffers at most this many).
pub(super) const FRAME_BATCH: usize = 256;

/// Whether any sink gets frames now.
pub(super) fn active(slots: &[Slot], recording: bool) -> bool {
    slots
        .iter()
        .any(|s| !s.failed && (recording || s.role != SinkRole::Recording))
}

/// `i % every == 0` for the (normally consecutive) indices of a run without a division per
/// step (two per step were ~5% of a recorded gas run); jumps either way resynchronise.
pub(super) struct Stride {
    every: u64,
    next: u64,
}

impl Stride {
    pub(super) fn new(every: u64) -> Stride {
        Stride {
            every: every.max(1),
            next: 0,
        }
    }

    /// Steps from index `i` to the next index this hits (≥ 1).
    pub(super) fn to_next(&self, i: u64) -> u64 {
        self.every - i % self.every
    }

    #[inline]
    pub(super) fn hit(&mut self, i: u64) -> bool {
        if i >= self.next || i.saturating_add(self.every) < self.next {
            self.next = i.next_multiple_of(self.every);
        }
        if i == self.next {
            self.next += self.every;
            true
        } else {
            false
        }
    }
}

/// Hand the buffered frames to every sink that takes them, and empty the buffer.
pub(super) fn each_frames(
    slots: &mut [Slot],
    errors: &mut Vec<String>,
    recording: bool,
    frames: &mut Vec<Frame>,
) {
    if frames.is_empty() {
        return;
    }
    for slot in slots.iter_mut() {
        if slot.failed || (!recording && slot.role == SinkRole::Recording) {
            continue;
        }
        if let Err(e) = slot.sink.frames(frames) {
            slot.failed = true;
            errors.push(format!("sink stopped: {e}"));
        }
    }
    frames.clear();
}

pub(super) fn each_sink_rec(
    slots: &mut [Slot],
    errors: &mut Vec<String>,
    recording: bool,
    f: impl FnMut(&mut dyn Sink) -> Result<(), SinkError>,
) {
    let role = if recording {
        None
    } else {
        Some(SinkRole::Stream)
    };
    each_sink(slots, errors, role, f)
}

pub(super) fn each_sink(
    slots: &mut [Slot],
    errors: &mut Vec<String>,
    only: Option<SinkRole>,
    mut f: impl FnMut(&mut dyn Sink) -> Result<(), SinkError>,
) {
    for slot in slots.iter_mut() {
        if slot.failed || only.is_some_and(|r| r != slot.role) {
            continue;
        }
        if let Err(e) = f(slot.sink.as_mut()) {
            slot.failed = true;
            errors.push(format!("sink stopped: {e}"));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Stride;

    /// Same answers as `i % every == 0`, for consecutive indices and after jumps both ways.
    #[test]
    fn stride_matches_the_modulo() {
        for every in [1, 2, 7, 10_000] {
            let mut s = Stride::new(every);
            let seq = (0..25_000u64)
                .chain(40_000..40_100)
                .chain(3..30_000)
                .chain([12]);
            for i in seq {
                assert_eq!(s.to_next(i), every - i % every);
                assert_eq!(s.hit(i), i.is_multiple_of(every), "every {every}, i {i}");
            }
        }
    }
}
