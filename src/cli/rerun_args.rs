//! The `--rerun` flags, as a struct `run` (and the TUI) flatten into their own arguments, and
//! the one call that turns them into a sink. Present in every build; without the `rerun`
//! feature a `--rerun` flag is an input error naming the feature.

use crate::rerun_sink::{self, RerunError, RerunOptions, RerunTarget};
use crate::run::{RunMeta, Sink};
use std::path::PathBuf;

#[derive(Clone, Debug, Default, clap::Args)]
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

/// The Rerun sink the flags ask for, if any. A viewer that cannot be spawned, or a server that
/// does not answer, is a warning on stderr and `Ok(None)`: the run goes on (recording MCAP).
/// Bad flags, or `--rerun` in a build without the feature, are errors (exit 2).
pub fn sink_for(args: &RerunArgs, meta: &RunMeta) -> Result<Option<Box<dyn Sink>>, RerunError> {
    let Some((target, opts)) = args.target()? else {
        return Ok(None);
    };
    match rerun_sink::open(&target, &opts, meta) {
        Ok(sink) => Ok(Some(sink)),
        Err(e) if e.is_recoverable() => {
            eprintln!("warning: {e}");
            Ok(None)
        }
        Err(e) => Err(e),
    }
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
