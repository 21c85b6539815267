//! Recordings of the real engines: record → verify with zero mismatches, seek equals a
//! straight run, a tampered value is caught.

#[path = "support/mock.rs"]
mod mock;

use grainline::record::{McapSink, Recording};
use grainline::replay::{self, VerifyOptions};
use grainline::run::{Controller, RunMeta, SinkRole, engines};
use grainline::scene::{self, Scene};
use std::path::Path;

fn scene(spec: &str, sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scene::load(spec, &sets).expect("scene loads").scene
}

fn meta(scene: &Scene) -> RunMeta {
    RunMeta {
        scene_toml: scene::emit::to_toml(scene),
        scene_name: scene.name.clone(),
        kind: scene.kind().to_string(),
        seed: scene.run.seed,
        version: env!("CARGO_PKG_VERSION").to_string(),
        every: scene.record.every,
        keyframe_every: scene.record.keyframe_every,
    }
}

fn record(path: &Path, scene: &Scene) -> Recording {
    let sim = engines::build(scene).expect("engine builds");
    let m = meta(scene);
    let mut c = Controller::new(sim, m.clone());
    c.add_sink(
        Box::new(McapSink::create(path, &m).unwrap()),
        SinkRole::Recording,
    );
    c.run(None, None);
    Recording::open(path).unwrap()
}

const GAS: &[&str] = &[
    "gas.grains=200",
    "gas.length=200",
    "run.collisions=30000",
    "record.keyframe_every=7000",
];

#[test]
fn gas_round_trip_verifies_with_zero_mismatches() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene("gas-m-3-6", GAS);
    let rec = record(&dir.path().join("gas.mcap"), &s);
    assert!(rec.finished() && rec.frames.count > 30000, "{rec:?}");
    verifies_both_ways(&rec);
}

#[test]
fn gas_seek_equals_a_straight_run() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene("gas-m-3-6", GAS);
    let rec = record(&dir.path().join("seek.mcap"), &s);
    seeks_like_a_straight_run(
        &rec,
        &s,
        &[0, 1, 6999, 7000, 7001, 20000, rec.frames.last_index],
    );
}

#[test]
fn gas_tampered_file_fails_verify_at_that_event() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene("gas-m-3-6", GAS);
    let path = dir.path().join("t.mcap");
    record(&path, &s);
    let bad = dir.path().join("bad.mcap");
    mock::rewrite(&path, &bad, |f| {
        if let grainline::run::Frame::Gas(g) = f
            && g.event == 12345
        {
            g.e_dis += 1e-12;
        }
    });
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(["verify", "--json"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["mismatch"]["step"], 12345);
    assert_eq!(v["mismatch"]["field"], "e_dis");
    assert!(String::from_utf8_lossy(&out.stderr).contains("step 12345"));
}

/// `run --log-every K` records every K-th event (and says so), and verify checks exactly those.
#[test]
fn log_every_k_records_every_kth_gas_event_and_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("k.mcap");
    let bin = env!("CARGO_BIN_EXE_grainline");
    let p = path.to_str().unwrap();
    let run = mock::grainline_ok([
        "run",
        "gas-m-3-6",
        "--headless",
        "--json",
        "--log-every",
        "10",
        "--set",
        "run.t_end=20",
        "--record",
        p,
    ]);
    let events = serde_json::from_slice::<serde_json::Value>(&run.stdout).unwrap()["events"]
        .as_u64()
        .unwrap();
    let rec = Recording::open(&path).unwrap();
    assert_eq!(rec.meta.every, 10);
    assert_eq!(rec.frames.count, events / 10);
    assert!(rec.frames().all(|f| f.unwrap().index() % 10 == 0));
    let out = mock::grainline_ok(["verify", "--json", p]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["frames_checked"].as_u64(), Some(events / 10), "{v}");
    // K = 0 is refused with the accepted range.
    let bad = std::process::Command::new(bin)
        .args([
            "run",
            "gas-m-3-6",
            "--headless",
            "--log-every",
            "0",
            "--no-record",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--log-every"));
}

const CHAIN: &[&str] = &[
    "chain.grains=100",
    "run.t_end=5",
    "record.keyframe_every=1500",
];

#[test]
fn chain_round_trip_verifies_with_zero_mismatches() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene("chain-sonic-b4", CHAIN);
    let rec = record(&dir.path().join("chain.mcap"), &s);
    assert!(rec.finished() && rec.frames.count >= 5000, "{rec:?}");
    verifies_both_ways(&rec);
}

#[test]
fn chain_seek_equals_a_straight_run() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene("chain-sonic-b4", CHAIN);
    let rec = record(&dir.path().join("seek.mcap"), &s);
    seeks_like_a_straight_run(
        &rec,
        &s,
        &[0, 1, 1499, 1500, 1501, 4000, rec.frames.last_index],
    );
}

/// verify from keyframes and straight: 0 mismatches, every frame checked.
fn verifies_both_ways(rec: &Recording) {
    for straight in [false, true] {
        let r = replay::verify(
            rec,
            &VerifyOptions {
                straight,
                jobs: None,
            },
        )
        .unwrap();
        assert_eq!(r.mismatch, None);
        assert_eq!(r.frames_checked, rec.frames.count);
    }
}

/// seek(step) has the state of a straight run to that step, bit for bit.
fn seeks_like_a_straight_run(rec: &Recording, s: &Scene, steps: &[u64]) {
    for &step in steps {
        let mut straight = engines::build(s).unwrap();
        while straight.index() < step {
            straight.step();
        }
        assert_eq!(
            replay::seek(rec, step).unwrap().keyframe(),
            straight.keyframe(),
            "step {step}"
        );
    }
}

/// Damped chains keep their decay observers' arrays in each keyframe: every method's
/// recording verifies (from keyframes and straight) and seeks like a straight run.
#[test]
fn damped_chain_recordings_verify_and_seek_with_every_method() {
    let dir = tempfile::tempdir().unwrap();
    for (preset, method, dt) in [
        ("chain-damped-viscous-moderate", "gear6", "1e-3"),
        ("chain-damped-kk-strong", "verlet", "2e-4"),
        ("chain-damped-viscous-strong", "rk4", "1e-3"),
        ("chain-damped-kk-weak", "dop853", "1e-3"),
    ] {
        let method = format!("integrator.method={method}");
        let dt = format!("integrator.dt={dt}");
        let s = scene(preset, &[CHAIN, &[method.as_str(), dt.as_str()]].concat());
        let rec = record(&dir.path().join(format!("{preset}.mcap")), &s);
        assert!(
            rec.finished() && rec.keyframes.len() >= 2,
            "{preset}: {rec:?}"
        );
        verifies_both_ways(&rec);
        let last = rec.frames.last_index;
        seeks_like_a_straight_run(&rec, &s, &[0, 1, last / 2, last]);
    }
}
