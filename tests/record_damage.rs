//! Files a crash leaves behind: killed mid-run (readable up to the last flush), a panic
//! (finished as `aborted`), truncated or with a flipped byte (what is intact is read, the
//! rest reported, never a panic), and what the reader commands say about them.

#[path = "support/mock.rs"]
mod mock;

use grainline::record::{McapSink, Recording, Tail};
use grainline::replay::{self, Engine, VerifyOptions};
use grainline::run::Sink;
use mock::{MockEngine, meta, record};
use std::path::Path;
use std::process::Command;

/// Writes `steps` frames, flushing after `flush_at`, then vanishes like a SIGKILLed process.
fn killed_run(path: &Path, steps: u64, flush_at: u64) {
    let (scene, meta) = meta("chain", 1, 400);
    let mut sim = MockEngine { steps }.build(&scene).unwrap();
    let live = path.with_extension("live");
    let mut sink = McapSink::create(&live, &meta).unwrap();
    sink.start(&meta, Some(&sim.keyframe())).unwrap();
    while !sim.finished() {
        let f = sim.step();
        sink.frame(&f).unwrap();
        if f.index() % 400 == 0 {
            sink.keyframe(f.index(), sim.time(), &sim.keyframe())
                .unwrap();
        }
        if f.index() == flush_at {
            sink.tick().unwrap();
        }
    }
    // No finish, no drop: buffered bytes and the open chunk are lost, as after SIGKILL.
    std::mem::forget(sink);
    // The writer thread lives on (chunks handed to it before the "kill" still land), so
    // the file as it is at this moment, copied, is what a kill would leave.
    std::fs::copy(&live, path).unwrap();
}

#[test]
fn a_killed_run_reads_up_to_the_last_flush_and_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("killed.mcap");
    killed_run(&path, 3000, 1500);
    let rec = Recording::open(&path).unwrap();
    assert!(!rec.finished());
    assert_ne!(rec.tail, Tail::Finished);
    assert!(rec.end.is_none());
    assert!(
        rec.frames.count >= 1500 && rec.frames.count < 3000,
        "{}",
        rec.frames.count
    );
    assert_eq!(rec.frames.last_index, rec.frames.count);
    let r =
        replay::verify_with(&rec, &MockEngine { steps: 3000 }, &VerifyOptions::default()).unwrap();
    assert_eq!((r.mismatch, r.frames_checked), (None, rec.frames.count));
    // The CLI says so too.
    let out = mock::grainline_ok(["inspect", "--json", path.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["finished"], false);
    assert_eq!(v["steps"], rec.frames.last_index);
}

#[test]
fn a_run_killed_right_after_start_still_has_its_scene() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("early.mcap");
    killed_run(&path, 50, 0);
    let rec = Recording::open(&path).unwrap();
    assert_eq!((rec.finished(), rec.keyframes.len()), (false, 1));
    assert_eq!(rec.meta.kind, "chain");
}

#[test]
fn a_panicking_run_leaves_a_finished_file_marked_aborted() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("panic.mcap");
    let p = path.clone();
    let joined = std::thread::spawn(move || {
        let (scene, meta) = meta("gas", 1, 100);
        let mut sim = MockEngine { steps: 1000 }.build(&scene).unwrap();
        let mut sink = McapSink::create(&p, &meta).unwrap();
        sink.start(&meta, Some(&sim.keyframe())).unwrap();
        for _ in 0..321 {
            sink.frame(&sim.step()).unwrap();
        }
        panic!("engine blew up");
    })
    .join();
    assert!(joined.is_err());
    let rec = Recording::open(&path).unwrap();
    assert!(rec.finished());
    let end = rec.end.unwrap();
    assert_eq!(
        (end.reason.as_str(), end.index, rec.frames.count),
        ("aborted", 321, 321)
    );
}

fn lcg(state: &mut u64) -> u64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    *state >> 33
}

fn no_panic_open(bytes: Vec<u8>) -> Result<Recording, String> {
    no_panic(bytes, Recording::from_bytes)
}

fn no_panic(
    bytes: Vec<u8>,
    read: fn(Vec<u8>, &Path) -> Result<Recording, grainline::record::RecordError>,
) -> Result<Recording, String> {
    std::panic::catch_unwind(|| read(bytes, Path::new("x.mcap")))
        .map_err(|_| "reader panicked".to_string())
        .and_then(|r| r.map_err(|e| e.to_string()))
}

#[test]
fn every_single_byte_flip_is_noticed_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flip.mcap");
    let good = record(&path, "gas", 600, 1, 200);
    let bytes = std::fs::read(&path).unwrap();
    let mut seed = 7;
    for _ in 0..1500 {
        let mut b = bytes.clone();
        let at = lcg(&mut seed) as usize % b.len();
        b[at] ^= 1 << (lcg(&mut seed) % 8);
        // Through the frame index and with the checking pass.
        for read in [Recording::from_bytes, Recording::from_bytes_checked] {
            match no_panic(b.clone(), read) {
                // What is intact is read, and the damage is reported, never passed over.
                Ok(rec) => {
                    assert!(
                        !rec.damage().is_empty(),
                        "flip at byte {at} of {} went unnoticed",
                        bytes.len()
                    );
                    assert!(rec.frames.count <= good.frames.count, "flip at {at}");
                }
                Err(e) => assert!(!e.contains("panicked"), "flip at byte {at} panicked"),
            }
        }
    }
}

/// Where each chunk of frames ends in `bytes` and how many frames it holds.
fn chunk_ends(rec: &Recording, bytes: &[u8]) -> Vec<(usize, u64)> {
    rec.frame_chunks()
        .iter()
        .map(|c| {
            let o = c.offset as usize;
            let len = u64::from_le_bytes(bytes[o + 1..o + 9].try_into().unwrap()) as usize;
            (o + 9 + len, c.count)
        })
        .collect()
}

#[test]
fn a_cut_anywhere_reads_every_whole_chunk_before_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.mcap");
    let good = record(&path, "chain", 30000, 1, 5000);
    let bytes = std::fs::read(&path).unwrap();
    let ends = chunk_ends(&good, &bytes);
    assert!(ends.len() >= 3, "{ends:?}");
    let mut seed = 11;
    for _ in 0..300 {
        let cut = 1 + lcg(&mut seed) as usize % (bytes.len() - 1);
        let whole: u64 = ends.iter().filter(|e| e.0 <= cut).map(|e| e.1).sum();
        match no_panic_open(bytes[..cut].to_vec()) {
            Ok(rec) => {
                assert!(!rec.finished(), "cut at {cut} looks finished");
                assert_eq!(rec.frames.count, whole, "cut at {cut}");
                let read = rec.frames().map(Result::unwrap).count() as u64;
                assert_eq!(read, whole, "cut at {cut}");
            }
            // Only before the scene is in the file.
            Err(e) => assert!(whole == 0 && !e.contains("panicked"), "cut at {cut}: {e}"),
        }
    }
}

#[test]
fn every_reader_command_reads_what_is_left_of_a_truncated_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("whole.mcap");
    mock::gas_recording(&path);
    let good = std::fs::read(&path).unwrap();
    let mut seed = 3;
    let mut tried = 0;
    while tried < 10 {
        let cut = 8 + lcg(&mut seed) as usize % (good.len() - 8);
        let last = match Recording::from_bytes(good[..cut].to_vec(), &path) {
            Ok(rec) if rec.lost_anything() => grainline::replay::seek::last_step(&rec),
            _ => continue, // a record boundary (a valid unfinished file), or before the scene
        };
        tried += 1;
        let bad = dir.path().join(format!("cut-{cut}.mcap"));
        std::fs::write(&bad, &good[..cut]).unwrap();
        for (args, code) in [
            (&["inspect", "--json"][..], 0),
            (&["verify"], 1),
            // Replay reaches any step up to the last one the file still holds.
            (
                &["replay", "--headless", "--json", "--at", "10"],
                if last >= 10 { 0 } else { 2 },
            ),
        ] {
            let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
                .args(args)
                .arg(&bad)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(
                out.status.code(),
                Some(code),
                "{args:?} on a cut at {cut}: {err}"
            );
            assert!(
                err.contains("is damaged") && err.contains("byte "),
                "{args:?}: {err}"
            );
            assert!(!err.contains("panicked"), "{args:?}: {err}");
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 64,
        failure_persistence: None,
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// Random flips, cuts and insertions: the reader never panics, and what it reads is
    /// a part of the original (never more frames, never a frame that was not there).
    #[test]
    fn the_reader_survives_mutated_files(
        edits in proptest::collection::vec((0u8..3, proptest::prelude::any::<u32>(), proptest::prelude::any::<u8>()), 1..6)
    ) {
        let (bytes, frames) = small_recording();
        let mut b = bytes.clone();
        for (kind, at, v) in edits {
            let at = at as usize % b.len();
            match kind {
                0 => b[at] ^= v | 1,
                1 => b.truncate(at.max(1)),
                _ => b.insert(at, v),
            }
        }
        for read in [Recording::from_bytes, Recording::from_bytes_checked] {
            if let Ok(rec) = no_panic(b.clone(), read) {
                proptest::prop_assert!(rec.frames.count <= frames.len() as u64);
                let read = std::panic::catch_unwind(|| {
                    rec.frames().filter_map(Result::ok).collect::<Vec<_>>()
                });
                proptest::prop_assert!(read.is_ok(), "streaming frames panicked");
                for f in read.unwrap() {
                    proptest::prop_assert_eq!(Some(&f), frames.get((f.index() as usize).wrapping_sub(1)));
                }
            }
        }
    }
}

/// A small recording (a few chunks) and its frames, made once.
fn small_recording() -> (Vec<u8>, Vec<grainline::run::Frame>) {
    static ONCE: std::sync::OnceLock<(Vec<u8>, Vec<grainline::run::Frame>)> =
        std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("small.mcap");
        let rec = record(&path, "chain", 12000, 1, 4000);
        let frames = rec.frames().map(Result::unwrap).collect();
        (std::fs::read(&path).unwrap(), frames)
    })
    .clone()
}

#[test]
fn inspect_says_in_words_why_a_file_is_unfinished() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("killed.mcap");
    killed_run(&path, 3000, 1500);
    let out = mock::grainline_ok(["inspect", path.to_str().unwrap()]);
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(!s.contains("UNFINISHED") && !s.contains("Cut)"), "{s}");
    assert!(s.contains("unfinished: the file stops"), "{s}");
}

#[test]
fn a_reader_that_goes_away_ends_inspect_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("many.mcap");
    // A keyframe every step: the JSON is larger than a pipe holds, so the write must fail.
    record(&path, "chain", 3000, 1, 1);
    let mut child = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(["inspect", "--json"])
        .arg(&path)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.is_empty(), "{err}");
    assert_ne!(out.status.code(), Some(101), "a panic's exit code");
}
