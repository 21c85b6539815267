//! The compression level of the writer thread, adapted to keep up with the simulation.
//!
//! Frames arrive faster than zstd's default levels compress them when the simulation is
//! cheap per step (the gas: ~100 raw bytes per event at ~7 million events per second), and
//! a writer that falls behind stalls the simulation on the bounded chunk queue. So the
//! level walks a ladder of zstd's fast levels: one rung faster whenever a chunk is waiting
//! behind the one being compressed, one rung back (better ratio) after a few chunks in a
//! row found the queue empty. The frames in the file are the same at every level; only the
//! file size and the compression time change (see scripts/bench-record.sh).

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Fastest last. Level −1 is zstd's fast strategy without Huffman-coded literals; the
/// negative levels skip ever more positions when searching for matches.
pub const LADDER: [i32; 5] = [-1, -3, -5, -8, -12];
/// Chunks in a row with an empty queue before a rung back up.
const CALM: u32 = 4;

/// Chunks sent to the writer and not yet compressed (shared by both threads).
#[derive(Clone, Default)]
pub struct Queued(Arc<AtomicUsize>);

impl Queued {
    pub fn sent(&self) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }
    fn done(&self) {
        self.0.fetch_sub(1, Ordering::Relaxed);
    }
    fn waiting(&self) -> usize {
        self.0.load(Ordering::Relaxed)
    }
}

pub struct Pace {
    queued: Queued,
    rung: usize,
    calm: u32,
}

impl Pace {
    pub fn new(queued: Queued) -> Pace {
        Pace {
            queued,
            rung: 0,
            calm: 0,
        }
    }

    /// The level for the chunk about to be compressed (which is counted as queued).
    pub fn level(&mut self) -> i32 {
        if self.queued.waiting() > 1 {
            self.rung = (self.rung + 1).min(LADDER.len() - 1);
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

    /// The chunk is compressed.
    pub fn compressed(&self) {
        self.queued.done();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_up_when_behind_and_recovers_when_calm() {
        let q = Queued::default();
        let mut p = Pace::new(q.clone());
        // Three chunks waiting: each level() call sees a backlog.
        for _ in 0..3 {
            q.sent();
        }
        assert_eq!(p.level(), LADDER[1]);
        p.compressed();
        assert_eq!(p.level(), LADDER[2]);
        p.compressed();
        // Only the current chunk is queued: calm, back up one rung after CALM chunks.
        let mut levels = Vec::new();
        for _ in 0..CALM as usize * 2 {
            levels.push(p.level());
            p.compressed();
            q.sent();
        }
        assert_eq!(levels[CALM as usize - 2], LADDER[2]);
        assert_eq!(levels[CALM as usize - 1], LADDER[1]);
        assert_eq!(*levels.last().unwrap(), LADDER[0]);
        // Never past the fastest rung.
        for _ in 0..20 {
            q.sent();
        }
        for _ in 0..10 {
            p.level();
        }
        assert_eq!(p.level(), *LADDER.last().unwrap());
    }
}
