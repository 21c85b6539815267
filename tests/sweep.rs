//! Sweeps: the table depends only on (scene, sweep, seeds) — the same for 1 and 2 jobs and
//! after an interrupted run is resumed; SLURM script generation; merge.

use std::process::Command;

fn grainline(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args)
        .env("GRAINLINE_QUIET", "1")
        .output()
        .expect("binary runs")
}

const SMALL: &[&str] = &[
    "--set",
    "gas.grains=20",
    "--set",
    "gas.length=20",
    "--set",
    "run.t_end=100",
];

fn sweep(out: &str, jobs: &str) -> String {
    let mut args = vec![
        "sweep",
        "gas-m-3-6",
        "--vary",
        "effects.walls.t_right=6,12",
        "--seeds",
        "3",
        "--jobs",
        jobs,
        "--out",
        out,
        "--json",
    ];
    args.extend_from_slice(SMALL);
    let o = grainline(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(format!("{out}/results.csv")).unwrap()
}

#[test]
fn same_table_for_one_and_two_jobs_and_after_resume() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("a").display().to_string();
    let b = d.path().join("b").display().to_string();
    let ta = sweep(&a, "1");
    let tb = sweep(&b, "2");
    assert_eq!(ta, tb, "table depends on the job count");
    assert!(ta.contains("q_cold") && ta.lines().count() > 20, "{ta}");
    // Resume: remove some task results (as a kill would leave them missing) and rerun.
    let tasks: Vec<_> = std::fs::read_dir(format!("{a}/tasks"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(tasks.len(), 6);
    for t in tasks.iter().take(3) {
        std::fs::remove_file(t).unwrap();
    }
    let merged = grainline(&["sweep", "--merge", &a]);
    assert!(merged.status.success());
    assert!(String::from_utf8_lossy(&merged.stderr).contains("3 runs have no result yet"));
    let resumed = sweep(&a, "2");
    assert_eq!(resumed, ta, "resumed sweep differs");
    // Timings are kept apart from the table.
    let timings = std::fs::read_to_string(format!("{a}/timings.csv")).unwrap();
    assert_eq!(timings.lines().count(), 7);
    assert!(!ta.contains("wall_s") && !ta.contains("per_s"));
}

#[test]
fn a_different_sweep_in_the_same_folder_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("a").display().to_string();
    sweep(&a, "2");
    let mut args = vec![
        "sweep",
        "gas-m-3-6",
        "--vary",
        "effects.walls.t_right=7",
        "--out",
        &a,
    ];
    args.extend_from_slice(SMALL);
    let o = grainline(&args);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweep"));
}

#[test]
fn slurm_script_and_task_mode() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("s").display().to_string();
    let file = d.path().join("job.sbatch").display().to_string();
    let mut args = vec![
        "sweep",
        "gas-m-3-6",
        "--vary",
        "gas.grains+gas.length=10,20,30",
        "--seeds",
        "2",
        "--out",
        &out,
        "--emit-slurm",
        &file,
    ];
    args.extend_from_slice(&SMALL[4..]);
    let o = grainline(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let script = std::fs::read_to_string(&file).unwrap();
    for want in [
        "#SBATCH --array=0-2",
        "#SBATCH --signal=B:TERM@120",
        "--task \"$SLURM_ARRAY_TASK_ID\"",
        "'--vary'",
        "gas.grains+gas.length=10,20,30",
    ] {
        let want = want.replace("'--vary'", "--vary");
        assert!(script.contains(&want), "script lacks {want}:\n{script}");
    }
    // Golden shape: everything but the binary path and folder is fixed.
    let exe = std::fs::canonicalize(env!("CARGO_BIN_EXE_grainline")).unwrap();
    let outc = std::fs::canonicalize(&out).unwrap();
    let normal = script
        .replace(&exe.display().to_string(), "GRAINLINE")
        .replace(&outc.display().to_string(), "OUT");
    let golden = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/sweep.sbatch"
    ))
    .unwrap();
    assert_eq!(normal, golden);
    // Run the array tasks by hand, as SLURM would, then merge.
    for t in ["2", "0", "1"] {
        let mut a = vec![
            "sweep",
            "gas-m-3-6",
            "--vary",
            "gas.grains+gas.length=10,20,30",
            "--seeds",
            "2",
            "--out",
            &out,
            "--task",
            t,
        ];
        a.extend_from_slice(&SMALL[4..]);
        assert!(grainline(&a).status.success());
    }
    let m = grainline(&["sweep", "--merge", &out, "--json"]);
    assert!(m.status.success());
    let v: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
    assert_eq!(v["missing_tasks"], 0);
    let rows = v["rows"].as_array().unwrap();
    assert!(
        rows.iter()
            .any(|r| r["point"] == 2 && r["field"] == "q_cold" && r["n"] == 2)
    );
}

#[test]
fn bad_axes_are_refused() {
    for (spec, want) in [
        ("chain.b", "expected key="),
        ("chain.b=1:2", "expected key="),
        ("chain.b=-1,2", "chain.b"),
    ] {
        let o = grainline(&["sweep", "chain", "--vary", spec]);
        assert_eq!(o.status.code(), Some(2), "{spec}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(want),
            "{spec}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// A sweep task runs the engine's own frameless loop; `grainline run` (a view is attached, so
/// every event makes a frame) must reach the same state: every summary number agrees bit for
/// bit. The sweep also prints the ensemble temperature profile with standard errors.
#[test]
fn sweep_tasks_match_framed_runs_and_print_the_profile() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("s").display().to_string();
    let mut args = vec![
        "sweep",
        "gas-profile",
        "--seeds",
        "2",
        "--base-seed",
        "7",
        "--out",
        &out,
    ];
    args.extend_from_slice(SMALL);
    let o = grainline(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("temperature profile") && text.contains("over 2 seeds"),
        "{text}"
    );
    let profile_lines = text
        .lines()
        .skip_while(|l| !l.contains("temperature profile"))
        .skip(2)
        .take_while(|l| !l.starts_with("largest"))
        .count();
    assert_eq!(profile_lines, 20, "{text}");
    assert!(
        text.contains("largest |balance_error| of the 2 runs"),
        "{text}"
    );
    let task: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{out}/tasks/p00000-s8.json")).unwrap(),
    )
    .unwrap();
    let mut run_args = vec!["run", "gas-profile", "--headless", "--json", "--no-record"];
    run_args.extend_from_slice(SMALL);
    run_args.extend_from_slice(&["--set", "run.seed=8"]);
    let r = grainline(&run_args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let run: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let sweep = task["summary"].as_object().unwrap();
    assert!(sweep["collisions"].as_u64().unwrap() > 1000);
    for (k, v) in sweep {
        if !k.contains("per_s") {
            assert_eq!(Some(v), run.get(k), "{k}");
        }
    }
}

/// A sweep killed with SIGKILL part-way (no chance to clean up) and run again gives the table
/// of an uninterrupted sweep: finished task files are kept, half-written ones never appear
/// (each is written to a temporary name and renamed).
#[test]
fn killed_sweep_resumes_to_the_same_table() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("whole").display().to_string();
    let b = d.path().join("killed").display().to_string();
    let args = |out: &str| -> Vec<String> {
        [
            "sweep",
            "gas-m-3-6",
            "--vary",
            "effects.walls.t_right=6,9,12,15",
            "--seeds",
            "4",
            "--jobs",
            "2",
            "--out",
            out,
            "--set",
            "gas.grains=200",
            "--set",
            "gas.length=200",
            "--set",
            "run.t_end=1000",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let whole = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args(&a))
        .env("GRAINLINE_QUIET", "1")
        .output()
        .unwrap();
    assert!(whole.status.success());
    let mut child = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args(&b))
        .env("GRAINLINE_QUIET", "1")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let tasks = std::path::Path::new(&b).join("tasks");
    let count = || {
        std::fs::read_dir(&tasks).map_or(0, |r| {
            r.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "json"))
            })
            .count()
        })
    };
    let t0 = std::time::Instant::now();
    while count() < 2 && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let left = count();
    assert!(
        (2..16).contains(&left),
        "kill landed after {left} of 16 tasks"
    );
    let resumed = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args(&b))
        .env("GRAINLINE_QUIET", "1")
        .output()
        .unwrap();
    assert!(resumed.status.success());
    let err = String::from_utf8_lossy(&resumed.stderr);
    let ran: usize = err
        .lines()
        .find(|l| l.contains("runs done in"))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|w| w.parse().ok())
        .unwrap_or(usize::MAX);
    assert_eq!(ran, 16 - left, "the resumed sweep reran finished tasks");
    let ta = std::fs::read_to_string(format!("{a}/results.csv")).unwrap();
    let tb = std::fs::read_to_string(format!("{b}/results.csv")).unwrap();
    assert_eq!(ta, tb, "killed and resumed sweep differs");
}
