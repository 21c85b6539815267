//! What the writer thread tells the simulation side without a message (so the hot path
//! reads an atomic, not a channel): its first failed write, and the frames whole in the file.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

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
    pub(super) fn fail(&self, e: &str) {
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
