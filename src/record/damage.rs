//! What a damaged recording lost, in terms a user can act on: where the damaged part is,
//! how long, what is wrong with it, and which frames (steps) it held, exactly from the
//! frame index when that survived, else bounded by the intact frames around it. Every
//! reader keeps what is intact and carries this list along instead of refusing the file.

use serde::Serialize;

/// Which frames a skipped part held.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Held {
    /// First frame index (step or event) it held, or could have held.
    pub first: u64,
    /// Last one; `None`: the file ends there, so everything after `first` is missing.
    pub last: Option<u64>,
    /// How many frames, when the frame index says so.
    pub count: Option<u64>,
    /// From the frame index (exact), or from the intact neighbours (an upper bound).
    pub exact: bool,
}

/// One damaged or missing part of a file.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Damage {
    /// Byte offset where the damaged part starts.
    pub offset: u64,
    /// Its length in bytes (what the reader skipped).
    pub bytes: u64,
    /// What is wrong, in words.
    pub what: String,
    /// The frames it held, when it held any that are now missing.
    pub frames: Option<Held>,
    /// Something the writer wrote is not read back (verify fails). False for losses of a
    /// redundant copy: the summary section repeats what the data section holds.
    pub lost: bool,
}

impl Damage {
    pub fn lost(offset: usize, bytes: usize, what: impl Into<String>) -> Self {
        Damage {
            offset: offset as u64,
            bytes: bytes as u64,
            what: what.into(),
            frames: None,
            lost: true,
        }
    }

    /// A damaged part whose loss costs nothing (a redundant copy, a stale index).
    pub fn note(offset: usize, bytes: usize, what: impl Into<String>) -> Self {
        Damage {
            lost: false,
            ..Damage::lost(offset, bytes, what)
        }
    }

    /// One line: where, how long, what, and what it held.
    pub fn describe(&self) -> String {
        let held = match self.frames {
            Some(h) => format!("; {}", h.describe()),
            None if self.lost => "; no frames missing around it".to_string(),
            None => String::new(),
        };
        format!(
            "byte {} ({} bytes): {}{held}",
            self.offset, self.bytes, self.what
        )
    }
}

impl Held {
    /// `lo..=hi` in words.
    pub fn describe(&self) -> String {
        match (self.exact, self.last, self.count) {
            (true, Some(last), Some(n)) => {
                format!("held frames {}..={} ({n} frames)", self.first, last)
            }
            (_, Some(last), _) => format!("frames {}..={} are missing around it", self.first, last),
            (_, None, _) => format!(
                "no frames after {} could be read",
                self.first.saturating_sub(1)
            ),
        }
    }

    /// The steps it covers (`None`: to the end of the run).
    pub fn range(&self) -> (u64, Option<u64>) {
        (self.first, self.last)
    }
}
