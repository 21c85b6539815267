//! The quick reproduction mode runs (as in CI): every figure's files exist, the report's
//! verdict rows parse, and the physics that must hold even at the quick scale holds.

use grainline::study::thesis::{self, Options, Status, report};
use std::collections::HashMap;
use std::path::Path;

fn csv(dir: &Path, name: &str) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn x(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap_or(f64::NAN)
}

#[test]
fn quick_reproduction() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("thesis-quick");
    let opts = Options {
        quick: true,
        out: out.clone(),
        jobs: 0,
    };
    let t = std::time::Instant::now();
    let outcome = thesis::run(&opts, &|m| eprintln!("{m}")).expect("quick reproduction runs");
    eprintln!("quick mode: {:.1} s", t.elapsed().as_secs_f64());

    // Files: the report, the verdicts and every file a verdict names.
    let text = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(out.join("verdicts.json").exists());
    for v in &outcome.verdicts {
        for f in &v.files {
            assert!(out.join(f).exists(), "{}: missing {f}", v.figure);
        }
    }
    // Every figure of the results chapter has a verdict row, and each row parses.
    // (The "beyond the thesis" verdicts have a table of their own: tests/beyond_thesis.rs.)
    let rows = report::parse_verdicts(&text);
    let thesis_verdicts = outcome
        .verdicts
        .iter()
        .filter(|v| !v.figure.starts_with("Beyond"))
        .count();
    assert_eq!(rows.len(), thesis_verdicts);
    assert!(
        text.contains("Beyond"),
        "REPORT.md lacks the beyond-the-thesis section"
    );
    let allowed = [
        "reproduced",
        "partly reproduced",
        "not reproduced",
        "not run",
    ];
    for (fig, status) in &rows {
        assert!(
            allowed.contains(&status.as_str()),
            "{fig}: verdict {status:?}"
        );
    }
    let mut covered = Vec::new();
    for (fig, _) in &rows {
        let nums: Vec<u32> = fig
            .split("3.")
            .skip(1)
            .filter_map(|p| p.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok())
            .collect();
        if let (Some(a), Some(b)) = (nums.first(), nums.last()) {
            covered.extend(*a..=*b);
        }
    }
    for n in 1..=18 {
        assert!(covered.contains(&n), "no verdict for Fig 3.{n}");
    }

    // Gas: heat reaches the cold wall at the largest ΔT, in both models.
    let q = csv(&out, "fig3_3_net_transport.csv");
    for model in ["M", "D"] {
        let last = q.iter().rfind(|r| r["model"] == model).unwrap();
        assert!(
            x(last, "q_cold") > 3.0 * x(last, "q_cold_se"),
            "model {model}: Q_cold = {} ± {}",
            x(last, "q_cold"),
            x(last, "q_cold_se")
        );
    }
    // Gas: the bulk temperature lies between the wall temperatures once ΔT is well above the
    // threshold (ΔT ≥ 9).
    for (file, model) in [
        ("fig3_4_temperature_profiles_D.csv", "D"),
        ("fig3_5_temperature_profiles_M.csv", "M"),
    ] {
        for r in csv(&out, file) {
            let (dt, bin, t) = (x(&r, "delta_t"), x(&r, "bin"), x(&r, "temperature"));
            if dt >= 9.0 && (2.0..18.0).contains(&bin) {
                assert!(
                    t > 3.0 && t < 3.0 + dt,
                    "model {model} ΔT {dt} bin {bin}: T = {t}"
                );
            }
        }
    }
    // Finite contacts: a section with one row per claim of Figs 3.3-3.9, its files, and the
    // soft engine at the thesis' t0 carrying far less heat than the instantaneous maps.
    assert!(text.contains("## Beyond the thesis: its gas figures with finite contacts"));
    assert_eq!(
        text.lines().filter(|l| l.starts_with("| 3.")).count(),
        outcome.finite.len()
    );
    for n in 3..=9 {
        assert!(
            outcome
                .finite
                .iter()
                .any(|v| v.figure.contains(&format!("3.{n}"))),
            "no finite-contact verdict for Fig 3.{n}"
        );
    }
    for v in &outcome.finite {
        for f in &v.files {
            assert!(out.join(f).exists(), "{}: missing {f}", v.figure);
        }
    }
    let soft = csv(&out, "finite-t0/fig3_3_net_transport.csv");
    for model in ["M", "D"] {
        let (e, s) = (
            q.iter().rfind(|r| r["model"] == model).unwrap(),
            soft.iter().rfind(|r| r["model"] == model).unwrap(),
        );
        assert!(
            x(s, "q_cold") < 0.1 * x(e, "q_cold"),
            "model {model}: soft Q_cold {} vs event {}",
            x(s, "q_cold"),
            x(e, "q_cold")
        );
    }
    // Chain (when this build has the chain engine): the BCA error in sonic vacuum.
    let chain = outcome
        .verdicts
        .iter()
        .find(|v| v.figure == "Fig 3.14")
        .unwrap();
    if chain.status == Status::NotRun {
        eprintln!("chain engine not in this build: BCA-vs-simulation checks skipped");
    } else {
        let rows = csv(&out, "fig3_14_speed_vs_b.csv");
        let err = |b: f64| {
            rows.iter()
                .find(|r| (x(r, "b") - b).abs() < 1e-12 * b.max(1.0))
                .map(|r| x(r, "rel_error"))
                .unwrap()
        };
        let (e0, e20) = (err(1e-5), err(20.0));
        assert!((0.02..0.03).contains(&e0), "ε(B̃ = 1e-5) = {e0}");
        assert!(e20 < 0.005, "ε(B̃ = 20) = {e20}");
    }
}
