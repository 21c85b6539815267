//! The checking pass: every chunk inflated (in parallel, a window at a time), every record
//! decoded in file order, so the first problem in the file is the one reported. What it
//! learns about the run (channels, scene, keyframes, steers, end, frame span) lands in a
//! `Pass`, which the indexed open fills too, from the chunks it does inflate.

use super::messages::{decode_end, decode_scene};
use super::{ChannelInfo, ChunkSpan, FrameSpan, KeyframeEntry, RecordedEnd, SteerEntry};
use crate::record::index::FrameChunk;
use crate::record::scan::{self, OP_CHANNEL, OP_CHUNK, OP_MESSAGE, OP_METADATA, OP_SCHEMA, Rec};
use crate::record::{METADATA_NAME, RecordError, TOPIC_END, TOPIC_KEYFRAME, TOPIC_SCENE};
use crate::record::{TOPIC_CHAIN, TOPIC_GAS, TOPIC_STEER, schema};
use crate::run::{Frame, RunMeta};
use rayon::prelude::*;
use std::collections::HashMap;

/// Memory for keeping the decoded frames of an opened recording.
const CACHE_BYTES: usize = 256 << 20;
/// Chunks decompressed in parallel while opening.
const OPEN_WINDOW: usize = 16;

/// Everything learned about the run from the records read.
#[derive(Default)]
pub(super) struct Pass {
    schemas: HashMap<u16, (String, String)>,
    pub channels: HashMap<u16, (String, usize)>,
    pub infos: Vec<ChannelInfo>,
    pub scene: Option<(RunMeta, u32)>,
    pub metadata: Option<Vec<(String, String)>>,
    /// The `grainline.index` metadata, when the file has one.
    pub index: Option<Vec<(String, String)>>,
    pub keyframes: Vec<KeyframeEntry>,
    pub steers: Vec<SteerEntry>,
    pub end: Option<RecordedEnd>,
    pub frames: FrameSpan,
    pub order: u64,
    /// The frames of the chunk being read (`None` before its first frame).
    chunk: Option<FrameChunk>,
    /// Frames decoded from the current chunk, kept for the cache (`None`: not caching).
    keep: Option<Vec<Frame>>,
    /// Set by the indexed open: frames belong in the listed chunks, not in those it reads.
    frames_listed: bool,
}

/// What the checking pass found: the run, the chunks holding frames, the cached frames.
pub(super) type Checked = (Pass, Vec<ChunkSpan>, Option<Vec<Vec<Frame>>>);

/// Read every record of the file, inflating every chunk.
pub(super) fn check_all(recs: &[Rec], keep: bool) -> Result<Checked, RecordError> {
    let mut pass = Pass {
        keep: keep.then(Vec::new),
        ..Pass::default()
    };
    let mut chunks = Vec::new();
    let mut cached = keep.then(Vec::new);
    let mut cached_bytes = 0;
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
                pass.chunk(&inner)?;
                let frames = pass.keep.as_mut().map(std::mem::take).unwrap_or_default();
                if let Some(mut c) = pass.chunk.take() {
                    c.offset = rec.offset as u64;
                    chunks.push(ChunkSpan {
                        len: rec.body.len(),
                        frames: c,
                        only_frames: false,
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
            _ => {
                pass.top_level(rec)?;
                // Frames outside chunks are not streamed: not cached either.
                if let Some(k) = &mut pass.keep {
                    k.clear();
                }
            }
        }
    }
    Ok((pass, chunks, cached))
}

impl FrameSpan {
    /// Append `count` frames from `first` (at `t_first`) on, which must follow those held.
    pub(super) fn extend(
        &mut self,
        (first, t_first): (u64, f64),
        (last, t_last): (u64, f64),
        count: u64,
    ) -> Result<(), RecordError> {
        if self.count > 0 && first <= self.last_index {
            return Err(RecordError::corrupt(format!(
                "frame {first} follows frame {}",
                self.last_index
            )));
        }
        if self.count == 0 {
            (self.first_index, self.t_first) = (first, t_first);
        }
        (self.last_index, self.t_last) = (last, t_last);
        self.count += count;
        Ok(())
    }
}

/// What a chunk may change in a `Pass`, to undo it when the chunk turns out unreadable
/// part-way (the tolerant read skips such a chunk whole).
pub(super) struct Savepoint {
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, (String, usize)>,
    infos: Vec<u64>,
    scene: Option<(RunMeta, u32)>,
    metadata: Option<Vec<(String, String)>>,
    index: Option<Vec<(String, String)>>,
    keyframes: usize,
    steers: usize,
    end: Option<RecordedEnd>,
    frames: FrameSpan,
    order: u64,
    keep: Option<usize>,
}

impl Pass {
    /// A pass for the tolerant read (keeping decoded frames or not).
    pub fn keeping(keep: bool) -> Self {
        Pass {
            keep: keep.then(Vec::new),
            ..Pass::default()
        }
    }

    /// The frames of the chunk just read (its offset still to be set), and the decoded
    /// frames kept for the cache.
    pub fn take_chunk(&mut self) -> (Option<FrameChunk>, Vec<Frame>) {
        let kept = self.keep.as_mut().map(std::mem::take).unwrap_or_default();
        (self.chunk.take(), kept)
    }

    /// Stop keeping decoded frames (they no longer fit the budget).
    pub fn stop_keeping(&mut self) {
        self.keep = None;
    }

    pub fn savepoint(&self) -> Savepoint {
        Savepoint {
            schemas: self.schemas.clone(),
            channels: self.channels.clone(),
            infos: self.infos.iter().map(|c| c.messages).collect(),
            scene: self.scene.clone(),
            metadata: self.metadata.clone(),
            index: self.index.clone(),
            keyframes: self.keyframes.len(),
            steers: self.steers.len(),
            end: self.end.clone(),
            frames: self.frames,
            order: self.order,
            keep: self.keep.as_ref().map(Vec::len),
        }
    }

    pub fn rollback(&mut self, s: Savepoint) {
        self.infos.truncate(s.infos.len());
        for (c, n) in self.infos.iter_mut().zip(s.infos) {
            c.messages = n;
        }
        (self.schemas, self.channels) = (s.schemas, s.channels);
        (self.scene, self.metadata, self.index, self.end) = (s.scene, s.metadata, s.index, s.end);
        self.keyframes.truncate(s.keyframes);
        self.steers.truncate(s.steers);
        (self.frames, self.order, self.chunk) = (s.frames, s.order, None);
        if let (Some(k), Some(n)) = (&mut self.keep, s.keep) {
            k.truncate(n);
        }
    }

    /// A pass for the indexed open: frames are only allowed in the listed chunks.
    pub fn frames_listed() -> Self {
        Pass {
            frames_listed: true,
            ..Pass::default()
        }
    }

    /// A record outside chunks.
    pub fn top_level(&mut self, rec: &Rec) -> Result<(), RecordError> {
        match rec.op {
            OP_METADATA => {
                let (name, map) = scan::metadata(rec.body)?;
                if name == METADATA_NAME {
                    self.metadata = Some(map);
                } else if name == crate::record::index::INDEX_NAME {
                    self.index = Some(map);
                }
            }
            op @ (OP_SCHEMA | OP_CHANNEL | OP_MESSAGE) => self.record(op, rec.body)?,
            _ => {}
        }
        Ok(())
    }

    /// The records of an inflated chunk.
    pub fn chunk(&mut self, inner: &[u8]) -> Result<(), RecordError> {
        for r in scan::inner_records(inner) {
            let (op, body) = r?;
            self.record(op, body)?;
        }
        Ok(())
    }

    pub fn record(&mut self, op: u8, body: &[u8]) -> Result<(), RecordError> {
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
            TOPIC_CHAIN | TOPIC_GAS => {
                if self.frames_listed {
                    return Err(RecordError::corrupt(
                        "a frame outside the chunks the frame index lists",
                    ));
                }
                let kind = if topic == TOPIC_GAS { "gas" } else { "chain" };
                let f = schema::decode_frame(kind, payload)?;
                self.frames
                    .extend((f.index(), f.time()), (f.index(), f.time()), 1)?;
                match &mut self.chunk {
                    Some(c) => c.push(f.index(), f.time()),
                    None => self.chunk = Some(FrameChunk::starting(f.index(), f.time())),
                }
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
