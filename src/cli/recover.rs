//! `grainline recover IN.mcap OUT.mcap`: a clean, finished, indexed copy of everything a
//! damaged, cut or killed recording still holds, written by our own writer in the layout a
//! run writes (so every reader takes its fast path), and a list of what was dropped. OUT is
//! created exclusively: recover never replaces a file.

use super::{CliResult, Failure};
use crate::record::proto::Enc;
use crate::record::schema;
use crate::record::sink::{CHUNK_SIZE, Ids, log_time};
use crate::record::write::McapWriter;
use crate::record::{METADATA_NAME, RecordError, Recording};
use crate::run::Frame;
use anyhow::anyhow;
use serde_json::json;
use std::cell::Cell;
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct RecoverArgs {
    /// The damaged (or cut, or unfinished) recording.
    pub input: PathBuf,
    /// The copy to write; must not exist yet.
    pub output: PathBuf,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Frames handed to the writer at once.
const BATCH: usize = 4096;

pub fn main(args: &RecoverArgs) -> CliResult {
    let rec = Recording::open_checked(&args.input).map_err(|e| Failure::Input(e.into()))?;
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&args.output)
        .map_err(|e| {
            Failure::Input(if e.kind() == std::io::ErrorKind::AlreadyExists {
                anyhow!(
                    "{} exists: recover writes a new file and never replaces one (name another)",
                    args.output.display()
                )
            } else {
                anyhow!("cannot create {}: {e}", args.output.display())
            })
        })?;
    if let Err(e) = copy(&rec, file) {
        // Only what this command created goes.
        let _ = std::fs::remove_file(&args.output);
        return Err(Failure::Input(anyhow!(
            "cannot write {}: {e}",
            args.output.display()
        )));
    }
    let back = Recording::open_checked(&args.output).map_err(|e| {
        Failure::Check(anyhow!(
            "the copy {} does not read back: {e}",
            args.output.display()
        ))
    })?;
    if !back.finished() || back.lost_anything() || back.frames != rec.frames {
        return Err(Failure::Check(anyhow!(
            "the copy {} does not hold what was read ({} frames of {})",
            args.output.display(),
            back.frames.count,
            rec.frames.count
        )));
    }
    let dropped: Vec<_> = rec.damage().iter().filter(|d| d.lost).collect();
    if args.json {
        let v = json!({
            "input": args.input.display().to_string(),
            "output": args.output.display().to_string(),
            "finished": back.finished(),
            "input_finished": rec.finished(),
            "frames": rec.frames,
            "keyframes": rec.keyframes.len(),
            "steers": rec.steers.len(),
            "end": rec.end.is_some(),
            "dropped": dropped,
            "notes": rec.damage().iter().filter(|d| !d.lost).collect::<Vec<_>>(),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("json values serialise")
        );
        return Ok(());
    }
    let f = &rec.frames;
    println!(
        "recovered {} frames (steps {}..={}), {} keyframes, {} steers{} into {}",
        f.count,
        f.first_index,
        f.last_index,
        rec.keyframes.len(),
        rec.steers.len(),
        if rec.end.is_some() {
            ", the end record"
        } else {
            " (no end record: the run did not finish its file)"
        },
        args.output.display()
    );
    if dropped.is_empty() {
        println!(
            "dropped nothing: every record of {} was intact",
            args.input.display()
        );
    }
    for d in dropped {
        println!("dropped  {}", d.describe());
    }
    for d in rec.damage().iter().filter(|d| !d.lost) {
        println!("note     {}", d.describe());
    }
    Ok(())
}

/// A keyframe or steer, in the order the run wrote them.
enum Event<'a> {
    Key(&'a crate::record::KeyframeEntry),
    Steer(&'a crate::record::SteerEntry),
}

/// Write everything `rec` holds into `file`, in a run's layout: the scene, then frames
/// with keyframes and steers where they happened (after the frame of their index), then
/// the end record.
fn copy(rec: &Recording, file: std::fs::File) -> Result<(), RecordError> {
    let meta = &rec.meta;
    let library = format!("grainline {} (recover)", env!("CARGO_PKG_VERSION"));
    let mut w = McapWriter::create(file, &library, CHUNK_SIZE)?;
    let map: BTreeMap<String, String> = match &rec.metadata {
        Some(m) => m.iter().cloned().collect(),
        None => [
            ("scene_toml", meta.scene_toml.clone()),
            ("scene_name", meta.scene_name.clone()),
            ("kind", meta.kind.clone()),
            ("seed", meta.seed.to_string()),
            ("version", meta.version.clone()),
            ("schema_version", rec.schema_version.to_string()),
            ("every", meta.every.to_string()),
            ("keyframe_every", meta.keyframe_every.to_string()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
    };
    w.metadata(METADATA_NAME, &map)?;
    let dropped: Vec<String> = rec
        .damage()
        .iter()
        .filter(|d| d.lost)
        .map(|d| d.describe())
        .collect();
    if !dropped.is_empty() {
        // Say in the copy itself that it is not the whole run.
        let note: BTreeMap<String, String> = [
            ("source".to_string(), rec.path.display().to_string()),
            ("dropped".to_string(), dropped.join("\n")),
        ]
        .into_iter()
        .collect();
        w.metadata("grainline.recovered", &note)?;
    }
    let ids = Ids::define(&mut w, &meta.kind);
    // One sequence for every message, as a run numbers them.
    let seq = Cell::new(0u32);
    let alone = |w: &mut McapWriter, ch: u16, t: f64, data: &[u8]| {
        let s = seq.get();
        seq.set(s.wrapping_add(1));
        w.message_alone(ch, s, log_time(t), data)
    };
    let mut scene = Vec::new();
    let mut e = Enc::new(&mut scene);
    e.string(1, &meta.scene_toml);
    e.string(2, &meta.scene_name);
    e.string(3, &meta.kind);
    e.uint(4, meta.seed);
    e.string(5, &meta.version);
    e.uint(6, rec.schema_version as u64);
    e.uint(7, meta.every);
    e.uint(8, meta.keyframe_every);
    alone(&mut w, ids.scene, 0.0, &scene)?;
    let mut events: Vec<(u64, u64, Event)> = rec
        .keyframes
        .iter()
        .map(|k| (k.index, k.order, Event::Key(k)))
        .chain(
            rec.steers
                .iter()
                .map(|s| (s.index, s.order, Event::Steer(s))),
        )
        .collect();
    events.sort_by_key(|e| (e.0, e.1));
    let mut events = events.into_iter().peekable();
    let event = |w: &mut McapWriter, e: Event| match e {
        Event::Key(k) => alone(
            w,
            ids.keyframe,
            k.t,
            &schema::encode_keyframe(k.index, k.t, &k.state),
        ),
        Event::Steer(s) => alone(
            w,
            ids.steer,
            s.t,
            &schema::encode_steer(s.index, s.t, &s.change),
        ),
    };
    let mut batch: Vec<Frame> = Vec::with_capacity(BATCH);
    let put = |w: &mut McapWriter, batch: &mut Vec<Frame>| -> Result<(), RecordError> {
        w.frames(
            ids.frame,
            seq.get(),
            batch,
            |f| (f.index(), f.time(), log_time(f.time())),
            |f, b: &mut [u8; schema::FRAME_MAX]| match f {
                Frame::Chain(c) => {
                    schema::put_chain(c, b.first_chunk_mut().expect("FRAME_MAX fits"))
                }
                Frame::Gas(g) => schema::put_gas(g, b.first_chunk_mut().expect("FRAME_MAX fits")),
            },
        )?;
        seq.set(seq.get().wrapping_add(batch.len() as u32));
        batch.clear();
        Ok(())
    };
    for f in rec.frames() {
        let f = f?;
        while let Some((_, _, e)) = events.next_if(|e| e.0 < f.index()) {
            put(&mut w, &mut batch)?;
            event(&mut w, e)?;
        }
        batch.push(f);
        if batch.len() == BATCH {
            put(&mut w, &mut batch)?;
        }
    }
    put(&mut w, &mut batch)?;
    for (_, _, e) in events {
        event(&mut w, e)?;
    }
    if let Some(end) = &rec.end {
        let mut b = Vec::new();
        let mut e = Enc::new(&mut b);
        e.string(1, &end.reason);
        e.string(2, &end.detail);
        e.uint(3, end.index);
        e.double(4, end.t);
        e.double(5, end.wall_s);
        e.string(
            6,
            &serde_json::to_string(&end.summary).unwrap_or_else(|_| "null".into()),
        );
        alone(&mut w, ids.end, end.t, &b)?;
    }
    w.finish()
}
