//! A recording and the free space of its disk: a warning when it runs low, and below the
//! reserve a stop that leaves the file finished and readable (the run goes on, exits 1 and
//! says so). `GRAINLINE_DISK_RESERVE` moves the reserve, so no disk has to be filled.

use grainline::record::estimate::free_bytes;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_grainline");

fn run(dir: &std::path::Path, reserve: u64) -> (std::process::Output, serde_json::Value) {
    let out = Command::new(BIN)
        .args([
            "run",
            "gas",
            "--headless",
            "--json",
            "--set",
            "run.t_end=50",
            "--record",
        ])
        .arg(dir.join("g.mcap"))
        .env("GRAINLINE_DISK_RESERVE", reserve.to_string())
        .env("GRAINLINE_QUIET", "1")
        .output()
        .unwrap();
    let v = serde_json::from_slice(&out.stdout).unwrap();
    (out, v)
}

#[test]
fn below_the_reserve_the_recording_stops_finished() {
    let d = tempfile::tempdir().unwrap();
    let (out, v) = run(d.path(), u64::MAX / 8);
    assert_eq!(out.status.code(), Some(1));
    let err = v["recording"]["error"].as_str().unwrap();
    assert!(err.starts_with("recording stopped at step"), "{err}");
    assert!(err.contains("is finished and readable"), "{err}");
    assert_eq!(v["recording"]["ok"], false);
    assert_eq!(v["end"], "finished", "the run itself went on to its end");
    let file = d.path().join("g.mcap");
    let inspect = Command::new(BIN)
        .arg("inspect")
        .arg(&file)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&inspect.stdout);
    assert!(text.contains("finished: interrupted"), "{text}");
    assert!(text.contains("below the reserve"), "{text}");
    let verify = Command::new(BIN).arg("verify").arg(&file).output().unwrap();
    assert!(
        verify.status.success(),
        "{}",
        String::from_utf8_lossy(&verify.stderr)
    );
}

#[test]
fn low_space_warns_and_records_on() {
    let d = tempfile::tempdir().unwrap();
    let free = free_bytes(&d.path().join("g.mcap")).unwrap();
    // Free space is between the reserve and four times it: a warning, no stop.
    let (out, v) = run(d.path(), free / 2);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(v["recording"]["ok"], true);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning: disk space low:"), "{err}");
    assert!(err.contains("recording stops below"), "{err}");
    assert_eq!(
        err.matches("disk space low").count(),
        1,
        "warned once: {err}"
    );
}
