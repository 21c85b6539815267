//! Reading a recording back: the run's facts, keyframes, steers and end record in memory,
//! frames streamed chunk by chunk in order. Opening checks the whole file (its chunks
//! decompressed in parallel), so a reader command fails up front (exit 2) instead of halfway
//! through; the frames it decoded are kept when they fit a memory budget.

use super::proto::Dec;
use super::scan::{self, OP_CHANNEL, OP_CHUNK, OP_MESSAGE, OP_METADATA, OP_SCHEMA, Tail};
use super::schema::{self, SCHEMA_VERSION};
use super::{
    METADATA_NAME, RecordError, TOPIC_END, TOPIC_KEYFRAME, TOPIC_SCENE, TOPIC_STEER, frame_topic,
};
use crate::run::{Frame, RunMeta, Steer};
use rayon::prelude::*;
use serde::Serialize;
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub struct KeyframeEntry {
    /// The state after frame `index`.
    pub index: u64,
    pub t: f64,
    /// Position among all messages of the file (orders keyframes and steers at one index).
    pub order: u64,
    pub state: Vec<u8>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SteerEntry {
    /// Applied after frame `index`, before the next step.
    pub index: u64,
    pub t: f64,
    pub order: u64,
    pub change: Steer,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelInfo {
    pub topic: String,
    pub schema: String,
    pub encoding: String,
    pub messages: u64,
}

/// The `/run/end` record: `reason` is finished, interrupted, unstable or aborted (a panic).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordedEnd {
    pub reason: String,
    pub detail: String,
    pub index: u64,
    pub t: f64,
    pub wall_s: f64,
    pub summary: serde_json::Value,
}

/// Which frames the file holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FrameSpan {
    pub count: u64,
    pub first_index: u64,
    pub last_index: u64,
    pub t_first: f64,
    pub t_last: f64,
}

#[derive(Clone, Copy, Debug)]
struct ChunkSpan {
    offset: usize,
    len: usize,
    last_index: u64,
}

pub struct Recording {
    pub path: PathBuf,
    pub meta: RunMeta,
    pub schema_version: u32,
    pub tail: Tail,
    pub end: Option<RecordedEnd>,
    pub keyframes: Vec<KeyframeEntry>,
    pub steers: Vec<SteerEntry>,
    pub channels: Vec<ChannelInfo>,
    pub frames: FrameSpan,
    pub bytes: u64,
    data: Vec<u8>,
    chunks: Vec<ChunkSpan>,
    /// The frames of each chunk, decoded while opening, when all of them fit
    /// `CACHE_BYTES` (verify and replay then read them without decompressing again).
    cached: Option<Vec<Vec<Frame>>>,
    frame_channels: Vec<u16>,
}

/// Memory for keeping the decoded frames of an opened recording.
const CACHE_BYTES: usize = 256 << 20;
/// Chunks decompressed in parallel while opening.
const OPEN_WINDOW: usize = 16;

/// Everything learned in the one pass over the file.
#[derive(Default)]
struct Pass {
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, (String, usize)>,
    infos: Vec<ChannelInfo>,
    scene: Option<(RunMeta, u32)>,
    metadata: Option<Vec<(String, String)>>,
    keyframes: Vec<KeyframeEntry>,
    steers: Vec<SteerEntry>,
    end: Option<RecordedEnd>,
    frames: FrameSpan,
    order: u64,
    /// Frames decoded from the current chunk, kept for the cache (`None`: not caching).
    keep: Option<Vec<Frame>>,
}

impl Recording {
    /// Read and check a recording. Unfinished files (a killed run) open; damaged ones fail.
    pub fn open(path: &Path) -> Result<Recording, RecordError> {
        let data = std::fs::read(path).map_err(|source| RecordError::Io {
            action: "read",
            path: path.display().to_string(),
            source,
        })?;
        Self::from_bytes(data, path)
    }

    /// `open`, keeping the decoded frames when they fit the memory budget: for readers of
    /// every frame (verify, replay), which then do not decompress the file a second time.
    pub fn open_keeping_frames(path: &Path) -> Result<Recording, RecordError> {
        let data = std::fs::read(path).map_err(|source| RecordError::Io {
            action: "read",
            path: path.display().to_string(),
            source,
        })?;
        Self::read(data, path, true)
    }

    pub fn from_bytes(data: Vec<u8>, path: &Path) -> Result<Recording, RecordError> {
        Self::read(data, path, false)
    }

    fn read(data: Vec<u8>, path: &Path, keep: bool) -> Result<Recording, RecordError> {
        let mut pass = Pass {
            keep: keep.then(Vec::new),
            ..Pass::default()
        };
        let mut chunks = Vec::new();
        let mut cached = keep.then(Vec::new);
        let mut cached_bytes = 0;
        let (recs, tail) = scan::top_level(&data)?;
        // Chunks decompress in parallel, a window at a time; records are read in file order,
        // so the first problem in the file is the one reported.
        let mut inflated = Vec::new().into_iter();
        for (i, rec) in recs.iter().enumerate() {
            if i % OPEN_WINDOW == 0 {
                let window = &recs[i..recs.len().min(i + OPEN_WINDOW)];
                inflated = window
                    .par_iter()
                    .map(|r| (r.op == OP_CHUNK).then(|| scan::chunk_records(r.body, r.offset)))
                    .collect::<Vec<_>>()
                    .into_iter();
            }
            let inner = inflated.next().flatten();
            match rec.op {
                OP_CHUNK => {
                    let inner = inner.expect("chunks are inflated")?;
                    if let Some(k) = &mut pass.keep {
                        k.reserve(inner.len() / 64);
                    }
                    let before = pass.frames.count;
                    for r in scan::inner_records(&inner) {
                        let (op, body) = r?;
                        pass.record(op, body)?;
                    }
                    let frames = pass.keep.as_mut().map(std::mem::take).unwrap_or_default();
                    if pass.frames.count > before {
                        chunks.push(ChunkSpan {
                            offset: rec.offset,
                            len: rec.body.len(),
                            last_index: pass.frames.last_index,
                        });
                        cached_bytes += frames.len() * std::mem::size_of::<Frame>();
                        if cached_bytes > CACHE_BYTES {
                            (cached, pass.keep) = (None, None);
                        }
                        if let Some(c) = &mut cached {
                            c.push(frames);
                        }
                    }
                }
                OP_METADATA => {
                    let (name, map) = scan::metadata(rec.body)?;
                    if name == METADATA_NAME {
                        pass.metadata = Some(map);
                    }
                }
                op @ (OP_SCHEMA | OP_CHANNEL | OP_MESSAGE) => {
                    pass.record(op, rec.body)?;
                    // Frames outside chunks are not streamed: not cached either.
                    if let Some(k) = &mut pass.keep {
                        k.clear();
                    }
                }
                _ => {}
            }
        }
        let (meta, schema_version) = match pass.scene.take() {
            Some(s) => s,
            None => meta_from_metadata(pass.metadata.as_deref())?,
        };
        if schema_version > SCHEMA_VERSION {
            return Err(RecordError::Format(format!(
                "schema version {schema_version} is newer than this grainline reads ({SCHEMA_VERSION})"
            )));
        }
        let topic = frame_topic(&meta.kind);
        let frame_channels = pass
            .channels
            .iter()
            .filter(|(_, (t, _))| t == topic)
            .map(|(id, _)| *id)
            .collect();
        Ok(Recording {
            path: path.to_path_buf(),
            meta,
            schema_version,
            tail,
            end: pass.end,
            keyframes: pass.keyframes,
            steers: pass.steers,
            channels: pass.infos,
            frames: pass.frames,
            bytes: data.len() as u64,
            data,
            chunks,
            cached,
            frame_channels,
        })
    }

    /// Did the writer finish the file (footer written)? False after a SIGKILL.
    pub fn finished(&self) -> bool {
        self.tail == Tail::Finished
    }

    /// The recorded scene, re-validated.
    pub fn scene(&self) -> Result<crate::scene::Scene, RecordError> {
        crate::scene::from_text(
            &self.meta.scene_toml,
            "<recorded scene>",
            &self.meta.scene_name,
            &[],
        )
        .map(|l| l.scene)
        .map_err(|e| RecordError::Format(format!("the recorded scene does not load: {e}")))
    }

    /// All frames in order.
    pub fn frames(&self) -> Frames<'_> {
        self.frames_from(0)
    }

    /// Frames with index ≥ `from`, in order, decoding only the chunks that hold them.
    pub fn frames_from(&self, from: u64) -> Frames<'_> {
        let chunk = self.chunks.partition_point(|c| c.last_index < from);
        Frames {
            rec: self,
            chunk,
            from,
            buf: Cow::Owned(Vec::new()),
            pos: 0,
        }
    }

    /// The latest keyframe at or before frame `index`.
    pub fn keyframe_before(&self, index: u64) -> Option<&KeyframeEntry> {
        self.keyframes
            .iter()
            .filter(|k| k.index <= index)
            .max_by_key(|k| (k.index, k.order))
    }

    fn chunk_frames(&self, c: ChunkSpan) -> Result<Vec<Frame>, RecordError> {
        let body = &self.data[c.offset + 9..c.offset + 9 + c.len];
        let inner = scan::chunk_records(body, c.offset)?;
        let mut out = Vec::with_capacity(inner.len() / 64);
        for r in scan::inner_records(&inner) {
            let (op, body) = r?;
            if op != OP_MESSAGE {
                continue;
            }
            let (ch, _, payload) = scan::message(body)?;
            if self.frame_channels.contains(&ch) {
                out.push(schema::decode_frame(&self.meta.kind, payload)?);
            }
        }
        Ok(out)
    }
}

impl std::fmt::Debug for Recording {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recording")
            .field("path", &self.path)
            .field("tail", &self.tail)
            .field("frames", &self.frames)
            .field("keyframes", &self.keyframes.len())
            .field("bytes", &self.bytes)
            .finish_non_exhaustive()
    }
}

/// Streams frames chunk by chunk (memory bounded by one chunk).
pub struct Frames<'a> {
    rec: &'a Recording,
    chunk: usize,
    from: u64,
    /// The current chunk's frames (borrowed from the cache, or decoded) and the next one.
    buf: Cow<'a, [Frame]>,
    pos: usize,
}

impl Iterator for Frames<'_> {
    type Item = Result<Frame, RecordError>;
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(&f) = self.buf.get(self.pos) {
                self.pos += 1;
                if f.index() >= self.from {
                    return Some(Ok(f));
                }
                continue;
            }
            let c = *self.rec.chunks.get(self.chunk)?;
            self.chunk += 1;
            self.pos = 0;
            if let Some(frames) = self.rec.cached.as_ref().and_then(|v| v.get(self.chunk - 1)) {
                self.buf = Cow::Borrowed(frames);
                continue;
            }
            match self.rec.chunk_frames(c) {
                Ok(v) => self.buf = Cow::Owned(v),
                Err(e) => {
                    self.chunk = usize::MAX;
                    return Some(Err(e));
                }
            }
        }
    }
}

impl Pass {
    fn record(&mut self, op: u8, body: &[u8]) -> Result<(), RecordError> {
        match op {
            OP_SCHEMA => {
                let s = scan::schema(body)?;
                self.schemas
                    .insert(s.id, (s.name.to_string(), s.encoding.to_string()));
            }
            OP_CHANNEL => {
                let c = scan::channel(body)?;
                if self.channels.get(&c.id).is_some_and(|(t, _)| t != c.topic) {
                    return Err(RecordError::corrupt(format!(
                        "channel {} is defined twice",
                        c.id
                    )));
                }
                if !self.channels.contains_key(&c.id) {
                    let (schema, _) = self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                    self.infos.push(ChannelInfo {
                        topic: c.topic.to_string(),
                        schema,
                        encoding: c.encoding.to_string(),
                        messages: 0,
                    });
                    self.channels
                        .insert(c.id, (c.topic.to_string(), self.infos.len() - 1));
                }
            }
            OP_MESSAGE => self.message(body)?,
            _ => {}
        }
        Ok(())
    }

    fn message(&mut self, body: &[u8]) -> Result<(), RecordError> {
        let (ch, _, payload) = scan::message(body)?;
        let Some((topic, info)) = self.channels.get(&ch) else {
            return Err(RecordError::corrupt(format!(
                "message on undefined channel {ch}"
            )));
        };
        self.infos[*info].messages += 1;
        let order = self.order;
        self.order += 1;
        match topic.as_str() {
            super::TOPIC_CHAIN | super::TOPIC_GAS => {
                let f = schema::decode_frame(
                    if topic == super::TOPIC_GAS {
                        "gas"
                    } else {
                        "chain"
                    },
                    payload,
                )?;
                let s = &mut self.frames;
                if s.count > 0 && f.index() <= s.last_index {
                    return Err(RecordError::corrupt(format!(
                        "frame {} follows frame {}",
                        f.index(),
                        s.last_index
                    )));
                }
                if s.count == 0 {
                    (s.first_index, s.t_first) = (f.index(), f.time());
                }
                (s.last_index, s.t_last) = (f.index(), f.time());
                s.count += 1;
                if let Some(k) = &mut self.keep {
                    k.push(f);
                }
            }
            TOPIC_KEYFRAME => {
                let (index, t, state) = schema::decode_keyframe(payload)?;
                self.keyframes.push(KeyframeEntry {
                    index,
                    t,
                    order,
                    state,
                });
            }
            TOPIC_STEER => {
                let (index, t, change) = schema::decode_steer(payload)?;
                self.steers.push(SteerEntry {
                    index,
                    t,
                    order,
                    change,
                });
            }
            TOPIC_SCENE => self.scene = Some(decode_scene(payload)?),
            TOPIC_END => self.end = Some(decode_end(payload)?),
            _ => {}
        }
        Ok(())
    }
}

fn decode_scene(b: &[u8]) -> Result<(RunMeta, u32), RecordError> {
    let mut m = RunMeta {
        scene_toml: String::new(),
        scene_name: String::new(),
        kind: String::new(),
        seed: 0,
        version: String::new(),
        every: 1,
        keyframe_every: 1,
    };
    let mut version = 0;
    let mut d = Dec::new(b);
    while let Some((n, v)) = d.field()? {
        match n {
            1 => m.scene_toml = v.as_str("scene_toml")?.to_string(),
            2 => m.scene_name = v.as_str("scene_name")?.to_string(),
            3 => m.kind = v.as_str("kind")?.to_string(),
            4 => m.seed = v.as_u64("seed")?,
            5 => m.version = v.as_str("version")?.to_string(),
            6 => version = u32::try_from(v.as_u64("schema_version")?).unwrap_or(u32::MAX),
            7 => m.every = v.as_u64("every")?,
            8 => m.keyframe_every = v.as_u64("keyframe_every")?,
            _ => {}
        }
    }
    Ok((m, version))
}

fn decode_end(b: &[u8]) -> Result<RecordedEnd, RecordError> {
    let mut e = RecordedEnd {
        reason: String::new(),
        detail: String::new(),
        index: 0,
        t: 0.0,
        wall_s: 0.0,
        summary: serde_json::Value::Null,
    };
    let mut d = Dec::new(b);
    while let Some((n, v)) = d.field()? {
        match n {
            1 => e.reason = v.as_str("reason")?.to_string(),
            2 => e.detail = v.as_str("detail")?.to_string(),
            3 => e.index = v.as_u64("index")?,
            4 => e.t = v.as_f64("t")?,
            5 => e.wall_s = v.as_f64("wall_s")?,
            6 => {
                e.summary = serde_json::from_str(v.as_str("summary_json")?)
                    .unwrap_or(serde_json::Value::Null)
            }
            _ => {}
        }
    }
    Ok(e)
}

fn meta_from_metadata(map: Option<&[(String, String)]>) -> Result<(RunMeta, u32), RecordError> {
    let map = map.ok_or_else(|| {
        RecordError::Format("no /run/scene message and no grainline metadata".into())
    })?;
    let get = |k: &str| {
        map.iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    let num = |k: &str| {
        get(k)
            .parse::<u64>()
            .map_err(|_| RecordError::Format(format!("metadata `{k}` is not a number")))
    };
    let meta = RunMeta {
        scene_toml: get("scene_toml"),
        scene_name: get("scene_name"),
        kind: get("kind"),
        seed: num("seed")?,
        version: get("version"),
        every: num("every")?,
        keyframe_every: num("keyframe_every")?,
    };
    Ok((meta, num("schema_version")? as u32))
}
