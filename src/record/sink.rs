//! The MCAP sink: one protobuf message per frame into zstd chunks, flushed on every tick
//! (≈1 s) so a SIGKILL loses at most the open chunk; every other message (scene, keyframe,
//! steer, end) in a chunk of its own, so chunks of frames can be indexed and skipped; and
//! finished on drop if the run never reached `finish` (a panic), with the end reason
//! `aborted`.

use super::schema::{self, MessageDef};
use super::write::McapWriter;
use super::{
    METADATA_NAME, RecordError, TOPIC_END, TOPIC_KEYFRAME, TOPIC_SCENE, TOPIC_STEER, frame_topic,
};
use crate::run::{EndReason, Frame, RunEnd, RunMeta, Sink, SinkError, Steer};
use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Uncompressed bytes per chunk: small enough that the open chunk a SIGKILL loses is
/// short, large enough for zstd to find the repetition between frames.
pub const CHUNK_SIZE: usize = 512 * 1024;

#[derive(Clone, Copy)]
struct Ids {
    frame: u16,
    keyframe: u16,
    steer: u16,
    scene: u16,
    end: u16,
}

pub struct McapSink {
    path: PathBuf,
    writer: Option<McapWriter>,
    ids: Ids,
    seq: u32,
    /// Index and time of the last frame, for the end message if the run never finishes.
    last: (u64, f64),
}

/// Simulated time as MCAP log time (nanoseconds), so plots and timelines show sim time.
#[inline]
pub fn log_time(t: f64) -> u64 {
    (t * 1e9) as u64
}

impl McapSink {
    pub fn create(path: &Path, meta: &RunMeta) -> Result<Self, RecordError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| RecordError::Io {
                action: "create folder",
                path: dir.display().to_string(),
                source,
            })?;
        }
        let file = File::create(path).map_err(|source| RecordError::Io {
            action: "create",
            path: path.display().to_string(),
            source,
        })?;
        let mut w = McapWriter::create(file, &format!("grainline {}", meta.version), CHUNK_SIZE)?;
        w.metadata(METADATA_NAME, &metadata_map(meta))?;
        let descriptor = schema::descriptor_set();
        let mut channel = |def: &MessageDef, topic: &str| -> u16 {
            let sid = w.schema(&schema::full_name(def), "protobuf", &descriptor);
            w.channel(sid, topic, "protobuf")
        };
        let gas = meta.kind == "gas";
        let ids = Ids {
            frame: channel(
                if gas {
                    &schema::GAS_EVENT
                } else {
                    &schema::CHAIN_STEP
                },
                frame_topic(&meta.kind),
            ),
            keyframe: channel(&schema::KEYFRAME, TOPIC_KEYFRAME),
            steer: channel(&schema::STEER, TOPIC_STEER),
            scene: channel(&schema::SCENE, TOPIC_SCENE),
            end: channel(&schema::RUN_END, TOPIC_END),
        };
        Ok(McapSink {
            path: path.to_path_buf(),
            writer: Some(w),
            ids,
            seq: 0,
            last: (0, 0.0),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn write(&mut self, channel: u16, t: f64, data: &[u8]) -> Result<(), SinkError> {
        let w = self
            .writer
            .as_mut()
            .ok_or_else(|| SinkError("recording already finished".into()))?;
        let seq = self.seq;
        self.seq = self.seq.wrapping_add(1);
        w.message_alone(channel, seq, log_time(t), data)
            .map_err(|e| SinkError(format!("{}: {e}", self.path.display())))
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

    fn close(&mut self) -> Result<(), SinkError> {
        if let Some(mut w) = self.writer.take() {
            w.finish()
                .map_err(|e| SinkError(format!("{}: {e}", self.path.display())))?;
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
        self.write_scene(meta)?;
        if let Some(state) = first {
            self.write(
                self.ids.keyframe,
                0.0,
                &schema::encode_keyframe(0, 0.0, state),
            )?;
        }
        self.tick()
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
        result.map_err(|e| SinkError(format!("{}: {e}", self.path.display())))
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
        match self.writer.as_mut() {
            Some(w) => w
                .sync()
                .map_err(|e| SinkError(format!("{}: {e}", self.path.display()))),
            None => Ok(()),
        }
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
        self.write_end(reason, &detail, end.index, end.t, end.wall_s, &summary)?;
        self.close()
    }
}

impl Drop for McapSink {
    /// A run that panicked (or a sink dropped unfinished) still leaves a finished file.
    fn drop(&mut self) {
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
