//! A minimal MCAP writer tuned for one small message per simulation step. The simulation
//! thread only appends records to an in-memory chunk; a background thread compresses each
//! full chunk (zstd, at a level that keeps up: see `pace`) and writes it, so recording costs
//! the hot loop a memcpy per frame.
//! A chunk goes to disk as one write with a placeholder length that is patched afterwards,
//! so a SIGKILL leaves either whole chunks or a marked, ignorable open one.

use super::RecordError;
use super::pace::{self, Pace, Queued};
use super::scan::{
    MAGIC, OP_CHANNEL, OP_CHUNK, OP_DATA_END, OP_FOOTER, OP_MESSAGE, OP_METADATA, OP_SCHEMA,
};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::os::unix::fs::FileExt;
use std::sync::mpsc::{Receiver, Sender, SyncSender, channel, sync_channel};
use std::thread::JoinHandle;

const OP_HEADER: u8 = 0x01;
const OP_CHUNK_INDEX: u8 = 0x08;
const OP_STATISTICS: u8 = 0x0B;
const OP_METADATA_INDEX: u8 = 0x0D;
const OP_SUMMARY_OFFSET: u8 = 0x0E;
/// Bytes before a message's data: opcode, record length, channel, sequence, log and publish time.
const MESSAGE_HEAD: usize = 1 + 8 + 2 + 4 + 8 + 8;
/// Room past the chunk size so the message that crosses it still fits the buffer.
const CHUNK_SLACK: usize = 4096;

fn put_str(b: &mut Vec<u8>, s: &str) {
    b.extend_from_slice(&(s.len() as u32).to_le_bytes());
    b.extend_from_slice(s.as_bytes());
}

fn record(op: u8, body: &[u8]) -> Vec<u8> {
    let mut r = Vec::with_capacity(body.len() + 9);
    r.push(op);
    r.extend_from_slice(&(body.len() as u64).to_le_bytes());
    r.extend_from_slice(body);
    r
}

enum Job {
    /// Raw records written outside chunks (header, metadata).
    Raw(Vec<u8>, Option<String>),
    /// The first `len` bytes of `records` are the chunk's records (the buffer is reused).
    Chunk {
        records: Vec<u8>,
        len: usize,
        start: u64,
        end: u64,
    },
    /// Answer once every earlier job is in the file.
    Sync(SyncSender<()>),
    Finish {
        summary_records: Vec<u8>,
        counts: BTreeMap<u16, u64>,
        bounds: (u64, u64),
        schemas: u16,
        channels: u32,
    },
}

pub struct McapWriter {
    tx: Option<SyncSender<Job>>,
    worker: Option<JoinHandle<Result<(), String>>>,
    /// The open chunk: its first `used` bytes; the buffer is kept at full length, so
    /// appending is a copy into place (no growth, no zero fill).
    chunk: Vec<u8>,
    used: usize,
    bounds: Option<(u64, u64)>,
    chunk_bounds: Option<(u64, u64)>,
    /// Messages per channel, indexed by channel id.
    counts: Vec<u64>,
    /// Chunk buffers the writer thread is done with, for reuse (no fresh pages per chunk).
    spare: Receiver<Vec<u8>>,
    /// Schema and channel records: in the first chunk and again in the summary.
    defs: Vec<u8>,
    schemas: u16,
    channels: u32,
    chunk_size: usize,
    queued: Queued,
}

impl McapWriter {
    pub fn create(file: File, library: &str, chunk_size: usize) -> Result<Self, RecordError> {
        let (tx, rx) = sync_channel::<Job>(2);
        let (back, spare) = channel();
        let queued = Queued::default();
        let pace = Pace::new(queued.clone());
        let worker = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || worker(file, rx, back, pace))
            .map_err(|e| RecordError::Write(format!("cannot start the writer thread: {e}")))?;
        let mut w = McapWriter {
            tx: Some(tx),
            worker: Some(worker),
            chunk: vec![0; chunk_size + CHUNK_SLACK],
            used: 0,
            bounds: None,
            chunk_bounds: None,
            counts: vec![0],
            spare,
            defs: Vec::new(),
            schemas: 0,
            channels: 0,
            chunk_size,
            queued,
        };
        let mut h = Vec::new();
        put_str(&mut h, "");
        put_str(&mut h, library);
        let mut raw = MAGIC.to_vec();
        raw.extend(record(OP_HEADER, &h));
        w.send(Job::Raw(raw, None))?;
        Ok(w)
    }

    fn send(&mut self, job: Job) -> Result<(), RecordError> {
        let sent = self
            .tx
            .as_ref()
            .map(|tx| tx.send(job).is_ok())
            .unwrap_or(false);
        if sent {
            return Ok(());
        }
        // The worker has stopped: its error says why.
        self.tx = None;
        Err(RecordError::Write(
            match self.worker.take().map(|h| h.join()) {
                Some(Ok(Err(e))) => e,
                Some(Err(_)) => "the writer thread panicked".into(),
                _ => "the recording is closed".into(),
            },
        ))
    }

    pub fn metadata(
        &mut self,
        name: &str,
        map: &BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        let mut b = Vec::new();
        put_str(&mut b, name);
        let mut m = Vec::new();
        for (k, v) in map {
            put_str(&mut m, k);
            put_str(&mut m, v);
        }
        b.extend_from_slice(&(m.len() as u32).to_le_bytes());
        b.extend(m);
        self.flush()?;
        self.send(Job::Raw(record(OP_METADATA, &b), Some(name.to_string())))
    }

    pub fn schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> u16 {
        self.schemas += 1;
        let mut b = self.schemas.to_le_bytes().to_vec();
        put_str(&mut b, name);
        put_str(&mut b, encoding);
        b.extend_from_slice(&(data.len() as u32).to_le_bytes());
        b.extend_from_slice(data);
        self.defs.extend(record(OP_SCHEMA, &b));
        self.schemas
    }

    pub fn channel(&mut self, schema: u16, topic: &str, encoding: &str) -> u16 {
        let id = self.channels as u16 + 1;
        self.channels += 1;
        let mut b = id.to_le_bytes().to_vec();
        b.extend_from_slice(&schema.to_le_bytes());
        put_str(&mut b, topic);
        put_str(&mut b, encoding);
        b.extend_from_slice(&0u32.to_le_bytes());
        self.defs.extend(record(OP_CHANNEL, &b));
        self.counts.resize(id as usize + 1, 0);
        id
    }

    /// Append one message to the open chunk.
    pub fn message(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        data: &[u8],
    ) -> Result<(), RecordError> {
        self.message_with(channel, sequence, log_time, data.len(), |b| {
            b.copy_from_slice(data);
            data.len()
        })
    }

    /// Append one message whose data `encode` writes in place into the open chunk (the hot
    /// path: no allocation, no syscall). `encode` gets `max_len` bytes and returns how many
    /// it used.
    #[inline]
    pub fn message_with(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        max_len: usize,
        encode: impl FnOnce(&mut [u8]) -> usize,
    ) -> Result<(), RecordError> {
        let need = MESSAGE_HEAD + max_len;
        if self.chunk_bounds.is_some() && self.used + need > self.chunk.len() {
            // A big message (a keyframe) starts the next chunk rather than growing this one.
            self.flush()?;
        }
        if self.used == 0 && self.chunk_bounds.is_none() && self.bounds.is_none() {
            let defs = std::mem::take(&mut self.defs);
            self.room(defs.len()).copy_from_slice(&defs);
            self.used = defs.len();
            self.defs = defs;
        }
        let start = self.used;
        let rec = self.room(need);
        let n = encode(&mut rec[MESSAGE_HEAD..need]);
        rec[0] = OP_MESSAGE;
        rec[1..9].copy_from_slice(&((MESSAGE_HEAD - 9 + n) as u64).to_le_bytes());
        rec[9..11].copy_from_slice(&channel.to_le_bytes());
        rec[11..15].copy_from_slice(&sequence.to_le_bytes());
        rec[15..23].copy_from_slice(&log_time.to_le_bytes());
        rec[23..31].copy_from_slice(&log_time.to_le_bytes());
        self.used = start + MESSAGE_HEAD + n;
        if let Some(c) = self.counts.get_mut(channel as usize) {
            *c += 1;
        }
        let b = self.chunk_bounds.get_or_insert((log_time, log_time));
        b.0 = b.0.min(log_time);
        b.1 = b.1.max(log_time);
        if self.used >= self.chunk_size {
            self.flush()?;
        }
        Ok(())
    }

    /// The `n` bytes after the open chunk's records, growing the buffer only for a message
    /// larger than a whole chunk.
    fn room(&mut self, n: usize) -> &mut [u8] {
        let end = self.used + n;
        if end > self.chunk.len() {
            self.chunk.resize(end, 0);
        }
        &mut self.chunk[self.used..end]
    }

    /// Hand the open chunk to the writer thread (it reaches the file shortly after).
    pub fn flush(&mut self) -> Result<(), RecordError> {
        let Some((start, end)) = self.chunk_bounds.take() else {
            return Ok(());
        };
        let b = self.bounds.get_or_insert((start, end));
        (b.0, b.1) = (b.0.min(start), b.1.max(end));
        let next = self
            .spare
            .try_recv()
            .unwrap_or_else(|_| vec![0; self.chunk_size + CHUNK_SLACK]);
        let records = std::mem::replace(&mut self.chunk, next);
        let len = std::mem::take(&mut self.used);
        self.queued.sent();
        self.send(Job::Chunk {
            records,
            len,
            start,
            end,
        })
    }

    /// Flush, then wait until the file holds everything written so far.
    pub fn sync(&mut self) -> Result<(), RecordError> {
        self.flush()?;
        let (tx, rx) = sync_channel(1);
        self.send(Job::Sync(tx))?;
        rx.recv()
            .map_err(|_| RecordError::Write("the writer thread stopped".into()))
    }

    /// Write the last chunk, the summary and the footer; wait for the file to be complete.
    pub fn finish(&mut self) -> Result<(), RecordError> {
        if self.tx.is_none() {
            return Ok(());
        }
        if self.bounds.is_none() && self.chunk_bounds.is_none() {
            // No message at all: still put the definitions in the data section.
            let defs = self.defs.clone();
            self.room(defs.len()).copy_from_slice(&defs);
            self.used = defs.len();
            self.chunk_bounds = Some((0, 0));
        }
        self.flush()?;
        let counts = std::mem::take(&mut self.counts)
            .into_iter()
            .enumerate()
            .skip(1)
            .map(|(id, n)| (id as u16, n))
            .collect();
        let job = Job::Finish {
            summary_records: self.defs.clone(),
            counts,
            bounds: self.bounds.unwrap_or((0, 0)),
            schemas: self.schemas,
            channels: self.channels,
        };
        self.send(job)?;
        self.tx = None;
        match self.worker.take().map(|h| h.join()) {
            Some(Ok(Err(e))) => Err(RecordError::Write(e)),
            Some(Err(_)) => Err(RecordError::Write("the writer thread panicked".into())),
            _ => Ok(()),
        }
    }
}

struct ChunkIndex {
    start: u64,
    end: u64,
    offset: u64,
    length: u64,
    compressed: u64,
    uncompressed: u64,
}

fn worker(
    file: File,
    rx: Receiver<Job>,
    back: Sender<Vec<u8>>,
    mut pace: Pace,
) -> Result<(), String> {
    let mut pos = 0u64;
    let mut crc = crc32fast::Hasher::new();
    let mut chunks: Vec<ChunkIndex> = Vec::new();
    let mut metas: Vec<(u64, u64, String)> = Vec::new();
    let mut level = pace::LADDER[0];
    let mut z = zstd::bulk::Compressor::new(level).map_err(|e| format!("zstd: {e}"))?;
    let mut out = &file;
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
            } => {
                let records = &buffer[..len];
                let next = pace.level();
                if next != level {
                    z.set_compression_level(next)
                        .map_err(|e| format!("zstd: {e}"))?;
                    level = next;
                }
                let data = z.compress(records).map_err(|e| format!("zstd: {e}"))?;
                pace.compressed();
                let mut b = Vec::with_capacity(data.len() + 64);
                b.push(OP_CHUNK);
                b.extend_from_slice(&u64::MAX.to_le_bytes());
                b.extend_from_slice(&start.to_le_bytes());
                b.extend_from_slice(&end.to_le_bytes());
                b.extend_from_slice(&(records.len() as u64).to_le_bytes());
                b.extend_from_slice(&crc32fast::hash(records).to_le_bytes());
                put_str(&mut b, "zstd");
                b.extend_from_slice(&(data.len() as u64).to_le_bytes());
                b.extend_from_slice(&data);
                let uncompressed = records.len() as u64;
                // The buffer goes back for reuse; a finished writer simply drops it.
                let _ = back.send(buffer);
                let len = (b.len() - 9) as u64;
                let offset = pos;
                put(&b, &mut pos, None)?;
                // Patch the real length in only once the whole chunk is in the file.
                file.write_all_at(&len.to_le_bytes(), offset + 1)
                    .map_err(|e| format!("write failed: {e}"))?;
                b[1..9].copy_from_slice(&len.to_le_bytes());
                crc.update(&b);
                chunks.push(ChunkIndex {
                    start,
                    end,
                    offset,
                    length: b.len() as u64,
                    compressed: data.len() as u64,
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
    for r in super::scan::inner_records(defs).flatten() {
        let whole = record(r.0, r.1);
        if r.0 == OP_SCHEMA {
            s.extend(whole)
        } else {
            c.extend(whole)
        }
    }
    (s, c)
}
