//! The exporter: frames and snapshots → `.rrd` with the live layout; `--every K` keeps exactly
//! every K-th frame plus the last, `--full` keeps all. And the live sink's memory and row
//! count stay bounded by wall time, not by steps, over 10^7 frames (the process's
//! memory on such a run is measured by scripts/bench-rerun.sh).
#![cfg(feature = "rerun")]

mod rerun_support;

use grainline::rerun_sink::export::{Item, export_rrd};
use grainline::rerun_sink::{RerunOptions, RerunSink, layout, readback};
use grainline::run::{EndReason, RunEnd, Simulation, Sink};
use rerun_support::{Fake, meta};

fn items(sim: &mut Fake, frames: u64, snapshot_every: u64) -> Vec<Item> {
    let mut out = Vec::new();
    for _ in 0..frames {
        out.push(Item::Frame(sim.step()));
        if sim.index().is_multiple_of(snapshot_every) {
            out.push(Item::Snapshot(Box::new(sim.snapshot()), sim.live()));
        }
    }
    out
}

fn end(index: u64) -> RunEnd {
    RunEnd {
        reason: EndReason::Finished,
        index,
        t: 0.0,
        wall_s: 0.0,
        summary: serde_json::json!({}),
    }
}

#[test]
fn export_decimated_and_full() {
    let dir = tempfile::tempdir().unwrap();
    let mut sim = Fake::chain(16, 1001);
    let all = items(&mut sim, 1001, 250);
    let out = dir.path().join("k10.rrd");
    let st = export_rrd(&out, &meta("chain"), all.clone(), 10, Some(&end(1001))).unwrap();
    assert_eq!((st.frames, st.samples, st.pictures), (1001, 101, 4));
    let s = readback::summarize(&out).unwrap();
    assert_eq!(s.rows(layout::CHAIN_ENERGY), 101);
    assert_eq!(s.entities[layout::CHAIN_ENERGY].steps, Some((1, 1001)));
    assert_eq!(s.rows(layout::CHAIN_VELOCITY), 4);
    assert_eq!(s.rows(layout::CHAIN_MOMENTUM), 4);
    assert_eq!(s.rows(&layout::live_path("chain", "pulse_speed")), 4);

    let out = dir.path().join("full.rrd");
    export_rrd(&out, &meta("chain"), all, 1, None).unwrap();
    let s = readback::summarize(&out).unwrap();
    assert_eq!(s.rows(layout::CHAIN_PULSE_GRAIN), 1001);
}

#[test]
fn export_gas_layout_matches_the_live_one() {
    let dir = tempfile::tempdir().unwrap();
    let mut sim = Fake::gas(8, 500);
    let out = dir.path().join("gas.rrd");
    export_rrd(
        &out,
        &meta("gas"),
        items(&mut sim, 500, 100),
        1,
        Some(&end(500)),
    )
    .unwrap();
    let s = readback::summarize(&out).unwrap();
    assert_eq!(s.rows(layout::GAS_WALLS), 500);
    assert_eq!(s.rows(layout::GAS_PROFILE), 5);
    for p in [
        layout::GAS_E_DIS,
        layout::GAS_GRAINS,
        layout::GAS_PHASE,
        layout::SCENE,
        layout::EVENTS,
    ] {
        assert!(s.entities.contains_key(p), "{p}");
    }
}

#[test]
fn ten_million_frames_stay_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("long.rrd");
    let rec = rerun::RecordingStreamBuilder::new("grainline")
        .save(&out)
        .unwrap();
    let opts = RerunOptions {
        rate: 30.0,
        ..RerunOptions::default()
    };
    let mut sink = RerunSink::new(rec, opts);
    let m = meta("chain");
    sink.start(&m, None).unwrap();
    let mut sim = Fake::chain(8, u64::MAX);
    let t0 = std::time::Instant::now();
    for _ in 0..10_000_000u64 {
        sink.frame(&sim.step()).unwrap();
    }
    let wall = t0.elapsed().as_secs_f64();
    sink.finish(&end(sim.index())).unwrap();
    drop(sink);
    let s = readback::summarize(&out).unwrap();
    let rows = s.rows(layout::CHAIN_ENERGY);
    assert!(
        rows >= 2 && rows as f64 <= wall * 30.0 + 3.0,
        "{rows} rows in {wall:.2} s"
    );
    assert_eq!(
        s.entities[layout::CHAIN_ENERGY].steps,
        Some((1, 10_000_000))
    );
    // What the sink costs per frame is measured in scripts/bench-rerun.sh, not here.
}
