//! Reading a recording back: the run's facts, keyframes, steers and end record in memory,
//! frames streamed chunk by chunk in order. A finished file with a frame index opens without
//! inflating its frame chunks (verify then inflates each once, in its parallel segments,
//! and a chunk that disagrees with the index fails there); any other file, and every
//! `open_checked`, gets the checking pass, which decodes everything up front (its chunks
//! decompressed in parallel) and can keep the decoded frames when they fit a memory budget.
//! A file either refuses (a CRC, a cut, a foreign layout) is read tolerantly instead: what
//! is intact is kept, what is not is listed in `damage()` with the frames it held.

mod frames;
mod indexed;
mod messages;
mod pass;
mod salvage;

pub use frames::Frames;

use super::damage::Damage;
use super::index::{self, FrameChunk};
use super::load::{self, BlockCrcs};
use super::salvage as walk;
use super::scan::{self, Tail};
use super::schema::SCHEMA_VERSION;
use super::{RecordError, frame_topic};
use crate::run::{Frame, RunMeta, Steer};
use serde::Serialize;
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

/// A chunk holding frames.
#[derive(Clone, Copy, Debug)]
struct ChunkSpan {
    /// Length of the chunk record's body.
    len: usize,
    /// Where it is and which frames it holds.
    frames: FrameChunk,
    /// Listed by the frame index: must hold these frames and nothing else.
    only_frames: bool,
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
    /// Opened through the frame index (frame chunks not yet inflated, checked as read).
    pub indexed: bool,
    /// What a damaged file lost (see `damage()`); empty for a clean one.
    damage: Vec<Damage>,
    /// The `grainline` metadata record's pairs, when the file has it.
    pub metadata: Option<Vec<(String, String)>>,
    /// The file's bytes; after a sparse load, without the frame chunks' bodies.
    data: Vec<u8>,
    /// Where the frame chunks' bodies are read from after a sparse load.
    file: Option<std::fs::File>,
    chunks: Vec<ChunkSpan>,
    /// The frames of each chunk, decoded while opening, when all of them fit the
    /// budget (replay then reads them without decompressing again).
    cached: Option<Vec<Vec<Frame>>>,
    frame_channels: Vec<u16>,
}

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    /// Through the frame index when the file has one.
    Indexed,
    /// The checking pass.
    Checked,
    /// The checking pass, keeping the decoded frames.
    Keep,
}

/// What reading the records found, before the run's facts are taken from it.
struct Parts {
    pass: pass::Pass,
    chunks: Vec<ChunkSpan>,
    cached: Option<Vec<Vec<Frame>>>,
    damage: Vec<Damage>,
}

/// Where the bytes of a file's data section come from, for its CRC.
enum Source {
    /// All in memory, with their block CRCs.
    Memory(BlockCrcs),
    /// Frame chunks left on disk (a sparse load).
    File(std::fs::File),
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RecordError + '_ {
    move |error| RecordError::Io {
        action: "read",
        path: path.display().to_string(),
        error,
    }
}

fn read_file(path: &Path) -> Result<(Vec<u8>, Source), RecordError> {
    let (data, crcs) = load::read(path).map_err(io_error(path))?;
    Ok((data, Source::Memory(crcs)))
}

impl Recording {
    /// Open a recording for reading its frames in order: through its frame index when it
    /// has one (frame chunks are then checked as they are read), else as `open_checked`.
    /// Unfinished files (a killed run) open; damaged ones fail.
    pub fn open(path: &Path) -> Result<Recording, RecordError> {
        if let Some((data, file)) = load::read_sparse(path).map_err(io_error(path))? {
            // Anything amiss: read it whole, so that the checks report it as they would.
            if let Ok(rec) = Self::read((data, Source::File(file)), path, Mode::Indexed)
                && rec.indexed
            {
                return Ok(rec);
            }
        }
        Self::read(read_file(path)?, path, Mode::Indexed)
    }

    /// Read and check the whole recording up front (and its frame index against it).
    pub fn open_checked(path: &Path) -> Result<Recording, RecordError> {
        Self::read(read_file(path)?, path, Mode::Checked)
    }

    /// `open_checked`, keeping the decoded frames when they fit the memory budget: for a
    /// reader that goes back and forth (the replay view) without decompressing again.
    pub fn open_keeping_frames(path: &Path) -> Result<Recording, RecordError> {
        Self::read(read_file(path)?, path, Mode::Keep)
    }

    /// `open` on bytes already read.
    pub fn from_bytes(data: Vec<u8>, path: &Path) -> Result<Recording, RecordError> {
        let crcs = BlockCrcs::of(&data);
        Self::read((data, Source::Memory(crcs)), path, Mode::Indexed)
    }

    /// `open_checked` on bytes already read.
    pub fn from_bytes_checked(data: Vec<u8>, path: &Path) -> Result<Recording, RecordError> {
        let crcs = BlockCrcs::of(&data);
        Self::read((data, Source::Memory(crcs)), path, Mode::Checked)
    }

    fn read(
        (data, source): (Vec<u8>, Source),
        path: &Path,
        mode: Mode,
    ) -> Result<Recording, RecordError> {
        let prefix_crc = |end: usize| match &source {
            Source::Memory(crcs) => Ok(crcs.prefix(&data, end)),
            Source::File(f) => load::file_crc(f, end).map_err(io_error(path)),
        };
        let sparse = matches!(source, Source::File(_));
        let (parts, tail, indexed) = match Self::strict(&data, &prefix_crc, sparse, mode) {
            Ok(p) => p,
            // A sparse load is only for clean files: the caller reads this one whole.
            Err(e) if sparse => return Err(e),
            Err(e @ RecordError::Io { .. }) => return Err(e),
            Err(_) => {
                // Keep what is intact: the tolerant walk and read, which report the rest.
                let scanned = walk::scan(&data, &prefix_crc)?;
                let tail = scanned.tail;
                (
                    self::salvage::read_all(scanned, mode == Mode::Keep)?,
                    tail,
                    false,
                )
            }
        };
        let Parts {
            mut pass,
            chunks,
            cached,
            damage,
        } = parts;
        let metadata = pass.metadata.clone();
        let (meta, schema_version) = match pass.scene.take() {
            Some(s) => s,
            None => messages::meta_from_metadata(pass.metadata.as_deref())?,
        };
        if schema_version > SCHEMA_VERSION {
            return Err(RecordError::Format(format!(
                "schema version {schema_version} is newer than this grainline reads ({SCHEMA_VERSION})"
            )));
        }
        let topic = frame_topic(&meta.kind);
        let frame_channels: Vec<u16> = pass
            .channels
            .iter()
            .filter(|(_, (t, _))| t == topic)
            .map(|(id, _)| *id)
            .collect();
        if indexed && pass.frames.count > 0 {
            // The frames were counted from the index, not message by message.
            let info = pass
                .infos
                .iter_mut()
                .find(|c| c.topic == topic)
                .ok_or_else(|| {
                    RecordError::corrupt(format!("frames indexed but no {topic} channel"))
                })?;
            info.messages += pass.frames.count;
        }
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
            indexed,
            damage,
            metadata,
            data,
            file: match source {
                Source::File(f) => Some(f),
                Source::Memory(_) => None,
            },
            chunks,
            cached,
            frame_channels,
        })
    }

    /// The strict read: every CRC must hold and every record decode; the first problem
    /// is an error (the caller then reads tolerantly).
    fn strict(
        data: &[u8],
        prefix_crc: &dyn Fn(usize) -> Result<u32, RecordError>,
        sparse: bool,
        mode: Mode,
    ) -> Result<(Parts, Tail, bool), RecordError> {
        let (recs, tail) = scan::top_level_with(data, prefix_crc)?;
        let index = (mode == Mode::Indexed && tail == Tail::Finished)
            .then(|| find_index(&recs))
            .transpose()?
            .flatten();
        let (pass, chunks, cached) = match &index {
            Some(map) => {
                let (pass, chunks) = indexed::open(&recs, map)?;
                (pass, chunks, None)
            }
            None if sparse => {
                return Err(RecordError::Format("no frame index after all".into()));
            }
            None => {
                let (pass, chunks, cached) = pass::check_all(&recs, mode == Mode::Keep)?;
                if let Some(map) = pass.index.as_deref().filter(|_| tail == Tail::Finished) {
                    let listed = index::decode(map)?;
                    if !listed.iter().eq(chunks.iter().map(|c| &c.frames)) {
                        return Err(RecordError::corrupt(
                            "the frame index does not match the chunks of frames in the file",
                        ));
                    }
                }
                (pass, chunks, cached)
            }
        };
        let parts = Parts {
            pass,
            chunks,
            cached,
            damage: Vec::new(),
        };
        Ok((parts, tail, index.is_some()))
    }

    /// Parts of the file that could not be read, or that were damaged (empty for a clean
    /// file).
    pub fn damage(&self) -> &[Damage] {
        &self.damage
    }

    /// Did reading skip anything the writer wrote (frames, keyframes, ...)?
    pub fn lost_anything(&self) -> bool {
        self.damage.iter().any(|d| d.lost)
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
        .map(|l| {
            let mut scene = l.scene;
            // Schema 1 chain frames had another clock and energy sum (see `SCHEMA_VERSION`).
            if let crate::scene::System::Chain(c) = &mut scene.system {
                c.integrator.schema1_frames = self.schema_version < 2;
                c.integrator.unfloored_contacts = self.schema_version < 3;
            }
            scene
        })
        .map_err(|e| RecordError::Format(format!("the recorded scene does not load: {e}")))
    }

    /// All frames in order.
    pub fn frames(&self) -> Frames<'_> {
        self.frames_from(0)
    }

    /// Frames with index ≥ `from`, in order, decoding only the chunks that hold them.
    pub fn frames_from(&self, from: u64) -> Frames<'_> {
        let chunk = self.chunks.partition_point(|c| c.frames.last < from);
        Frames::new(self, chunk, from)
    }

    /// The chunks holding frames, in file order (what the frame index lists, for a file
    /// written with one).
    pub fn frame_chunks(&self) -> Vec<FrameChunk> {
        self.chunks.iter().map(|c| c.frames).collect()
    }

    /// The latest keyframe at or before frame `index`.
    pub fn keyframe_before(&self, index: u64) -> Option<&KeyframeEntry> {
        self.keyframes
            .iter()
            .filter(|k| k.index <= index)
            .max_by_key(|k| (k.index, k.order))
    }
}

/// The `grainline.index` metadata record of a file, if it has one.
fn find_index(recs: &[scan::Rec]) -> Result<Option<Vec<(String, String)>>, RecordError> {
    for r in recs.iter().rev().filter(|r| r.op == scan::OP_METADATA) {
        let (name, map) = scan::metadata(r.body)?;
        if name == index::INDEX_NAME {
            return Ok(Some(map));
        }
    }
    Ok(None)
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
