//! Where frames go: the Sink trait (MCAP file, Rerun stream, memory) and the memory sink.

use super::frame::Frame;
use super::simulation::Steer;

/// Facts about a run that every recording carries.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunMeta {
    /// The fully resolved scene as TOML (re-parses to the same scene).
    pub scene_toml: String,
    pub scene_name: String,
    pub kind: String,
    pub seed: u64,
    pub version: String,
    /// Record every k-th frame.
    pub every: u64,
    pub keyframe_every: u64,
}

impl RunMeta {
    /// The facts every recording of this scene carries.
    pub fn for_scene(scene: &crate::scene::Scene) -> RunMeta {
        RunMeta {
            scene_toml: crate::scene::emit::to_toml(scene),
            scene_name: scene.name.clone(),
            kind: scene.kind().to_string(),
            seed: scene.run.seed,
            version: env!("CARGO_PKG_VERSION").to_string(),
            every: scene.record.every,
            keyframe_every: scene.record.keyframe_every,
        }
    }
}

/// Why a run ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndReason {
    Finished,
    /// Ctrl-C, SIGTERM, or a stop from the TUI.
    Interrupted,
    Unstable(String),
}

#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RunEnd {
    pub reason: EndReason,
    pub index: u64,
    pub t: f64,
    pub wall_s: f64,
    pub summary: serde_json::Value,
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct SinkError(pub String);

impl From<std::io::Error> for SinkError {
    fn from(e: std::io::Error) -> Self {
        SinkError(e.to_string())
    }
}

/// A consumer of a run's frames. Called on the simulation thread: keep `frame` cheap.
pub trait Sink: Send {
    fn start(&mut self, meta: &RunMeta, first: Option<&[u8]>) -> Result<(), SinkError>;
    fn frame(&mut self, frame: &Frame) -> Result<(), SinkError>;
    /// Consecutive frames in order (the controller hands them over in batches).
    fn frames(&mut self, frames: &[Frame]) -> Result<(), SinkError> {
        frames.iter().try_for_each(|f| self.frame(f))
    }
    /// A full-state keyframe after frame `index`.
    fn keyframe(&mut self, index: u64, t: f64, state: &[u8]) -> Result<(), SinkError>;
    /// A parameter changed after frame `index`.
    fn steer(&mut self, index: u64, t: f64, change: &Steer) -> Result<(), SinkError>;
    /// How often (wall time) this sink wants a full `Snapshot` of the system; `None` = never.
    fn snapshot_every(&self) -> Option<std::time::Duration> {
        None
    }
    /// A picture of the whole system plus the live numbers, at `snapshot_every`.
    fn snapshot(
        &mut self,
        _snap: &super::frame::Snapshot,
        _live: &super::frame::Live,
    ) -> Result<(), SinkError> {
        Ok(())
    }
    /// Called about once a second of wall time: flush what is buffered.
    fn tick(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError>;
}

/// Keeps everything in memory (tests, replay comparisons).
#[derive(Debug, Default)]
pub struct MemorySink {
    pub meta: Option<RunMeta>,
    pub frames: Vec<Frame>,
    pub keyframes: Vec<(u64, f64, Vec<u8>)>,
    pub steers: Vec<(u64, f64, Steer)>,
    pub end: Option<RunEnd>,
}

impl Sink for MemorySink {
    fn start(&mut self, meta: &RunMeta, first: Option<&[u8]>) -> Result<(), SinkError> {
        self.meta = Some(meta.clone());
        if let Some(state) = first {
            self.keyframes.push((0, 0.0, state.to_vec()));
        }
        Ok(())
    }
    fn frame(&mut self, frame: &Frame) -> Result<(), SinkError> {
        self.frames.push(*frame);
        Ok(())
    }
    fn frames(&mut self, frames: &[Frame]) -> Result<(), SinkError> {
        self.frames.extend_from_slice(frames);
        Ok(())
    }
    fn keyframe(&mut self, index: u64, t: f64, state: &[u8]) -> Result<(), SinkError> {
        self.keyframes.push((index, t, state.to_vec()));
        Ok(())
    }
    fn steer(&mut self, index: u64, t: f64, change: &Steer) -> Result<(), SinkError> {
        self.steers.push((index, t, change.clone()));
        Ok(())
    }
    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError> {
        self.end = Some(end.clone());
        Ok(())
    }
}

/// Lets a caller keep a handle on a sink the controller owns.
impl<S: Sink> Sink for std::sync::Arc<std::sync::Mutex<S>> {
    fn start(&mut self, meta: &RunMeta, first: Option<&[u8]>) -> Result<(), SinkError> {
        self.lock().expect("sink lock").start(meta, first)
    }
    fn frame(&mut self, frame: &Frame) -> Result<(), SinkError> {
        self.lock().expect("sink lock").frame(frame)
    }
    fn frames(&mut self, frames: &[Frame]) -> Result<(), SinkError> {
        self.lock().expect("sink lock").frames(frames)
    }
    fn keyframe(&mut self, index: u64, t: f64, state: &[u8]) -> Result<(), SinkError> {
        self.lock().expect("sink lock").keyframe(index, t, state)
    }
    fn steer(&mut self, index: u64, t: f64, change: &Steer) -> Result<(), SinkError> {
        self.lock().expect("sink lock").steer(index, t, change)
    }
    fn tick(&mut self) -> Result<(), SinkError> {
        self.lock().expect("sink lock").tick()
    }
    fn snapshot_every(&self) -> Option<std::time::Duration> {
        self.lock().expect("sink lock").snapshot_every()
    }
    fn snapshot(
        &mut self,
        snap: &super::frame::Snapshot,
        live: &super::frame::Live,
    ) -> Result<(), SinkError> {
        self.lock().expect("sink lock").snapshot(snap, live)
    }
    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError> {
        self.lock().expect("sink lock").finish(end)
    }
}
