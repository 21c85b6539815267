//! Figs 3.1-3.2: energy injected and absorbed by each wall against time, for two initial
//! temperatures (model D, walls 6 | 10 as in the thesis' captions): linear after a short
//! transient, with slopes that do not depend on the initial temperature. These runs are
//! longer than the other gas runs (`Scale::ledger_t_end`): the initial temperature is
//! remembered in the rates like 1/t, and the report shows that decay window by window.

use super::Scale;
use super::common::{Csv, GasSpec, Model, Status, Verdict, f, linfit, mean_se, par_map};
use crate::study::svg::{Plot, Series};
use std::path::Path;

const T_LEFT: f64 = 6.0;
const T_RIGHT: f64 = 10.0;
const INITIAL: [f64; 2] = [1.0, 6.0];
/// Live keys, in CSV order. The right wall (T = 10) is the hot one.
const KEYS: [(&str, &str); 5] = [
    ("e_inj_cold", "injected, left wall T=6"),
    ("e_abs_cold", "absorbed, left wall T=6"),
    ("e_inj_hot", "injected, right wall T=10"),
    ("e_abs_hot", "absorbed, right wall T=10"),
    ("e_dis", "dissipated"),
];
const SAMPLES: usize = 400;

/// One run's samples: (time, value per key).
type Samples = Vec<(f64, Vec<f64>)>;

struct Curve {
    /// Mean sample time, and per key (mean, se) over seeds.
    t: Vec<f64>,
    values: Vec<Vec<(f64, f64)>>,
    /// Per key: slope (mean, se over seeds) over the linear part, and R² of the mean curve.
    slopes: Vec<(f64, f64)>,
    r2: Vec<f64>,
    /// Per key: rate (mean, se) over the first and the second half of the linear part.
    halves: Vec<[(f64, f64); 2]>,
    /// Per key: rate (mean, se) over [t/2, t] for each t of `memory_times`.
    memory: Vec<Vec<(f64, f64)>>,
}

/// The ends t of the windows [t/2, t] over which the memory of the initial temperature is
/// shown decaying: t_end/16, t_end/4, t_end.
fn memory_times(scale: &Scale) -> [f64; 3] {
    let t = scale.ledger_t_end;
    [t / 16.0, t / 4.0, t]
}

fn run_one(scale: &Scale, t_init: f64, seed: u64) -> Result<Samples, String> {
    let spec = GasSpec {
        model: Model::D,
        grains: scale.gas_n,
        length: scale.gas_n as f64,
        gamma: scale.gamma,
        t_left: T_LEFT,
        t_right: T_RIGHT,
        t_init,
        t_end: scale.ledger_t_end,
        seed,
        warmup_fraction: scale.warmup,
        placement: "lattice",
    };
    let d = super::common::drive(&spec.scene()?, Some(scale.ledger_t_end / SAMPLES as f64))?;
    Ok(d.samples
        .iter()
        .map(|(t, live)| {
            let v = KEYS
                .iter()
                .map(|(k, _)| live.iter().find(|(n, _)| n == k).map_or(f64::NAN, |e| e.1))
                .collect();
            (*t, v)
        })
        .collect())
}

fn curve(scale: &Scale, runs: &[Samples]) -> Curve {
    let n = runs.iter().map(|r| r.len()).min().unwrap_or(0);
    let t: Vec<f64> = (0..n)
        .map(|i| mean_se(&runs.iter().map(|r| r[i].0).collect::<Vec<_>>()).0)
        .collect();
    let values: Vec<Vec<(f64, f64)>> = (0..KEYS.len())
        .map(|k| {
            (0..n)
                .map(|i| mean_se(&runs.iter().map(|r| r[i].1[k]).collect::<Vec<_>>()))
                .collect()
        })
        .collect();
    let from = scale.warmup * scale.ledger_t_end;
    let slopes = (0..KEYS.len())
        .map(|k| {
            let per_seed: Vec<f64> = runs
                .iter()
                .map(|r| {
                    let p: Vec<(f64, f64)> = r
                        .iter()
                        .filter(|(t, _)| *t >= from)
                        .map(|(t, v)| (*t, v[k]))
                        .collect();
                    linfit(&p).0
                })
                .collect();
            mean_se(&per_seed)
        })
        .collect();
    let r2 = (0..KEYS.len())
        .map(|k| {
            let p: Vec<(f64, f64)> = (0..n)
                .filter(|&i| t[i] >= from)
                .map(|i| (t[i], values[k][i].0))
                .collect();
            linfit(&p).2
        })
        .collect();
    let to = scale.ledger_t_end;
    let mid = 0.5 * (from + to);
    let at = |r: &[(f64, Vec<f64>)], t: f64, k: usize| {
        let i = r.iter().position(|s| s.0 >= t).unwrap_or(r.len() - 1);
        (r[i].0, r[i].1[k])
    };
    let halves = (0..KEYS.len())
        .map(|k| {
            let rate = |a: f64, b: f64| {
                let v: Vec<f64> = runs
                    .iter()
                    .map(|r| {
                        let (ta, ya) = at(r, a, k);
                        let (tb, yb) = at(r, b, k);
                        (yb - ya) / (tb - ta)
                    })
                    .collect();
                mean_se(&v)
            };
            [rate(from, mid), rate(mid, to)]
        })
        .collect();
    let memory = (0..KEYS.len())
        .map(|k| {
            memory_times(scale)
                .iter()
                .map(|&te| {
                    let v: Vec<f64> = runs
                        .iter()
                        .map(|r| {
                            let (ta, ya) = at(r, te / 2.0, k);
                            let (tb, yb) = at(r, te, k);
                            (yb - ya) / (tb - ta)
                        })
                        .collect();
                    mean_se(&v)
                })
                .collect()
        })
        .collect();
    Curve {
        t,
        values,
        slopes,
        r2,
        halves,
        memory,
    }
}

pub fn run(scale: &Scale, dir: &Path) -> Result<Vec<Verdict>, String> {
    let tasks: Vec<(usize, u64)> = (0..INITIAL.len())
        .flat_map(|i| (1..=scale.ledger_seeds).map(move |s| (i, s)))
        .collect();
    let results = par_map(&tasks, |&(i, s)| run_one(scale, INITIAL[i], s));
    let mut per_t0: Vec<Vec<Samples>> = vec![Vec::new(); INITIAL.len()];
    for (&(i, _), r) in tasks.iter().zip(results) {
        per_t0[i].push(r?);
    }
    let curves: Vec<Curve> = per_t0.iter().map(|r| curve(scale, r)).collect();
    let mut verdicts = Vec::new();
    let from = scale.warmup * scale.ledger_t_end;
    for (i, c) in curves.iter().enumerate() {
        let fig = format!("Fig 3.{}", i + 1);
        let stem = format!("fig3_{}_wall_energies_T0_{}", i + 1, INITIAL[i]);
        let mut csv = Csv::new(&["t"]);
        for (k, _) in KEYS {
            csv.header.push(k.to_string());
            csv.header.push(format!("{k}_se"));
        }
        for (j, t) in c.t.iter().enumerate() {
            let mut row = vec![f(*t)];
            for v in &c.values {
                row.push(f(v[j].0));
                row.push(f(v[j].1));
            }
            csv.row(row);
        }
        let plot = Plot {
            title: format!(
                "{fig}: wall energies, model D, walls {T_LEFT}|{T_RIGHT}, initial T = {}",
                INITIAL[i]
            ),
            x_label: "time t".into(),
            y_label: "cumulative energy".into(),
            log_x: false,
            log_y: false,
            series: KEYS
                .iter()
                .enumerate()
                .map(|(k, (_, label))| Series {
                    label: label.to_string(),
                    points: c
                        .t
                        .iter()
                        .zip(&c.values[k])
                        .map(|(t, v)| (*t, v.0))
                        .collect(),
                    line: true,
                })
                .collect(),
        };
        let files = super::common::write_figure(dir, &stem, &plot, &[], &csv)?;
        let min_r2 = c.r2[..4].iter().copied().fold(f64::INFINITY, f64::min);
        let mut parts = Vec::new();
        let mut words = Vec::new();
        for (k, (key, _)) in KEYS.iter().enumerate().take(4) {
            let [a, b] = c.halves[k];
            let tol = (3.0 * a.1.hypot(b.1)).max(0.05 * a.0.abs().max(b.0.abs()));
            parts.push((a.0 - b.0).abs() <= tol);
            words.push(format!("{key} {:.3} vs {:.3}", a.0, b.0));
        }
        verdicts.push(
            Verdict::new(
                &fig,
                "injected and absorbed wall energies grow linearly after a short transient",
                format!(
                    "initial T = {}: rates over the two halves of t ∈ [{from}, {}]: {} (constant \
                     if they agree within 3 s.e. or 5%); least R² of a line through the mean \
                     curves there: {min_r2:.5}",
                    INITIAL[i],
                    scale.ledger_t_end,
                    words.join(", ")
                ),
                Status::from_parts(&parts),
            )
            .with_files(&files),
        );
    }
    // Slopes independent of the initial temperature.
    let mut ok = Vec::new();
    let mut words = Vec::new();
    let mut csv = Csv::new(&["quantity", "slope_T0_1", "se_T0_1", "slope_T0_6", "se_T0_6"]);
    for (k, (key, _)) in KEYS.iter().enumerate() {
        let (a, b) = (curves[0].slopes[k], curves[1].slopes[k]);
        csv.row(vec![key.to_string(), f(a.0), f(a.1), f(b.0), f(b.1)]);
        let diff = (a.0 - b.0).abs();
        let tol = (3.0 * (a.1 * a.1 + b.1 * b.1).sqrt()).max(0.03 * a.0.abs().max(b.0.abs()));
        if k < 4 {
            ok.push(diff <= tol);
            words.push(format!(
                "{key} {:.3} vs {:.3} (|Δ| {diff:.3}, allowed {tol:.3})",
                a.0, b.0
            ));
        }
    }
    // The memory of the initial temperature, window by window (not part of the verdict).
    let memory: Vec<String> = memory_times(scale)
        .iter()
        .enumerate()
        .map(|(w, te)| {
            let d: Vec<String> = KEYS
                .iter()
                .enumerate()
                .take(4)
                .map(|(k, (key, _))| {
                    let (a, b) = (curves[0].memory[k][w], curves[1].memory[k][w]);
                    format!("{key} {:+.3}±{:.3}", b.0 - a.0, a.1.hypot(b.1))
                })
                .collect();
            format!("[{}, {te}]: {}", te / 2.0, d.join(", "))
        })
        .collect();
    let name = "fig3_1-2_wall_slopes.csv";
    std::fs::write(dir.join(name), csv.text()).map_err(|e| e.to_string())?;
    verdicts.push(
        Verdict::new(
            "Figs 3.1-3.2",
            "the steady-state slopes (injection and absorption rates) do not depend on the \
             initial temperature",
            format!(
                "rates for initial T = 1 vs 6, t ≥ {from}: {} (allowed: 3 s.e. or 3%); the \
                 memory of the start, rate(T0 = 6) − rate(T0 = 1) over earlier windows, falls \
                 like 1/t: {}",
                words.join("; "),
                memory.join("; ")
            ),
            Status::from_parts(&ok),
        )
        .with_files(&[name.to_string()]),
    );
    Ok(verdicts)
}
