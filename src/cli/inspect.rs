//! `grainline inspect FILE.mcap`: what a recording holds, and whether it was finished.

use super::{CliResult, Failure};
use crate::record::{Recording, Tail};
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// A recording written by `grainline run` (finished or cut off by a kill).
    pub file: PathBuf,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also print the recorded scene (text mode).
    #[arg(long)]
    pub scene: bool,
    /// Include the recorded frame at this step, decoded (repeatable; JSON `frames_at`).
    #[arg(long = "frame", value_name = "STEP")]
    pub frames: Vec<u64>,
}

pub fn main(args: &InspectArgs) -> CliResult {
    let rec = Recording::open_checked(&args.file).map_err(|e| Failure::Input(e.into()))?;
    warn_damage(&rec);
    let mut v = describe(&rec);
    let mut at = Vec::new();
    for &step in &args.frames {
        let f = rec
            .frames_from(step)
            .next()
            .transpose()
            .map_err(|e| Failure::Input(e.into()))?;
        match f.filter(|f| f.index() == step) {
            Some(f) => at.push(f),
            None => {
                return Err(Failure::Input(anyhow::anyhow!(
                    "no frame recorded at step {step}"
                )));
            }
        }
    }
    v["frames_at"] = serde_json::to_value(&at).expect("frames serialise");
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("json values serialise")
        );
        return Ok(());
    }
    let m = &rec.meta;
    println!("{}", rec.path.display());
    println!(
        "  scene    {} ({}), seed {}, grainline {}, schema v{}",
        m.scene_name, m.kind, m.seed, m.version, rec.schema_version
    );
    let state = match (&rec.end, rec.finished()) {
        (Some(e), true) => format!(
            "finished: {}{}",
            e.reason,
            if e.detail.is_empty() {
                String::new()
            } else {
                format!(" ({})", e.detail)
            }
        ),
        (None, true) => "finished (no end record)".into(),
        (_, false) => format!(
            "unfinished: {}; readable up to step {}",
            unfinished(rec.tail),
            rec.frames.last_index
        ),
    };
    println!("  state    {state}");
    for d in rec.damage() {
        let label = if d.lost { "damaged" } else { "note" };
        println!("  {label:<8} {}", d.describe());
    }
    let f = &rec.frames;
    println!(
        "  frames   {} (steps {}..={}, every {}), t = {} .. {}",
        f.count, f.first_index, f.last_index, m.every, f.t_first, f.t_last
    );
    let mut kf: Vec<String> = rec.keyframes.iter().map(|k| k.index.to_string()).collect();
    let shown = kf.len();
    if shown > 12 {
        // A long run's keyframes: the first and last few (all of them in --json).
        kf.splice(6..shown - 6, ["…".to_string()]);
    }
    println!(
        "  keyframes {} at steps [{}] (every {})",
        shown,
        kf.join(", "),
        m.keyframe_every
    );
    for s in &rec.steers {
        println!("  steer    after step {}: {}", s.index, s.change.describe());
    }
    println!(
        "  size     {} bytes ({:.1} bytes per frame)",
        rec.bytes,
        per_frame(&rec)
    );
    for c in &rec.channels {
        println!(
            "  channel  {:<16} {:>10} messages  {} ({})",
            c.topic, c.messages, c.schema, c.encoding
        );
    }
    for f in &at {
        println!(
            "  frame    {}",
            serde_json::to_string(f).expect("frames serialise")
        );
    }
    if args.scene {
        print!("\n{}", m.scene_toml);
    }
    Ok(())
}

/// Why a file has no footer, in words.
pub fn unfinished(tail: Tail) -> &'static str {
    match tail {
        Tail::Finished => "finished",
        Tail::Cut => {
            "the file stops after its last whole record, without the summary and footer a \
             finished run writes (the run was killed, or the file was cut)"
        }
        Tail::OpenChunk => {
            "the file stops inside a chunk the writer never closed (the run was killed \
             while writing it)"
        }
    }
}

/// Warn on stderr about what a damaged recording lost (the command goes on with the rest).
pub fn warn_damage(rec: &Recording) {
    let lost: Vec<_> = rec.damage().iter().filter(|d| d.lost).collect();
    if lost.is_empty() {
        return;
    }
    eprintln!(
        "warning: {} is damaged: {} part{} skipped, the rest is read (`grainline recover` \
         writes a clean copy of it)",
        rec.path.display(),
        lost.len(),
        if lost.len() == 1 { "" } else { "s" }
    );
    for d in lost {
        eprintln!("  skipped  {}", d.describe());
    }
}

fn per_frame(rec: &Recording) -> f64 {
    if rec.frames.count == 0 {
        0.0
    } else {
        rec.bytes as f64 / rec.frames.count as f64
    }
}

/// The `--json` object (also what `scripts/check-mcap.py` compares against).
pub fn describe(rec: &Recording) -> serde_json::Value {
    let m = &rec.meta;
    json!({
        "path": rec.path.display().to_string(),
        "finished": rec.finished(),
        "tail": rec.tail,
        "damaged": rec.lost_anything(),
        "damage": rec.damage(),
        "end": rec.end,
        "scene_name": m.scene_name,
        "kind": m.kind,
        "seed": m.seed,
        "version": m.version,
        "schema_version": rec.schema_version,
        "every": m.every,
        "keyframe_every": m.keyframe_every,
        "steps": rec.frames.last_index,
        "frames": rec.frames,
        "time_span": [rec.frames.t_first, rec.frames.t_last],
        "keyframes": rec.keyframes.iter().map(|k| json!({"index": k.index, "t": k.t, "bytes": k.state.len()})).collect::<Vec<_>>(),
        "steers": rec.steers.iter().map(|s| json!({"index": s.index, "t": s.t, "change": s.change})).collect::<Vec<_>>(),
        "channels": rec.channels,
        "bytes": rec.bytes,
        "bytes_per_frame": per_frame(rec),
        "scene_toml": m.scene_toml,
    })
}
