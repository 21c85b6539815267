//! What a live view is handed: snapshots decimated by the engine to at most `VIEW_POINTS`
//! grains equal the whole snapshot decimated afterwards (chain: runs of grains by their
//! fastest one, bit for bit; gas: every N/m-th grain), keep the fastest grain of the chain,
//! cost the same however long the chain (grains past the front are not read), and small
//! systems come back whole. A view attached to a run without sinks gets the frameless loop:
//! the same state as the framed run, bit for bit.

use grainline::run::chain_run::ChainRun;
use grainline::run::gas_run::GasRun;
use grainline::run::{Controller, RunMeta, Simulation, Snapshot, Status, VIEW_POINTS};
use grainline::scene::{self, Scene, System};
use std::sync::{Arc, Mutex};

fn load(name: &str, sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scene::load(name, &sets).expect("the preset loads").scene
}

fn chain(sets: &[&str]) -> (Scene, ChainRun) {
    let scene = load("chain", sets);
    let System::Chain(setup) = &scene.system else {
        panic!("a chain scene")
    };
    let run = ChainRun::new(&scene, setup);
    (scene, run)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn a_chain_view_is_the_whole_snapshot_decimated() {
    for active in ["true", "false"] {
        let region = format!("integrator.active_region={active}");
        let (_, mut run) = chain(&["chain.grains=20000", "integrator.dt=0.01", &region]);
        for steps in [0u64, 1, 3000, 40_000] {
            run.advance(steps);
            let whole = run.snapshot();
            let view = run.view(VIEW_POINTS);
            let want = whole.clone().decimated(VIEW_POINTS);
            assert_eq!(view.velocities.len(), VIEW_POINTS);
            assert_eq!(
                bits(&view.velocities),
                bits(&want.velocities),
                "{active} {steps}"
            );
            assert_eq!(
                bits(&view.positions),
                bits(&want.positions),
                "{active} {steps}"
            );
            assert_eq!(view.extent, 20000.0);
            // The pulse survives: the fastest grain of the chain is the fastest entry.
            let top = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert_eq!(top(&view.velocities), top(&whole.velocities));
        }
    }
}

#[test]
fn small_systems_come_back_whole() {
    let (_, mut run) = chain(&["chain.grains=300"]);
    run.advance(5000);
    assert_eq!(run.view(VIEW_POINTS), run.snapshot());
    let s = Snapshot {
        profile: (0..2000).map(|b| b as f64).collect(),
        ..Snapshot::default()
    }
    .decimated(500);
    // Profiles merge by the mean of their bins: bins 4k..4k+3 average to 4k + 1.5.
    assert_eq!(s.profile.len(), 500);
    assert!(
        s.profile
            .iter()
            .enumerate()
            .all(|(k, &v)| v == 4.0 * k as f64 + 1.5)
    );
}

#[test]
fn a_gas_view_samples_grains_evenly() {
    let scene = load(
        "gas-m-3-6",
        &[
            "gas.grains=5000",
            "gas.length=5000",
            "run.collisions=200000",
        ],
    );
    let System::Gas(setup) = &scene.system else {
        panic!("a gas scene")
    };
    let mut run = GasRun::new(&scene, setup);
    for _ in 0..50_000 {
        run.step();
    }
    let (whole, view) = (run.snapshot(), run.view(VIEW_POINTS));
    assert_eq!(view.positions.len(), VIEW_POINTS);
    for k in 0..VIEW_POINTS {
        let i = k * 5000 / VIEW_POINTS;
        assert_eq!(view.positions[k].to_bits(), whole.positions[i].to_bits());
        assert_eq!(view.velocities[k].to_bits(), whole.velocities[i].to_bits());
    }
    assert_eq!(view.profile, whole.profile);
}

/// A chain of 10^6 grains shows in the same few hundred entries as one of 10^4, and the view
/// reads only up to the front: early in the run it is much cheaper than copying the state.
#[test]
fn a_view_of_a_long_chain_reads_only_up_to_the_front() {
    let (_, mut run) = chain(&["chain.grains=1000000", "integrator.dt=0.01"]);
    run.advance(2000);
    let t = std::time::Instant::now();
    for _ in 0..20 {
        std::hint::black_box(run.view(VIEW_POINTS));
    }
    let view = t.elapsed();
    let t = std::time::Instant::now();
    for _ in 0..20 {
        std::hint::black_box(run.snapshot());
    }
    let whole = t.elapsed();
    assert!(
        view * 20 < whole,
        "a view took {view:?}, whole snapshots {whole:?} (20 each)"
    );
}

/// The TUI's controller (commands and a status, no sink) runs the engine's frameless loop:
/// it reaches the state a framed run reaches, and its status holds a decimated snapshot.
#[test]
fn a_view_without_sinks_gets_the_frameless_loop_and_the_same_state() {
    let (scene, mut framed) = chain(&["chain.grains=6000", "integrator.dt=0.01", "run.t_end=300"]);
    while !framed.finished() {
        framed.step();
    }
    let (_, run) = chain(&["chain.grains=6000", "integrator.dt=0.01", "run.t_end=300"]);
    let ctl = Controller::new(Box::new(run), RunMeta::for_scene(&scene));
    let (_tx, rx) = std::sync::mpsc::channel();
    let status = Arc::new(Mutex::new(Status::default()));
    let end = ctl.run(Some(rx), Some(Arc::clone(&status)));
    assert_eq!(end.index, framed.index());
    assert_eq!(end.summary["pulse_speed"], framed.summary()["pulse_speed"]);
    assert_eq!(
        end.summary["arrival_times"],
        framed.summary()["arrival_times"]
    );
    let st = status.lock().unwrap();
    assert_eq!(st.snapshot.velocities.len(), VIEW_POINTS);
    assert_eq!(st.snapshot, framed.view(VIEW_POINTS));
    let tenths = end.summary["phases"]["steps"].as_array().unwrap();
    assert_eq!(tenths.len(), 10);
    let total: f64 = tenths.iter().map(|s| s.as_f64().unwrap()).sum();
    assert_eq!(total, end.index as f64);
}
