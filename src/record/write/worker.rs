//! The writer thread: compresses each chunk (zstd, at the level `pace` picks), writes it
//! with a placeholder length patched once it is whole, and at the end writes the frame-chunk
//! index, Data End, the summary and the footer. When a write fails (disk full, I/O error)
//! it cuts the file back to its last whole record, says so through `Shared`, drops what
//! comes after and, at the end, still tries to finish the file with what it holds.

use super::{Job, Shared, metadata_record, put_str, record};
use crate::record::index::{self, FrameChunk};
use crate::record::pace::{self, Pace};
use crate::record::scan::{MAGIC, OP_CHANNEL, OP_CHUNK, OP_DATA_END, OP_FOOTER, OP_SCHEMA};
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::os::unix::fs::FileExt;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, Sender};
use std::time::Instant;

const OP_CHUNK_INDEX: u8 = 0x08;
const OP_STATISTICS: u8 = 0x0B;
const OP_METADATA_INDEX: u8 = 0x0D;
const OP_SUMMARY_OFFSET: u8 = 0x0E;

struct ChunkIndex {
    start: u64,
    end: u64,
    offset: u64,
    length: u64,
    compressed: u64,
    uncompressed: u64,
}

/// What the file holds so far: enough to write its index and summary at any point.
struct Written {
    pos: u64,
    crc: crc32fast::Hasher,
    chunks: Vec<ChunkIndex>,
    metas: Vec<(u64, u64, String)>,
    frame_chunks: Vec<FrameChunk>,
    /// Messages per channel in the chunks that reached the file.
    counts: Vec<u64>,
}

fn put(
    mut out: &File,
    bytes: &[u8],
    pos: &mut u64,
    crc: Option<&mut crc32fast::Hasher>,
) -> Result<(), String> {
    out.write_all(bytes)
        .map_err(|e| format!("write failed: {e}"))?;
    if let Some(c) = crc {
        c.update(bytes);
    }
    *pos += bytes.len() as u64;
    Ok(())
}

pub(super) fn worker(
    file: File,
    rx: Receiver<Job>,
    back: Sender<Vec<u8>>,
    mut pace: Pace,
    shared: Arc<Shared>,
) -> Result<(), String> {
    let mut w = Written {
        pos: 0,
        crc: crc32fast::Hasher::new(),
        chunks: Vec::new(),
        metas: Vec::new(),
        frame_chunks: Vec::new(),
        counts: Vec::new(),
    };
    let mut level = pace::LADDER[0];
    let mut z = zstd::bulk::Compressor::new(level).map_err(|e| format!("zstd: {e}"))?;
    // The chunk record being written (reused: no fresh pages per chunk).
    let mut b: Vec<u8> = Vec::new();
    // The first write that failed: everything after it is dropped.
    let mut failed: Option<String> = None;
    for job in rx {
        let mark = w.pos;
        let result = match job {
            Job::Sync(ack) => {
                let _ = ack.send(());
                Ok(())
            }
            Job::Chunk { records, .. } if failed.is_some() => {
                let _ = back.send(records);
                Ok(())
            }
            Job::Raw(..) if failed.is_some() => Ok(()),
            Job::Raw(bytes, name) => {
                let r = put(&file, &bytes, &mut w.pos, Some(&mut w.crc));
                if let (Ok(()), Some(name)) = (&r, name) {
                    w.metas.push((mark, bytes.len() as u64, name));
                }
                r
            }
            Job::Chunk {
                records: buffer,
                len,
                start,
                end,
                frames,
                counts,
            } => {
                let records = &buffer[..len];
                let next = pace.level(records.len());
                let began = Instant::now();
                if next != level {
                    z.set_compression_level(next)
                        .map_err(|e| format!("zstd: {e}"))?;
                    level = next;
                }
                // The chunk record in one reused buffer, compressed in place after its header.
                b.clear();
                b.push(OP_CHUNK);
                b.extend_from_slice(&u64::MAX.to_le_bytes());
                b.extend_from_slice(&start.to_le_bytes());
                b.extend_from_slice(&end.to_le_bytes());
                b.extend_from_slice(&(records.len() as u64).to_le_bytes());
                b.extend_from_slice(&crc32fast::hash(records).to_le_bytes());
                put_str(&mut b, "zstd");
                b.extend_from_slice(&0u64.to_le_bytes());
                let head = b.len();
                b.reserve(zstd::zstd_safe::compress_bound(records.len()));
                let mut into = std::io::Cursor::new(&mut b);
                into.set_position(head as u64);
                let n = z
                    .compress_to_buffer(records, &mut into)
                    .map_err(|e| format!("zstd: {e}"))?;
                b[head - 8..head].copy_from_slice(&(n as u64).to_le_bytes());
                pace.compressed(records.len());
                let compressed = Instant::now();
                let uncompressed = records.len() as u64;
                // The buffer goes back for reuse; a finished writer simply drops it.
                let _ = back.send(buffer);
                let len = (b.len() - 9) as u64;
                let offset = w.pos;
                let mut pos = w.pos;
                // Patch the real length in only once the whole chunk is in the file.
                let r = put(&file, &b, &mut pos, None).and_then(|()| {
                    file.write_all_at(&len.to_le_bytes(), offset + 1)
                        .map_err(|e| format!("write failed: {e}"))
                });
                if r.is_ok() {
                    w.pos = pos;
                    pace.took(
                        compressed.duration_since(began).as_secs_f64(),
                        compressed.elapsed().as_secs_f64(),
                    );
                    b[1..9].copy_from_slice(&len.to_le_bytes());
                    w.crc.update(&b);
                    if let Some(mut f) = frames {
                        f.offset = offset;
                        shared.frames.fetch_add(f.count, Ordering::Relaxed);
                        w.frame_chunks.push(f);
                    }
                    w.counts = counts;
                    w.chunks.push(ChunkIndex {
                        start,
                        end,
                        offset,
                        length: b.len() as u64,
                        compressed: n as u64,
                        uncompressed,
                    });
                }
                r
            }
            Job::Finish {
                summary_records,
                schemas,
                channels,
            } => {
                let r = finish(&file, &mut w, &summary_records, schemas, channels);
                match r {
                    Ok(()) => shared.finished.store(true, Ordering::Relaxed),
                    Err(_) => cut(&file, mark),
                }
                return match failed {
                    Some(first) => Err(first),
                    None => r,
                };
            }
        };
        if let Err(e) = result
            && failed.is_none()
        {
            // Back to the last whole record: the file reads as if the run had stopped there.
            cut(&file, mark);
            w.pos = mark;
            shared.fail(&e);
            failed = Some(e);
        }
    }
    // The sender went away without finishing (the sink was forgotten): leave the file as is.
    failed.map_or(Ok(()), Err)
}

/// Drop everything past `len` and write from there on.
fn cut(mut file: &File, len: u64) {
    let _ = file.set_len(len);
    let _ = file.seek(SeekFrom::Start(len));
}

/// The frame-chunk index, Data End, the summary and the footer for what `w` holds.
fn finish(
    file: &File,
    w: &mut Written,
    summary_records: &[u8],
    schemas: u16,
    channels: u32,
) -> Result<(), String> {
    // The index goes in the data section, as a metadata record any reader lists.
    let meta = metadata_record(index::INDEX_NAME, &index::encode(&w.frame_chunks));
    w.metas
        .push((w.pos, meta.len() as u64, index::INDEX_NAME.to_string()));
    put(file, &meta, &mut w.pos, Some(&mut w.crc))?;
    let data_crc = w.crc.clone().finalize();
    put(
        file,
        &record(OP_DATA_END, &data_crc.to_le_bytes()),
        &mut w.pos,
        None,
    )?;
    let bounds = w
        .chunks
        .iter()
        .fold(None, |b: Option<(u64, u64)>, c| {
            Some(b.map_or((c.start, c.end), |b| (b.0.min(c.start), b.1.max(c.end))))
        })
        .unwrap_or((0, 0));
    let summary_start = w.pos;
    let mut s = Vec::new();
    let mut offsets = Vec::new();
    let mut group = |s: &mut Vec<u8>, op: u8, recs: Vec<u8>| {
        if !recs.is_empty() {
            offsets.push((op, summary_start + s.len() as u64, recs.len() as u64));
            s.extend(recs);
        }
    };
    let (sch, chan): (Vec<u8>, Vec<u8>) = split_defs(summary_records);
    group(&mut s, OP_SCHEMA, sch);
    group(&mut s, OP_CHANNEL, chan);
    let counts: Vec<(u16, u64)> = (1..=channels as usize)
        .map(|id| (id as u16, w.counts.get(id).copied().unwrap_or(0)))
        .collect();
    let mut st = Vec::new();
    st.extend_from_slice(&counts.iter().map(|c| c.1).sum::<u64>().to_le_bytes());
    st.extend_from_slice(&schemas.to_le_bytes());
    st.extend_from_slice(&channels.to_le_bytes());
    st.extend_from_slice(&0u32.to_le_bytes());
    st.extend_from_slice(&(w.metas.len() as u32).to_le_bytes());
    st.extend_from_slice(&(w.chunks.len() as u32).to_le_bytes());
    st.extend_from_slice(&bounds.0.to_le_bytes());
    st.extend_from_slice(&bounds.1.to_le_bytes());
    st.extend_from_slice(&((counts.len() * 10) as u32).to_le_bytes());
    for (ch, n) in &counts {
        st.extend_from_slice(&ch.to_le_bytes());
        st.extend_from_slice(&n.to_le_bytes());
    }
    group(&mut s, OP_STATISTICS, record(OP_STATISTICS, &st));
    let mut ci = Vec::new();
    for c in &w.chunks {
        let mut b = Vec::new();
        for v in [c.start, c.end, c.offset, c.length] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&0u32.to_le_bytes());
        b.extend_from_slice(&0u64.to_le_bytes());
        put_str(&mut b, "zstd");
        b.extend_from_slice(&c.compressed.to_le_bytes());
        b.extend_from_slice(&c.uncompressed.to_le_bytes());
        ci.extend(record(OP_CHUNK_INDEX, &b));
    }
    group(&mut s, OP_CHUNK_INDEX, ci);
    let mut mi = Vec::new();
    for (off, len, name) in &w.metas {
        let mut b = off.to_le_bytes().to_vec();
        b.extend_from_slice(&len.to_le_bytes());
        put_str(&mut b, name);
        mi.extend(record(OP_METADATA_INDEX, &b));
    }
    group(&mut s, OP_METADATA_INDEX, mi);
    let offset_start = summary_start + s.len() as u64;
    for (op, start, len) in offsets {
        let mut b = vec![op];
        b.extend_from_slice(&start.to_le_bytes());
        b.extend_from_slice(&len.to_le_bytes());
        s.extend(record(OP_SUMMARY_OFFSET, &b));
    }
    s.push(OP_FOOTER);
    s.extend_from_slice(&20u64.to_le_bytes());
    s.extend_from_slice(&summary_start.to_le_bytes());
    s.extend_from_slice(&offset_start.to_le_bytes());
    let summary_crc = crc32fast::hash(&s);
    s.extend_from_slice(&summary_crc.to_le_bytes());
    s.extend_from_slice(MAGIC);
    put(file, &s, &mut w.pos, None)?;
    let mut out = file;
    out.flush().map_err(|e| format!("flush failed: {e}"))
}

/// Schema records and channel records, each group in order.
fn split_defs(defs: &[u8]) -> (Vec<u8>, Vec<u8>) {
    let (mut s, mut c) = (Vec::new(), Vec::new());
    for r in crate::record::scan::inner_records(defs).flatten() {
        let whole = record(r.0, r.1);
        if r.0 == OP_SCHEMA {
            s.extend(whole)
        } else {
            c.extend(whole)
        }
    }
    (s, c)
}
