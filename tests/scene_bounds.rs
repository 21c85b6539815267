//! Scenes are bounded before anything is allocated or run: huge counts, endless runs and scene
//! paths that are not small regular files exit 2 with one clear line, never a panic, an abort
//! or a hang; `--dry-run` prints the estimates.

use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Address space the child may use: far below what any refused scene would allocate, far
/// above what a refusal needs. An allocation the checks missed aborts instead of exiting 2.
const CHILD_AS_BYTES: u64 = 4 << 30;

struct Out {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Run the binary under a memory rlimit, killed after `limit` (a hang is a failure).
fn grainline(args: &[&str], limit: Duration) -> Out {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_grainline"));
    cmd.args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let r = libc::rlimit {
                rlim_cur: CHILD_AS_BYTES,
                rlim_max: CHILD_AS_BYTES,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &r) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().expect("spawn grainline");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            break;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("grainline {args:?} still running after {limit:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("output");
    Out {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn refused(args: &[&str], want: &[&str]) {
    let o = grainline(args, Duration::from_secs(20));
    assert_eq!(
        o.code,
        Some(2),
        "{args:?}: expected exit 2 (None = killed by a signal): {}",
        o.stderr
    );
    assert!(!o.stderr.contains("panicked"), "{args:?}: {}", o.stderr);
    assert_eq!(o.stderr.trim().lines().count(), 1, "{args:?}: {}", o.stderr);
    for w in want {
        assert!(o.stderr.contains(w), "{args:?}: lacks {w:?}: {}", o.stderr);
    }
}

#[test]
fn huge_sizes_exit_2_before_allocating_with_and_without_dry_run() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "chain",
            "chain.grains=9223372036854775807",
            &["chain.grains", "[2, 1e9]"],
        ),
        ("chain", "chain.grains=1e12", &["chain.grains", "[2, 1e9]"]),
        // Within the schema's bound, beyond memory: the estimate and the limit are named.
        (
            "chain",
            "chain.grains=1e9",
            &["chain.grains", "200.0 GB", "may use"],
        ),
        (
            "gas",
            "gas.grains=1e9",
            &["gas.grains", "320.0 GB", "may use"],
        ),
        ("gas", "observe.bins=1e12", &["observe.bins", "[1, 1e6]"]),
    ];
    for (scene, set, want) in cases {
        refused(&["run", scene, "--set", set, "--dry-run"], want);
        refused(
            &["run", scene, "--set", set, "--headless", "--no-record"],
            want,
        );
    }
}

#[test]
fn endless_runs_are_refused_with_the_estimate_unless_allowed() {
    let cases: &[(&str, &str, &str)] = &[
        // 220 / 1e-300 steps.
        ("chain", "integrator.dt=1e-300", "2.200e302 steps"),
        // 1e300 / 1e-3 steps.
        ("chain", "run.t_end=1e300", "1.000e303 steps"),
        ("gas", "run.t_end=1e300", "events"),
        // Time per collision → 0: the collision rate overflows.
        ("gas", "gas.length=1e-300", "more than 1e308 events"),
        ("gas", "observe.sample_dt=1e-300", "profile samples"),
    ];
    for (scene, set, want) in cases {
        for mode in ["--dry-run", "--headless"] {
            refused(
                &["run", scene, "--set", set, mode, "--no-record"],
                &[want, "run.allow_long", "1e12"],
            );
        }
    }
    // Asked for explicitly, the dry run passes and states the same estimate.
    let o = grainline(
        &[
            "run",
            "chain",
            "--set",
            "integrator.dt=1e-300",
            "--allow-long",
            "--dry-run",
        ],
        Duration::from_secs(20),
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(o.stdout.contains("# steps: 2.200e302"), "{}", o.stdout);
    assert!(o.stdout.contains("allow_long = true"), "{}", o.stdout);
    // A sweep point is checked the same way before anything runs.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sw");
    refused(
        &[
            "sweep",
            "chain",
            "--vary",
            "integrator.dt=1e-3,1e-300",
            "--out",
            out.to_str().unwrap(),
        ],
        &["point 1", "2.200e302 steps"],
    );
}

#[test]
fn scene_paths_that_are_not_small_regular_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("scene.fifo");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let big = dir.path().join("big.toml");
    let mut text = String::from("kind = \"chain\"\n");
    while text.len() < 2_000_000 {
        text.push_str("# padding padding padding padding padding padding padding\n");
    }
    std::fs::write(&big, text).unwrap();
    let cases: Vec<(String, &str)> = vec![
        (fifo.display().to_string(), "a fifo"),
        ("/dev/zero".into(), "a device"),
        (dir.path().display().to_string(), "a directory"),
        (big.display().to_string(), "larger than a scene file can be"),
    ];
    for (path, want) in &cases {
        refused(&["run", path, "--dry-run"], &[path, want]);
        refused(&["run", path, "--headless", "--no-record"], &[path, want]);
    }
}

#[test]
fn seed_bound_and_effect_switches_are_stated() {
    refused(
        &[
            "run",
            "chain",
            "--set",
            "run.seed=18446744073709551615",
            "--dry-run",
        ],
        &["run.seed", "[0, 9223372036854775807]"],
    );
    refused(
        &["run", "chain", "--set", "effects=off", "--dry-run"],
        &[
            "effects",
            "effects.gravity",
            "effects.dissipation",
            "effects.walls",
        ],
    );
    refused(
        &["run", "gas", "--set", "effects.nosuch=off", "--dry-run"],
        &["unknown key `effects.nosuch`"],
    );
    refused(
        &[
            "bca",
            "--b",
            "1",
            "--g",
            "1e-3",
            "--grains",
            "9223372036854775807",
        ],
        &["--grains", "[6, 1e7]"],
    );
}

#[test]
fn scenes_keys_lists_every_count_bound() {
    let o = grainline(&["scenes", "--keys", "--json"], Duration::from_secs(20));
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    let keys = v["keys"].as_array().unwrap();
    let accepted = |k: &str| {
        keys.iter()
            .find(|x| x["key"] == k)
            .unwrap_or_else(|| panic!("{k} missing"))["accepted"]
            .as_str()
            .unwrap()
            .to_string()
    };
    for (k, bound) in [
        ("chain.grains", "[2, 1e9]"),
        ("gas.grains", "[2, 1e9]"),
        ("observe.bins", "[1, 1e6]"),
        ("run.seed", "[0, 9223372036854775807]"),
        ("run.collisions", "[1, 1e15]"),
        ("record.every", "[1, 1e15]"),
        ("record.keyframe_every", "[1, 1e15]"),
        ("observe.snapshots", "at most 10000"),
    ] {
        assert!(accepted(k).contains(bound), "{k}: {}", accepted(k));
    }
    // No count is left unbounded.
    for x in keys {
        let a = x["accepted"].as_str().unwrap();
        assert!(!a.contains("whole number ≥"), "{}: {a}", x["key"]);
    }
}

#[test]
fn dry_run_prints_steps_events_memory_and_recording_estimates() {
    let json = |args: &[&str]| -> serde_json::Value {
        let o = grainline(args, Duration::from_secs(20));
        assert_eq!(o.code, Some(0), "{}", o.stderr);
        serde_json::from_str(&o.stdout).unwrap()
    };
    // Chain: round(t_end/dt) steps, from the resolved scene itself.
    let c = json(&["run", "chain", "--dry-run", "--json"]);
    let steps =
        (c["run"]["t_end"].as_f64().unwrap() / c["integrator"]["dt"].as_f64().unwrap()).round();
    assert_eq!(c["estimate"]["work"].as_f64().unwrap(), steps);
    assert_eq!(c["estimate"]["unit"], "steps");
    assert_eq!(c["estimate"]["exact"], true);
    // The limit is this machine's memory unless a lower limit applies (the rlimit here).
    let limit = c["estimate"]["memory_limit"]["bytes"].as_f64().unwrap();
    assert_eq!(limit, CHILD_AS_BYTES as f64);
    let mem = c["estimate"]["memory_bytes"].as_f64().unwrap();
    assert!(mem > 1e6 && mem < limit, "{mem}");
    // Recording size: against a recorded run of the same scene, shortened.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("c.mcap");
    let short = ["--set", "run.t_end=30"];
    let est = json(&["run", "chain", short[0], short[1], "--dry-run", "--json"]);
    let o = grainline(
        &[
            "run",
            "chain",
            short[0],
            short[1],
            "--headless",
            "--record",
            file.to_str().unwrap(),
        ],
        Duration::from_secs(120),
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let real = std::fs::metadata(&file).unwrap().len() as f64;
    let guess = est["estimate"]["recording_bytes"].as_f64().unwrap();
    assert!(
        guess / real > 0.5 && guess / real < 2.0,
        "recording estimate {guess} vs {real} bytes written"
    );
    // Gas: an estimate of the events, against a short measured elastic run (no walls, no
    // dissipation: the temperature stays at its initial value).
    let elastic = [
        "--set",
        "effects.walls=off",
        "--set",
        "effects.dissipation=off",
        "--set",
        "run.t_end=100",
    ];
    let mut args = vec!["run", "gas"];
    args.extend(elastic);
    args.extend(["--dry-run", "--json"]);
    let g = json(&args);
    assert_eq!(g["estimate"]["unit"], "events");
    assert_eq!(g["estimate"]["exact"], false);
    let (n, l) = (
        g["gas"]["grains"].as_f64().unwrap(),
        g["gas"]["length"].as_f64().unwrap(),
    );
    let t = g["initial"]["temperature"].as_f64().unwrap();
    let est = g["estimate"]["work"].as_f64().unwrap();
    // N·ρ·√(T/π)·t_end pairs (walls add ~0.1 %).
    let formula = n * (n / l) * (t / std::f64::consts::PI).sqrt() * 100.0;
    assert!((est / formula - 1.0).abs() < 0.01, "{est} vs {formula}");
    let mut args = vec!["run", "gas"];
    args.extend(elastic);
    args.extend(["--headless", "--json", "--no-record"]);
    let o = grainline(&args, Duration::from_secs(120));
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let run: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    let measured = run["collisions"].as_f64().unwrap();
    assert!(
        (est / measured - 1.0).abs() < 0.1,
        "estimated {est} events, measured {measured}"
    );
    // The text form says the same as TOML comments, so the output still parses as a scene.
    let o = grainline(&["run", "gas", "--dry-run"], Duration::from_secs(20));
    assert_eq!(o.code, Some(0));
    for w in [
        "# events:",
        "estimated",
        "# memory: about",
        "# recording: about",
    ] {
        assert!(o.stdout.contains(w), "lacks {w}: {}", o.stdout);
    }
    let _: toml::Value = toml::from_str(&o.stdout).unwrap();
}

#[test]
fn the_tui_form_and_steering_get_the_same_bounds() {
    // Both rebuild the scene from its flat keys with `scene::rebuild` (src/tui/form.rs,
    // src/tui/steer.rs): the same checks apply.
    let base = grainline::scene::load("chain", &[]).unwrap();
    for set in [
        "chain.grains=1e9",
        "chain.grains=9223372036854775807",
        "integrator.dt=1e-300",
    ] {
        let e = grainline::scene::rebuild(&base.flat, "chain", &[set.to_string()]).unwrap_err();
        assert!(e.to_string().starts_with("--set "), "{set}: {e}");
    }
    let gas = grainline::scene::load("gas", &[]).unwrap();
    for set in ["observe.bins=1e12", "gas.length=1e-300", "effects=off"] {
        assert!(grainline::scene::rebuild(&gas.flat, "gas", &[set.to_string()]).is_err());
    }
}
