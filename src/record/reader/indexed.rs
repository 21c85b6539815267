//! Opening a finished file through its frame index: the chunks the index lists (frames
//! only) stay compressed, every other chunk (scene, keyframes, steers, end) is inflated in
//! parallel and read in file order. Frame chunks are checked later, each when it is first
//! decoded (`frames.rs`); the file's data-section CRC, checked before any of this, already
//! covers every byte of them.

use super::ChunkSpan;
use super::pass::Pass;
use crate::record::RecordError;
use crate::record::index::{self, FrameChunk};
use crate::record::scan::{self, OP_CHUNK, Rec};
use rayon::prelude::*;

/// Read the records of a file whose index lists `listed`; frame chunks are not inflated.
pub(super) fn open(
    recs: &[Rec],
    map: &[(String, String)],
) -> Result<(Pass, Vec<ChunkSpan>), RecordError> {
    let listed = index::decode(map)?;
    let mut next = listed.iter().peekable();
    let mut plan: Vec<Option<&FrameChunk>> = Vec::with_capacity(recs.len());
    for r in recs {
        let c = next.next_if(|c| c.offset == r.offset as u64);
        if c.is_some() && r.op != OP_CHUNK {
            return Err(RecordError::corrupt(format!(
                "the frame index lists the record at byte {} as a chunk",
                r.offset
            )));
        }
        plan.push(c);
    }
    if let Some(c) = next.next() {
        return Err(RecordError::corrupt(format!(
            "the frame index lists a chunk at byte {} that the file does not have",
            c.offset
        )));
    }
    let inflated: Vec<Option<Result<Vec<u8>, RecordError>>> = recs
        .par_iter()
        .zip(&plan)
        .map(|(r, p)| {
            (r.op == OP_CHUNK && p.is_none()).then(|| scan::chunk_records(r.body, r.offset))
        })
        .collect();
    let mut pass = Pass::frames_listed();
    let mut chunks = Vec::with_capacity(listed.len());
    for ((rec, listed), inner) in recs.iter().zip(plan).zip(inflated) {
        if let Some(c) = listed {
            pass.frames
                .extend((c.first, c.t_first), (c.last, c.t_last), c.count)?;
            // Message order as the checking pass counts it: the frames are messages too.
            pass.order += c.count;
            chunks.push(ChunkSpan {
                len: rec.body.len(),
                frames: *c,
                only_frames: true,
            });
        } else if let Some(inner) = inner {
            pass.chunk(&inner?)?;
        } else {
            pass.top_level(rec)?;
        }
    }
    Ok((pass, chunks))
}
