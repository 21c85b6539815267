//! The Rust BCA against the independent Python/mpmath BCA stored with the chain cross-check
//! (scripts/chain_crosscheck.json): every case's bca_speed, refitted here over the same grain
//! window, must agree to 1e-10 relative. Also keeps the stored file's format honest.

use grainline::physics::bca;
use serde_json::Value;

fn crosscheck() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/chain_crosscheck.json");
    let text = std::fs::read_to_string(path).expect("scripts/chain_crosscheck.json");
    serde_json::from_str(&text).expect("valid JSON")
}

/// Least-squares slope of grain index vs arrival time (the cross-check's pulse speed).
fn slope(k: &[f64], t: &[f64]) -> f64 {
    let n = k.len() as f64;
    let (km, tm) = (k.iter().sum::<f64>() / n, t.iter().sum::<f64>() / n);
    let sxy: f64 = k.iter().zip(t).map(|(k, t)| (k - km) * (t - tm)).sum();
    let sxx: f64 = t.iter().map(|t| (t - tm) * (t - tm)).sum();
    sxy / sxx
}

#[test]
fn rust_bca_matches_the_crosscheck_bca() {
    let doc = crosscheck();
    let cases = doc["cases"].as_array().expect("cases");
    assert!(cases.len() >= 8);
    let mut worst: f64 = 0.0;
    for c in cases {
        let name = c["case"].as_str().unwrap();
        let (b, delta, g) = (
            c["b"].as_f64().unwrap(),
            c["delta"].as_f64().unwrap(),
            c["g"].as_f64().unwrap(),
        );
        let n = c["N"].as_u64().unwrap() as usize;
        let (lo, hi) = (
            c["fit_window"][0].as_u64().unwrap() as usize,
            c["fit_window"][1].as_u64().unwrap() as usize,
        );
        let ours = if g > 0.0 {
            // 0-based grain i of the cross-check is 1-based grain i+1 here
            let col = bca::gravity(b, g, n);
            let k: Vec<f64> = (lo..hi).map(|i| i as f64).collect();
            let t: Vec<f64> = (lo..hi).map(|i| col.grains[i].arrival).collect();
            slope(&k, &t)
        } else {
            bca::precompressed(b, delta).speed
        };
        let theirs = c["bca_speed"].as_f64().unwrap();
        let e = ((ours - theirs) / theirs).abs();
        assert!(e <= 1e-10, "{name}: rust {ours} vs python {theirs} ({e:e})");
        worst = worst.max(e);
        let sim = c["pulse_speed"].as_f64().unwrap();
        let rel = c["rel_error"].as_f64().unwrap();
        assert!(
            (rel - (theirs - sim).abs() / theirs).abs() < 1e-15,
            "{name}"
        );
        assert!(c["tolerance_check"].is_null() || c["tolerance_check"]["rel_diff"].is_f64());
    }
    eprintln!("Rust BCA vs cross-check BCA: worst relative difference {worst:.1e}");
}
