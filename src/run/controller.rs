//! The RunController: owns a Simulation, steps it, applies Commands between batches, feeds
//! Sinks with frames and keyframes at their cadence, and publishes a Status for views.
//! It never waits on a view: the UI reads the latest Status when it draws.

use super::frame::{Frame, Live, Snapshot};
use super::simulation::{Simulation, Steer};
use super::sink::{EndReason, RunEnd, RunMeta, Sink};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

mod feed;
mod publish;

use feed::{FRAME_BATCH, Stride, active, each_frames, each_sink, each_sink_rec};
use publish::{ViewCost, publish};

/// What a view can ask of a running simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Pause,
    Resume,
    /// Advance this many steps, then stay paused.
    Step(u64),
    /// Cap the speed at this many steps per second (`None` = as fast as possible).
    Rate(Option<f64>),
    /// Hold simulated time to this much per wall second (`None` = as fast as possible).
    Pace(Option<f64>),
    Steer(Steer),
    /// Switch the recording sinks on or off.
    Record(bool),
    Stop,
}

/// The latest state of a run, for views.
#[derive(Clone, Debug, Default)]
pub struct Status {
    pub index: u64,
    pub t: f64,
    pub paused: bool,
    pub recording: bool,
    pub steps_per_s: f64,
    pub grain_steps_per_s: f64,
    pub live: Live,
    pub snapshot: Snapshot,
    pub last_frame: Option<Frame>,
    pub end: Option<RunEnd>,
    /// Problems a sink reported (shown, never fatal to the run).
    pub sink_errors: Vec<String>,
}

/// Whether a sink is a recording (switchable with `Command::Record`) or always on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SinkRole {
    Recording,
    Stream,
}

struct Slot {
    sink: Box<dyn Sink>,
    role: SinkRole,
    failed: bool,
}

pub struct Controller {
    sim: Box<dyn Simulation>,
    slots: Vec<Slot>,
    meta: RunMeta,
    /// Set by signal handlers or the UI: stop at the next step boundary.
    pub stop: Arc<AtomicBool>,
    guard_every: u64,
    status_every: Duration,
    /// Put a view's `Snapshot` (at most `VIEW_POINTS` grains: `Simulation::view`) into every
    /// published status (views need it; progress lines don't).
    pub status_snapshots: bool,
}

impl Controller {
    pub fn new(sim: Box<dyn Simulation>, meta: RunMeta) -> Self {
        Controller {
            sim,
            slots: Vec::new(),
            meta,
            stop: Arc::new(AtomicBool::new(false)),
            guard_every: 256,
            status_every: Duration::from_millis(33),
            status_snapshots: true,
        }
    }

    pub fn add_sink(&mut self, sink: Box<dyn Sink>, role: SinkRole) {
        self.slots.push(Slot {
            sink,
            role,
            failed: false,
        });
    }

    /// Run to the end (or until stopped). `commands` and `status` connect a view.
    pub fn run(
        mut self,
        commands: Option<Receiver<Command>>,
        status: Option<Arc<Mutex<Status>>>,
    ) -> RunEnd {
        let start = Instant::now();
        let mut errors = Vec::new();
        let mut recording = true;
        // What views are told: a run without recording sinks (--no-record) is not recording.
        let records = self.slots.iter().any(|s| s.role == SinkRole::Recording);
        let first = if self.slots.is_empty() {
            Vec::new()
        } else {
            self.sim.keyframe()
        };
        for slot in &mut self.slots {
            if let Err(e) = slot.sink.start(&self.meta, Some(&first)) {
                slot.failed = true;
                errors.push(format!("sink failed to start: {e}"));
            }
        }
        let mut every = Stride::new(self.meta.every);
        let mut kf_every = Stride::new(self.meta.keyframe_every);
        let mut paused = false;
        let mut rate: Option<f64> = None;
        let mut pacer = super::pace::Pacer::new(self.sim.time());
        let mut pending_steps: u64 = 0;
        let mut batch: u64 = 64;
        let mut last_guard = self.sim.index();
        let mut last_status = Instant::now() - self.status_every;
        let mut last_tick = Instant::now();
        let mut rate_mark = (Instant::now(), self.sim.index());
        let snap_every: Option<Duration> = self
            .slots
            .iter()
            .filter_map(|s| s.sink.snapshot_every())
            .min();
        let mut last_snap = Instant::now() - snap_every.unwrap_or_default();
        let mut speed = (0.0, Instant::now(), self.sim.index());
        let mut views = self.status_snapshots.then(|| ViewCost {
            last: Instant::now() - Duration::from_secs(1),
            cost: Duration::ZERO,
        });
        let progress = |sim: &dyn Simulation| sim.progress().map(|p| p.0);
        let mut phases = super::phases::Phases::new(
            start,
            self.sim.index(),
            progress(&*self.sim).unwrap_or(0.0),
        );
        // Nobody takes frames (no sink): let the engine run its own loop. Views (headless
        // progress lines, the TUI) need no frames: the status is published between batches,
        // from the state, and commands are applied between batches on either path. (With a
        // sink that is only switched off the frames go on, so the digest chain stays whole.)
        let frameless = self.slots.is_empty();
        let mut pending: Vec<Frame> = Vec::with_capacity(FRAME_BATCH);
        let mut reason = None;
        while reason.is_none() {
            if self.stop.load(Ordering::Relaxed) || super::interrupted() {
                reason = Some(EndReason::Interrupted);
                break;
            }
            if self.sim.finished() {
                reason = Some(EndReason::Finished);
                break;
            }
            // Commands and status between batches.
            if let Some(rx) = &commands {
                loop {
                    let cmd = if paused && pending_steps == 0 {
                        match rx.recv_timeout(Duration::from_millis(30)) {
                            Ok(c) => Some(c),
                            Err(RecvTimeoutError::Timeout) => None,
                            Err(RecvTimeoutError::Disconnected) => Some(Command::Stop),
                        }
                    } else {
                        rx.try_recv().ok()
                    };
                    let Some(cmd) = cmd else { break };
                    match cmd {
                        Command::Pause => paused = true,
                        Command::Resume => {
                            paused = false;
                            pending_steps = 0;
                            // A pause is not caught up afterwards.
                            pacer.restart(self.sim.time());
                            rate_mark = (Instant::now(), self.sim.index());
                        }
                        Command::Step(n) => {
                            paused = true;
                            pending_steps += n;
                        }
                        Command::Rate(r) => {
                            rate = r.filter(|r| *r > 0.0);
                            rate_mark = (Instant::now(), self.sim.index());
                        }
                        Command::Pace(p) => pacer.set(p, self.sim.time()),
                        Command::Steer(change) => match self.sim.steer(&change) {
                            Ok(()) => {
                                let (i, t) = (self.sim.index(), self.sim.time());
                                each_sink(&mut self.slots, &mut errors, None, |s| {
                                    s.steer(i, t, &change)
                                });
                            }
                            Err(e) => {
                                errors.push(format!("cannot change {}: {e}", change.describe()))
                            }
                        },
                        Command::Record(on) if on != recording => {
                            recording = on;
                            if on {
                                // A keyframe lets verify and replay resume after the gap.
                                let (i, t, kf) =
                                    (self.sim.index(), self.sim.time(), self.sim.keyframe());
                                for slot in &mut self.slots {
                                    slot.failed &= slot.role != SinkRole::Recording;
                                }
                                each_sink(
                                    &mut self.slots,
                                    &mut errors,
                                    Some(SinkRole::Recording),
                                    |s| s.keyframe(i, t, &kf),
                                );
                            }
                        }
                        Command::Record(_) => {}
                        Command::Stop => {
                            self.stop.store(true, Ordering::Relaxed);
                        }
                    }
                    if self.stop.load(Ordering::Relaxed) {
                        break;
                    }
                }
                if self.stop.load(Ordering::Relaxed) {
                    continue;
                }
            }
            if let Some(st) = &status
                && last_status.elapsed() >= self.status_every
            {
                let now = Instant::now();
                let dt = now.duration_since(speed.1).as_secs_f64();
                if dt > 0.25 {
                    speed = (
                        (self.sim.index() - speed.2) as f64 / dt,
                        now,
                        self.sim.index(),
                    );
                }
                publish(
                    st,
                    &*self.sim,
                    views.as_mut(),
                    paused && pending_steps == 0,
                    recording && records,
                    speed.0,
                    &errors,
                    None,
                );
                last_status = now;
            }
            if paused && pending_steps == 0 {
                continue;
            }
            let mut n = if pending_steps > 0 {
                pending_steps.min(batch)
            } else {
                batch
            };
            if let Some(r) = rate {
                let allowed = (rate_mark.0.elapsed().as_secs_f64() * r) as u64 + rate_mark.1;
                let idx = self.sim.index();
                if idx >= allowed {
                    std::thread::sleep(Duration::from_millis(5));
                    continue;
                }
                n = n.min(allowed - idx);
            }
            let (t_before, i_before) = (self.sim.time(), self.sim.index());
            if pending_steps == 0 {
                match pacer.gate(t_before) {
                    super::pace::Gate::Wait(d) => {
                        std::thread::sleep(d);
                        continue;
                    }
                    super::pace::Gate::Steps(k) => n = n.min(k),
                }
            }
            let t0 = Instant::now();
            // Nobody listening: no frames to hand over, no keyframes to serialise.
            let listening = active(&self.slots, recording);
            if frameless {
                self.sim.advance(n);
            } else {
                let mut out = feed::Out {
                    slots: &mut self.slots,
                    errors: &mut errors,
                    recording,
                    pending: &mut pending,
                };
                let strides = (&mut every, &mut kf_every);
                feed::steps(&mut *self.sim, &mut out, strides, listening, n, t0);
            }
            each_frames(&mut self.slots, &mut errors, recording, &mut pending);
            pacer.observed(self.sim.index() - i_before, self.sim.time() - t_before);
            phases.observe(progress(&*self.sim), self.sim.index());
            pending_steps = pending_steps.saturating_sub(n);
            let el = t0.elapsed();
            if el < Duration::from_millis(2) && batch < 1 << 16 {
                batch *= 2;
            } else if el > Duration::from_millis(10) && batch > 1 {
                batch /= 2;
            }
            if self.sim.index() - last_guard >= self.guard_every || self.sim.finished() {
                last_guard = self.sim.index();
                if let Err(e) = self.sim.guard() {
                    reason = Some(EndReason::Unstable(e.0));
                }
            }
            if let Some(every) = snap_every
                && last_snap.elapsed() >= every
            {
                last_snap = Instant::now();
                let (snap, live) = (self.sim.snapshot(), self.sim.live());
                for slot in self
                    .slots
                    .iter_mut()
                    .filter(|s| !s.failed && s.sink.snapshot_every().is_some())
                {
                    if let Err(e) = slot.sink.snapshot(&snap, &live) {
                        slot.failed = true;
                        errors.push(format!("sink stopped: {e}"));
                    }
                }
            }
            if last_tick.elapsed() >= Duration::from_secs(1) {
                last_tick = Instant::now();
                each_sink_rec(&mut self.slots, &mut errors, recording, |s| s.tick());
            }
        }
        let reason = reason.expect("loop ends with a reason");
        let (i, t) = (self.sim.index(), self.sim.time());
        if !matches!(reason, EndReason::Unstable(_)) && active(&self.slots, recording) {
            let kf = self.sim.keyframe();
            each_sink_rec(&mut self.slots, &mut errors, recording, |s| {
                s.keyframe(i, t, &kf)
            });
        }
        phases.observe(progress(&*self.sim), i);
        let mut summary = self.sim.summary();
        if let (Some(o), Some((_, of))) = (summary.as_object_mut(), self.sim.progress())
            && let Some(p) = phases.json(of)
        {
            o.insert("phases".into(), p);
        }
        let end = RunEnd {
            reason,
            index: i,
            t,
            wall_s: start.elapsed().as_secs_f64(),
            summary,
        };
        // Finishing is never skipped: a switched-off recording still closes its file.
        for slot in &mut self.slots {
            if let Err(e) = slot.sink.finish(&end) {
                errors.push(format!("sink failed to finish: {e}"));
            }
        }
        if let Some(st) = &status {
            publish(
                st,
                &*self.sim,
                views.as_mut(),
                true,
                recording && records,
                0.0,
                &errors,
                Some(end.clone()),
            );
        }
        for e in &errors {
            eprintln!("warning: {e}");
        }
        end
    }
}
