//! Nothing a user records is lost or clobbered: runs started together get distinct default
//! files that all verify; `--record` never overwrites; `--force` replaces only an earlier
//! recording (never the scene, never another kind of file, never one still being written);
//! a recording whose writes fail fails the run and keeps what reached the disk, readable.

#[path = "support/mock.rs"]
mod mock;

use grainline::record::{McapSink, Recording};
use grainline::run::Sink;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_grainline");

/// A short chain run (2000 steps), recording wherever `extra` says, in `cwd`.
fn chain_run(cwd: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.current_dir(cwd).args([
        "run",
        "chain",
        "--headless",
        "--json",
        "--set",
        "chain.grains=20",
        "--set",
        "run.t_end=2",
    ]);
    c.args(extra);
    c
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not JSON ({e}); stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn verify(path: &Path) {
    let out = Command::new(BIN).arg("verify").arg(path).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{} does not verify: {}",
        path.display(),
        stderr(&out)
    );
}

/// No temporary sibling (`FILE.partial-…`) is left in `dir`.
fn no_partials(dir: &Path) {
    let left: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(".partial-"))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn runs_started_at_once_get_distinct_default_files_that_all_verify() {
    let dir = tempfile::tempdir().unwrap();
    // All spawned before any is waited for: they start within the same second.
    let children: Vec<_> = (0..6)
        .map(|_| {
            chain_run(dir.path(), &[])
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let mut paths = Vec::new();
    for c in children {
        let out = c.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let v = json(&out);
        assert_eq!(v["recording"]["ok"], true);
        assert_eq!(v["recording"]["frames"], 2000);
        paths.push(PathBuf::from(v["recording"]["path"].as_str().unwrap()));
    }
    let mut distinct = paths.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), 6, "{paths:?}");
    let on_disk = std::fs::read_dir(dir.path().join("sessions/runs"))
        .unwrap()
        .count();
    assert_eq!(on_disk, 6);
    for p in &paths {
        let p = dir.path().join(p);
        assert_eq!(Recording::open(&p).unwrap().frames.count, 2000);
        verify(&p);
    }
}

#[test]
fn record_onto_an_existing_file_is_refused_and_leaves_it_alone() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.mcap");
    let first = chain_run(dir.path(), &["--record", "r.mcap"]).output().unwrap();
    assert_eq!(first.status.code(), Some(0), "{}", stderr(&first));
    let before = std::fs::read(&path).unwrap();
    let again = chain_run(dir.path(), &["--record", "r.mcap", "--set", "run.seed=7"])
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2));
    let err = stderr(&again);
    assert!(err.contains("r.mcap") && err.contains("--force"), "{err}");
    assert!(again.stdout.is_empty(), "nothing ran");
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

#[test]
fn force_replaces_an_earlier_recording_and_the_new_one_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.mcap");
    let first = chain_run(dir.path(), &["--record", "r.mcap"]).output().unwrap();
    assert_eq!(first.status.code(), Some(0), "{}", stderr(&first));
    let before = std::fs::read(&path).unwrap();
    let out = chain_run(
        dir.path(),
        &["--record", "r.mcap", "--force", "--set", "run.t_end=3"],
    )
    .output()
    .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(json(&out)["recording"]["frames"], 3000);
    assert_ne!(std::fs::read(&path).unwrap(), before);
    assert_eq!(Recording::open(&path).unwrap().frames.count, 3000);
    verify(&path);
    no_partials(dir.path());
}

#[test]
fn the_scene_file_is_never_a_target_even_with_force() {
    let dir = tempfile::tempdir().unwrap();
    let dry = Command::new(BIN)
        .args(["run", "chain", "--dry-run", "--set", "chain.grains=20"])
        .output()
        .unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, &dry.stdout).unwrap();
    std::os::unix::fs::symlink(&scene, dir.path().join("link.mcap")).unwrap();
    for target in ["s.toml", "./s.toml", "link.mcap"] {
        for force in [false, true] {
            let mut c = Command::new(BIN);
            c.current_dir(dir.path())
                .args(["run", "s.toml", "--headless", "--json", "--record", target]);
            if force {
                c.arg("--force");
            }
            let out = c.output().unwrap();
            assert_eq!(out.status.code(), Some(2), "{target} {force}");
            let err = stderr(&out);
            assert!(err.contains("scene file"), "{target}: {err}");
            assert_eq!(std::fs::read(&scene).unwrap(), dry.stdout);
        }
    }
}

#[test]
fn a_file_that_is_not_a_recording_is_never_replaced_even_with_force() {
    let dir = tempfile::tempdir().unwrap();
    let text = dir.path().join("notes.mcap");
    std::fs::write(&text, "my notes\n").unwrap();
    let empty = dir.path().join("empty.mcap");
    std::fs::write(&empty, "").unwrap();
    std::fs::create_dir(dir.path().join("folder.mcap")).unwrap();
    for (name, what) in [
        ("notes.mcap", "a text file"),
        ("empty.mcap", "an empty file"),
        ("folder.mcap", "a directory"),
        ("/dev/full", "a device"),
    ] {
        let out = chain_run(dir.path(), &["--record", name, "--force"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = stderr(&out);
        assert!(err.contains(name) && err.contains(what), "{name}: {err}");
    }
    assert_eq!(std::fs::read(&text).unwrap(), b"my notes\n");
    assert_eq!(std::fs::read(&empty).unwrap(), b"");
    no_partials(dir.path());
}

#[test]
fn force_never_takes_over_a_recording_still_being_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("live.mcap");
    let (_, meta) = mock::meta("chain", 1, 100);
    // This process is writing the file (its sink holds the lock) ...
    let mut sink = McapSink::create(&path, &meta).unwrap();
    sink.start(&meta, None).unwrap();
    let before = std::fs::read(&path).unwrap();
    // ... so another run is told so and leaves it alone.
    let out = chain_run(dir.path(), &["--record", "live.mcap", "--force"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("another run is writing it"), "{}", stderr(&out));
    assert_eq!(std::fs::read(&path).unwrap(), before);
    no_partials(dir.path());
    drop(sink);
    // Once it is finished, it is an earlier recording like any other.
    let out = chain_run(dir.path(), &["--record", "live.mcap", "--force"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    verify(&path);
}

/// A gas run whose file may not grow past `limit` bytes (RLIMIT_FSIZE: writes beyond it
/// fail with EFBIG, as on a full disk; SIGXFSZ ignored so the write returns the error).
fn gas_run_with_file_limit(cwd: &Path, record: &str, limit: u64) -> Output {
    use std::os::unix::process::CommandExt;
    let mut c = Command::new(BIN);
    c.current_dir(cwd).args([
        "run",
        "gas",
        "--headless",
        "--json",
        "--set",
        "run.t_end=300",
        "--record",
        record,
    ]);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        c.pre_exec(move || {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let lim = libc::rlimit {
                rlim_cur: limit,
                rlim_max: limit,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    c.output().unwrap()
}

#[test]
fn a_recording_that_cannot_be_written_fails_the_run_and_keeps_what_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.mcap");
    // ~55 bytes an event, ~170 000 events: about 9 MB wanted, 1 MB allowed.
    let out = gas_run_with_file_limit(dir.path(), "g.mcap", 1 << 20);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let v = json(&out);
    let rec = &v["recording"];
    assert_eq!(rec["ok"], false, "{rec}");
    let error = rec["error"].as_str().unwrap();
    assert!(error.contains("g.mcap") && error.contains("os error"), "{error}");
    assert!(stderr(&out).contains(error), "said on stderr too");
    assert!(
        !stderr(&out).contains("(os error 27): File too large"),
        "the OS error is said once: {}",
        stderr(&out)
    );
    // What reached the file is a readable recording of exactly the frames reported.
    let frames = rec["frames"].as_u64().unwrap();
    assert!(frames > 1000, "{rec}");
    assert!(std::fs::metadata(&path).unwrap().len() <= 1 << 20);
    let opened = Recording::open(&path).unwrap();
    assert_eq!(opened.frames.count, frames);
    assert!(
        (opened.frames.count as f64) < v["events"].as_f64().unwrap(),
        "the run went on past the failure"
    );
    verify(&path);
}
