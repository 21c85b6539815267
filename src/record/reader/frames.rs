//! Frames streamed in order, one chunk decoded at a time (or borrowed from the frames kept
//! while opening). A chunk the frame index vouched for is checked here, when it is first
//! decoded: it must hold exactly the frames the index says, and nothing else.

use super::{ChunkSpan, Recording};
use crate::record::RecordError;
use crate::record::scan::{self, OP_MESSAGE};
use crate::record::schema;
use crate::run::Frame;
use std::borrow::Cow;

/// Streams frames chunk by chunk (memory bounded by one chunk).
pub struct Frames<'a> {
    pub(super) rec: &'a Recording,
    pub(super) chunk: usize,
    pub(super) from: u64,
    /// The current chunk's frames (borrowed from the cache, or decoded) and the next one.
    pub(super) buf: Cow<'a, [Frame]>,
    pub(super) pos: usize,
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
            match chunk_frames(self.rec, c) {
                Ok(v) => self.buf = Cow::Owned(v),
                Err(e) => {
                    self.chunk = usize::MAX;
                    return Some(Err(e));
                }
            }
        }
    }
}

/// The frames of one chunk, checked against what opening learned about it.
fn chunk_frames(rec: &Recording, c: ChunkSpan) -> Result<Vec<Frame>, RecordError> {
    let offset = c.frames.offset as usize;
    let body = rec
        .data
        .get(offset + 9..offset + 9 + c.len)
        .ok_or_else(|| RecordError::corrupt(format!("no chunk at byte {offset}")))?;
    let inner = scan::chunk_records(body, offset)?;
    let mut out = Vec::with_capacity(c.frames.count as usize);
    let stray = || {
        RecordError::corrupt(format!(
            "chunk at byte {offset} holds a record that is not a frame, \
             but the frame index lists it as frames only"
        ))
    };
    for r in scan::inner_records(&inner) {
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
    Ok(out)
}
