//! Bad scenes and bad `--set` values: exit code 2, and the message names the key and what
//! would be accepted (and the file position, for files).

use std::process::Command;

fn grainline(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const CHAIN: &str = "kind = \"chain\"\n[chain]\ngrains = 100\nb = 1e-5\n[run]\nt_end = 10.0\n";
const GAS: &str = "kind = \"gas\"\n[gas]\ngrains = 100\n[effects.dissipation]\nmodel = \"momentum-conserving\"\ngamma = 1e-4\n[effects.walls]\nt_left = 3.0\nt_right = 6.0\n[run]\nt_end = 10.0\n";

/// (file text, --set values, fragments the message must contain)
fn cases() -> Vec<(&'static str, Vec<&'static str>, Vec<&'static str>)> {
    vec![
        (
            CHAIN,
            vec!["chain.b=-1"],
            vec!["chain.b", "≥ 0", "--set chain.b=-1"],
        ),
        (
            CHAIN,
            vec!["chain.grains=1"],
            vec!["chain.grains", "[2, 1e9]"],
        ),
        (
            CHAIN,
            vec!["chain.grains=2.5"],
            vec!["chain.grains", "whole number"],
        ),
        (CHAIN, vec!["integrator.dt=0"], vec!["integrator.dt", "> 0"]),
        (
            CHAIN,
            vec!["integrator.dt=-1e-3"],
            vec!["integrator.dt", "> 0"],
        ),
        (
            CHAIN,
            vec!["integrator.method=euler"],
            vec!["integrator.method", "gear6", "rk4"],
        ),
        (
            CHAIN,
            vec!["integrator.method=event"],
            vec!["integrator.method", "gear6, verlet, rk4, dop853"],
        ),
        (
            CHAIN,
            vec!["integrator.alpha0=1/6"],
            vec!["integrator.alpha0", "3/20", "3/16"],
        ),
        (
            CHAIN,
            vec!["effects.precompression.delta=-0.1"],
            vec!["effects.precompression.delta", "(0, 100]"],
        ),
        (
            CHAIN,
            vec!["effects.precompression.delta=101"],
            vec!["effects.precompression.delta", "(0, 100]"],
        ),
        (
            CHAIN,
            vec!["effects.precompression=on"],
            vec!["effects.precompression.delta", "missing"],
        ),
        (
            CHAIN,
            vec!["effects.gravity.g=-1"],
            vec!["effects.gravity.g", "> 0"],
        ),
        (
            CHAIN,
            vec!["effects.gravity.g=1e-3", "effects.precompression.delta=0.1"],
            vec!["effects.gravity", "cannot be combined"],
        ),
        (CHAIN, vec!["run.t_end=abc"], vec!["run.t_end", "> 0"]),
        (CHAIN, vec!["run.t_end=off"], vec!["run.t_end", "missing"]),
        (
            CHAIN,
            vec!["chain.bb=3"],
            vec!["chain.bb", "unknown key", "chain.b"],
        ),
        (
            CHAIN,
            vec!["gas.grains=10"],
            vec!["gas.grains", "not a key of a chain scene"],
        ),
        (
            CHAIN,
            vec!["record.every=0"],
            vec!["record.every", "[1, 1e15]"],
        ),
        (
            CHAIN,
            vec!["integrator.impact.until=1", "integrator.impact.dt=0.1"],
            vec!["integrator.impact.dt", "≤ integrator.dt"],
        ),
        (
            CHAIN,
            vec!["observe.fit_skip=99"],
            vec!["observe.fit_skip", "fewer than 2"],
        ),
        (CHAIN, vec!["kind=liquid"], vec!["kind", "chain, gas"]),
        (CHAIN, vec!["nonsense"], vec!["key=value"]),
        (
            GAS,
            vec!["effects.dissipation.gamma=1.5"],
            vec!["effects.dissipation.gamma", "√2"],
        ),
        (
            GAS,
            vec![
                "effects.dissipation.model=momentum-dissipating",
                "effects.dissipation.gamma=3",
            ],
            vec!["effects.dissipation.gamma", "2√2"],
        ),
        (
            GAS,
            vec!["effects.dissipation.model=viscous"],
            vec![
                "effects.dissipation.model",
                "momentum-conserving",
                "momentum-dissipating",
            ],
        ),
        (
            GAS,
            vec!["effects.walls.t_left=-3"],
            vec!["effects.walls.t_left", "> 0"],
        ),
        (
            GAS,
            vec!["effects.walls.t_right=0"],
            vec!["effects.walls.t_right", "> 0"],
        ),
        (
            GAS,
            vec!["effects.walls.kind=maxwell"],
            vec!["effects.walls.kind", "flux-weighted", "gaussian"],
        ),
        (GAS, vec!["gas.length=0"], vec!["gas.length", "> 0"]),
        (
            GAS,
            vec!["initial.temperature=-1"],
            vec!["initial.temperature", "> 0"],
        ),
        (
            GAS,
            vec!["run.collisions=0"],
            vec!["run.collisions", "[1, 1e15]"],
        ),
        (
            GAS,
            vec!["observe.warmup_fraction=1"],
            vec!["observe.warmup_fraction", "[0, 1)"],
        ),
        (
            GAS,
            vec!["integrator.method=gear6"],
            vec!["integrator.method", "event, soft"],
        ),
        (
            GAS,
            vec!["chain.b=1"],
            vec!["chain.b", "not a key of a gas scene"],
        ),
        (
            GAS,
            vec!["effects.walls=off", "run.t_end=off"],
            vec!["run.t_end", "run.collisions"],
        ),
        // Errors inside files name line:column.
        (
            "kind = \"chain\"\n[chain]\ngrains = 100\nb = -2.0\n[run]\nt_end = 1.0\n",
            vec![],
            vec![":4:5", "chain.b", "≥ 0"],
        ),
        (
            "kind = \"chain\"\n[chain]\ngrains = \"many\"\n[run]\nt_end = 1.0\n",
            vec![],
            vec![":3:10", "chain.grains", "whole number"],
        ),
        (
            "kind = \"gas\"\n[gas]\ngrains = 10\n[effects.walls]\nt_left = 1.0\n[run]\nt_end = 1.0\n",
            vec![],
            vec!["effects.walls.t_right", "missing"],
        ),
        (
            "kind = \"chain\"\n[chain\ngrains = 10\n",
            vec![],
            vec![":2:", "not valid toml"],
        ),
        (
            "kind = \"chain\"\n[chain]\ngrains = 100\n[run]\nt_end = 1.0\nspeed = 3\n",
            vec![],
            vec![":6:", "run.speed", "unknown key"],
        ),
        (
            "[chain]\ngrains = 100\n",
            vec![],
            vec!["kind", "chain, gas"],
        ),
    ]
}

#[test]
fn bad_input_table_exits_2_naming_key_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let cases = cases();
    assert!(cases.len() >= 25);
    for (i, (text, sets, want)) in cases.into_iter().enumerate() {
        let path = dir.path().join(format!("case{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let mut args = vec![
            "run".to_string(),
            path.display().to_string(),
            "--dry-run".into(),
        ];
        for s in &sets {
            args.push("--set".into());
            args.push(s.to_string());
        }
        let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let (code, err) = grainline(&argv);
        assert_eq!(
            code, 2,
            "case {i} {sets:?}: expected exit 2, got {code}: {err}"
        );
        for w in want {
            assert!(
                err.contains(w),
                "case {i} {sets:?}: message lacks {w:?}: {err}"
            );
        }
        assert_eq!(
            err.trim().lines().count(),
            1,
            "case {i}: one-line message expected: {err}"
        );
        assert!(!err.contains("panicked"), "case {i}: {err}");
    }
}

#[test]
fn unknown_scene_and_unreadable_file_exit_2() {
    let (code, err) = grainline(&["run", "no-such-scene", "--dry-run"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("no-such-scene") && err.contains("grainline scenes"),
        "{err}"
    );
}
