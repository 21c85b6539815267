//! A gas run with both stop conditions reports progress towards the one that stops it: its
//! `phases` cover all ten tenths (with `last_over_first`) whichever comes first.

#[path = "support/cli.rs"]
mod cli;

fn phases(collisions: &str, t_end: &str) -> serde_json::Value {
    let (c, t) = (
        format!("run.collisions={collisions}"),
        format!("run.t_end={t_end}"),
    );
    let args = ["run", "gas-m-3-6", "--headless", "--json", "--no-record"];
    let sets = [
        "--set",
        "gas.grains=100",
        "--set",
        "gas.length=100",
        "--set",
        &c,
        "--set",
        &t,
    ];
    cli::json(&[&args[..], &sets[..]].concat())["phases"].clone()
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
