//! Record → read → verify with the mock engine: counts, values, steers, cadence, tampering.

#[path = "support/mock.rs"]
mod mock;

use grainline::record::{McapSink, Recording};
use grainline::replay::{self, Engine, VerifyOptions};
use grainline::run::{EndReason, Frame, RunEnd, Sink, Steer};
use mock::{MockEngine, meta, record};

#[test]
fn chain_and_gas_round_trip_with_zero_mismatches() {
    let dir = tempfile::tempdir().unwrap();
    for kind in ["chain", "gas"] {
        let path = dir.path().join(format!("{kind}.mcap"));
        let rec = record(&path, kind, 5000, 1, 1000);
        assert!(rec.finished());
        assert_eq!(rec.end.as_ref().unwrap().reason, "finished");
        assert_eq!(rec.frames.count, 5000);
        assert_eq!((rec.frames.first_index, rec.frames.last_index), (1, 5000));
        // Initial, every 1000, and the final one (5000 twice: cadence and end).
        assert_eq!(
            rec.keyframes.iter().map(|k| k.index).collect::<Vec<_>>(),
            [0, 1000, 2000, 3000, 4000, 5000, 5000]
        );
        let frames: Vec<Frame> = rec.frames().map(Result::unwrap).collect();
        assert_eq!(frames.len(), 5000);
        assert_eq!(matches!(frames[0], Frame::Gas(_)), kind == "gas");
        for straight in [false, true] {
            let r = replay::verify_with(
                &rec,
                &MockEngine { steps: 5000 },
                &VerifyOptions {
                    straight,
                    jobs: None,
                },
            )
            .unwrap();
            assert_eq!(r.mismatch, None, "{kind} straight={straight}");
            assert_eq!(r.frames_checked, 5000);
            assert_eq!(r.keyframes_checked, 7);
        }
    }
}

#[test]
fn record_every_k_keeps_every_kth_frame_and_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let rec = record(&dir.path().join("k.mcap"), "gas", 1000, 7, 300);
    assert_eq!(rec.frames.count, 1000 / 7);
    assert!(rec.frames().all(|f| f.unwrap().index() % 7 == 0));
    let r =
        replay::verify_with(&rec, &MockEngine { steps: 1000 }, &VerifyOptions::default()).unwrap();
    assert_eq!((r.mismatch, r.frames_checked), (None, 1000 / 7));
}

/// Drives a sink like the controller does, with steers at chosen steps.
fn record_with_steers(path: &std::path::Path, steers: &[(u64, Steer)], steps: u64, kf: u64) {
    let (scene, meta) = meta("gas", 1, kf);
    let mut sim = MockEngine { steps }.build(&scene).unwrap();
    let mut sink = McapSink::create(path, &meta).unwrap();
    sink.start(&meta, Some(&sim.keyframe())).unwrap();
    while !sim.finished() {
        let f = sim.step();
        sink.frame(&f).unwrap();
        if f.index() % kf == 0 {
            sink.keyframe(f.index(), sim.time(), &sim.keyframe())
                .unwrap();
        }
        for (at, s) in steers.iter().filter(|(at, _)| *at == f.index()) {
            sim.steer(s).unwrap();
            sink.steer(*at, sim.time(), s).unwrap();
        }
    }
    let end = RunEnd {
        reason: EndReason::Finished,
        index: sim.index(),
        t: sim.time(),
        wall_s: 0.0,
        summary: sim.summary(),
    };
    sink.finish(&end).unwrap();
}

#[test]
fn steers_are_replayed_at_their_steps_in_verify_and_seek() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("steer.mcap");
    // One steer right at a keyframe (after it), one between keyframes.
    let steers = [(500, Steer::Gamma(0.3)), (1234, Steer::Gamma(0.0))];
    record_with_steers(&path, &steers, 2000, 500);
    let rec = Recording::open(&path).unwrap();
    assert_eq!(rec.steers.len(), 2);
    let engine = MockEngine { steps: 2000 };
    let r = replay::verify_with(&rec, &engine, &VerifyOptions::default()).unwrap();
    assert_eq!((r.mismatch.clone(), r.steers_applied), (None, 2), "{r:?}");
    // Without the steers the run would differ: a recording of the unsteered run disagrees.
    let plain = dir.path().join("plain.mcap");
    record_with_steers(&plain, &[], 2000, 500);
    let frames_plain: Vec<Frame> = Recording::open(&plain)
        .unwrap()
        .frames()
        .map(Result::unwrap)
        .collect();
    let frames_steer: Vec<Frame> = rec.frames().map(Result::unwrap).collect();
    assert_eq!(frames_plain[499], frames_steer[499]);
    assert_ne!(frames_plain[500], frames_steer[500]);
    // Seek past both steers equals the steered frames.
    let mut sim = replay::seek_with(&rec, &engine, 1500).unwrap();
    assert_eq!(sim.step(), frames_steer[1500]);
}

#[test]
fn seek_equals_a_straight_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let rec = record(&dir.path().join("seek.mcap"), "chain", 3000, 1, 1000);
    let engine = MockEngine { steps: 3000 };
    let scene = rec.scene().unwrap();
    for step in [0, 1, 999, 1000, 1001, 2500, 3000] {
        let mut straight = engine.build(&scene).unwrap();
        while straight.index() < step {
            straight.step();
        }
        let sought = replay::seek_with(&rec, &engine, step).unwrap();
        assert_eq!(sought.keyframe(), straight.keyframe(), "step {step}");
    }
    assert!(replay::seek_with(&rec, &engine, 3001).is_err());
}

#[test]
fn a_tampered_value_fails_verify_naming_the_step_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.mcap");
    record(&path, "chain", 2000, 1, 500);
    let bad = dir.path().join("bad.mcap");
    mock::rewrite(&path, &bad, |f| {
        if let Frame::Chain(c) = f
            && c.step == 1377
        {
            c.energy = f64::from_bits(c.energy.to_bits() ^ 1);
        }
    });
    let rec = Recording::open(&bad).unwrap();
    let r =
        replay::verify_with(&rec, &MockEngine { steps: 2000 }, &VerifyOptions::default()).unwrap();
    let m = r.mismatch.expect("a mismatch");
    assert_eq!((m.step, m.field.as_str()), (1377, "energy"));
}

#[test]
fn frames_kept_while_opening_equal_frames_decoded_on_demand() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("kept.mcap");
    record(&path, "gas", 40000, 1, 7000);
    let (plain, kept) = (
        Recording::open(&path).unwrap(),
        Recording::open_keeping_frames(&path).unwrap(),
    );
    for from in [0, 1, 6999, 20001, 40000, 40001] {
        let a: Vec<Frame> = plain.frames_from(from).map(Result::unwrap).collect();
        let b: Vec<Frame> = kept.frames_from(from).map(Result::unwrap).collect();
        assert_eq!(
            a.len() as u64,
            40001u64.saturating_sub(from.max(1)),
            "from {from}"
        );
        assert_eq!(a, b, "from {from}");
    }
}
