//! The compression level of the writer thread, adapted to keep up with the simulation.
//!
//! Frames arrive faster than zstd's default levels compress them when the simulation is
//! cheap per step (the gas: ~100 raw bytes per event at ~7 million events per second), and
//! a writer that falls behind stalls the simulation on the bounded chunk queue. So the
//! level walks a ladder of zstd's fast levels: one rung faster whenever a full chunk's worth
//! of bytes is waiting behind the one being compressed, one rung back (better ratio) after a
//! few chunks in a row found less. (Bytes, not chunks: a keyframe's small chunk of its own,
//! sent right behind the frames before it, is not a backlog.)
//!
//! A backlog has two causes, and they want opposite answers. When compressing is what
//! takes the writer's time, a faster level helps. When writing does (a long run that has
//! filled the page cache waits on the disk: ~120 MB/s here, against the gas's ~500 MB/s of
//! frames at −32), a faster level only makes more bytes for the same disk, and the idle CPU
//! is better spent on the best ratio. So the writer reports how long each chunk took to
//! compress and to write, and a backlog moves the level toward whichever side is short.
//! The frames in the file are the same at every level; only the file size and the time
//! change (see scripts/bench-record.sh).

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Fastest last. Level −1 is zstd's fast strategy without Huffman-coded literals; the
/// negative levels skip ever more positions when searching for matches. Past −12 the gain
/// in speed is uneven on this stream (the skip interacts with the ~100-byte period of the
/// frames): −32 compresses the gas events better than −24 or −50 and faster than −12.
pub const LADDER: [i32; 6] = [-1, -3, -5, -8, -12, -32];
/// Chunks in a row without a backlog before a rung back up. Slow to climb back: the
/// writer's work slows the simulation thread even from the other core (the cores share
/// caches and memory: a zstd process beside the gas engine slowed it by 20–30 % here), so a
/// simulation that pushed the writer to a fast rung keeps it there rather than oscillating.
const CALM: u32 = 32;

/// Bytes of chunks sent to the writer and not yet compressed (shared by both threads).
#[derive(Clone, Default)]
pub struct Queued(Arc<AtomicUsize>);

impl Queued {
    pub fn sent(&self, bytes: usize) {
        self.0.fetch_add(bytes, Ordering::Relaxed);
    }
    fn done(&self, bytes: usize) {
        self.0.fetch_sub(bytes, Ordering::Relaxed);
    }
    fn waiting(&self) -> usize {
        self.0.load(Ordering::Relaxed)
    }
}

pub struct Pace {
    queued: Queued,
    /// Bytes of a full chunk.
    full: usize,
    rung: usize,
    calm: u32,
    /// Share of the writer's recent time spent writing (vs compressing), smoothed.
    writing: f64,
}

impl Pace {
    pub fn new(queued: Queued, full: usize) -> Pace {
        Pace {
            queued,
            full,
            rung: 0,
            calm: 0,
            writing: 0.0,
        }
    }

    /// The level for the chunk of `bytes` about to be compressed (counted as queued).
    pub fn level(&mut self, bytes: usize) -> i32 {
        if self.queued.waiting().saturating_sub(bytes) >= self.full {
            self.rung = if self.writing > 0.5 {
                // Waiting on the disk: fewer bytes, not faster compression.
                self.rung.saturating_sub(1)
            } else {
                (self.rung + 1).min(LADDER.len() - 1)
            };
            self.calm = 0;
        } else {
            self.calm += 1;
            if self.calm >= CALM && self.rung > 0 {
                self.rung -= 1;
                self.calm = 0;
            }
        }
        LADDER[self.rung]
    }

    /// The chunk of `bytes` is compressed.
    pub fn compressed(&self, bytes: usize) {
        self.queued.done(bytes);
    }

    /// How long the last chunk took to compress and to write (seconds).
    pub fn took(&mut self, compress: f64, write: f64) {
        let total = compress + write;
        if total > 0.0 {
            self.writing = 0.75 * self.writing + 0.25 * (write / total);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: usize = 100;

    #[test]
    fn speeds_up_when_behind_and_recovers_when_calm() {
        let q = Queued::default();
        let mut p = Pace::new(q.clone(), FULL);
        // Three chunks waiting: each level() call sees a backlog.
        for _ in 0..3 {
            q.sent(FULL);
        }
        assert_eq!(p.level(FULL), LADDER[1]);
        p.compressed(FULL);
        assert_eq!(p.level(FULL), LADDER[2]);
        p.compressed(FULL);
        // Only the current chunk is queued: calm, back up one rung after CALM chunks.
        let mut levels = Vec::new();
        for _ in 0..CALM as usize * 2 {
            levels.push(p.level(FULL));
            p.compressed(FULL);
            q.sent(FULL);
        }
        assert_eq!(levels[CALM as usize - 2], LADDER[2]);
        assert_eq!(levels[CALM as usize - 1], LADDER[1]);
        assert_eq!(*levels.last().unwrap(), LADDER[0]);
        // Never past the fastest rung.
        for _ in 0..20 {
            q.sent(FULL);
        }
        for _ in 0..10 {
            p.level(FULL);
        }
        assert_eq!(p.level(FULL), *LADDER.last().unwrap());
    }

    #[test]
    fn a_backlog_behind_slow_writes_asks_for_fewer_bytes() {
        let q = Queued::default();
        let mut p = Pace::new(q.clone(), FULL);
        for _ in 0..20 {
            q.sent(FULL);
        }
        // Compression-bound: faster levels.
        for _ in 0..3 {
            p.took(0.9, 0.1);
            p.level(FULL);
            p.compressed(FULL);
        }
        assert_eq!(p.level(FULL), LADDER[4]);
        p.compressed(FULL);
        // Then the disk holds the writer up (compress 1 ms, write 9 ms per chunk): back
        // toward the best ratio, down to the first rung and no further.
        let mut levels = Vec::new();
        for _ in 0..8 {
            p.took(0.001, 0.009);
            levels.push(p.level(FULL));
            p.compressed(FULL);
        }
        assert!(levels.windows(2).all(|w| w[1] >= w[0]), "{levels:?}");
        assert_eq!(*levels.last().unwrap(), LADDER[0]);
    }

    #[test]
    fn a_small_chunk_behind_the_current_one_is_no_backlog() {
        let q = Queued::default();
        let mut p = Pace::new(q.clone(), FULL);
        // A part-full chunk of frames, then a keyframe's chunk, sent together, many times.
        for _ in 0..20 {
            q.sent(FULL / 2);
            q.sent(FULL / 3);
            assert_eq!(p.level(FULL / 2), LADDER[0]);
            p.compressed(FULL / 2);
            assert_eq!(p.level(FULL / 3), LADDER[0]);
            p.compressed(FULL / 3);
        }
        // A full chunk waiting behind one is.
        q.sent(FULL / 2);
        q.sent(FULL);
        assert_eq!(p.level(FULL / 2), LADDER[1]);
    }
}
