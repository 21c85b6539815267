//! `replay --headless --at`: the last recorded step is reachable, one past it is refused
//! (it used to simulate past the end), and `t=TIME` picks the first frame at or after TIME.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_grainline");

fn replay(path: &std::path::Path, at: &str) -> (Option<i32>, serde_json::Value, String) {
    let out = Command::new(BIN)
        .args(["replay", "--headless", "--json", "--at", at])
        .arg(path)
        .output()
        .unwrap();
    (
        out.status.code(),
        serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn replay_at_stays_inside_the_recording() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("c.mcap");
    let st = Command::new(BIN)
        .args([
            "run",
            "chain",
            "--headless",
            "--json",
            "--set",
            "run.t_end=2",
        ])
        .arg("--record")
        .arg(&path)
        .output()
        .unwrap();
    assert!(st.status.success());
    // dt = 1e-3, t_end = 2: steps 1..=2000 at t = n·dt.
    let (code, v, err) = replay(&path, "2000");
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["step"], 2000);
    assert_eq!(v["matches_recording"], true);
    let (code, _, err) = replay(&path, "2001");
    assert_eq!(code, Some(2));
    assert!(err.contains("0..=2000"), "{err}");
    let (code, v, err) = replay(&path, "t=1.5");
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["step"], 1500, "{v}");
    assert!(v["t"].as_f64().unwrap() >= 1.5);
    let (code, _, err) = replay(&path, "t=3");
    assert_eq!(code, Some(2));
    assert!(err.contains("last recorded frame"), "{err}");
    let (code, _, err) = replay(&path, "soon");
    assert_eq!(code, Some(2));
    assert!(err.contains("t=TIME"), "{err}");
}
