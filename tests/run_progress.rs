//! A gas run with both stop conditions reports progress towards the one that stops it: its
//! `phases` cover all ten tenths (with `last_over_first`) whichever comes first.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_grainline");

fn phases(collisions: &str, t_end: &str) -> serde_json::Value {
    let out = Command::new(BIN)
        .args(["run", "gas-m-3-6", "--headless", "--json", "--no-record"])
        .args(["--set", "gas.grains=100", "--set", "gas.length=100"])
        .args(["--set", &format!("run.collisions={collisions}")])
        .args(["--set", &format!("run.t_end={t_end}")])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["phases"].clone()
}

#[test]
fn phases_follow_the_condition_that_stops_the_run() {
    // t_end comes first (about 50 collisions per unit time at N = 100).
    let p = phases("100000000", "100");
    assert_eq!(p["of"], "simulated time", "{p}");
    assert_eq!(p["wall_s"].as_array().map(Vec::len), Some(10), "{p}");
    assert!(
        p["last_over_first"].as_f64().is_some_and(|r| r > 0.0),
        "{p}"
    );
    // The collision count comes first.
    let p = phases("20000", "1e6");
    assert_eq!(p["of"], "collisions", "{p}");
    assert_eq!(p["wall_s"].as_array().map(Vec::len), Some(10), "{p}");
    assert!(
        p["last_over_first"].as_f64().is_some_and(|r| r > 0.0),
        "{p}"
    );
}
