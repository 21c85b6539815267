//! Free space under a recording while it is written: a warning level, and a reserve below
//! which the recording stops (finished and readable) rather than run into a full disk.
//!
//! The reserve is 5 % of the file system, at least 1 MB and at most 256 MB; the warning
//! comes at four times the reserve. `GRAINLINE_DISK_RESERVE=BYTES` sets the reserve (tests).

use super::estimate::{free_bytes, human, total_bytes};
use std::path::Path;

/// Free space and the levels that matter for a recording on that disk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Space {
    pub free: u64,
    /// Below this the recording stops.
    pub reserve: u64,
}

impl Space {
    /// The disk under `path` (`None` if it cannot be asked).
    pub fn of(path: &Path) -> Option<Space> {
        let free = free_bytes(path)?;
        let reserve = match std::env::var("GRAINLINE_DISK_RESERVE") {
            Ok(v) => v.trim().parse::<u64>().ok(),
            Err(_) => None,
        }
        .unwrap_or_else(|| default_reserve(total_bytes(path)));
        Some(Space { free, reserve })
    }

    pub fn warn_level(&self) -> u64 {
        self.reserve.saturating_mul(4)
    }

    /// Free space is low (warn) but the recording goes on.
    pub fn low(&self) -> bool {
        self.free < self.warn_level()
    }

    /// The recording must stop now.
    pub fn exhausted(&self) -> bool {
        self.free < self.reserve
    }

    /// "only 800.0 MB free on the disk of FILE; recording stops below 256.0 MB"
    pub fn warning(&self, path: &Path) -> String {
        format!(
            "disk space low: {} free on the disk of {}; recording stops below {}",
            human(self.free as f64),
            path.display(),
            human(self.reserve as f64)
        )
    }
}

/// 5 % of the file system, within [1 MB, 256 MB] (1 MB when its size is unknown).
pub fn default_reserve(total: Option<u64>) -> u64 {
    const LO: u64 = 1_000_000;
    const HI: u64 = 256_000_000;
    total.map_or(LO, |t| (t / 20).clamp(LO, HI))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reserve_is_five_percent_within_bounds() {
        assert_eq!(default_reserve(None), 1_000_000);
        assert_eq!(default_reserve(Some(2_000_000)), 1_000_000);
        assert_eq!(default_reserve(Some(100_000_000)), 5_000_000);
        assert_eq!(default_reserve(Some(1_000_000_000_000)), 256_000_000);
    }

    #[test]
    fn levels_order() {
        let s = Space {
            free: 3_000_000,
            reserve: 1_000_000,
        };
        assert!(s.low() && !s.exhausted());
        let s = Space { free: 999_999, ..s };
        assert!(s.exhausted());
        let s = Space {
            free: 4_000_000,
            ..s
        };
        assert!(!s.low());
    }
}
