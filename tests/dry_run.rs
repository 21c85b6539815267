//! `grainline run PRESET --dry-run --json` prints the resolved scene: every key of the file
//! with the file's value, plus the defaults.

use std::process::Command;

#[path = "support/cli.rs"]
mod cli;

fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, serde_json::Value)>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        _ => out.push((prefix.to_string(), v.clone())),
    }
}

fn dry_run(spec: &str) -> serde_json::Value {
    cli::json(&["run", spec, "--dry-run", "--json"])
}

#[test]
fn dry_run_matches_the_file_field_by_field() {
    for name in [
        "chain-gravity-b4",
        "chain-precomp-b20",
        "gas-d-3-21",
        "gas-soft-m",
    ] {
        let path = format!("{}/sessions/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let file: toml::Value = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let file = serde_json::to_value(file).unwrap();
        let resolved = dry_run(&path);
        let mut want = Vec::new();
        flatten("", &file, &mut want);
        let mut got = Vec::new();
        flatten("", &resolved, &mut got);
        for (k, v) in &want {
            let g = got
                .iter()
                .find(|(gk, _)| gk == k)
                .unwrap_or_else(|| panic!("{name}: {k} missing from dry run"));
            let same = match (v.as_f64(), g.1.as_f64()) {
                (Some(a), Some(b)) => a == b,
                _ => *v == g.1,
            };
            assert!(same, "{name}: {k}: file {v} vs resolved {}", g.1);
        }
        assert_eq!(resolved["kind"], file["kind"]);
        assert_eq!(resolved["name"], name);
        // Defaults are filled in.
        assert!(
            resolved["run"]["seed"].is_u64(),
            "{name}: seed default missing"
        );
        assert!(resolved["record"]["every"].is_u64());
        assert!(got.len() > want.len(), "{name}: no defaults added");
    }
}

#[test]
fn dry_run_of_a_builtin_works_from_any_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .current_dir(dir.path())
        .args(["run", "gas", "--dry-run", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["kind"], "gas");
}

#[test]
fn every_subcommand_explains_itself() {
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .arg("--help")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        text.contains("granular") && text.contains("Exit codes"),
        "{text}"
    );
    let subs: Vec<String> = text
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  ") || l.is_empty())
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|s| s != "help")
        .collect();
    assert!(subs.len() >= 2, "{text}");
    for s in subs {
        let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
            .args([&s, "--help"])
            .output()
            .unwrap();
        let h = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && h.contains("Usage:") && h.lines().count() > 5,
            "{s} --help: {h}"
        );
    }
}
