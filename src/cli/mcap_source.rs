//! A recording as the TUI's `FrameSource`: frames decoded once, full pictures by seeking
//! (nearest keyframe + re-simulation), and verification against a fresh re-simulation
//! running on a background thread while the replay is shown.

use crate::record::Recording;
use crate::replay::{self, Engines, TrackPoint};
use crate::run::{Frame, Live, RunMeta, Snapshot, Steer};
use crate::tui::FrameSource;
use std::cell::RefCell;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

/// Points of the live numbers read along the whole run for the replay's charts.
pub const TRACK_POINTS: usize = 1024;

/// The track being computed (None), computed, or why it could not be.
type TrackSlot = Arc<Mutex<Option<Result<Arc<Vec<TrackPoint>>, String>>>>;

#[derive(Debug, Default)]
struct Verdict {
    done: bool,
    /// Step of the first mismatching frame.
    mismatch: Option<u64>,
    error: Option<String>,
}

pub struct McapSource {
    rec: Arc<Recording>,
    frames: Vec<Frame>,
    verdict: Arc<Mutex<Verdict>>,
    /// The state at one frame, re-simulated: its picture and live numbers.
    cache: RefCell<Option<(usize, Snapshot, Live)>>,
    track: TrackSlot,
    stop: Arc<AtomicBool>,
}

impl Drop for McapSource {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

impl McapSource {
    pub fn open(path: &std::path::Path) -> Result<McapSource, String> {
        let rec = Recording::open(path).map_err(|e| e.to_string())?;
        let frames = rec
            .frames()
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let rec = Arc::new(rec);
        let verdict = Arc::new(Mutex::new(Verdict::default()));
        let (r, v) = (Arc::clone(&rec), Arc::clone(&verdict));
        std::thread::spawn(move || {
            let out = replay::verify::verify(&r, &replay::verify::VerifyOptions::default());
            let mut v = v.lock().expect("verdict lock");
            match out {
                Ok(report) => v.mismatch = report.mismatch.map(|m| m.step),
                Err(e) => v.error = Some(e.to_string()),
            }
            v.done = true;
        });
        // The charts: the live numbers along the run, from one re-simulation.
        let track = TrackSlot::default();
        let stop = Arc::new(AtomicBool::new(false));
        let steps = replay::track::spread(
            &frames.iter().map(|f| f.index()).collect::<Vec<_>>(),
            TRACK_POINTS,
        );
        let (r, slot, st) = (Arc::clone(&rec), Arc::clone(&track), Arc::clone(&stop));
        std::thread::spawn(move || {
            let out = replay::track(&r, &Engines, &steps, &st)
                .map(Arc::new)
                .map_err(|e| e.to_string());
            *slot.lock().expect("track lock") = Some(out);
        });
        Ok(McapSource {
            rec,
            frames,
            verdict,
            cache: RefCell::new(None),
            track,
            stop,
        })
    }

    /// Blocks until the track is computed (tests, headless checks).
    pub fn wait_track(&self) -> Result<Arc<Vec<TrackPoint>>, String> {
        loop {
            if let Some(t) = self.track.lock().expect("track lock").clone() {
                return t;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }

    /// Frame `i`'s state re-simulated (nearest keyframe + steps): picture and live numbers.
    fn state_at(&self, i: usize) -> Option<(Snapshot, Live)> {
        if let Some((j, s, l)) = &*self.cache.borrow()
            && *j == i
        {
            return Some((s.clone(), l.clone()));
        }
        let step = self.frames.get(i)?.index();
        let sim = replay::seek_with(&self.rec, &Engines, step).ok()?;
        let (snap, live) = (sim.snapshot(), sim.live());
        *self.cache.borrow_mut() = Some((i, snap.clone(), live.clone()));
        Some((snap, live))
    }
}

impl FrameSource for McapSource {
    fn meta(&self) -> &RunMeta {
        &self.rec.meta
    }
    fn len(&self) -> usize {
        self.frames.len()
    }
    fn frame(&self, i: usize) -> Frame {
        self.frames[i.min(self.frames.len().saturating_sub(1))]
    }
    fn snapshot_at(&self, i: usize) -> Option<Snapshot> {
        self.state_at(i).map(|s| s.0)
    }
    fn live_at(&self, i: usize) -> Option<Live> {
        self.state_at(i).map(|s| s.1)
    }
    fn track(&self) -> Option<Arc<Vec<TrackPoint>>> {
        self.track.lock().expect("track lock").clone()?.ok()
    }
    fn verified(&self, i: usize) -> Option<bool> {
        let v = self.verdict.lock().expect("verdict lock");
        if !v.done || v.error.is_some() {
            return None;
        }
        let step = self.frames.get(i)?.index();
        Some(v.mismatch.is_none_or(|m| step < m))
    }
    fn first_mismatch(&self) -> Option<usize> {
        let step = self.verdict.lock().expect("verdict lock").mismatch?;
        Some(self.frames.partition_point(|f| f.index() < step))
    }
    fn verifying(&self) -> bool {
        !self.verdict.lock().expect("verdict lock").done
    }
    fn verify_error(&self) -> Option<String> {
        self.verdict.lock().expect("verdict lock").error.clone()
    }
    fn steers(&self) -> Vec<(u64, f64, Steer)> {
        self.rec
            .steers
            .iter()
            .map(|s| (s.index, s.t, s.change.clone()))
            .collect()
    }
}
