//! The tolerant read, for a file the checking pass refuses: every record the tolerant walk
//! kept is read, and a chunk that does not inflate, fails its CRC or does not decode is
//! skipped whole (its effects on the run undone) and reported with the frames it held:
//! exactly, from the frame index when that survived and agrees with the intact chunks,
//! else bounded by the intact frames around it.

use super::pass::Pass;
use super::{ChunkSpan, Parts};
use crate::record::RecordError;
use crate::record::damage::{Damage, Held};
use crate::record::index::{self, FrameChunk};
use crate::record::salvage::Scanned;
use crate::record::scan::{self, OP_CHANNEL, OP_CHUNK, OP_SCHEMA};
use rayon::prelude::*;

/// Memory for keeping the decoded frames (as the checking pass).
const CACHE_BYTES: usize = 256 << 20;
/// Chunks decompressed in parallel.
const WINDOW: usize = 16;

/// The error's text without the kind's prefix (the damage list says it is damage).
fn words(e: &RecordError) -> String {
    match e {
        RecordError::Corrupt(s) | RecordError::Decode(s) | RecordError::Format(s) => s.clone(),
        other => other.to_string(),
    }
}

pub(super) fn read_all(s: Scanned, keep: bool) -> Result<Parts, RecordError> {
    let mut pass = Pass::keeping(keep);
    // Definitions from the summary first: a damaged first chunk loses the data section's.
    for r in s
        .summary
        .iter()
        .filter(|r| matches!(r.op, OP_SCHEMA | OP_CHANNEL))
    {
        let sp = pass.savepoint();
        if pass.top_level(r).is_err() {
            pass.rollback(sp);
        }
    }
    let mut damage = s.damage;
    let mut chunks: Vec<ChunkSpan> = Vec::new();
    let mut cached = keep.then(Vec::new);
    let mut cached_bytes = 0;
    let mut found = 0;
    for window in s.recs.chunks(WINDOW) {
        let inflated: Vec<_> = window
            .par_iter()
            .map(|r| (r.op == OP_CHUNK).then(|| scan::chunk_records(r.body, r.offset)))
            .collect();
        for (rec, inner) in window.iter().zip(inflated) {
            let sp = pass.savepoint();
            let read = match &inner {
                Some(Ok(inner)) => pass.chunk(inner),
                Some(Err(e)) => Err(RecordError::corrupt(words(e))),
                None => pass.top_level(rec),
            };
            if let Err(e) = read {
                pass.rollback(sp);
                let what = match inner {
                    Some(_) => format!("chunk skipped: {}", words(&e)),
                    None => format!("record 0x{:02x} skipped: {}", rec.op, words(&e)),
                };
                damage.push(Damage::lost(rec.offset, rec.body.len() + 9, what));
                found += 1;
                continue;
            }
            if inner.is_none() {
                continue;
            }
            let (frames, kept) = pass.take_chunk();
            if let Some(mut c) = frames {
                c.offset = rec.offset as u64;
                chunks.push(ChunkSpan {
                    len: rec.body.len(),
                    frames: c,
                    only_frames: false,
                });
                cached_bytes += kept.len() * std::mem::size_of::<crate::run::Frame>();
                if cached_bytes > CACHE_BYTES {
                    cached = None;
                    pass.stop_keeping();
                }
                if let Some(c) = &mut cached {
                    c.push(kept);
                }
            }
        }
    }
    if s.data_crc_bad && found == 0 && !damage.iter().any(|d| d.lost) {
        let end = s.recs.last().map_or(0, |r| r.offset);
        damage.push(Damage::lost(
            0,
            end,
            "the data section fails its crc though every chunk passes its own: a record \
             outside the chunks (header, metadata) or a chunk's header is damaged",
        ));
    }
    let listed = usable_index(&pass, &chunks, &damage);
    if pass.index.is_some() && listed.is_none() && damage.iter().all(|d| !d.lost) {
        damage.push(Damage::note(
            0,
            0,
            "the grainline.index metadata does not match the file's chunks (rewritten by \
             another tool?): not used",
        ));
    }
    let end = pass.end.as_ref().map(|e| e.index);
    for d in damage.iter_mut().filter(|d| d.lost) {
        d.frames = held(d, listed.as_deref(), &chunks, end);
    }
    damage.sort_by_key(|d| d.offset);
    Ok(Parts {
        pass,
        chunks,
        cached,
        damage,
    })
}

/// The chunks the frame index lists, when it agrees with every intact chunk of frames
/// (each listed chunk either read as listed, or inside a skipped part).
fn usable_index(pass: &Pass, chunks: &[ChunkSpan], damage: &[Damage]) -> Option<Vec<FrameChunk>> {
    let listed = index::decode(pass.index.as_deref()?).ok()?;
    let skipped = |o: u64| {
        damage
            .iter()
            .any(|d| d.lost && d.offset <= o && o < d.offset + d.bytes)
    };
    let mut intact = chunks.iter().peekable();
    for c in &listed {
        match intact.next_if(|i| i.frames.offset == c.offset) {
            Some(i) if i.frames == *c => {}
            Some(_) => return None,
            None if skipped(c.offset) => {}
            None => return None,
        }
    }
    intact.next().is_none().then_some(listed)
}

/// The frames a skipped part held: the listed chunks inside it, or the gap between the
/// intact frames around it (`None` when there is no gap).
fn held(
    d: &Damage,
    listed: Option<&[FrameChunk]>,
    chunks: &[ChunkSpan],
    end: Option<u64>,
) -> Option<Held> {
    let inside: Vec<&FrameChunk> = listed
        .unwrap_or_default()
        .iter()
        .filter(|c| d.offset <= c.offset && c.offset < d.offset + d.bytes)
        .collect();
    if let (Some(a), Some(b)) = (inside.first(), inside.last()) {
        return Some(Held {
            first: a.first,
            last: Some(b.last),
            count: Some(inside.iter().map(|c| c.count).sum()),
            exact: true,
        });
    }
    if listed.is_some() {
        // The index lists every chunk of frames: this part held none.
        return None;
    }
    let after = chunks.partition_point(|c| c.frames.offset < d.offset);
    let first = after
        .checked_sub(1)
        .map_or(1, |p| chunks[p].frames.last + 1);
    let last = match chunks.get(after) {
        Some(next) => Some(next.frames.first.checked_sub(1)?),
        None => end,
    };
    if last.is_some_and(|l| l < first) {
        return None;
    }
    Some(Held {
        first,
        last,
        count: None,
        exact: false,
    })
}
