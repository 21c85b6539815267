//! A recording as the TUI's `FrameSource`: frames decoded once, full pictures by seeking
//! (nearest keyframe + re-simulation), and verification against a fresh re-simulation
//! running on a background thread while the replay is shown.

use crate::record::Recording;
use crate::replay::{self, Engines};
use crate::run::{Frame, RunMeta, Snapshot, Steer};
use crate::tui::FrameSource;
use std::cell::RefCell;
use std::sync::{Arc, Mutex};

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
    cache: RefCell<Option<(usize, Snapshot)>>,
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
        Ok(McapSource {
            rec,
            frames,
            verdict,
            cache: RefCell::new(None),
        })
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
        if let Some((j, s)) = &*self.cache.borrow()
            && *j == i
        {
            return Some(s.clone());
        }
        let step = self.frames.get(i)?.index();
        let sim = replay::seek_with(&self.rec, &Engines, step).ok()?;
        let snap = sim.snapshot();
        *self.cache.borrow_mut() = Some((i, snap.clone()));
        Some(snap)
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
