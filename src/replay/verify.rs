//! Verify: re-simulate the recorded scene and compare every recorded frame and keyframe
//! bit for bit. The run is cut at keyframes into segments checked in parallel: segment 0
//! starts from the scene and seed, each later one from its keyframe, and each segment must
//! reproduce the keyframe that ends it, so the chain of segments equals one straight run.

use super::{Engine, Engines, ReplayError};
use crate::record::{KeyframeEntry, Recording, SteerEntry};
use crate::run::{Frame, Simulation};
use crate::scene::Scene;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

#[derive(Clone, Debug, Default)]
pub struct VerifyOptions {
    /// One straight run from the seed, no keyframe restores (slower, no parallelism).
    pub straight: bool,
    /// Worker threads (default: rayon's, one per core).
    pub jobs: Option<usize>,
}

/// The first disagreement between the file and the re-simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mismatch {
    pub step: u64,
    pub field: String,
    pub recorded: String,
    pub simulated: String,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct VerifyReport {
    pub frames_checked: u64,
    pub keyframes_checked: u64,
    pub steers_applied: u64,
    pub segments: usize,
    pub steps_simulated: u64,
    pub last_step: u64,
    pub file_finished: bool,
    pub mismatch: Option<Mismatch>,
    pub wall_s: f64,
}

pub fn verify(rec: &Recording, opts: &VerifyOptions) -> Result<VerifyReport, ReplayError> {
    verify_with(rec, &Engines, opts)
}

#[derive(Clone, Copy)]
enum Ev<'a> {
    Key(&'a KeyframeEntry),
    Steer(&'a SteerEntry),
}

impl Ev<'_> {
    fn at(&self) -> (u64, u64) {
        match self {
            Ev::Key(k) => (k.index, k.order),
            Ev::Steer(s) => (s.index, s.order),
        }
    }
}

#[derive(Default)]
struct Seg {
    frames: u64,
    keys: u64,
    steers: u64,
    steps: u64,
    mismatch: Option<Mismatch>,
}

pub fn verify_with(
    rec: &Recording,
    engine: &dyn Engine,
    opts: &VerifyOptions,
) -> Result<VerifyReport, ReplayError> {
    let t0 = Instant::now();
    let scene = rec.scene()?;
    let mut events: Vec<Ev> = rec
        .keyframes
        .iter()
        .map(Ev::Key)
        .chain(rec.steers.iter().map(Ev::Steer))
        .collect();
    events.sort_by_key(Ev::at);
    let last = super::seek::last_step(rec);
    // Segment boundaries: positions in `events` of the keyframes a segment restores from.
    let mut starts: Vec<Option<usize>> = vec![None];
    if !opts.straight {
        let mut prev = None;
        for (i, e) in events.iter().enumerate() {
            if let Ev::Key(k) = e
                && k.index > 0
                && prev != Some(k.index)
                && k.index < last
            {
                starts.push(Some(i));
                prev = Some(k.index);
            }
        }
    }
    let first_bad = AtomicU64::new(u64::MAX);
    let run = |s: usize| -> Result<Seg, ReplayError> {
        let from = starts[s];
        let to = starts.get(s + 1).copied().flatten();
        let evs = &events[from.map_or(0, |i| i + 1)..to.map_or(events.len(), |i| i + 1)];
        let end = to.map_or(last, |i| events[i].at().0);
        let start = from.map(|i| match events[i] {
            Ev::Key(k) => k,
            Ev::Steer(_) => unreachable!("segments start at keyframes"),
        });
        segment(rec, engine, &scene, start, evs, end, &first_bad)
    };
    let segs: Vec<Result<Seg, ReplayError>> = match opts.jobs {
        Some(1) => (0..starts.len()).map(run).collect(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| ReplayError::Engine(e.to_string()))?
            .install(|| (0..starts.len()).into_par_iter().map(run).collect()),
        None => (0..starts.len()).into_par_iter().map(run).collect(),
    };
    let mut report = VerifyReport {
        segments: starts.len(),
        last_step: last,
        file_finished: rec.finished(),
        ..Default::default()
    };
    for seg in segs {
        let seg = seg?;
        report.frames_checked += seg.frames;
        report.keyframes_checked += seg.keys;
        report.steers_applied += seg.steers;
        report.steps_simulated += seg.steps;
        if let Some(m) = seg.mismatch
            && report.mismatch.as_ref().is_none_or(|r| m.step < r.step)
        {
            report.mismatch = Some(m);
        }
    }
    report.wall_s = t0.elapsed().as_secs_f64();
    Ok(report)
}

fn segment(
    rec: &Recording,
    engine: &dyn Engine,
    scene: &Scene,
    start: Option<&KeyframeEntry>,
    events: &[Ev],
    end: u64,
    first_bad: &AtomicU64,
) -> Result<Seg, ReplayError> {
    let mut seg = Seg::default();
    let mut sim: Box<dyn Simulation> = match start {
        None => engine.build(scene).map_err(ReplayError::Engine)?,
        Some(k) => {
            let sim = engine
                .restore(scene, &k.state)
                .map_err(ReplayError::Engine)?;
            if sim.index() != k.index {
                seg.mismatch = Some(mismatch(k.index, "keyframe index", k.index, sim.index()));
                return Ok(seg);
            }
            sim
        }
    };
    let from = sim.index();
    let mut frames = rec
        .frames_from(from + 1)
        .take_while(|f| f.as_ref().map_or(true, |f| f.index() <= end));
    let mut next = frames.next().transpose()?;
    let mut evs = events.iter().peekable();
    let fail = |seg: &mut Seg, m: Mismatch| {
        first_bad.fetch_min(m.step, Ordering::Relaxed);
        seg.mismatch = Some(m);
    };
    loop {
        let i = sim.index();
        while let Some(e) = evs.next_if(|e| e.at().0 == i) {
            match e {
                Ev::Key(k) => {
                    seg.keys += 1;
                    let state = sim.keyframe();
                    if state != k.state {
                        let at = state
                            .iter()
                            .zip(&k.state)
                            .position(|(a, b)| a != b)
                            .unwrap_or(state.len().min(k.state.len()));
                        let m = Mismatch {
                            step: i,
                            field: "keyframe".into(),
                            recorded: format!(
                                "{} bytes, first difference at byte {at}",
                                k.state.len()
                            ),
                            simulated: format!("{} bytes", state.len()),
                        };
                        fail(&mut seg, m);
                        return Ok(seg);
                    }
                }
                Ev::Steer(s) => {
                    seg.steers += 1;
                    sim.steer(&s.change).map_err(|e| {
                        ReplayError::Diverged(format!("steer at step {}: {e}", s.index))
                    })?;
                }
            }
        }
        if i >= end || first_bad.load(Ordering::Relaxed) < i {
            return Ok(seg);
        }
        // SIGINT / SIGTERM: stop checking (the command says the verdict is incomplete).
        if i.is_multiple_of(4096) && crate::run::interrupted() {
            return Ok(seg);
        }
        if sim.finished() {
            fail(
                &mut seg,
                mismatch(i + 1, "steps", "recorded", "the scene ends here"),
            );
            return Ok(seg);
        }
        let frame = sim.step();
        seg.steps += 1;
        match &next {
            Some(f) if f.index() == frame.index() => {
                seg.frames += 1;
                if let Some(m) = compare(f, &frame) {
                    fail(&mut seg, m);
                    return Ok(seg);
                }
                next = frames.next().transpose()?;
            }
            Some(f) if f.index() < frame.index() => {
                fail(
                    &mut seg,
                    mismatch(f.index(), "index", f.index(), "never produced"),
                );
                return Ok(seg);
            }
            _ => {}
        }
    }
}

fn mismatch(
    step: u64,
    field: &str,
    recorded: impl std::fmt::Display,
    simulated: impl std::fmt::Display,
) -> Mismatch {
    Mismatch {
        step,
        field: field.into(),
        recorded: recorded.to_string(),
        simulated: simulated.to_string(),
    }
}

/// Field by field, floats by their bits: the first that differs.
pub fn compare(rec: &Frame, sim: &Frame) -> Option<Mismatch> {
    let step = rec.index();
    let f = |name: &str, a: f64, b: f64| {
        (a.to_bits() != b.to_bits()).then(|| mismatch(step, name, a, b))
    };
    let u = |name: &str, a: u64, b: u64| (a != b).then(|| mismatch(step, name, a, b));
    let x = |name: &str, a: u64, b: u64| {
        (a != b).then(|| mismatch(step, name, format!("{a:016x}"), format!("{b:016x}")))
    };
    match (rec, sim) {
        (Frame::Chain(a), Frame::Chain(b)) => u("step", a.step, b.step)
            .or_else(|| f("t", a.t, b.t))
            .or_else(|| f("energy", a.energy, b.energy))
            .or_else(|| u("pulse_grain", a.pulse_grain as u64, b.pulse_grain as u64))
            .or_else(|| f("max_velocity", a.max_velocity, b.max_velocity))
            .or_else(|| x("digest", a.digest, b.digest)),
        (Frame::Gas(a), Frame::Gas(b)) => u("event", a.event, b.event)
            .or_else(|| f("t", a.t, b.t))
            .or_else(|| u("kind", a.kind as u64, b.kind as u64))
            .or_else(|| u("grain", a.grain as u64, b.grain as u64))
            .or_else(|| f("e_inj_left", a.e_inj_left, b.e_inj_left))
            .or_else(|| f("e_abs_left", a.e_abs_left, b.e_abs_left))
            .or_else(|| f("e_inj_right", a.e_inj_right, b.e_inj_right))
            .or_else(|| f("e_abs_right", a.e_abs_right, b.e_abs_right))
            .or_else(|| f("e_dis", a.e_dis, b.e_dis))
            .or_else(|| x("digest", a.digest, b.digest)),
        _ => Some(mismatch(step, "kind", "one kind of frame", "another")),
    }
}
