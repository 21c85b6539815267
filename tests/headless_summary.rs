//! The headless summary a person reads (`run --headless` without `--json`): its layout as
//! a snapshot (from fixed run results, so every number is known), and the real command
//! printing it with the headline numbers first and the JSON keys untouched.

use grainline::cli::summary;
use std::process::Command;

#[path = "support/snapshot.rs"]
mod snapshot;
use snapshot::check;

#[test]
fn chain_and_gas_summary_layout() {
    let chain = serde_json::json!({
        "pulse_speed": 0.8405093429049975, "bca_speed": 0.8200637657066598,
        "rel_error": 0.02493169196509907, "energy_drift": 1.7052190770527886e-09,
        "max_energy_drift": 1.9e-09, "pulse_grain": 184, "grains": 200, "steps": 220000,
        "fit_window": [20, 190], "method": "gear6", "dt": 0.001, "wall_s": 0.2105,
        "grain_steps_per_s": 2.09e8, "t": 220.0, "end": "finished",
    });
    let gas = serde_json::json!({
        "q_hot": 1.9136630006498647, "q_cold": 0.9479447643246377,
        "rates": {"dis": 0.38112269134100496}, "t_hot": 6.0, "t_cold": 3.0,
        "temperature_profile": [5.8, 5.1, 4.6, 4.2, 3.9, 3.6, 3.4, 3.3],
        "warmup": 28.577380332470412, "window": 71.42261966752959,
        "balance_error": -3.68e-16, "events_per_s": 7101217.97, "events": 58843,
        "collisions": 58767, "collision_rate": 598.5778762947849, "wall_s": 0.008286,
        "t": 100.0, "end": {"unstable": "energy jumped"},
    });
    check(
        "summary_chain",
        &(summary::lines("chain", &chain).join("\n") + "\n"),
    );
    check(
        "summary_gas",
        &(summary::lines("gas", &gas).join("\n") + "\n"),
    );
    // The values column is aligned: every headline row's unit starts in the same column.
    let lines = summary::lines("chain", &chain);
    let col = |l: &str, unit: &str| l.find(unit).unwrap();
    assert_eq!(
        col(&lines[1], "grains per unit time"),
        col(&lines[2], "grains per unit time")
    );
}

#[test]
fn the_command_prints_the_summary_headline_first() {
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args([
            "run",
            "chain",
            "--headless",
            "--no-record",
            "--set",
            "run.t_end=30",
        ])
        .env("GRAINLINE_QUIET", "1")
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let labels: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split("  ").find(|s| !s.is_empty()).unwrap_or("").trim())
        .collect();
    assert_eq!(
        &labels[..7],
        [
            "pulse speed",
            "BCA speed",
            "error vs BCA",
            "energy drift",
            "pulse at grain",
            "steps",
            "wall time"
        ],
        "{text}"
    );
    assert!(text.lines().count() < 12, "{text}");
    assert!(
        !text.contains("arrival_times") && !text.contains("0.84050934"),
        "{text}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args([
            "run",
            "gas",
            "--headless",
            "--no-record",
            "--set",
            "run.t_end=30",
        ])
        .env("GRAINLINE_QUIET", "1")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    for want in [
        "Q_hot",
        "Q_cold",
        "dissipation",
        "T profile",
        "balance error",
        "events/s",
    ] {
        assert!(text.contains(want), "{want} missing:\n{text}");
    }
    assert!(!text.contains("velocity_histogram"), "{text}");
}
