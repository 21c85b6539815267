//! Exact stops (a gas run never passes t_end, in every mode: recorded frames, frameless,
//! soft engine) and signals to every long command (they stop within seconds, sweep planning
//! included, and exit 128 + the signal).

use grainline::record::Recording;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_grainline");

fn run_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(BIN)
        .args(args)
        .env("GRAINLINE_QUIET", "1")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `gas-collapse` (t_end = 100) used to end at t = 249.27: its last event lay far past t_end.
#[test]
fn gas_collapse_ends_at_t_end_exactly() {
    let v = run_json(&["run", "gas-collapse", "--headless", "--json", "--no-record"]);
    assert_eq!(v["end"], "finished");
    assert_eq!(v["t"].as_f64(), Some(100.0), "{v}");
}

/// A recorded run's last frame is at t_end, every frame before it earlier, and it verifies.
#[test]
fn recorded_gas_run_never_passes_t_end() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("g.mcap");
    let p = path.to_str().unwrap();
    for (scene, t_end) in [("gas-collapse", "100"), ("gas-m-3-6", "37.3")] {
        let _ = std::fs::remove_file(&path);
        let v = run_json(&[
            "run",
            scene,
            "--headless",
            "--json",
            "--set",
            &format!("run.t_end={t_end}"),
            "--record",
            p,
        ]);
        let t_end: f64 = t_end.parse().unwrap();
        assert_eq!(v["t"].as_f64(), Some(t_end), "{scene}: {v}");
        let rec = Recording::open(&path).unwrap();
        let times: Vec<f64> = rec.frames().map(|f| f.unwrap().time()).collect();
        assert_eq!(times.last().copied(), Some(t_end), "{scene}");
        assert!(times.iter().all(|&t| t <= t_end), "{scene}");
        let st = Command::new(BIN).arg("verify").arg(&path).output().unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
    }
}

/// The soft engine's clock is n·dt: it stops at the last step not past t_end.
#[test]
fn soft_gas_stops_at_or_before_t_end() {
    let v = run_json(&[
        "run",
        "gas-soft-m",
        "--headless",
        "--json",
        "--no-record",
        "--set",
        "run.t_end=10.05",
        "--set",
        "gas.grains=20",
        "--set",
        "gas.length=20",
        "--set",
        "integrator.dt=0.1",
    ]);
    let t = v["t"].as_f64().unwrap();
    assert!(t <= 10.05 && t > 10.05 - 0.1, "t = {t}");
    assert_eq!(v["events"].as_u64(), Some(100), "{v}");
}

/// Start `args`, wait `after`, send `sig`, and return (exit code, seconds it took to end).
fn signalled(args: &[&str], after: Duration, sig: &str) -> (Option<i32>, f64) {
    let mut child = Command::new(BIN)
        .args(args)
        .env("GRAINLINE_QUIET", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    assert!(child.try_wait().unwrap().is_none(), "{args:?} ended early");
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
    let t0 = Instant::now();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            return (st.code(), t0.elapsed().as_secs_f64());
        }
        if t0.elapsed() > Duration::from_secs(20) {
            child.kill().unwrap();
            panic!("{args:?} still running 20 s after {sig}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Planning a huge sweep (one file look-up per task) used to ignore SIGTERM.
#[test]
fn sweep_planning_honours_sigterm() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("sw");
    let (code, s) = signalled(
        &[
            "sweep",
            "chain",
            "--seeds",
            "5000000",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_millis(700),
        "-TERM",
    );
    assert_eq!(code, Some(143));
    assert!(s < 5.0, "took {s} s");
}

#[test]
fn every_long_command_exits_128_plus_the_signal() {
    let d = tempfile::tempdir().unwrap();
    let repro = d.path().join("repro");
    // A recording whose straight verify takes several seconds.
    let rec = d.path().join("v.mcap");
    let st = Command::new(BIN)
        .args([
            "run",
            "gas",
            "--headless",
            "--json",
            "--set",
            "run.t_end=6000",
        ])
        .arg("--record")
        .arg(&rec)
        .env("GRAINLINE_QUIET", "1")
        .output()
        .unwrap();
    assert!(st.status.success());
    let verify = ["verify", "--straight", rec.to_str().unwrap()];
    let long_run = [
        "run",
        "gas",
        "--headless",
        "--json",
        "--no-record",
        "--set",
        "run.t_end=1e6",
    ];
    for (args, sig, want) in [
        (&long_run[..], "-INT", 130),
        (&long_run[..], "-TERM", 143),
        (&["accuracy", "chain"][..], "-TERM", 143),
        (&verify[..], "-INT", 130),
        (
            &["reproduce", "--out", repro.to_str().unwrap()][..],
            "-TERM",
            143,
        ),
    ] {
        let (code, s) = signalled(args, Duration::from_millis(800), sig);
        assert_eq!(code, Some(want), "{args:?} {sig}");
        assert!(s < 5.0, "{args:?} took {s} s to stop");
    }
}
