//! The pulse-speed prediction from the scene alone (`physics::wave::predict`) against the
//! converged simulated pulse speed of an independent scipy chain (`scripts/predict_table.py
//! --simulate`, stored in `scripts/predict_table.json`: DOP853 rtol 1e-11, the same fit as
//! `pulse_speed`), next to the BCA's error from the same file (mpmath BCA).

use grainline::physics::wave::predict;

fn stored() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/predict_table.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Issue 19's bound on every case.
const TARGET: f64 = 5e-3;
/// What the formation run reaches (measured worst 1.8e-5: the step's fourth-order error,
/// `tests/wave_formation.rs`): a tighter regression bound, with a margin of ~3x.
const REACHED: f64 = 5e-5;

#[test]
fn the_prediction_is_within_half_a_percent_of_the_simulated_speed_in_every_case() {
    let data = stored();
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 24);
    for c in cases {
        let name = c["case"].as_str().unwrap();
        let (b, delta, g) = (
            c["b"].as_f64().unwrap(),
            c["delta"].as_f64().unwrap(),
            c["g"].as_f64().unwrap(),
        );
        let (worst_p, worst_b) = if g > 0.0 {
            let n = c["N"].as_u64().unwrap() as usize;
            let col = predict::column(b, g, n).unwrap();
            let mut wp: f64 = 0.0;
            let mut wb: f64 = 0.0;
            for w in c["local"].as_array().unwrap() {
                let first = w["first"].as_u64().unwrap() as usize;
                let sim = w["sim"].as_f64().unwrap();
                let bca = w["bca"].as_f64().unwrap();
                let p = col.speed(first, first + 10).unwrap();
                wp = wp.max((p - sim).abs() / sim);
                wb = wb.max((bca - sim).abs() / bca);
            }
            (wp, wb)
        } else {
            let sim = c["pulse_speed"].as_f64().unwrap();
            let bca = c["bca_speed"].as_f64().unwrap();
            let p = predict::kicked(b, delta, c["N"].as_u64().unwrap() as usize)
                .unwrap()
                .speed;
            ((p - sim).abs() / sim, (bca - sim).abs() / bca)
        };
        assert!(
            worst_p < worst_b,
            "{name}: prediction {worst_p:e} vs BCA {worst_b:e}"
        );
        assert!(worst_p < TARGET, "{name}: {worst_p:e} (BCA {worst_b:e})");
        assert!(worst_p < REACHED, "{name}: {worst_p:e}");
        // ten times better than the BCA at least, everywhere
        assert!(
            10.0 * worst_p < worst_b,
            "{name}: {worst_p:e} vs BCA {worst_b:e}"
        );
    }
}
