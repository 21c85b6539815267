//! `grainline export FILE.mcap --rrd OUT.rrd [--every K | --full]`: a recording made on a
//! compute node, turned into a Rerun file to inspect later in the viewer (same layout as
//! `run --rerun`). Grain pictures come from the recording's keyframes, restored into an engine.

use super::{CliResult, Failure};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The MCAP recording (from `grainline run --record`).
    pub recording: PathBuf,
    /// Where to write the Rerun file.
    #[arg(long, value_name = "OUT.rrd")]
    pub rrd: PathBuf,
    /// Keep every K-th frame in the series (default: about 100 000 samples in all).
    #[arg(long, value_name = "K", conflicts_with = "full")]
    pub every: Option<u64>,
    /// Keep every frame (large files on long runs).
    #[arg(long)]
    pub full: bool,
    /// One JSON object on stdout: what was written.
    #[arg(long)]
    pub json: bool,
}

/// Series samples `export` keeps by default.
pub const DEFAULT_SAMPLES: u64 = 100_000;

impl ExportArgs {
    /// The frame stride, given how many frames the recording holds (if known).
    pub fn stride(&self, frames: Option<u64>) -> u64 {
        match (self.full, self.every, frames) {
            (true, _, _) => 1,
            (_, Some(k), _) => k.max(1),
            (_, None, Some(n)) => n.div_ceil(DEFAULT_SAMPLES).max(1),
            (_, None, None) => 1,
        }
    }
}

#[cfg(not(feature = "rerun"))]
pub fn main(_args: &ExportArgs) -> CliResult {
    Err(Failure::Input(anyhow::anyhow!(
        crate::rerun_sink::NOT_BUILT
    )))
}

#[cfg(feature = "rerun")]
pub fn main(args: &ExportArgs) -> CliResult {
    if args.every == Some(0) {
        return Err(Failure::Input(anyhow::anyhow!(
            "bad --every 0: expected a positive stride"
        )));
    }
    let source = source::open(&args.recording)?;
    let every = args.stride(source.frames);
    let stats = crate::rerun_sink::export::export_rrd(
        &args.rrd,
        &source.meta,
        source.items,
        every,
        source.end.as_ref(),
    )
    .map_err(|e| Failure::Input(e.into()))?;
    let summary = serde_json::json!({
        "recording": args.recording.display().to_string(),
        "rrd": args.rrd.display().to_string(),
        "every": every,
        "frames": stats.frames,
        "samples": stats.samples,
        "pictures": stats.pictures,
        "steers": stats.steers,
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary).expect("json"));
    } else {
        eprintln!(
            "wrote {}: {} of {} frames (every {every}), {} pictures",
            args.rrd.display(),
            stats.samples,
            stats.frames,
            stats.pictures
        );
    }
    Ok(())
}

/// Where the frames come from: the MCAP reader of the recording layer.
#[cfg(feature = "rerun")]
mod source {
    use super::Failure;
    use crate::rerun_sink::export::Item;
    use crate::run::{RunEnd, RunMeta};
    use std::path::Path;

    pub struct Source {
        pub meta: RunMeta,
        pub frames: Option<u64>,
        pub items: Box<dyn Iterator<Item = Item>>,
        pub end: Option<RunEnd>,
    }

    pub fn open(path: &Path) -> Result<Source, Failure> {
        Err(Failure::Input(anyhow::anyhow!(
            "cannot read {}: this build has no MCAP recording reader yet",
            path.display()
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(every: Option<u64>, full: bool) -> ExportArgs {
        ExportArgs {
            recording: "a.mcap".into(),
            rrd: "a.rrd".into(),
            every,
            full,
            json: false,
        }
    }

    #[test]
    fn strides() {
        assert_eq!(args(None, true).stride(Some(10_000_000)), 1);
        assert_eq!(args(Some(7), false).stride(Some(10)), 7);
        assert_eq!(args(None, false).stride(Some(10_000_000)), 100);
        assert_eq!(args(None, false).stride(Some(500)), 1);
        assert_eq!(args(None, false).stride(None), 1);
    }
}
