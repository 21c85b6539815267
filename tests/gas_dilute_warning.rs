//! The warning from the measured diluteness ratio: a dissipative event-driven run whose own
//! t0/τ_free ends above the study's limit says so (run --json, headless summary); a dilute
//! run, a soft-engine run and an elastic run do not.

use grainline::cli::summary;
use grainline::run::dilute_check;
use grainline::scene;
use grainline::study::thesis::common::drive;
use serde_json::Value;

fn run(name: &str, sets: &[&str]) -> (Value, f64, f64) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let loaded = scene::load(name, &sets).expect("scene loads");
    let gas = loaded.scene.gas().expect("a gas scene").gas.clone();
    let v = drive(&loaded.scene, None).expect("runs").summary;
    let ratio = v["diluteness"].as_f64().expect("a measured ratio");
    let limit = dilute_check::applies(&gas).map_or(f64::NAN, |l| l.0);
    (v, ratio, limit)
}

fn warned(v: &Value) -> bool {
    v.get("diluteness_warning").is_some()
}

#[test]
fn dense_event_runs_are_warned_with_their_measured_ratio() {
    for name in ["gas-m-3-6", "gas-d-3-6"] {
        let (v, ratio, limit) = run(name, &["run.t_end=40", "gas.grains=200", "gas.length=200"]);
        assert!(
            ratio > limit,
            "{name}: ratio {ratio} should be far above {limit}"
        );
        let w = v["diluteness_warning"].as_str().expect("warned");
        assert!(w.contains(&format!("{ratio:.3}")), "{name}: {w}");
        let lines = summary::lines(name, &v).join("\n");
        assert!(lines.contains("warning: measured t0/τ_free"), "{lines}");
        assert!(lines.contains("t0/τ_free"), "{lines}");
    }
}

#[test]
fn dilute_soft_and_elastic_runs_are_not_warned() {
    // Density 1e-3: t0/τ_free ≈ 2·t0·ρ·√(T/π) ≈ 0.005, below both models' limits.
    for name in ["gas-m-3-6", "gas-d-3-6"] {
        let (v, ratio, limit) = run(
            name,
            &["run.t_end=20000", "gas.grains=20", "gas.length=20000"],
        );
        assert!(
            ratio < limit,
            "{name}: ratio {ratio} should be below {limit}"
        );
        assert!(!warned(&v), "{name}: {v}");
        let lines = summary::lines(name, &v).join("\n");
        assert!(!lines.contains("warning"), "{lines}");
    }
    // The soft engine integrates the contacts: never warned, however dense.
    let (v, ratio, _) = run(
        "gas-m-3-6",
        &[
            "run.t_end=20",
            "gas.grains=100",
            "gas.length=100",
            "integrator.method=soft",
            "integrator.dt=0.05",
        ],
    );
    assert!(ratio > 0.1, "soft ratio {ratio}");
    assert!(!warned(&v));
    // An elastic gas: the study measured the dissipative maps only.
    let (v, ratio, _) = run("gas-elastic", &["run.t_end=50"]);
    assert!(ratio > 1.0);
    assert!(!warned(&v));
}

#[test]
fn the_tui_cell_flags_only_an_event_run_above_its_model_limit() {
    let load = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        scene::load("gas-m-3-6", &sets)
            .unwrap()
            .scene
            .gas()
            .unwrap()
            .gas
            .clone()
    };
    let num = |x: f64| format!("{x:.2}");
    let m = load(&[]);
    let (lim, _) = dilute_check::applies(&m).expect("event, dissipative");
    assert_eq!(
        dilute_check::cell(&m, Some(4.05), num).unwrap(),
        format!("4.05 > {lim}!")
    );
    assert_eq!(
        dilute_check::cell(&m, Some(lim / 2.0), num).unwrap(),
        num(lim / 2.0)
    );
    assert_eq!(dilute_check::cell(&m, None, num), None);
    let soft = load(&["integrator.method=soft"]);
    assert_eq!(dilute_check::cell(&soft, Some(4.05), num).unwrap(), "4.05");
    let d = load(&["effects.dissipation.model=momentum-dissipating"]);
    assert!(
        dilute_check::applies(&d).unwrap().0 != lim,
        "per-model limits"
    );
}
