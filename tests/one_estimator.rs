//! One estimator: the live view, the TUI replay, `replay --headless --at` and `run --json`
//! read the pulse speed, its error, the energy drift and the gas rates from the same
//! function (`Simulation::live`, `summary`) of the same state, so they agree bit for bit.
//! The "live" side here is the engine stepped directly (what the controller publishes);
//! the other side is the recording of a `grainline run`, read back.

use crossterm::event::{KeyCode, KeyEvent};
use grainline::cli::mcap_source::McapSource;
use grainline::run::{Live, Simulation, engines};
use grainline::scene;
use grainline::tui::{App, FrameSource, Hooks, Theme};
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_grainline");

fn record(dir: &Path, scene: &str, sets: &[&str]) -> (std::path::PathBuf, serde_json::Value) {
    let file = dir.join(format!("{scene}.mcap"));
    let mut cmd = Command::new(BIN);
    cmd.args(["run", scene, "--headless", "--json", "--record"])
        .arg(&file)
        .env("GRAINLINE_QUIET", "1");
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (file, serde_json::from_slice(&out.stdout).unwrap())
}

/// The engine stepped to each of `steps` from the start: its live numbers there.
fn stepped(scene: &str, sets: &[&str], steps: &[u64]) -> (Vec<Live>, Box<dyn Simulation>) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let loaded = scene::load(scene, &sets).unwrap();
    let mut sim = engines::build(&loaded.scene).unwrap();
    let mut out = Vec::new();
    for &k in steps {
        while sim.index() < k {
            sim.step();
        }
        out.push(sim.live());
    }
    (out, sim)
}

fn get(live: &Live, name: &str) -> f64 {
    live.iter().find(|(n, _)| *n == name).unwrap().1
}

fn same(a: f64, b: f64, what: &str) {
    assert_eq!(a.to_bits(), b.to_bits(), "{what}: {a} vs {b}");
}

#[test]
fn chain_live_replay_headless_and_json_agree() {
    let dir = tempfile::tempdir().unwrap();
    let sets = ["run.t_end=60"];
    let (file, json) = record(dir.path(), "chain", &sets);
    let k = 50_000u64;
    let (live, end_sim) = stepped("chain", &sets, &[k, 60_000]);
    let names = [
        "pulse_speed",
        "bca_speed",
        "rel_error",
        "energy_drift",
        "pulse_grain",
    ];

    // The recording, re-simulated at the frame of step k (what the TUI replay shows).
    let src = McapSource::open(&file).unwrap();
    let i = (0..src.len()).find(|&i| src.frame(i).index() == k).unwrap();
    let replayed = src.live_at(i).unwrap();
    for n in names {
        same(get(&live[0], n), get(&replayed, n), n);
    }
    // Along the whole run (the charts): every tracked point is the engine's value there.
    let track = src.wait_track().unwrap();
    assert!(track.len() > 500, "{} points", track.len());
    let p = &track[track.len() / 2];
    let (at, _) = stepped("chain", &sets, &[p.index]);
    same(
        get(&at[0], "pulse_grain"),
        get(&p.live, "pulse_grain"),
        "track",
    );

    // The TUI replay's view, after `:50000`.
    let mut app = App::replay(Box::new(src), Hooks::default(), Theme::plain()).unwrap();
    app.handle_key(KeyEvent::from(KeyCode::Char(':')));
    for c in k.to_string().chars() {
        app.handle_key(KeyEvent::from(KeyCode::Char(c)));
    }
    app.handle_key(KeyEvent::from(KeyCode::Enter));
    let view = &app.replay.as_ref().unwrap().view;
    for n in ["pulse_speed", "rel_error", "energy_drift"] {
        same(get(&live[0], n), view.live(n).unwrap(), n);
    }

    // `replay --headless --json --at k`.
    let out = Command::new(BIN)
        .args(["replay", "--headless", "--json", "--at", &k.to_string()])
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for n in names {
        same(get(&live[0], n), v["live"][n].as_f64().unwrap(), n);
    }

    // `run --json` at the end: the same fit as the live numbers there.
    let end = end_sim.summary();
    for n in ["pulse_speed", "rel_error", "energy_drift"] {
        same(get(&live[1], n), json[n].as_f64().unwrap(), n);
        same(end[n].as_f64().unwrap(), json[n].as_f64().unwrap(), n);
    }
}

#[test]
fn gas_replay_rates_are_the_live_ones() {
    let dir = tempfile::tempdir().unwrap();
    let sets = ["run.collisions=60000", "gas.grains=100", "gas.length=100"];
    let (file, _) = record(dir.path(), "gas-m-3-6", &sets);
    let src = McapSource::open(&file).unwrap();
    let track = src.wait_track().unwrap();
    assert!(track.len() > 500);
    let picks: Vec<_> = [10, track.len() / 3, track.len() - 1]
        .iter()
        .map(|&j| track[j].clone())
        .collect();
    let (live, _) = stepped(
        "gas-m-3-6",
        &sets,
        &picks.iter().map(|p| p.index).collect::<Vec<_>>(),
    );
    for (p, l) in picks.iter().zip(&live) {
        for n in ["q_hot", "q_cold", "dissipation_rate", "balance_error"] {
            same(get(l, n), get(&p.live, n), n);
        }
    }
    // The replay's chart: those values, not differences of recorded frames.
    let app = App::replay(Box::new(src), Hooks::default(), Theme::plain());
    let mut app = app.unwrap();
    app.handle_key(KeyEvent::from(KeyCode::End));
    let r = app.replay.as_ref().unwrap();
    assert!(r.tracked());
    let last = picks.last().unwrap();
    same(
        r.view.q_hot.last().unwrap().1,
        get(&last.live, "q_hot"),
        "chart",
    );
}
