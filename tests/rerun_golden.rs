//! `grainline export` on the golden recordings in `tests/golden/` (how they were made:
//! `tests/golden/README.md`): the `.rrd` read back with the SDK's decoder must hold one series
//! row per recorded frame (or per kept frame with `--every`), one picture per keyframe, and
//! match the stored summary `tests/golden/*.rrd.json` (entities, rows, timelines, components;
//! `GRAINLINE_BLESS=1` rewrites it after an intended change).
#![cfg(feature = "rerun")]

use grainline::record::Recording;
use grainline::rerun_sink::{layout, readback};
use std::path::{Path, PathBuf};
use std::process::Command;

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

fn export(mcap: &Path, out: &Path, extra: &[&str]) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .arg("export")
        .arg(mcap)
        .arg("--rrd")
        .arg(out)
        .arg("--json")
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn check_against_stored(summary: &readback::RrdSummary, stored: &str) {
    let got = serde_json::to_string_pretty(summary).unwrap() + "\n";
    let path = golden(stored);
    if std::env::var_os("GRAINLINE_BLESS").is_some() {
        std::fs::write(&path, &got).unwrap();
    }
    let want = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (GRAINLINE_BLESS=1 writes it)", path.display()));
    assert_eq!(got, want, "export summary differs from {stored}");
}

#[test]
fn chain_golden_full_and_decimated() {
    // The schema-1 file the stored summary was made from (chain-small.mcap was regenerated
    // for schema 2 without the `rerun` feature at hand to re-bless the summary).
    let mcap = golden("chain-small-v1.mcap");
    let rec = Recording::open(&mcap).unwrap();
    let (frames, first, last) = (
        rec.frames.count,
        rec.frames.first_index,
        rec.frames.last_index,
    );
    let keyframes = rec.keyframes.len() as u64;
    let dir = tempfile::tempdir().unwrap();

    let out = dir.path().join("full.rrd");
    let report = export(&mcap, &out, &["--full"]);
    assert_eq!(report["frames"], frames);
    assert_eq!(report["samples"], frames);
    assert_eq!(report["pictures"], keyframes);
    let s = readback::summarize(&out).unwrap();
    assert!(s.application_ids.contains("grainline"));
    for p in layout::series_paths("chain") {
        let e = &s.entities[p];
        assert_eq!(e.rows, frames, "{p}");
        assert_eq!(e.steps, Some((first as i64, last as i64)), "{p}");
        assert!(e.timelines.contains(layout::STEP) && e.timelines.contains(layout::SIM_TIME));
    }
    for p in [
        layout::CHAIN_VELOCITY,
        layout::CHAIN_DISPLACEMENT,
        layout::CHAIN_MOMENTUM,
    ] {
        assert_eq!(s.rows(p), keyframes, "{p}: one picture per keyframe");
    }
    assert_eq!(s.entities[layout::SCENE].static_rows, 1);
    assert_eq!(s.rows(layout::EVENTS), 1, "the recorded end");
    check_against_stored(&s, "chain-small.rrd.json");

    // Every 7th frame from the first, plus the last one.
    let out = dir.path().join("every7.rrd");
    let report = export(&mcap, &out, &["--every", "7"]);
    let kept = (frames - 1) / 7 + 1 + u64::from((frames - 1) % 7 != 0);
    assert_eq!(report["samples"], kept);
    let s = readback::summarize(&out).unwrap();
    assert_eq!(s.rows(layout::CHAIN_ENERGY), kept);
    assert_eq!(
        s.entities[layout::CHAIN_ENERGY].steps,
        Some((first as i64, last as i64))
    );
}

#[test]
fn gas_golden_full() {
    let mcap = golden("gas-small.mcap");
    let rec = Recording::open(&mcap).unwrap();
    let frames = rec.frames.count;
    let keyframes = rec.keyframes.len() as u64;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gas.rrd");
    // Fewer frames than the default sample budget: the default keeps them all.
    let report = export(&mcap, &out, &[]);
    assert_eq!(report["every"], 1);
    let s = readback::summarize(&out).unwrap();
    for p in layout::series_paths("gas") {
        assert_eq!(s.rows(p), frames, "{p}");
    }
    for p in [layout::GAS_GRAINS, layout::GAS_PHASE, layout::GAS_PROFILE] {
        assert_eq!(s.rows(p), keyframes, "{p}: one picture per keyframe");
    }
    for name in ["q_hot", "q_cold", "rho2"] {
        assert_eq!(s.rows(&layout::live_path("gas", name)), keyframes, "{name}");
    }
    assert!(!s.entities.keys().any(|k| k.starts_with("chain")));
    check_against_stored(&s, "gas-small.rrd.json");
}

#[test]
fn a_damaged_recording_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, b"not an mcap file").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(["export"])
        .arg(&bad)
        .arg("--rrd")
        .arg(dir.path().join("x.rrd"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.mcap"), "{err}");
}
