//! Replay: a recording seen through the small `FrameSource` trait (the MCAP reader plugs in
//! behind it), playback state, and the live views fed from recorded frames.

use super::live::LiveState;
use crate::run::{Frame, RunMeta, Snapshot, Status, Steer};
use crate::scene;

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
    shown: Option<usize>,
    first_energy: Option<f64>,
    /// Chain: the BCA speed of the recorded scene and the grains the pulse speed is fitted
    /// over (the scene's fit window), as in the live run.
    bca: Option<f64>,
    fit: Option<(usize, usize)>,
    /// Stretches where recording was off.
    pub gaps: Vec<Gap>,
}

impl Replay {
    pub fn new(source: Box<dyn FrameSource>) -> Result<Self, String> {
        let m = source.meta();
        let loaded = scene::from_text(&m.scene_toml, "<recorded scene>", &m.scene_name, &[])
            .map_err(|e| format!("the recorded scene does not load: {e}"))?;
        let first_energy = match (source.is_empty(), source.len()) {
            (false, _) => match source.frame(0) {
                Frame::Chain(f) => Some(f.energy),
                Frame::Gas(_) => None,
            },
            _ => None,
        };
        let gaps = gaps(&*source);
        let bca = crate::run::engines::bca_speed(&loaded.scene);
        let fit = loaded
            .scene
            .chain()
            .map(|c| c.observe.fit_window(c.chain.grains));
        let mut r = Replay {
            source,
            pos: 0,
            playing: false,
            speed: 2,
            acc: 0.0,
            view: LiveState::new(loaded),
            shown: None,
            first_energy,
            bca,
            fit,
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

    /// Rebuild the view for the current frame (only when it changed).
    pub fn refresh(&mut self) {
        if self.shown == Some(self.pos) || self.source.is_empty() {
            return;
        }
        self.shown = Some(self.pos);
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
        let k = SAMPLES.min(self.pos + 1);
        let mut track = Vec::with_capacity(k);
        for j in 0..k {
            let i = if k == 1 {
                self.pos
            } else {
                j * self.pos / (k - 1)
            };
            let st = self.status_at(i, false);
            if let Some(Frame::Chain(c)) = st.last_frame {
                track.push((c.t, c.pulse_grain as f64));
            }
            view.absorb(st);
        }
        let mut last = self.status_at(self.pos, true);
        if let Some(b) = self.bca {
            last.live.push(("bca_speed", b));
        }
        if let Some(c) = self.fit.and_then(|(lo, hi)| pulse_speed(&track, lo, hi)) {
            last.live.push(("pulse_speed", c));
            if let Some(b) = self.bca {
                last.live.push(("rel_error", ((b - c) / b).abs()));
            }
        }
        view.absorb(last);
        self.view = view;
    }

    fn status_at(&self, i: usize, with_snapshot: bool) -> Status {
        let f = self.source.frame(i);
        let live: Vec<(&'static str, f64)> = match f {
            Frame::Chain(c) => {
                let mut v = vec![
                    ("pulse_grain", c.pulse_grain as f64),
                    ("energy", c.energy),
                    ("max_velocity", c.max_velocity),
                ];
                if let Some(e0) = self.first_energy.filter(|e| *e != 0.0) {
                    v.push(("energy_drift", (c.energy - e0) / e0.abs()));
                }
                v
            }
            Frame::Gas(g) => vec![
                ("e_inj_left", g.e_inj_left),
                ("e_abs_left", g.e_abs_left),
                ("e_inj_right", g.e_inj_right),
                ("e_abs_right", g.e_abs_right),
                ("e_dis", g.e_dis),
            ],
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

/// The pulse speed from recorded frames: the least-squares slope of the pulse grain against
/// time over the samples whose pulse lies in the fit window [lo, hi) (None with fewer than
/// 8 such samples or no time spread). The live run fits arrival times per grain instead; on
/// the same window both measure the steady speed.
fn pulse_speed(track: &[(f64, f64)], lo: usize, hi: usize) -> Option<f64> {
    let pts: Vec<(f64, f64)> = track
        .iter()
        .copied()
        .filter(|&(_, g)| g >= lo as f64 && g < hi as f64)
        .collect();
    if pts.len() < 8 {
        return None;
    }
    let n = pts.len() as f64;
    let (mt, mg) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, g)| (a + t / n, b + g / n));
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), &(t, g)| {
        (a + (t - mt) * (g - mg), b + (t - mt) * (t - mt))
    });
    (sxx > 0.0).then(|| sxy / sxx)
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
