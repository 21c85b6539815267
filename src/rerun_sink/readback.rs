//! Reading an `.rrd` file back (the SDK's own decoder): which entities it holds, how many rows
//! each, on which timelines. For tests and `grainline export`'s report; offline, no viewer.

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct EntityStats {
    /// Rows on the timelines (static rows not counted).
    pub rows: u64,
    pub static_rows: u64,
    pub timelines: BTreeSet<String>,
    /// Component identifiers, e.g. `Scalars:scalars`, `Points2D:positions`.
    pub components: BTreeSet<String>,
    /// First and last `step` value seen.
    pub steps: Option<(i64, i64)>,
}

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct RrdSummary {
    pub application_ids: BTreeSet<String>,
    pub chunks: u64,
    pub entities: BTreeMap<String, EntityStats>,
}

impl RrdSummary {
    pub fn rows(&self, entity: &str) -> u64 {
        self.entities.get(entity).map_or(0, |e| e.rows)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot open {0}: {1}")]
    Open(String, std::io::Error),
    #[error("{0} is not a readable .rrd file: {1}")]
    Decode(String, String),
}

/// Decode every message of an `.rrd` file and tally it per entity.
pub fn summarize(path: &Path) -> Result<RrdSummary, ReadError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| ReadError::Open(name.clone(), e))?;
    let decoder = DecoderApp::decode_eager(std::io::BufReader::new(file))
        .map_err(|e| ReadError::Decode(name.clone(), e.to_string()))?;
    let mut out = RrdSummary::default();
    for msg in decoder {
        let msg = msg.map_err(|e| ReadError::Decode(name.clone(), e.to_string()))?;
        match msg {
            LogMsg::SetStoreInfo(info) => {
                out.application_ids
                    .insert(info.info.application_id().to_string());
            }
            LogMsg::ArrowMsg(_, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow)
                    .map_err(|e| ReadError::Decode(name.clone(), e.to_string()))?;
                tally(&mut out, &chunk);
            }
            LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    Ok(out)
}

fn tally(out: &mut RrdSummary, chunk: &Chunk) {
    out.chunks += 1;
    let path = chunk.entity_path().to_string();
    let path = path.trim_start_matches('/').to_string();
    let e = out.entities.entry(path).or_default();
    let n = chunk.num_rows() as u64;
    if chunk.is_static() {
        e.static_rows += n;
    } else {
        e.rows += n;
    }
    for (name, col) in chunk.timelines() {
        e.timelines.insert(name.to_string());
        if name.as_str() == super::layout::STEP {
            let times = col.times_raw();
            if let (Some(lo), Some(hi)) = (times.iter().min(), times.iter().max()) {
                e.steps = Some(match e.steps {
                    Some((a, b)) => (a.min(*lo), b.max(*hi)),
                    None => (*lo, *hi),
                });
            }
        }
    }
    for d in chunk.component_descriptors() {
        e.components.insert(d.component.to_string());
    }
}
