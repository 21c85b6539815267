//! Post-hoc conversion of a run into an `.rrd` file with the same layout as the live stream:
//! fed by any iterator of frames and snapshots (a recording's reader, or a test), decimated to
//! every k-th frame or kept whole.

use super::layout::Layout;
use super::{RerunError, open};
use crate::run::{Frame, Live, RunEnd, RunMeta, Snapshot, Steer};
use std::path::Path;

/// What a recording yields, in order.
#[derive(Clone, Debug)]
pub enum Item {
    Frame(Frame),
    /// A full picture of the system (e.g. a keyframe restored into an engine).
    Snapshot(Box<Snapshot>, Live),
    Steer(u64, f64, Steer),
}

/// Rows are sent in columns of this many samples.
const COLUMN: usize = 4096;

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ExportStats {
    /// Frames read from the recording.
    pub frames: u64,
    /// Frames written as series samples.
    pub samples: u64,
    pub pictures: u64,
    pub steers: u64,
}

/// Write `items` through the layout into `layout`'s stream: every `every`-th frame (1 = all),
/// plus always the last one; every snapshot.
pub fn export_into(
    layout: &mut Layout,
    meta: &RunMeta,
    items: impl IntoIterator<Item = Item>,
    every: u64,
    end: Option<&RunEnd>,
) -> Result<ExportStats, RerunError> {
    let sdk = |e: rerun::RecordingStreamError| RerunError::Sdk(e.to_string());
    let every = every.max(1);
    let mut stats = ExportStats::default();
    layout.start(meta).map_err(sdk)?;
    let mut held: Option<Frame> = None;
    for item in items {
        // SIGINT / SIGTERM: stop here and finish the file with what it has.
        if stats.frames.is_multiple_of(4096) && crate::run::interrupted() {
            break;
        }
        match item {
            Item::Frame(f) => {
                stats.frames += 1;
                if (stats.frames - 1).is_multiple_of(every) {
                    layout.push_frame(&f);
                    stats.samples += 1;
                    held = None;
                    if layout.pending() >= COLUMN {
                        layout.flush_series().map_err(sdk)?;
                    }
                } else {
                    held = Some(f);
                }
            }
            Item::Snapshot(snap, live) => {
                layout.flush_series().map_err(sdk)?;
                layout.snapshot(&snap, &live).map_err(sdk)?;
                stats.pictures += 1;
            }
            Item::Steer(i, t, change) => {
                layout.steer(i, t, &change).map_err(sdk)?;
                stats.steers += 1;
            }
        }
    }
    if let Some(f) = held {
        layout.push_frame(&f);
        stats.samples += 1;
    }
    layout.flush_series().map_err(sdk)?;
    if let Some(end) = end {
        layout.end(end).map_err(sdk)?;
    }
    Ok(stats)
}

/// Convert into an `.rrd` file at `out` (finished and closed on return).
pub fn export_rrd(
    out: &Path,
    meta: &RunMeta,
    items: impl IntoIterator<Item = Item>,
    every: u64,
    end: Option<&RunEnd>,
) -> Result<ExportStats, RerunError> {
    let rec = open::save(out, &meta.scene_name)?;
    let mut layout = Layout::new(rec);
    let stats = export_into(&mut layout, meta, items, every, end)?;
    layout
        .stream()
        .flush_blocking()
        .map_err(|e| RerunError::Save {
            path: out.to_path_buf(),
            why: e.to_string(),
        })?;
    // Dropping the last handle finishes the file (footer, close).
    drop(layout);
    Ok(stats)
}

/// The `--every` that keeps about `target` samples of `frames`.
pub fn every_for(frames: u64, target: u64) -> u64 {
    frames.div_ceil(target.max(1)).max(1)
}
