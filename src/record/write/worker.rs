//! The writer thread: compresses each chunk (zstd, at the level `pace` picks), writes it
//! with a placeholder length patched once it is whole, and at the end writes the frame-chunk
//! index, Data End, the summary and the footer.

use super::{Job, metadata_record, put_str, record};
use crate::record::index::{self, FrameChunk};
use crate::record::pace::{self, Pace};
use crate::record::scan::{MAGIC, OP_CHANNEL, OP_CHUNK, OP_DATA_END, OP_FOOTER, OP_SCHEMA};
use std::fs::File;
use std::io::Write;
use std::os::unix::fs::FileExt;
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

pub(super) fn worker(
    file: File,
    rx: Receiver<Job>,
    back: Sender<Vec<u8>>,
    mut pace: Pace,
) -> Result<(), String> {
    let mut pos = 0u64;
    let mut crc = crc32fast::Hasher::new();
    let mut chunks: Vec<ChunkIndex> = Vec::new();
    let mut metas: Vec<(u64, u64, String)> = Vec::new();
    let mut frame_chunks: Vec<FrameChunk> = Vec::new();
    let mut level = pace::LADDER[0];
    let mut z = zstd::bulk::Compressor::new(level).map_err(|e| format!("zstd: {e}"))?;
    let mut out = &file;
    // The chunk record being written (reused: no fresh pages per chunk).
    let mut b: Vec<u8> = Vec::new();
    let mut put =
        |bytes: &[u8], pos: &mut u64, crc: Option<&mut crc32fast::Hasher>| -> Result<(), String> {
            out.write_all(bytes)
                .map_err(|e| format!("write failed: {e}"))?;
            if let Some(c) = crc {
                c.update(bytes);
            }
            *pos += bytes.len() as u64;
            Ok(())
        };
    for job in rx {
        match job {
            Job::Raw(bytes, name) => {
                if let Some(name) = name {
                    metas.push((pos, bytes.len() as u64, name));
                }
                put(&bytes, &mut pos, Some(&mut crc))?;
            }
            Job::Chunk {
                records: buffer,
                len,
                start,
                end,
                frames,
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
                let offset = pos;
                put(&b, &mut pos, None)?;
                // Patch the real length in only once the whole chunk is in the file.
                file.write_all_at(&len.to_le_bytes(), offset + 1)
                    .map_err(|e| format!("write failed: {e}"))?;
                pace.took(
                    compressed.duration_since(began).as_secs_f64(),
                    compressed.elapsed().as_secs_f64(),
                );
                b[1..9].copy_from_slice(&len.to_le_bytes());
                crc.update(&b);
                if let Some(mut f) = frames {
                    f.offset = offset;
                    frame_chunks.push(f);
                }
                chunks.push(ChunkIndex {
                    start,
                    end,
                    offset,
                    length: b.len() as u64,
                    compressed: n as u64,
                    uncompressed,
                });
            }
            Job::Sync(ack) => {
                let _ = ack.send(());
            }
            Job::Finish {
                summary_records,
                counts,
                bounds,
                schemas,
                channels,
            } => {
                // The index goes in the data section, as a metadata record any reader lists.
                let meta = metadata_record(index::INDEX_NAME, &index::encode(&frame_chunks));
                metas.push((pos, meta.len() as u64, index::INDEX_NAME.to_string()));
                put(&meta, &mut pos, Some(&mut crc))?;
                let data_crc = crc.clone().finalize();
                put(
                    &record(OP_DATA_END, &data_crc.to_le_bytes()),
                    &mut pos,
                    None,
                )?;
                let summary_start = pos;
                let mut s = Vec::new();
                let mut offsets = Vec::new();
                let mut group = |s: &mut Vec<u8>, op: u8, recs: Vec<u8>| {
                    if !recs.is_empty() {
                        offsets.push((op, summary_start + s.len() as u64, recs.len() as u64));
                        s.extend(recs);
                    }
                };
                let (sch, chan): (Vec<u8>, Vec<u8>) = split_defs(&summary_records);
                group(&mut s, OP_SCHEMA, sch);
                group(&mut s, OP_CHANNEL, chan);
                let mut st = Vec::new();
                st.extend_from_slice(&counts.values().sum::<u64>().to_le_bytes());
                st.extend_from_slice(&schemas.to_le_bytes());
                st.extend_from_slice(&channels.to_le_bytes());
                st.extend_from_slice(&0u32.to_le_bytes());
                st.extend_from_slice(&(metas.len() as u32).to_le_bytes());
                st.extend_from_slice(&(chunks.len() as u32).to_le_bytes());
                st.extend_from_slice(&bounds.0.to_le_bytes());
                st.extend_from_slice(&bounds.1.to_le_bytes());
                st.extend_from_slice(&((counts.len() * 10) as u32).to_le_bytes());
                for (ch, n) in &counts {
                    st.extend_from_slice(&ch.to_le_bytes());
                    st.extend_from_slice(&n.to_le_bytes());
                }
                group(&mut s, OP_STATISTICS, record(OP_STATISTICS, &st));
                let mut ci = Vec::new();
                for c in &chunks {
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
                for (off, len, name) in &metas {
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
                put(&s, &mut pos, None)?;
                out.flush().map_err(|e| format!("flush failed: {e}"))?;
                return Ok(());
            }
        }
    }
    // The sender went away without finishing (the sink was forgotten): leave the file as is.
    Ok(())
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
