//! Replay: a recording seen through the small `FrameSource` trait (the MCAP reader plugs in
//! behind it), playback state, and the live views fed from recorded frames.

use super::live::LiveState;
use crate::replay::TrackPoint;
use crate::run::{Frame, Live, RunMeta, Snapshot, Status, Steer};
use crate::scene;
use std::sync::Arc;

/// What the replay view needs from a recording.
pub trait FrameSource {
    fn meta(&self) -> &RunMeta;
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn frame(&self, i: usize) -> Frame;
    /// The full picture at frame `i` if the recording can give it (keyframe, re-simulation).
    fn snapshot_at(&self, i: usize) -> Option<Snapshot>;
    /// The engine's live numbers at frame `i` (the state re-simulated): what the live view
    /// showed at that step. `None`: the source cannot re-simulate.
    fn live_at(&self, _i: usize) -> Option<Live> {
        None
    }
    /// The live numbers along the whole run (ascending steps), once computed.
    fn track(&self) -> Option<Arc<Vec<TrackPoint>>> {
        None
    }
    /// Whether frame `i` matched a fresh re-simulation (`None` = not checked).
    fn verified(&self, i: usize) -> Option<bool>;
    /// Parameters changed during the run: (after frame index, t, change).
    fn steers(&self) -> Vec<(u64, f64, Steer)> {
        Vec::new()
    }
    /// The first frame that failed verification.
    fn first_mismatch(&self) -> Option<usize> {
        (0..self.len()).find(|&i| self.verified(i) == Some(false))
    }
    /// A re-simulation is checking the frames right now.
    fn verifying(&self) -> bool {
        false
    }
    /// Verification could not be carried out (why).
    fn verify_error(&self) -> Option<String> {
        None
    }
}

/// A stretch with no frames: recording was switched off (after frame `from`, before `to`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gap {
    pub from: (u64, f64),
    pub to: (u64, f64),
}

/// Where consecutive frames are further apart than the recording's stride.
pub fn gaps(source: &dyn FrameSource) -> Vec<Gap> {
    let every = source.meta().every.max(1);
    let mut out = Vec::new();
    for i in 1..source.len() {
        let (a, b) = (source.frame(i - 1), source.frame(i));
        if b.index() > a.index() + every {
            out.push(Gap {
                from: (a.index(), a.time()),
                to: (b.index(), b.time()),
            });
        }
    }
    out
}

/// Frames held in memory (tests; a finished run's `MemorySink`).
pub struct MemorySource {
    pub meta: RunMeta,
    pub frames: Vec<Frame>,
    pub snapshots: std::collections::BTreeMap<usize, Snapshot>,
    pub verified: Option<Vec<bool>>,
    pub steers: Vec<(u64, f64, Steer)>,
    /// The live numbers at some steps, as a re-simulation would give them.
    pub track: Option<Arc<Vec<TrackPoint>>>,
}

impl FrameSource for MemorySource {
    fn meta(&self) -> &RunMeta {
        &self.meta
    }
    fn len(&self) -> usize {
        self.frames.len()
    }
    fn frame(&self, i: usize) -> Frame {
        self.frames[i]
    }
    fn snapshot_at(&self, i: usize) -> Option<Snapshot> {
        self.snapshots.get(&i).cloned()
    }
    fn verified(&self, i: usize) -> Option<bool> {
        self.verified.as_ref().and_then(|v| v.get(i).copied())
    }
    fn steers(&self) -> Vec<(u64, f64, Steer)> {
        self.steers.clone()
    }
    fn live_at(&self, i: usize) -> Option<Live> {
        let k = self.frames.get(i)?.index();
        let t = self.track.as_ref()?;
        t.iter().find(|p| p.index == k).map(|p| p.live.clone())
    }
    fn track(&self) -> Option<Arc<Vec<TrackPoint>>> {
        self.track.clone()
    }
}

/// Playback speeds offered by `+`/`-`, in frames per second.
pub const PLAY_SPEEDS: [f64; 8] = [1.0, 10.0, 100.0, 1e3, 1e4, 1e5, 1e6, 1e7];
const SAMPLES: usize = 512;

pub struct Replay {
    pub source: Box<dyn FrameSource>,
    pub pos: usize,
    pub playing: bool,
    pub speed: usize,
    acc: f64,
    /// The live view's state, rebuilt from frames up to `pos`.
    pub view: LiveState,
    /// The frame shown, and whether the track was in when it was drawn.
    shown: Option<(usize, bool)>,
    /// Stretches where recording was off.
    pub gaps: Vec<Gap>,
}

impl Replay {
    pub fn new(source: Box<dyn FrameSource>) -> Result<Self, String> {
        let m = source.meta();
        let loaded = scene::from_text(&m.scene_toml, "<recorded scene>", &m.scene_name, &[])
            .map_err(|e| format!("the recorded scene does not load: {e}"))?;
        let gaps = gaps(&*source);
        let mut r = Replay {
            source,
            pos: 0,
            playing: false,
            speed: 2,
            acc: 0.0,
            view: LiveState::new(loaded),
            shown: None,
            gaps,
        };
        r.refresh();
        Ok(r)
    }

    pub fn last(&self) -> usize {
        self.source.len().saturating_sub(1)
    }

    pub fn step(&mut self, delta: isize) {
        self.playing = false;
        self.pos = (self.pos as isize + delta).clamp(0, self.last() as isize) as usize;
    }

    pub fn seek(&mut self, pos: usize) {
        self.pos = pos.min(self.last());
    }

    /// Advance playback by `dt` seconds of wall time.
    pub fn advance(&mut self, dt: f64) {
        if !self.playing {
            return;
        }
        self.acc += PLAY_SPEEDS[self.speed] * dt;
        let n = self.acc.floor();
        self.acc -= n;
        self.pos = (self.pos + n as usize).min(self.last());
        if self.pos == self.last() {
            self.playing = false;
        }
    }

    /// "1234" = the frame at step/event 1234; "t=12.5" or "12.5s" = the frame at that time.
    pub fn jump(&mut self, text: &str) -> Result<(), String> {
        let n = self.source.len();
        let target = match crate::replay::seek::parse_target(text)? {
            crate::replay::seek::Target::Time(t) => {
                partition(n, |i| self.source.frame(i).time() < t)
            }
            crate::replay::seek::Target::Step(k) => {
                partition(n, |i| self.source.frame(i).index() < k)
            }
        };
        self.playing = false;
        self.seek(target);
        Ok(())
    }

    /// Rebuild the view for the current frame (only when it or the track changed).
    pub fn refresh(&mut self) {
        let track = self.source.track();
        let key = (self.pos, track.is_some());
        if self.shown == Some(key) || self.source.is_empty() {
            return;
        }
        self.shown = Some(key);
        let mut view = LiveState::new(self.view.loaded.clone());
        view.replay = true;
        // Parameters and recording gaps up to the frame shown, in the order they happened.
        let now = self.source.frame(self.pos).index();
        let mut changes: Vec<(u64, String)> = Vec::new();
        for (i, t, s) in self.source.steers() {
            if i > now {
                continue;
            }
            match &s {
                Steer::WallTemperatures { t_left, t_right } => {
                    view.walls = Some((*t_left, *t_right))
                }
                Steer::Gamma(g) => view.gamma = Some(*g),
            }
            changes.push((
                i,
                format!("t = {}: {}", super::series::num(t), s.describe()),
            ));
        }
        for g in self.gaps.iter().filter(|g| g.from.0 < now) {
            changes.push((
                g.from.0,
                format!(
                    "t = {} … {}: recording off (steps {}…{} missing)",
                    super::series::num(g.from.1),
                    super::series::num(g.to.1),
                    g.from.0 + 1,
                    g.to.0 - 1
                ),
            ));
        }
        changes.sort_by_key(|c| c.0);
        view.changes = changes.into_iter().map(|c| c.1).collect();
        match &track {
            // The charts from the engine's own live numbers along the run: the live ones.
            Some(points) => {
                for p in points.iter().take_while(|p| p.index <= now) {
                    view.absorb(Status {
                        index: p.index,
                        t: p.t,
                        paused: true,
                        live: p.live.clone(),
                        ..Status::default()
                    });
                }
            }
            // Until it is in: the chain's pulse position from the frames (the same number);
            // no gas rates (a frame difference is another estimator).
            None => {
                let k = SAMPLES.min(self.pos + 1);
                for j in 0..k {
                    let i = if k == 1 {
                        self.pos
                    } else {
                        j * self.pos / (k - 1)
                    };
                    view.absorb(self.status_at(i, false));
                }
            }
        }
        let mut last = self.status_at(self.pos, true);
        if let Some(live) = self.source.live_at(self.pos) {
            last.live = live;
        }
        view.absorb(last);
        self.view = view;
    }

    /// Whether the charts are from the re-simulated run yet.
    pub fn tracked(&self) -> bool {
        self.shown.is_some_and(|s| s.1)
    }

    /// Frame `i` as a Status: the numbers a frame holds (the chain's pulse grain, energy
    /// and fastest speed; the gas' cumulative ledger for the frame shown only, so no rate
    /// is ever made from frame differences: the rates come from the engine).
    fn status_at(&self, i: usize, with_snapshot: bool) -> Status {
        let f = self.source.frame(i);
        let live: Vec<(&'static str, f64)> = match f {
            Frame::Chain(c) => vec![
                ("pulse_grain", c.pulse_grain as f64),
                ("energy", c.energy),
                ("max_velocity", c.max_velocity),
            ],
            Frame::Gas(g) if with_snapshot => vec![
                ("e_inj_left", g.e_inj_left),
                ("e_abs_left", g.e_abs_left),
                ("e_inj_right", g.e_inj_right),
                ("e_abs_right", g.e_abs_right),
                ("e_dis", g.e_dis),
            ],
            Frame::Gas(_) => Vec::new(),
        };
        let snapshot = if with_snapshot {
            self.source.snapshot_at(i).unwrap_or_default()
        } else {
            Snapshot::default()
        };
        Status {
            index: f.index(),
            t: f.time(),
            paused: !self.playing,
            live,
            snapshot,
            last_frame: Some(f),
            ..Status::default()
        }
    }
}

/// The first i in [0, n) for which `before(i)` is false (frames are in index and time order).
fn partition(n: usize, before: impl Fn(usize) -> bool) -> usize {
    let (mut lo, mut hi) = (0, n);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if before(mid) { lo = mid + 1 } else { hi = mid }
    }
    lo
}
