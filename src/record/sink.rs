//! The MCAP sink: one protobuf message per frame into zstd chunks, flushed on every tick
//! (≈1 s) so a SIGKILL loses at most the open chunk; every other message (scene, keyframe,
//! steer, end) in a chunk of its own, so chunks of frames can be indexed and skipped; and
//! finished on drop if the run never reached `finish` (a panic), with the end reason
//! `aborted`. A failed write is kept in its `RecordingHealth`, which the command line reads
//! after the run (the run then fails) and every later call answers.

use super::create::{Created, Pending, Target};
use super::schema::{self, MessageDef};
use super::write::{McapWriter, Shared};
use super::{
    METADATA_NAME, RECORDING_FAILED, RECORDING_STOPPED, RecordError, TOPIC_END, TOPIC_KEYFRAME,
    TOPIC_SCENE, TOPIC_STEER, frame_topic,
};
use crate::run::{EndReason, Frame, RunEnd, RunMeta, Sink, SinkError, Steer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};

/// Uncompressed bytes per chunk: small enough that the open chunk a SIGKILL loses is
/// short, large enough for zstd to find the repetition between frames.
pub const CHUNK_SIZE: usize = 512 * 1024;

/// The channel ids of a recording (the run's and a recovered copy's).
#[derive(Clone, Copy)]
pub(crate) struct Ids {
    pub frame: u16,
    pub keyframe: u16,
    pub steer: u16,
    pub scene: u16,
    pub end: u16,
}

impl Ids {
    /// Defines the schemas and channels of a recording of `kind` ("chain" or "gas").
    pub(crate) fn define(w: &mut McapWriter, kind: &str) -> Ids {
        let descriptor = schema::descriptor_set();
        let mut channel = |def: &MessageDef, topic: &str| -> u16 {
            let sid = w.schema(&schema::full_name(def), "protobuf", &descriptor);
            w.channel(sid, topic, "protobuf")
        };
        let frame = if kind == "gas" {
            &schema::GAS_EVENT
        } else {
            &schema::CHAIN_STEP
        };
        Ids {
            frame: channel(frame, frame_topic(kind)),
            keyframe: channel(&schema::KEYFRAME, TOPIC_KEYFRAME),
            steer: channel(&schema::STEER, TOPIC_STEER),
            scene: channel(&schema::SCENE, TOPIC_SCENE),
            end: channel(&schema::RUN_END, TOPIC_END),
        }
    }
}

/// How a recording went, readable from outside the run (the sink itself belongs to the
/// controller): the first error, and how many frames the file holds whole.
#[derive(Clone, Debug)]
pub struct RecordingHealth {
    pub path: PathBuf,
    shared: Arc<Shared>,
    error: Arc<Mutex<Option<String>>>,
    /// Free space on the recording's disk at the last check, and the level it stops at.
    space: Arc<Mutex<Option<super::space::Space>>>,
}

impl RecordingHealth {
    /// The first thing that went wrong (`None` = the recording is fine so far).
    pub fn error(&self) -> Option<String> {
        self.error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
            .or_else(|| self.shared.error())
    }

    /// Frames whole in the file (all of them once the recording is finished).
    pub fn frames(&self) -> u64 {
        self.shared.frames.load(Ordering::Relaxed)
    }

    /// The file was closed with its summary and footer (after a failure: what it holds).
    pub fn finished(&self) -> bool {
        self.shared.finished.load(Ordering::Relaxed)
    }

    /// Bytes in the file now (0 if it cannot be read).
    pub fn bytes(&self) -> u64 {
        std::fs::metadata(&self.path).map_or(0, |m| m.len())
    }

    /// Free space on its disk at the sink's last check (about once a second).
    pub fn space(&self) -> Option<super::space::Space> {
        *self.space.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// `{"path", "ok", "frames"}` plus `"error"` when it failed: the run's JSON.
    pub fn json(&self) -> serde_json::Value {
        let mut v = serde_json::json!({
            "path": self.path.display().to_string(),
            "ok": true,
            "frames": self.frames(),
        });
        if let Some(e) = self.error() {
            v["ok"] = false.into();
            v["error"] = e.into();
        }
        v
    }

    fn note(&self, e: &str) {
        self.error
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get_or_insert_with(|| e.to_string());
    }
}

pub struct McapSink {
    path: PathBuf,
    /// `--force` onto an earlier recording: renamed over it once the run has started.
    pending: Option<Pending>,
    health: RecordingHealth,
    writer: Option<McapWriter>,
    ids: Ids,
    seq: u32,
    /// Index and time of the last frame, for the end message if the run never finishes.
    last: (u64, f64),
    /// Frames since free space was last checked.
    unchecked: u64,
}

/// Simulated time as MCAP log time (nanoseconds), so plots and timelines show sim time.
#[inline]
pub fn log_time(t: f64) -> u64 {
    (t * 1e9) as u64
}

impl McapSink {
    /// A recording at `path`, which must not exist yet (its folder is made).
    pub fn create(path: &Path, meta: &RunMeta) -> Result<Self, RecordError> {
        let target = Target {
            path: Some(path.to_path_buf()),
            ..Target::default()
        };
        McapSink::open(super::create::create(&target, &meta.scene_name)?, meta)
    }

    /// A recording into a file `create::create` made.
    pub fn open(created: Created, meta: &RunMeta) -> Result<Self, RecordError> {
        let Created {
            file,
            path,
            pending,
        } = created;
        let w = McapWriter::create(file, &format!("grainline {}", meta.version), CHUNK_SIZE);
        let mut w = match w {
            Ok(w) => w,
            Err(e) => {
                pending.into_iter().for_each(Pending::abandon);
                return Err(e);
            }
        };
        if let Err(e) = w.metadata(METADATA_NAME, &metadata_map(meta)) {
            pending.into_iter().for_each(Pending::abandon);
            return Err(e);
        }
        let ids = Ids::define(&mut w, &meta.kind);
        let health = RecordingHealth {
            path: path.clone(),
            shared: w.shared(),
            error: Arc::default(),
            space: Arc::default(),
        };
        Ok(McapSink {
            path,
            pending,
            health,
            writer: Some(w),
            ids,
            seq: 0,
            last: (0, 0.0),
            unchecked: 0,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A handle on how this recording goes, for after the run.
    pub fn health(&self) -> RecordingHealth {
        self.health.clone()
    }

    /// The one shape of every error this sink reports (kept in its health).
    fn failed(&self, e: RecordError) -> SinkError {
        let e = match e {
            RecordError::Write(s) => s,
            e => e.to_string(),
        };
        let msg = format!("{RECORDING_FAILED}: {}: {e}", self.path.display());
        self.health.note(&msg);
        SinkError(msg)
    }

    fn write(&mut self, channel: u16, t: f64, data: &[u8]) -> Result<(), SinkError> {
        let w = self
            .writer
            .as_mut()
            .ok_or_else(|| SinkError("recording already finished".into()))?;
        let seq = self.seq;
        self.seq = self.seq.wrapping_add(1);
        let r = w.message_alone(channel, seq, log_time(t), data);
        r.map_err(|e| self.failed(e))
    }

    fn write_scene(&mut self, meta: &RunMeta) -> Result<(), SinkError> {
        let mut out = Vec::new();
        let mut e = super::proto::Enc::new(&mut out);
        e.string(1, &meta.scene_toml);
        e.string(2, &meta.scene_name);
        e.string(3, &meta.kind);
        e.uint(4, meta.seed);
        e.string(5, &meta.version);
        e.uint(6, schema::SCHEMA_VERSION as u64);
        e.uint(7, meta.every);
        e.uint(8, meta.keyframe_every);
        self.write(self.ids.scene, 0.0, &out)
    }

    fn write_end(
        &mut self,
        reason: &str,
        detail: &str,
        index: u64,
        t: f64,
        wall_s: f64,
        summary: &str,
    ) -> Result<(), SinkError> {
        let mut out = Vec::new();
        let mut e = super::proto::Enc::new(&mut out);
        e.string(1, reason);
        e.string(2, detail);
        e.uint(3, index);
        e.double(4, t);
        e.double(5, wall_s);
        e.string(6, summary);
        self.write(self.ids.end, t, &out)
    }

    /// Free space on the disk: noted for the screens; below the reserve the recording
    /// ends here, finished and readable, and says so (the run goes on unrecorded).
    fn check_space(&mut self) -> Result<(), SinkError> {
        self.unchecked = 0;
        let Some(space) = super::space::Space::of(&self.path) else {
            return Ok(());
        };
        *self.health.space.lock().unwrap_or_else(|p| p.into_inner()) = Some(space);
        if !space.exhausted() || self.writer.is_none() {
            return Ok(());
        }
        let (index, t) = self.last;
        let detail = format!(
            "{} free on its disk, below the reserve of {}",
            super::estimate::human(space.free as f64),
            super::estimate::human(space.reserve as f64)
        );
        let ended = self.write_end("interrupted", &detail, index, t, 0.0, "null");
        let closed = self.close();
        ended.and(closed)?;
        let msg = format!(
            "{RECORDING_STOPPED} at step {index}: {detail}; {} is finished and readable",
            self.path.display()
        );
        self.health.note(&msg);
        Err(SinkError(msg))
    }

    fn close(&mut self) -> Result<(), SinkError> {
        if let Some(mut w) = self.writer.take() {
            let r = w.finish();
            r.map_err(|e| self.failed(e))?;
        }
        Ok(())
    }
}

fn metadata_map(meta: &RunMeta) -> BTreeMap<String, String> {
    [
        ("scene_toml", meta.scene_toml.clone()),
        ("scene_name", meta.scene_name.clone()),
        ("kind", meta.kind.clone()),
        ("seed", meta.seed.to_string()),
        ("version", meta.version.clone()),
        ("schema_version", schema::SCHEMA_VERSION.to_string()),
        ("every", meta.every.to_string()),
        ("keyframe_every", meta.keyframe_every.to_string()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

impl Sink for McapSink {
    fn start(&mut self, meta: &RunMeta, first: Option<&[u8]>) -> Result<(), SinkError> {
        let started = self.write_scene(meta).and_then(|()| {
            if let Some(state) = first {
                self.write(
                    self.ids.keyframe,
                    0.0,
                    &schema::encode_keyframe(0, 0.0, state),
                )?;
            }
            self.tick()
        });
        // The new run has started cleanly: only now does it replace the old recording.
        if let Some(p) = self.pending.take() {
            match started {
                Ok(()) => p.commit(&self.path).map_err(|e| self.failed(e))?,
                Err(e) => {
                    p.abandon();
                    return Err(e);
                }
            }
        }
        started
    }

    fn frame(&mut self, frame: &Frame) -> Result<(), SinkError> {
        self.frames(std::slice::from_ref(frame))
    }

    /// Each frame is encoded straight into the open chunk.
    fn frames(&mut self, frames: &[Frame]) -> Result<(), SinkError> {
        let Some(last) = frames.last() else {
            return Ok(());
        };
        let w = self
            .writer
            .as_mut()
            .ok_or_else(|| SinkError("recording already finished".into()))?;
        let result = w.frames(
            self.ids.frame,
            self.seq,
            frames,
            |f| (f.index(), f.time(), log_time(f.time())),
            |f, b: &mut [u8; schema::FRAME_MAX]| match f {
                Frame::Chain(c) => {
                    schema::put_chain(c, b.first_chunk_mut().expect("FRAME_MAX fits"))
                }
                Frame::Gas(g) => schema::put_gas(g, b.first_chunk_mut().expect("FRAME_MAX fits")),
            },
        );
        self.seq = self.seq.wrapping_add(frames.len() as u32);
        self.last = (last.index(), last.time());
        result.map_err(|e| self.failed(e))?;
        // About every 200 kB of frames, between the ticks.
        self.unchecked += frames.len() as u64;
        if self.unchecked >= 4096 {
            self.check_space()?;
        }
        Ok(())
    }

    fn keyframe(&mut self, index: u64, t: f64, state: &[u8]) -> Result<(), SinkError> {
        self.write(
            self.ids.keyframe,
            t,
            &schema::encode_keyframe(index, t, state),
        )
    }

    fn steer(&mut self, index: u64, t: f64, change: &Steer) -> Result<(), SinkError> {
        self.write(self.ids.steer, t, &schema::encode_steer(index, t, change))
    }

    fn tick(&mut self) -> Result<(), SinkError> {
        let r = match self.writer.as_mut() {
            Some(w) => w.sync(),
            None => Ok(()),
        };
        r.map_err(|e| self.failed(e))?;
        self.check_space()
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError> {
        if self.writer.is_none() {
            return Ok(());
        }
        let (reason, detail) = match &end.reason {
            EndReason::Finished => ("finished", String::new()),
            EndReason::Interrupted => ("interrupted", String::new()),
            EndReason::Unstable(s) => ("unstable", s.clone()),
        };
        let summary = serde_json::to_string(&end.summary).unwrap_or_else(|_| "null".into());
        // After a failed write (already reported) there is no end message; the file is
        // still closed with what it holds.
        if self.health.error().is_some() {
            let _ = self.close();
            return Ok(());
        }
        let ended = self.write_end(reason, &detail, end.index, end.t, end.wall_s, &summary);
        let closed = self.close();
        ended.and(closed)
    }
}

impl Drop for McapSink {
    /// A run that panicked (or a sink dropped unfinished) still leaves a finished file.
    fn drop(&mut self) {
        // Never started: the old recording stays, the temporary file goes.
        if let Some(p) = self.pending.take() {
            if let Some(mut w) = self.writer.take() {
                let _ = w.finish();
            }
            p.abandon();
            return;
        }
        if self.writer.is_none() {
            return;
        }
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let (index, t) = self.last;
            let _ = self.write_end(
                "aborted",
                "the run stopped without finishing the recording",
                index,
                t,
                0.0,
                "null",
            );
            let _ = self.close();
        }));
    }
}
