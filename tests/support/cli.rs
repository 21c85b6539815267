//! The `grainline` binary as a test runs it: arguments in, the JSON object it prints out
//! (the command must succeed; its stderr is the failure message otherwise).

use std::process::Command;

pub fn json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}
