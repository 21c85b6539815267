//! Pulse speeds of grainline's converged runs against an independent tight-tolerance scipy
//! DOP853 integration (scripts/chain_crosscheck.py, rtol 1e-11, stored in
//! scripts/chain_crosscheck.json): agreement to 1e-4 relative or better, same fit window.

use grainline::run::engines;
use grainline::scene;

#[test]
fn converged_pulse_speeds_agree_with_scipy() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scripts/chain_crosscheck.json"
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for case in v["cases"].as_array().unwrap() {
        if case["required"] != true || case["N"].as_u64() > Some(200) {
            continue;
        }
        let (n, b, delta, g) = (
            case["N"].as_u64().unwrap(),
            case["b"].as_f64().unwrap(),
            case["delta"].as_f64().unwrap(),
            case["g"].as_f64().unwrap(),
        );
        let want = case["pulse_speed"].as_f64().unwrap();
        let t_end = case["t_end"].as_f64().unwrap();
        let mut sets = vec![
            format!("chain.grains={n}"),
            format!("chain.b={b}"),
            format!("run.t_end={t_end}"),
            "integrator.dt=1e-3".into(),
        ];
        if delta > 0.0 {
            sets.push(format!("effects.precompression.delta={delta}"));
        }
        if g > 0.0 {
            sets.push(format!("effects.gravity.g={g}"));
        }
        let loaded = scene::load("chain", &sets).unwrap();
        let mut sim = engines::build(&loaded.scene).unwrap();
        while !sim.finished() {
            sim.step();
        }
        let s = sim.summary();
        assert_eq!(
            s["fit_window"][0].as_u64(),
            case["fit_window"][0].as_u64(),
            "{}",
            case["case"]
        );
        assert_eq!(
            s["fit_window"][1].as_u64(),
            case["fit_window"][1].as_u64(),
            "{}",
            case["case"]
        );
        let got = s["pulse_speed"].as_f64().unwrap();
        let rel = ((got - want) / want).abs();
        eprintln!(
            "{:<28} grainline {got:.10} scipy {want:.10} rel {rel:.2e}",
            case["case"].as_str().unwrap()
        );
        assert!(
            rel <= 1e-4,
            "{}: grainline {got} vs scipy {want} ({rel:.2e})",
            case["case"]
        );
        // The BCA speeds of both codes agree far more tightly (same fit window).
        let bca = s["bca_speed"].as_f64().unwrap();
        let bca_want = case["bca_speed"].as_f64().unwrap();
        assert!(
            ((bca - bca_want) / bca_want).abs() < 1e-12,
            "{}: bca {bca} vs {bca_want}",
            case["case"]
        );
        worst = worst.max(rel);
        checked += 1;
    }
    assert!(checked >= 8, "only {checked} cases checked");
    eprintln!("worst relative difference {worst:.2e} over {checked} cases");
}
