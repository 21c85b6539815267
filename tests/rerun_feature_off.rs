//! In a build without the `rerun` feature, `grainline export` is an input error (exit 2) that
//! names the feature and how to build it.
#![cfg(not(feature = "rerun"))]

use std::process::Command;

#[test]
fn export_names_the_missing_feature() {
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(["export", "x.mcap", "--rrd", "x.rrd"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("built without Rerun support"), "{err}");
    assert!(
        err.contains("cargo build --release --features rerun"),
        "{err}"
    );
}
