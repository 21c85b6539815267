//! Recordings: every frame of a run to an MCAP file (protobuf channels, zstd chunks) and
//! back. The sink survives Ctrl-C, SIGTERM and panics; the reader keeps what is intact of
//! SIGKILLed, truncated and corrupted files and reports what it could not read.

pub mod create;
pub mod damage;
pub mod estimate;
pub mod index;
pub mod load;
pub mod pace;
pub mod proto;
pub mod reader;
pub mod salvage;
pub mod scan;
pub mod schema;
pub mod sink;
pub mod space;
pub mod write;

pub use create::Target;
pub use damage::{Damage, Held};
pub use reader::{ChannelInfo, FrameSpan, KeyframeEntry, RecordedEnd, Recording, SteerEntry};
pub use scan::Tail;
pub use schema::SCHEMA_VERSION;
pub use sink::{McapSink, RecordingHealth};

use crate::run::RunMeta;
use std::path::{Path, PathBuf};

pub const TOPIC_CHAIN: &str = "/chain/step";
pub const TOPIC_GAS: &str = "/gas/event";
pub const TOPIC_KEYFRAME: &str = "/run/keyframe";
pub const TOPIC_STEER: &str = "/run/steer";
pub const TOPIC_SCENE: &str = "/run/scene";
pub const TOPIC_END: &str = "/run/end";
/// Name of the MCAP metadata record that repeats the `/run/scene` facts.
pub const METADATA_NAME: &str = "grainline";

/// The per-frame topic for a scene kind (`chain` or `gas`).
pub fn frame_topic(kind: &str) -> &'static str {
    if kind == "gas" {
        TOPIC_GAS
    } else {
        TOPIC_CHAIN
    }
}

/// `sessions/runs/<scene>-<UTC timestamp>.mcap`, relative to the working directory.
pub fn default_path(scene_name: &str) -> PathBuf {
    let name: String = scene_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    Path::new("sessions")
        .join("runs")
        .join(format!("{name}-{}.mcap", utc_stamp(secs)))
}

/// `YYYYMMDDTHHMMSSZ` for seconds since the epoch (civil-from-days, no date crate).
fn utc_stamp(secs: u64) -> String {
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// Create the file (exclusively: never over an existing one) for a recording of the run
/// described by `meta`.
pub fn open_sink(path: &Path, meta: &RunMeta) -> Result<McapSink, RecordError> {
    McapSink::create(path, meta)
}

/// The sink for a recording `target` asks for (the one way every caller creates one);
/// its path is `sink.path()`.
pub fn sink_for(target: &Target, meta: &RunMeta) -> Result<McapSink, RecordError> {
    McapSink::open(create::create(target, &meta.scene_name)?, meta)
}

/// Prefix of a recording sink's errors: the TUI shows them in red, the run fails.
pub const RECORDING_FAILED: &str = "recording failed";
/// Prefix of the error of a recording stopped before its disk filled up (shown in red too).
pub const RECORDING_STOPPED: &str = "recording stopped";

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The OS error is part of the message (not a `source`), so a chain of causes printed
    /// with `{:#}` does not repeat it.
    #[error("cannot {action} {path}: {error}")]
    Io {
        action: &'static str,
        path: String,
        error: std::io::Error,
    },
    #[error("refusing to record to {path}: {why}")]
    Refused { path: String, why: String },
    #[error("damaged recording: {0}")]
    Corrupt(String),
    #[error("truncated recording: {what} at byte {offset}")]
    Truncated { offset: usize, what: String },
    #[error("undecodable message: {0}")]
    Decode(String),
    #[error("not a grainline recording: {0}")]
    Format(String),
    #[error("cannot write recording: {0}")]
    Write(String),
}

impl RecordError {
    pub fn corrupt(s: impl Into<String>) -> Self {
        RecordError::Corrupt(s.into())
    }
    pub fn truncated(offset: usize, what: &str) -> Self {
        RecordError::Truncated {
            offset,
            what: what.to_string(),
        }
    }
    pub fn decode(s: impl Into<String>) -> Self {
        RecordError::Decode(s.into())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn timestamps_are_civil_utc() {
        assert_eq!(super::utc_stamp(0), "19700101T000000Z");
        assert_eq!(super::utc_stamp(1_709_251_199), "20240229T235959Z");
    }

    #[test]
    fn default_path_is_under_sessions_runs() {
        let p = super::default_path("gas m/3 6");
        assert!(p.starts_with("sessions/runs"));
        assert!(
            p.file_name()
                .unwrap()
                .to_str()
                .unwrap()
                .starts_with("gas_m_3_6-")
        );
    }
}
