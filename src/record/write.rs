//! A minimal MCAP writer tuned for one small message per simulation step. The simulation
//! thread only appends records to an in-memory chunk; a background thread compresses each
//! full chunk (zstd, at a level that keeps up: see `pace`) and writes it, so recording costs
//! the hot loop a memcpy per frame.
//! A chunk goes to disk as one write with a placeholder length that is patched afterwards,
//! so a SIGKILL leaves either whole chunks or a marked, ignorable open one.

mod worker;

use super::RecordError;
use super::index::FrameChunk;
use super::pace::{Pace, Queued};
use super::scan::{MAGIC, OP_CHANNEL, OP_HEADER, OP_MESSAGE, OP_METADATA, OP_SCHEMA};
use std::collections::BTreeMap;
use std::fs::File;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, channel, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use worker::worker;

/// Bytes before a message's data: opcode, record length, channel, sequence, log and publish time.
const MESSAGE_HEAD: usize = 1 + 8 + 2 + 4 + 8 + 8;
/// Room past the chunk size so the message that crosses it still fits the buffer.
const CHUNK_SLACK: usize = 4096;

fn put_str(b: &mut Vec<u8>, s: &str) {
    b.extend_from_slice(&(s.len() as u32).to_le_bytes());
    b.extend_from_slice(s.as_bytes());
}

/// One Message record into `rec` (its header, then the data `encode` writes into the rest
/// and measures; publish time = log time); returns the record's length.
#[inline(always)]
fn put_message(
    rec: &mut [u8],
    channel: u16,
    sequence: u32,
    log_time: u64,
    encode: impl FnOnce(&mut [u8]) -> usize,
) -> usize {
    let (head, data) = rec.split_at_mut(MESSAGE_HEAD);
    let n = encode(data);
    let head: &mut [u8; MESSAGE_HEAD] = head.try_into().expect("split at MESSAGE_HEAD");
    head[0] = OP_MESSAGE;
    head[1..9].copy_from_slice(&((MESSAGE_HEAD - 9 + n) as u64).to_le_bytes());
    head[9..11].copy_from_slice(&channel.to_le_bytes());
    head[11..15].copy_from_slice(&sequence.to_le_bytes());
    head[15..23].copy_from_slice(&log_time.to_le_bytes());
    head[23..31].copy_from_slice(&log_time.to_le_bytes());
    MESSAGE_HEAD + n
}

fn record(op: u8, body: &[u8]) -> Vec<u8> {
    let mut r = Vec::with_capacity(body.len() + 9);
    r.push(op);
    r.extend_from_slice(&(body.len() as u64).to_le_bytes());
    r.extend_from_slice(body);
    r
}

/// A Metadata record.
fn metadata_record(name: &str, map: &BTreeMap<String, String>) -> Vec<u8> {
    let mut b = Vec::new();
    put_str(&mut b, name);
    let mut m = Vec::new();
    for (k, v) in map {
        put_str(&mut m, k);
        put_str(&mut m, v);
    }
    b.extend_from_slice(&(m.len() as u32).to_le_bytes());
    b.extend(m);
    record(OP_METADATA, &b)
}

/// What the writer thread tells the simulation side without a message: its first failed
/// write, and how many frames are whole in the file.
#[derive(Debug, Default)]
pub struct Shared {
    failed: AtomicBool,
    error: Mutex<Option<String>>,
    /// Frames in chunks that reached the file whole.
    pub frames: AtomicU64,
    /// The file got its summary and footer (also after a failed write: what it holds).
    pub finished: AtomicBool,
}

impl Shared {
    fn fail(&self, e: &str) {
        let mut err = self.error.lock().unwrap_or_else(|p| p.into_inner());
        err.get_or_insert_with(|| e.to_string());
        self.failed.store(true, Ordering::Release);
    }

    /// The first write that failed, if any.
    pub fn error(&self) -> Option<String> {
        if !self.failed.load(Ordering::Acquire) {
            return None;
        }
        self.error.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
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
        /// Set when the chunk holds only frames: goes into the index.
        frames: Option<FrameChunk>,
        /// Messages per channel id so far, this chunk included (the statistics of a file
        /// cut short by a failed write).
        counts: Vec<u64>,
    },
    /// Answer once every earlier job is in the file.
    Sync(SyncSender<()>),
    Finish {
        summary_records: Vec<u8>,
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
    /// The frames of the open chunk, while it holds nothing but frames.
    chunk_frames: Option<FrameChunk>,
    /// The open chunk holds something other than frames (definitions, a keyframe, ...).
    chunk_mixed: bool,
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
    shared: Arc<Shared>,
}

impl McapWriter {
    pub fn create(file: File, library: &str, chunk_size: usize) -> Result<Self, RecordError> {
        let (tx, rx) = sync_channel::<Job>(2);
        let (back, spare) = channel();
        let queued = Queued::default();
        let pace = Pace::new(queued.clone(), chunk_size);
        let shared = Arc::new(Shared::default());
        let for_worker = Arc::clone(&shared);
        let worker = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || worker(file, rx, back, pace, for_worker))
            .map_err(|e| RecordError::Write(format!("cannot start the writer thread: {e}")))?;
        let mut w = McapWriter {
            tx: Some(tx),
            worker: Some(worker),
            chunk: vec![0; chunk_size + CHUNK_SLACK],
            used: 0,
            bounds: None,
            chunk_bounds: None,
            chunk_frames: None,
            chunk_mixed: false,
            counts: vec![0],
            spare,
            defs: Vec::new(),
            schemas: 0,
            channels: 0,
            chunk_size,
            queued,
            shared,
        };
        let mut h = Vec::new();
        put_str(&mut h, "");
        put_str(&mut h, library);
        let mut raw = MAGIC.to_vec();
        raw.extend(record(OP_HEADER, &h));
        w.send(Job::Raw(raw, None))?;
        Ok(w)
    }

    /// The writer thread's view: its first failed write, frames whole in the file.
    pub fn shared(&self) -> Arc<Shared> {
        Arc::clone(&self.shared)
    }

    fn send(&mut self, job: Job) -> Result<(), RecordError> {
        // A failed write is reported at the next hand-over (once per chunk, not per frame).
        if let Some(e) = self.shared.error() {
            return Err(RecordError::Write(e));
        }
        self.send_anyway(job)
    }

    fn send_anyway(&mut self, job: Job) -> Result<(), RecordError> {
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
        self.flush()?;
        self.send(Job::Raw(metadata_record(name, map), Some(name.to_string())))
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
        self.append(channel, sequence, log_time, None, data.len(), |b| {
            b.copy_from_slice(data);
            data.len()
        })
    }

    /// Write one message in a chunk of its own (keyframes, steers, scene, end), so the
    /// chunks around it hold only frames and a reader can find it without inflating them.
    pub fn message_alone(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        data: &[u8],
    ) -> Result<(), RecordError> {
        self.flush()?;
        self.message(channel, sequence, log_time, data)?;
        self.flush()
    }

    /// Append frames in order, sequence numbers running on from `sequence` (the hot path:
    /// the chunk bookkeeping of `append` once per chunk, not per frame). `at(item)` gives
    /// its (index, t, log time); `encode` writes its message data into the message's
    /// largest encoding, `N` bytes, and returns how many it used.
    #[inline]
    pub fn frames<T, const N: usize>(
        &mut self,
        channel: u16,
        sequence: u32,
        items: &[T],
        at: impl Fn(&T) -> (u64, f64, u64),
        encode: impl Fn(&T, &mut [u8; N]) -> usize,
    ) -> Result<(), RecordError> {
        const { assert!(MESSAGE_HEAD + N <= CHUNK_SLACK) };
        let mut seq = sequence;
        let mut added = 0;
        for item in items {
            let (index, t, log_time) = at(item);
            let open = self.chunk_frames.as_mut().filter(|_| self.used > 0);
            let Some(c) = open else {
                // A new chunk (or one holding something else): the general path.
                self.append(channel, seq, log_time, Some((index, t)), N, |b| {
                    encode(item, b.try_into().expect("append passes exactly N bytes"))
                })?;
                seq = seq.wrapping_add(1);
                continue;
            };
            c.push(index, t);
            // `used` stays below the chunk size, and the buffer has CHUNK_SLACK beyond it.
            let start = self.used;
            let rec = &mut self.chunk[start..start + MESSAGE_HEAD + N];
            self.used += put_message(rec, channel, seq, log_time, |d| {
                encode(item, d.try_into().expect("N bytes"))
            });
            if let Some(b) = self.chunk_bounds.as_mut() {
                (b.0, b.1) = (b.0.min(log_time), b.1.max(log_time));
            }
            seq = seq.wrapping_add(1);
            added += 1;
            if self.used >= self.chunk_size {
                // The flushed chunk's statistics include these frames.
                if let Some(c) = self.counts.get_mut(channel as usize) {
                    *c += std::mem::take(&mut added);
                }
                self.flush()?;
            }
        }
        if let Some(c) = self.counts.get_mut(channel as usize) {
            *c += added;
        }
        Ok(())
    }

    #[inline]
    fn append(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        frame: Option<(u64, f64)>,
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
            self.chunk_mixed = true;
        }
        let rec = self.room(need);
        self.used += put_message(rec, channel, sequence, log_time, encode);
        if let Some(c) = self.counts.get_mut(channel as usize) {
            *c += 1;
        }
        match (frame, &mut self.chunk_frames) {
            (Some((i, t)), Some(c)) => c.push(i, t),
            (Some((i, t)), None) => self.chunk_frames = Some(FrameChunk::starting(i, t)),
            (None, _) => self.chunk_mixed = true,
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
        let mixed = std::mem::take(&mut self.chunk_mixed);
        let frames = self.chunk_frames.take().filter(|_| !mixed);
        self.queued.sent(len);
        let counts = self.counts.clone();
        self.send(Job::Chunk {
            records,
            len,
            start,
            end,
            frames,
            counts,
        })
    }

    /// Flush, then wait until the file holds everything written so far.
    pub fn sync(&mut self) -> Result<(), RecordError> {
        self.flush()?;
        let (tx, rx) = sync_channel(1);
        self.send(Job::Sync(tx))?;
        rx.recv()
            .map_err(|_| RecordError::Write("the writer thread stopped".into()))?;
        match self.shared.error() {
            Some(e) => Err(RecordError::Write(e)),
            None => Ok(()),
        }
    }

    /// Write the last chunk, the summary and the footer; wait for the file to be complete.
    /// After a failed write the file is still finished with what reached it, and the
    /// failure is the answer.
    pub fn finish(&mut self) -> Result<(), RecordError> {
        if self.tx.is_none() {
            return match self.shared.error() {
                Some(e) => Err(RecordError::Write(e)),
                None => Ok(()),
            };
        }
        if self.shared.error().is_some() {
            return self.end();
        }
        if self.bounds.is_none() && self.chunk_bounds.is_none() {
            // No message at all: still put the definitions in the data section.
            let defs = self.defs.clone();
            self.room(defs.len()).copy_from_slice(&defs);
            self.used = defs.len();
            self.chunk_bounds = Some((0, 0));
        }
        if let Err(e) = self.flush() {
            // The last chunk did not make it: finish with what did.
            let _ = self.end();
            return Err(e);
        }
        self.end()
    }

    /// Hand over the summary and wait for the writer thread to close the file.
    fn end(&mut self) -> Result<(), RecordError> {
        let job = Job::Finish {
            summary_records: self.defs.clone(),
            schemas: self.schemas,
            channels: self.channels,
        };
        self.send_anyway(job)?;
        self.tx = None;
        match self.worker.take().map(|h| h.join()) {
            Some(Ok(Err(e))) => Err(RecordError::Write(e)),
            Some(Err(_)) => Err(RecordError::Write("the writer thread panicked".into())),
            _ => Ok(()),
        }
    }
}
