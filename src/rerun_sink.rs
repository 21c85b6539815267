//! Streaming a run to the Rerun viewer: where to (`--rerun spawn|connect[=ADDR]|save=FILE.rrd`),
//! how often, and the error type. The flag parses in every build; the SDK parts (the sink, the
//! entity layout, the `.rrd` exporter and reader) only exist with the `rerun` cargo feature.

use crate::run::{RunMeta, Sink};
use std::path::PathBuf;
use std::time::Duration;

#[cfg(feature = "rerun")]
mod colors;
#[cfg(feature = "rerun")]
pub mod export;
#[cfg(feature = "rerun")]
pub mod layout;
#[cfg(feature = "rerun")]
mod open;
#[cfg(feature = "rerun")]
pub mod readback;
#[cfg(feature = "rerun")]
mod stream;

#[cfg(feature = "rerun")]
pub use stream::RerunSink;

/// The message every entry point gives when the feature is off.
pub const NOT_BUILT: &str = "this grainline was built without Rerun support: rebuild with \
     `cargo build --release --features rerun`";

/// Where the stream goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RerunTarget {
    /// Start a viewer (the `rerun` executable on PATH) and stream to it.
    Spawn,
    /// Stream to a running viewer or `rerun --serve`: `HOST:PORT` or a `rerun+http://…/proxy`
    /// URL; `None` = the default `127.0.0.1:9876`.
    Connect(Option<String>),
    /// Write an `.rrd` file (open it later with `rerun FILE.rrd`).
    Save(PathBuf),
}

impl std::str::FromStr for RerunTarget {
    type Err = RerunError;
    fn from_str(s: &str) -> Result<Self, RerunError> {
        let bad = |why: &str| RerunError::BadTarget {
            value: s.to_string(),
            why: why.to_string(),
        };
        match s.split_once('=') {
            None if s == "spawn" => Ok(RerunTarget::Spawn),
            None if s == "connect" => Ok(RerunTarget::Connect(None)),
            None if s == "save" => Err(bad("save needs a file: save=FILE.rrd")),
            Some(("connect", addr)) if !addr.trim().is_empty() => {
                Ok(RerunTarget::Connect(Some(addr.trim().to_string())))
            }
            Some(("connect", _)) => Err(bad("connect= needs an address, e.g. connect=host:9876")),
            Some(("save", file)) if !file.trim().is_empty() => {
                Ok(RerunTarget::Save(PathBuf::from(file.trim())))
            }
            Some(("save", _)) => Err(bad("save= needs a file name, e.g. save=run.rrd")),
            _ => Err(bad("expected spawn, connect[=ADDR] or save=FILE.rrd")),
        }
    }
}

impl RerunTarget {
    /// The gRPC proxy URL for `Connect` (the SDK's form: `rerun+http://HOST:PORT/proxy`).
    pub fn url(&self) -> Option<String> {
        let RerunTarget::Connect(addr) = self else {
            return None;
        };
        let addr = addr.as_deref().unwrap_or("127.0.0.1:9876");
        Some(if addr.contains("://") {
            addr.to_string()
        } else {
            format!("rerun+http://{addr}/proxy")
        })
    }
}

/// How the stream is shaped.
#[derive(Clone, Debug, PartialEq)]
pub struct RerunOptions {
    /// Updates per second of wall time (series samples and grain pictures); the MCAP file
    /// keeps every step regardless.
    pub rate: f64,
    /// Upper bound on grain-picture bytes per second: with many grains the pictures thin out
    /// below `rate` so the viewer (and an `.rrd` file) stays usable on long runs.
    pub picture_bytes_per_s: f64,
    /// Explicit viewer executable for `Spawn` (default: `rerun` on PATH).
    pub viewer: Option<PathBuf>,
    /// Local port a spawned viewer listens on.
    pub port: u16,
}

impl Default for RerunOptions {
    fn default() -> Self {
        RerunOptions {
            rate: 30.0,
            picture_bytes_per_s: 4e6,
            viewer: None,
            port: 9876,
        }
    }
}

impl RerunOptions {
    pub fn period(&self) -> Duration {
        Duration::from_secs_f64(1.0 / self.rate.clamp(1e-3, 1e4))
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RerunError {
    #[error("bad --rerun value `{value}`: {why}")]
    BadTarget { value: String, why: String },
    #[error("bad --rerun-rate {0}: expected a positive number of updates per second")]
    BadRate(f64),
    #[error("{NOT_BUILT}")]
    NotBuilt,
    /// The viewer cannot be started here (no executable, no display): not fatal to a run.
    #[error(
        "cannot spawn the Rerun viewer: {0}. The run goes on without it (still recording MCAP). \
         On a headless node use `--rerun save=FILE.rrd` (then `rerun FILE.rrd` where there is \
         a display) or `--rerun connect=HOST:PORT` to stream to a viewer running elsewhere"
    )]
    ViewerUnavailable(String),
    /// Nothing listens at the connect address: not fatal to a run.
    #[error(
        "no Rerun viewer or server answers at {0}. The run goes on without it (still recording \
         MCAP). Start one there (`rerun` or `rerun --serve`), or use `--rerun save=FILE.rrd`"
    )]
    Unreachable(String),
    #[error("cannot write {path}: {why}")]
    Save { path: PathBuf, why: String },
    #[error("rerun: {0}")]
    Sdk(String),
}

impl RerunError {
    /// Problems that leave the run going without a stream (the caller warns and goes on).
    pub fn is_recoverable(&self) -> bool {
        matches!(
            self,
            RerunError::ViewerUnavailable(_) | RerunError::Unreachable(_)
        )
    }
}

/// Open a Rerun sink for a run. Errors that `is_recoverable` mean "no stream, run anyway".
#[cfg(feature = "rerun")]
pub fn open(
    target: &RerunTarget,
    opts: &RerunOptions,
    meta: &RunMeta,
) -> Result<Box<dyn Sink>, RerunError> {
    let rec = open::stream_for(target, opts, &meta.scene_name)?;
    Ok(Box::new(RerunSink::new(rec, opts.clone())))
}

/// Without the feature there is nothing to open: a clear error naming the feature.
#[cfg(not(feature = "rerun"))]
pub fn open(
    _target: &RerunTarget,
    _opts: &RerunOptions,
    _meta: &RunMeta,
) -> Result<Box<dyn Sink>, RerunError> {
    Err(RerunError::NotBuilt)
}

/// Whether this build can stream to Rerun.
pub const fn available() -> bool {
    cfg!(feature = "rerun")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_parse() {
        assert_eq!("spawn".parse::<RerunTarget>().unwrap(), RerunTarget::Spawn);
        assert_eq!(
            "connect".parse::<RerunTarget>().unwrap(),
            RerunTarget::Connect(None)
        );
        let c: RerunTarget = "connect=10.0.0.2:9877".parse().unwrap();
        assert_eq!(c.url().unwrap(), "rerun+http://10.0.0.2:9877/proxy");
        assert_eq!(
            RerunTarget::Connect(None).url().unwrap(),
            "rerun+http://127.0.0.1:9876/proxy"
        );
        let u: RerunTarget = "connect=rerun+http://h:1/proxy".parse().unwrap();
        assert_eq!(u.url().unwrap(), "rerun+http://h:1/proxy");
        assert_eq!(
            "save=out/a.rrd".parse::<RerunTarget>().unwrap(),
            RerunTarget::Save("out/a.rrd".into())
        );
    }

    #[test]
    fn bad_targets_say_what_is_allowed() {
        for bad in ["", "save", "save=", "connect=", "spwan", "file=a.rrd"] {
            let e = bad.parse::<RerunTarget>().unwrap_err().to_string();
            assert!(e.starts_with("bad --rerun value"), "{bad}: {e}");
        }
        let e = "spwan".parse::<RerunTarget>().unwrap_err().to_string();
        assert!(e.contains("spawn, connect[=ADDR] or save=FILE.rrd"), "{e}");
    }

    #[test]
    fn headless_errors_suggest_save_and_connect() {
        let e = RerunError::ViewerUnavailable("no display".into());
        assert!(e.is_recoverable());
        let msg = e.to_string();
        assert!(msg.contains("--rerun save=FILE.rrd") && msg.contains("--rerun connect="));
        assert!(!RerunError::NotBuilt.is_recoverable());
        assert!(
            RerunError::NotBuilt
                .to_string()
                .contains("--features rerun")
        );
    }
}
