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
    super::signals::install_process()
        .map_err(|e| anyhow::anyhow!("cannot install signal handlers: {e}"))?;
    if args.every == Some(0) {
        return Err(Failure::Input(anyhow::anyhow!(
            "bad --every 0: expected a positive stride"
        )));
    }
    let rec = source::open(&args.recording)?;
    let every = args.stride(Some(rec.frames.count));
    let error = std::cell::RefCell::new(None);
    let items = source::items(&rec, &error)?;
    let stats = crate::rerun_sink::export::export_rrd(
        &args.rrd,
        &rec.meta,
        items,
        every,
        source::end_of(&rec).as_ref(),
    )
    .map_err(|e| Failure::Input(e.into()))?;
    if let Some(e) = error.into_inner() {
        return Err(e);
    }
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

/// Where the frames come from: the recording layer's MCAP reader. Keyframes become grain
/// pictures by restoring them into an engine; steers go in at their frame.
#[cfg(feature = "rerun")]
mod source {
    use super::Failure;
    use crate::record::{KeyframeEntry, RecordError, RecordedEnd, Recording, SteerEntry};
    use crate::rerun_sink::export::Item;
    use crate::run::{EndReason, Frame, RunEnd, engines};
    use crate::scene::Scene;
    use std::cell::RefCell;
    use std::collections::VecDeque;
    use std::path::Path;

    pub fn open(path: &Path) -> Result<Recording, Failure> {
        let rec = Recording::open(path).map_err(|e| {
            let name = path.display().to_string();
            let msg = e.to_string();
            Failure::Input(if msg.contains(&name) {
                anyhow::anyhow!(msg)
            } else {
                anyhow::anyhow!("{name}: {msg}")
            })
        })?;
        crate::cli::inspect::warn_damage(&rec);
        Ok(rec)
    }

    pub fn end_of(rec: &Recording) -> Option<RunEnd> {
        let RecordedEnd {
            reason,
            detail,
            index,
            t,
            wall_s,
            summary,
        } = rec.end.clone()?;
        let reason = match reason.as_str() {
            "finished" => EndReason::Finished,
            "interrupted" => EndReason::Interrupted,
            _ => EndReason::Unstable(format!("{reason}: {detail}")),
        };
        Some(RunEnd {
            reason,
            index,
            t,
            wall_s,
            summary,
        })
    }

    /// Frames in order, each followed by the keyframes and steers recorded after it. A read
    /// error ends the stream and is left in `error`.
    pub fn items<'a>(
        rec: &'a Recording,
        error: &'a RefCell<Option<Failure>>,
    ) -> Result<Items<'a>, Failure> {
        let scene = rec.scene().map_err(|e| Failure::Input(e.into()))?;
        let mut keys: Vec<_> = rec.keyframes.iter().collect();
        keys.sort_by_key(|k| (k.index, k.order));
        let mut steers: Vec<_> = rec.steers.iter().collect();
        steers.sort_by_key(|s| (s.index, s.order));
        let mut items = Items {
            scene,
            keys,
            steers,
            next_key: 0,
            next_steer: 0,
            frames: Box::new(rec.frames()),
            pending: VecDeque::new(),
            error,
        };
        items.upto(0);
        Ok(items)
    }

    type FrameIter<'a> = Box<dyn Iterator<Item = Result<Frame, RecordError>> + 'a>;

    pub struct Items<'a> {
        scene: Scene,
        keys: Vec<&'a KeyframeEntry>,
        steers: Vec<&'a SteerEntry>,
        next_key: usize,
        next_steer: usize,
        frames: FrameIter<'a>,
        pending: VecDeque<Item>,
        error: &'a RefCell<Option<Failure>>,
    }

    impl Items<'_> {
        /// Queue the keyframes (as pictures) and steers recorded at or before frame `index`.
        fn upto(&mut self, index: u64) {
            while let Some(kf) = self.keys.get(self.next_key).filter(|kf| kf.index <= index) {
                // A keyframe that does not restore (a damaged file) only loses its picture.
                if let Ok(sim) = engines::restore(&self.scene, &kf.state) {
                    self.pending
                        .push_back(Item::Snapshot(Box::new(sim.snapshot()), sim.live()));
                }
                self.next_key += 1;
            }
            while let Some(st) = self
                .steers
                .get(self.next_steer)
                .filter(|st| st.index <= index)
            {
                self.pending
                    .push_back(Item::Steer(st.index, st.t, st.change.clone()));
                self.next_steer += 1;
            }
        }
    }

    impl Iterator for Items<'_> {
        type Item = Item;
        fn next(&mut self) -> Option<Item> {
            if let Some(item) = self.pending.pop_front() {
                return Some(item);
            }
            match self.frames.next()? {
                Ok(f) => {
                    self.upto(f.index());
                    Some(Item::Frame(f))
                }
                Err(e) => {
                    *self.error.borrow_mut() = Some(Failure::Input(e.into()));
                    None
                }
            }
        }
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
