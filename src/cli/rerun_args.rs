//! The `--rerun` flags, as a struct `run` (and the TUI) flatten into their own arguments, and
//! the one call that turns them into a sink. Present in every build; without the `rerun`
//! feature a `--rerun` flag is an input error naming the feature.

use crate::rerun_sink::{self, RerunError, RerunOptions, RerunTarget};
use crate::run::{RunMeta, Sink, SinkRole};
use crate::scene::Loaded;
use crate::tui::{Notices, SinkFactory};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, clap::Args)]
pub struct RerunArgs {
    /// Stream to the Rerun viewer: `spawn` (start `rerun` from PATH), `connect[=HOST:PORT]`
    /// (a running viewer or `rerun --serve`; default 127.0.0.1:9876) or `save=FILE.rrd`.
    /// Needs a build with `--features rerun`.
    #[arg(long, value_name = "spawn|connect[=ADDR]|save=FILE.rrd")]
    pub rerun: Option<String>,
    /// Rerun updates per second of wall time (the MCAP recording keeps every step).
    #[arg(long, value_name = "HZ", default_value_t = 30.0)]
    pub rerun_rate: f64,
    /// Viewer executable for `--rerun spawn` (default: `rerun` on PATH).
    #[arg(long, value_name = "PATH", hide = true)]
    pub rerun_viewer: Option<PathBuf>,
}

impl Default for RerunArgs {
    /// No stream, at the flags' default rate.
    fn default() -> Self {
        RerunArgs {
            rerun: None,
            rerun_rate: 30.0,
            rerun_viewer: None,
        }
    }
}

impl RerunArgs {
    /// Validate the flags (stage two of parsing): `None` when no stream was asked for.
    pub fn target(&self) -> Result<Option<(RerunTarget, RerunOptions)>, RerunError> {
        let Some(raw) = self.rerun.as_deref() else {
            return Ok(None);
        };
        let target: RerunTarget = raw.parse()?;
        if !rerun_sink::available() {
            return Err(RerunError::NotBuilt);
        }
        if !(self.rerun_rate.is_finite() && self.rerun_rate > 0.0) {
            return Err(RerunError::BadRate(self.rerun_rate));
        }
        let opts = RerunOptions {
            rate: self.rerun_rate,
            viewer: self.rerun_viewer.clone(),
            ..RerunOptions::default()
        };
        Ok(Some((target, opts)))
    }
}

/// The Rerun sink the flags ask for, if any, for the `run`-th run of this process (0 = the
/// first; TUI restarts count up, and `save=FILE.rrd` then writes `FILE-2.rrd`, … so a restart
/// never overwrites the previous run's file). A viewer that cannot be spawned, or a server
/// that does not answer, goes to `warn` and gives `Ok(None)`: the run goes on (recording
/// MCAP). Bad flags, or `--rerun` in a build without the feature, are errors (exit 2).
pub fn sink_for(
    args: &RerunArgs,
    meta: &RunMeta,
    run: usize,
    warn: &mut dyn FnMut(String),
) -> Result<Option<Box<dyn Sink>>, RerunError> {
    let Some((target, opts)) = args.target()? else {
        return Ok(None);
    };
    let target = match target {
        RerunTarget::Save(path) if run > 0 => RerunTarget::Save(numbered(&path, run + 1)),
        t => t,
    };
    match rerun_sink::open(&target, &opts, meta) {
        Ok(sink) => Ok(Some(sink)),
        Err(e) if e.is_recoverable() => {
            warn(e.to_string());
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

/// `dir/run.rrd`, 2 → `dir/run-2.rrd`.
fn numbered(path: &Path, n: usize) -> PathBuf {
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    let name = match path.extension() {
        Some(ext) => format!("{stem}-{n}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{n}"),
    };
    path.with_file_name(name)
}

/// The TUI's sinks: the recording factory's, plus the Rerun stream the flags ask for (opened
/// anew for every run and restart). Warnings go to `notices` (the screen's footer), since
/// stderr is hidden behind the TUI; a stream that fails for another reason fails the start.
pub fn with_stream(mut recording: SinkFactory, args: RerunArgs, notices: Notices) -> SinkFactory {
    let mut runs = 0usize;
    Box::new(move |loaded: &Loaded| {
        let mut sinks = recording(loaded)?;
        let meta = RunMeta::for_scene(&loaded.scene);
        let mut warn = |w: String| notices.lock().unwrap_or_else(|e| e.into_inner()).push(w);
        let stream = sink_for(&args, &meta, runs, &mut warn).map_err(|e| e.to_string())?;
        runs += 1;
        sinks.extend(stream.map(|s| (s, SinkRole::Stream)));
        Ok(sinks)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(v: Option<&str>) -> RerunArgs {
        RerunArgs {
            rerun: v.map(str::to_string),
            rerun_rate: 30.0,
            rerun_viewer: None,
        }
    }

    #[test]
    fn restarts_get_numbered_files() {
        assert_eq!(
            numbered(Path::new("out/a.rrd"), 2),
            Path::new("out/a-2.rrd")
        );
        assert_eq!(numbered(Path::new("a"), 3), Path::new("a-3"));
    }

    #[test]
    fn no_flag_no_sink() {
        assert!(args(None).target().unwrap().is_none());
    }

    #[test]
    fn a_bad_value_is_an_input_error_in_any_build() {
        let e = args(Some("sav=x.rrd")).target().unwrap_err();
        assert!(matches!(e, RerunError::BadTarget { .. }), "{e}");
    }

    #[cfg(not(feature = "rerun"))]
    #[test]
    fn without_the_feature_the_error_names_it() {
        let e = args(Some("save=x.rrd")).target().unwrap_err().to_string();
        assert!(e.contains("built without Rerun support"), "{e}");
        assert!(e.contains("cargo build --release --features rerun"), "{e}");
    }

    #[cfg(feature = "rerun")]
    #[test]
    fn rate_must_be_positive() {
        let mut a = args(Some("save=x.rrd"));
        a.rerun_rate = 0.0;
        assert!(matches!(a.target(), Err(RerunError::BadRate(_))));
    }
}
