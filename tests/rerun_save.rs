//! A chain run and a gas run saved to `.rrd` through the controller, read back with the SDK's
//! decoder: entities, timelines, and row counts against the run (decimated, first and last kept).
#![cfg(feature = "rerun")]

mod rerun_support;

use grainline::rerun_sink::{self, RerunOptions, RerunTarget, layout, readback};
use grainline::run::{Controller, SinkRole};
use rerun_support::{Fake, meta};
use std::time::Instant;

fn run(sim: Fake, kind: &str, rate: f64) -> (readback::RrdSummary, u64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(format!("{kind}.rrd"));
    let m = meta(kind);
    let opts = RerunOptions {
        rate,
        ..RerunOptions::default()
    };
    let sink = rerun_sink::open(&RerunTarget::Save(out.clone()), &opts, &m).unwrap();
    let mut ctl = Controller::new(Box::new(sim), m);
    ctl.add_sink(sink, SinkRole::Stream);
    let t0 = Instant::now();
    let end = ctl.run(None, None);
    let wall = t0.elapsed().as_secs_f64();
    let s = readback::summarize(&out).unwrap();
    (s, end.index, wall)
}

/// Series rows: at most one per period of wall time plus the first and the last frame.
fn check_series(s: &readback::RrdSummary, path: &str, steps: u64, wall: f64, rate: f64) {
    let e = s
        .entities
        .get(path)
        .unwrap_or_else(|| panic!("no {path} in {:?}", s.entities.keys()));
    assert!(
        e.timelines.contains(layout::STEP) && e.timelines.contains(layout::SIM_TIME),
        "{e:?}"
    );
    assert!(e.components.iter().any(|c| c.contains("scalars")), "{e:?}");
    assert!(e.rows >= 2, "{path}: {} rows", e.rows);
    let bound = (wall * rate).ceil() as u64 + 2;
    assert!(
        e.rows <= bound,
        "{path}: {} rows > {bound} (decimation)",
        e.rows
    );
    assert_eq!(
        e.steps,
        Some((1, steps as i64)),
        "{path}: first and last step kept"
    );
    assert_eq!(e.static_rows, 1, "{path}: one SeriesLines style");
}

#[test]
fn chain_run_saves_series_points_and_momenta() {
    let rate = 200.0;
    let (s, steps, wall) = run(Fake::chain(64, 400_000), "chain", rate);
    assert_eq!(steps, 400_000);
    assert!(s.application_ids.contains("grainline"));
    for p in layout::series_paths("chain") {
        check_series(&s, p, steps, wall, rate);
    }
    let rows = s.rows(layout::CHAIN_ENERGY);
    for p in [layout::CHAIN_DRIFT, layout::CHAIN_PULSE_GRAIN] {
        assert_eq!(s.rows(p), rows, "{p}: every series has the same samples");
    }
    for p in [
        layout::CHAIN_VELOCITY,
        layout::CHAIN_DISPLACEMENT,
        layout::CHAIN_MOMENTUM,
    ] {
        let e = &s.entities[p];
        assert!(
            e.rows >= 1 && e.rows <= (wall * rate).ceil() as u64 + 1,
            "{p}: {e:?}"
        );
        assert!(e.timelines.contains(layout::STEP), "{p}");
    }
    assert!(
        s.entities[layout::CHAIN_VELOCITY]
            .components
            .iter()
            .any(|c| c.ends_with("colors"))
    );
    for name in ["pulse_grain", "pulse_speed", "energy_drift"] {
        assert!(
            s.rows(&layout::live_path("chain", name)) >= 1,
            "live {name}"
        );
    }
    assert_eq!(s.entities[layout::SCENE].static_rows, 1);
    assert!(s.rows(layout::EVENTS) >= 1, "the end of the run is logged");
    assert!(!s.entities.keys().any(|k| k.starts_with("gas")));
}

#[test]
fn gas_run_saves_wall_energies_grains_and_profile() {
    let rate = 100.0;
    let (s, steps, wall) = run(Fake::gas(32, 300_000), "gas", rate);
    for p in layout::series_paths("gas") {
        check_series(&s, p, steps, wall, rate);
    }
    assert_eq!(s.rows(layout::GAS_WALLS), s.rows(layout::GAS_E_DIS));
    for p in [layout::GAS_GRAINS, layout::GAS_PHASE, layout::GAS_PROFILE] {
        assert!(s.rows(p) >= 1, "{p}: {:?}", s.entities.get(p));
    }
    assert!(
        s.entities[layout::GAS_PROFILE]
            .components
            .iter()
            .any(|c| c.contains("abscissa"))
    );
    for name in ["q_hot", "q_cold", "rho2"] {
        assert!(s.rows(&layout::live_path("gas", name)) >= 1, "live {name}");
    }
    assert!(!s.entities.keys().any(|k| k.starts_with("chain")));
}
