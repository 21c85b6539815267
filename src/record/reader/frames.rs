//! Frames streamed in order, one chunk decoded at a time (or borrowed from the frames kept
//! while opening). A chunk the frame index vouched for is checked here, when it is first
//! decoded: it must hold exactly the frames the index says, and nothing else.

use super::{ChunkSpan, Recording};
use crate::record::RecordError;
use crate::record::scan::{self, OP_MESSAGE};
use crate::record::schema;
use crate::run::Frame;
use std::borrow::Cow;
use std::cell::RefCell;

/// A thread's buffers for decoding chunks: the zstd context, the inflated records, the
/// decoded frames. Verify runs many short streams per thread (one per segment); they reuse
/// these instead of faulting in fresh pages for every chunk.
#[derive(Default)]
pub(super) struct Scratch {
    z: Option<zstd::bulk::Decompressor<'static>>,
    compressed: Vec<u8>,
    records: Vec<u8>,
    frames: Vec<Frame>,
}

thread_local! {
    static SCRATCH: RefCell<Option<Scratch>> = const { RefCell::new(None) };
}

impl Scratch {
    /// This thread's buffers (fresh ones if another stream of this thread holds them).
    pub(super) fn take() -> Scratch {
        SCRATCH.with(|s| s.borrow_mut().take()).unwrap_or_default()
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
    scratch: Scratch,
}

impl<'a> Frames<'a> {
    /// Frames with index ≥ `from`, from the `chunk`-th chunk of frames on.
    pub(super) fn new(rec: &'a Recording, chunk: usize, from: u64) -> Self {
        let mut scratch = Scratch::take();
        let mut frames = std::mem::take(&mut scratch.frames);
        frames.clear();
        Frames {
            rec,
            chunk,
            from,
            buf: Cow::Owned(frames),
            pos: 0,
            scratch,
        }
    }
}

impl Drop for Frames<'_> {
    fn drop(&mut self) {
        let mut scratch = std::mem::take(&mut self.scratch);
        if let Cow::Owned(v) = std::mem::take(&mut self.buf) {
            scratch.frames = v;
        }
        let _ = SCRATCH.try_with(|s| *s.borrow_mut() = Some(scratch));
    }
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
            let mut out = match std::mem::take(&mut self.buf) {
                Cow::Owned(v) => v,
                Cow::Borrowed(_) => std::mem::take(&mut self.scratch.frames),
            };
            match chunk_frames(self.rec, c, &mut self.scratch, &mut out) {
                Ok(()) => self.buf = Cow::Owned(out),
                Err(e) => {
                    self.chunk = usize::MAX;
                    return Some(Err(e));
                }
            }
        }
    }
}

/// The frames of one chunk, checked against what opening learned about it.
fn chunk_frames(
    rec: &Recording,
    c: ChunkSpan,
    scratch: &mut Scratch,
    out: &mut Vec<Frame>,
) -> Result<(), RecordError> {
    let offset = c.frames.offset as usize;
    let body = match &rec.file {
        Some(file) => {
            use std::os::unix::fs::FileExt;
            let buf = &mut scratch.compressed;
            buf.resize(c.len, 0);
            file.read_exact_at(buf, offset as u64 + 9)
                .map_err(|e| RecordError::Io {
                    action: "read",
                    path: rec.path.display().to_string(),
                    error: e,
                })?;
            &scratch.compressed[..]
        }
        None => rec
            .data
            .get(offset + 9..offset + 9 + c.len)
            .ok_or_else(|| RecordError::corrupt(format!("no chunk at byte {offset}")))?,
    };
    let z = match &mut scratch.z {
        Some(z) => z,
        None => scratch.z.insert(
            zstd::bulk::Decompressor::new()
                .map_err(|e| RecordError::corrupt(format!("cannot start zstd: {e}")))?,
        ),
    };
    scan::inflate_chunk(body, offset, &mut scratch.records, z)?;
    let inner = &scratch.records;
    out.clear();
    out.reserve(c.frames.count as usize);
    let stray = || {
        RecordError::corrupt(format!(
            "chunk at byte {offset} holds a record that is not a frame, \
             but the frame index lists it as frames only"
        ))
    };
    for r in scan::inner_records(inner) {
        let (op, body) = r?;
        if op != OP_MESSAGE {
            if c.only_frames {
                return Err(stray());
            }
            continue;
        }
        let (ch, _, payload) = scan::message(body)?;
        if rec.frame_channels.contains(&ch) {
            out.push(schema::decode_frame(&rec.meta.kind, payload)?);
        } else if c.only_frames {
            return Err(stray());
        }
    }
    let (first, last) = (out.first(), out.last());
    let held = (
        out.len() as u64,
        first.map(|f| (f.index(), f.time().to_bits())),
        last.map(|f| (f.index(), f.time().to_bits())),
    );
    let f = &c.frames;
    let said = (
        f.count,
        Some((f.first, f.t_first.to_bits())),
        Some((f.last, f.t_last.to_bits())),
    );
    if held != said {
        return Err(RecordError::corrupt(format!(
            "chunk at byte {offset} holds {} frames ({}..={}), not the {} frames {}..={} \
             it was indexed with",
            held.0,
            held.1.map_or(0, |x| x.0),
            held.2.map_or(0, |x| x.0),
            f.count,
            f.first,
            f.last
        )));
    }
    if out.windows(2).any(|w| w[1].index() <= w[0].index()) {
        return Err(RecordError::corrupt(format!(
            "chunk at byte {offset} holds frames out of order"
        )));
    }
    Ok(())
}
