//! In a build without the `rerun` feature, `grainline export` and `run --rerun` are input
//! errors (exit 2) that name the feature and how to build it; a bad `--rerun` value is
//! refused the same way in every build.
#![cfg(not(feature = "rerun"))]

use std::process::Command;

fn grainline(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn export_names_the_missing_feature() {
    let (code, err) = grainline(&["export", "x.mcap", "--rrd", "x.rrd"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("built without Rerun support"), "{err}");
    assert!(
        err.contains("cargo build --release --features rerun"),
        "{err}"
    );
}

#[test]
fn run_with_rerun_names_the_missing_feature_before_running() {
    let (code, err) = grainline(&[
        "run",
        "chain",
        "--headless",
        "--no-record",
        "--rerun",
        "save=x.rrd",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--features rerun"), "{err}");
    assert!(!std::path::Path::new("x.rrd").exists());
}

#[test]
fn a_bad_rerun_value_says_what_is_accepted() {
    let (code, err) = grainline(&["run", "chain", "--headless", "--rerun", "sav=x.rrd"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("spawn, connect[=ADDR] or save=FILE.rrd"),
        "{err}"
    );
}
