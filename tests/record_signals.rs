//! Real signals to a real headless `grainline run` child: SIGTERM finishes the file (final
//! keyframe, end message) and it verifies; after SIGKILL the file is readable up to the last
//! flush, `inspect` says unfinished with its step count and `verify` checks those steps.

use grainline::record::Recording;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_grainline");

/// A headless run that would go on for hours, recording to `path`.
fn start(path: &Path, scene: &str, sets: &[&str]) -> Child {
    let mut c = Command::new(BIN);
    c.args(["run", scene, "--headless", "--json", "--record"])
        .arg(path);
    for s in sets {
        c.args(["--set", s]);
    }
    c.stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("grainline starts")
}

/// Wait until the file holds at least `frames` flushed frames (the sink flushes every second).
fn wait_for_frames(child: &mut Child, path: &Path, frames: u64) {
    let t0 = Instant::now();
    loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was signalled"
        );
        if let Ok(rec) = Recording::open(path)
            && rec.frames.count >= frames
        {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no frames flushed in 120 s"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .expect("kill runs")
        .success();
    assert!(ok, "kill {sig} failed");
}

fn finish(child: Child) -> Output {
    child.wait_with_output().expect("the child is waited for")
}

fn cli(args: &[&str], path: &Path) -> (Option<i32>, serde_json::Value, String) {
    let out = Command::new(BIN).args(args).arg(path).output().unwrap();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (
        out.status.code(),
        v,
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn sigterm_finishes_the_file(scene: &str, sets: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("term.mcap");
    let mut child = start(&path, scene, sets);
    wait_for_frames(&mut child, &path, 1);
    signal(&child, "-TERM");
    let out = finish(child);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "128 + SIGTERM: {stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["end"], "interrupted", "{v}");

    let rec = Recording::open(&path).unwrap();
    assert!(rec.finished(), "{:?}", rec.tail);
    let end = rec.end.as_ref().unwrap();
    assert_eq!(end.reason, "interrupted");
    assert_eq!(end.index, rec.frames.last_index);
    let last_kf = rec.keyframes.last().unwrap();
    assert_eq!(
        last_kf.index, end.index,
        "the final keyframe is at the last step"
    );

    let (code, inspect, err) = cli(&["inspect", "--json"], &path);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(inspect["finished"], true);
    assert_eq!(inspect["steps"], end.index);

    let (code, report, err) = cli(&["verify", "--json"], &path);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(report["ok"], true);
    assert_eq!(report["frames_checked"], rec.frames.count);
}

#[test]
fn sigterm_to_a_headless_chain_run_leaves_a_finished_file_that_verifies() {
    sigterm_finishes_the_file(
        "chain-sonic-b4",
        &[
            "chain.grains=200",
            "run.t_end=1e9",
            "record.keyframe_every=2000",
        ],
    );
}

#[test]
fn sigterm_to_a_headless_gas_run_leaves_a_finished_file_that_verifies() {
    sigterm_finishes_the_file("gas-m-3-6", &["run.t_end=1e8"]);
}

#[test]
fn after_sigkill_inspect_says_unfinished_and_verify_checks_what_is_there() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("kill.mcap");
    let mut child = start(&path, "gas-m-3-6", &["gas.grains=300", "run.t_end=1e9"]);
    // At least two flushes' worth, so the file holds real frames and keyframes.
    wait_for_frames(&mut child, &path, 50_000);
    signal(&child, "-KILL");
    let out = finish(child);
    assert_eq!(out.status.code(), None, "killed by a signal");

    let rec = Recording::open(&path).unwrap();
    assert!(!rec.finished());
    assert!(rec.end.is_none());
    assert!(rec.frames.count >= 50_000);
    assert_eq!(rec.frames.last_index, rec.frames.count);

    let (code, inspect, err) = cli(&["inspect", "--json"], &path);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(inspect["finished"], false);
    assert_eq!(inspect["steps"], rec.frames.last_index);

    let (code, report, err) = cli(&["verify", "--json"], &path);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(report["ok"], true);
    assert_eq!(report["file_finished"], false);
    assert_eq!(report["frames_checked"], rec.frames.count);
    assert_eq!(report["last_step"], rec.frames.last_index);
}
