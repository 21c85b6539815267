//! Pulse speeds against the binary collision approximation: sonic vacuum against B̃
//! (Fig 3.14), constant precompression against δ (Fig 3.16) and local speeds down a column
//! under gravity (Fig 3.18).

use super::Scale;
use super::chain_predict;
use super::chain_run::{ChainResult, ChainSpec, Config, speed_of, stiffness};
use super::common::{Csv, Status, Verdict, f, par_map, write_figure};
use crate::physics::bca;
use crate::study::svg::{Plot, Series};
use std::path::Path;

fn rel(bca: f64, sim: f64) -> f64 {
    ((bca - sim) / bca).abs()
}

/// Run the specs if the chain engine is there; `Err(reason)` for the whole batch otherwise.
fn run_all(specs: &[ChainSpec], chain: &Result<(), String>) -> Result<Vec<ChainResult>, String> {
    chain.clone()?;
    par_map(specs, |s| s.run()).into_iter().collect()
}

fn not_run(fig: &str, claim: &str, why: &str, bca_txt: String) -> Verdict {
    Verdict::new(
        fig,
        claim,
        format!("simulation not run ({why}); BCA side: {bca_txt}"),
        Status::NotRun,
    )
}

pub fn fig_3_14(scale: &Scale, dir: &Path, chain: &Result<(), String>) -> Result<Verdict, String> {
    let specs: Vec<ChainSpec> = scale
        .b_values
        .iter()
        .map(|&b| ChainSpec::new(scale.chain_n, b, Config::Sonic, scale.chain_dt))
        .collect();
    let sims = run_all(&specs, chain);
    let mut csv = Csv::new(&[
        "b",
        "bca_speed",
        "sim_speed",
        "rel_error",
        "energy_drift",
        "predicted_speed",
        "predicted_rel_error",
    ]);
    let mut errs = Vec::new();
    let mut pred = Vec::new();
    for (i, s) in specs.iter().enumerate() {
        let c_b = s.bca_speed();
        let (c_n, drift) = match &sims {
            Ok(r) => (r[i].pulse_speed, r[i].max_energy_drift),
            Err(_) => (f64::NAN, f64::NAN),
        };
        errs.push((s.b, rel(c_b, c_n)));
        let c_p = chain_predict::speed(s.b, 0.0, s.grains);
        pred.push((s.b, c_p, chain_predict::rel(c_p, c_n)));
        csv.row(vec![
            f(s.b),
            f(c_b),
            f(c_n),
            f(rel(c_b, c_n)),
            f(drift),
            f(c_p),
            f(chain_predict::rel(c_p, c_n)),
        ]);
    }
    let mut series = vec![Series {
        label: "BCA".into(),
        points: specs.iter().map(|s| (s.b, s.bca_speed())).collect(),
        line: true,
    }];
    series.push(chain_predict::series(
        "prediction".into(),
        pred.iter().map(|p| (p.0, p.1)).collect(),
    ));
    if let Ok(r) = &sims {
        series.push(Series {
            label: "simulation".into(),
            points: specs
                .iter()
                .zip(r)
                .map(|(s, r)| (s.b, r.pulse_speed))
                .collect(),
            line: false,
        });
    }
    let plot = Plot {
        title: format!(
            "Fig 3.14: pulse speed in sonic vacuum vs B̃ (N = {})",
            scale.chain_n
        ),
        x_label: "B̃".into(),
        y_label: "pulse speed (grains per unit time)".into(),
        log_x: true,
        log_y: false,
        series,
    };
    let mut files = write_figure(dir, "fig3_14_speed_vs_b", &plot, &[], &csv)?;
    let claim = "sonic vacuum: BCA error ε = |c_b − c_n|/c_b < 2.5% for every B̃ (max ≈ 2%), \
                 improving as B̃ grows";
    let bca_txt = specs
        .iter()
        .map(|s| format!("B̃ {}: c_b {:.5}", s.b, s.bca_speed()))
        .collect::<Vec<_>>()
        .join(", ");
    let Ok(_) = &sims else {
        return Ok(
            not_run("Fig 3.14", claim, sims.as_ref().unwrap_err(), bca_txt).with_files(&files),
        );
    };
    let err_plot = Plot {
        title: "Fig 3.14 (inset): BCA relative error vs B̃".into(),
        x_label: "B̃".into(),
        y_label: "ε".into(),
        log_x: true,
        log_y: true,
        series: vec![Series {
            label: "ε".into(),
            points: errs.clone(),
            line: true,
        }],
    };
    let name = "fig3_14_error_vs_b.svg";
    std::fs::write(dir.join(name), err_plot.to_svg()).map_err(|e| e.to_string())?;
    files.push(name.into());
    let max = errs.iter().map(|e| e.1).fold(0.0f64, f64::max);
    let improving = errs.last().unwrap().1 < errs[0].1;
    Ok(Verdict::new(
        "Fig 3.14",
        claim,
        format!(
            "ε: {}; max {:.2}% (need < 2.5%); ε(B̃ = {}) < ε(B̃ = {}): {improving}; {}",
            errs.iter()
                .map(|(b, e)| format!("B̃ {b}: {:.3}%", 100.0 * e))
                .collect::<Vec<_>>()
                .join(", "),
            100.0 * max,
            errs.last().unwrap().0,
            errs[0].0,
            chain_predict::verdict(
                &pred.iter().map(|p| p.2).collect::<Vec<_>>(),
                &errs.iter().map(|e| e.1).collect::<Vec<_>>()
            ),
        ),
        Status::from_parts(&[max < 0.025, improving]),
    )
    .with_files(&files))
}

pub fn fig_3_16(scale: &Scale, dir: &Path, chain: &Result<(), String>) -> Result<Verdict, String> {
    let bs = [1e-5, 4.0, 20.0];
    let specs: Vec<ChainSpec> = bs
        .iter()
        .flat_map(|&b| {
            scale.deltas.iter().map(move |&d| {
                ChainSpec::new(scale.chain_n, b, Config::Precompressed(d), scale.chain_dt)
            })
        })
        .collect();
    let sims = run_all(&specs, chain);
    let mut csv = Csv::new(&[
        "b",
        "delta",
        "bca_speed",
        "sound_speed",
        "bca_over_sound",
        "sim_speed",
        "rel_error",
        "energy_drift",
        "predicted_speed",
        "predicted_rel_error",
    ]);
    let mut series = Vec::new();
    let mut rows = Vec::new();
    let mut pred_errs = Vec::new();
    for &b in &bs {
        let mut bca_pts = Vec::new();
        let mut sim_pts = Vec::new();
        let mut pred_pts = Vec::new();
        for (i, s) in specs.iter().enumerate().filter(|(_, s)| s.b == b) {
            let Config::Precompressed(d) = s.config else {
                unreachable!()
            };
            let c_b = s.bca_speed();
            let c0 = stiffness(b, d).sqrt();
            let c_p = chain_predict::speed(b, d, s.grains);
            let (c_n, drift) = match &sims {
                Ok(r) => (r[i].pulse_speed, r[i].max_energy_drift),
                Err(_) => (f64::NAN, f64::NAN),
            };
            csv.row(vec![
                f(b),
                f(d),
                f(c_b),
                f(c0),
                f(c_b / c0),
                f(c_n),
                f(rel(c_b, c_n)),
                f(drift),
                f(c_p),
                f(chain_predict::rel(c_p, c_n)),
            ]);
            pred_pts.push((d, c_p));
            pred_errs.push(chain_predict::rel(c_p, c_n));
            bca_pts.push((d, c_b));
            sim_pts.push((d, c_n));
            rows.push((b, d, c_b, c0, rel(c_b, c_n)));
        }
        series.push(Series {
            label: format!("BCA, B̃ = {b}"),
            points: bca_pts,
            line: true,
        });
        series.push(chain_predict::series(
            format!("prediction, B̃ = {b}"),
            pred_pts,
        ));
        if sims.is_ok() {
            series.push(Series {
                label: format!("simulation, B̃ = {b}"),
                points: sim_pts,
                line: false,
            });
        }
    }
    let plot = Plot {
        title: format!(
            "Fig 3.16: pulse speed vs precompression δ (N = {})",
            scale.chain_n
        ),
        x_label: "δ".into(),
        y_label: "pulse speed (grains per unit time)".into(),
        log_x: true,
        log_y: true,
        series,
    };
    let mut files = write_figure(dir, "fig3_16_speed_vs_delta", &plot, &[], &csv)?;
    let (more, limit) = super::chain_limit::write(dir, &bs)?;
    files.extend(more);
    let claim = "constant precompression: BCA error < 8% for δ up to ≈ 0.13 (B̃ = 1e-5, 4, 20)";
    let strongest = rows
        .iter()
        .rfind(|r| r.0 == 20.0)
        .map_or(f64::NAN, |r| r.2 / r.3);
    let bca_txt = format!(
        "c_b / sound speed at δ = {}, B̃ = 20: {strongest:.4}; BCA alone far beyond: {limit} \
         (linear limit 2√2/π = {:.4})",
        scale.deltas.last().unwrap(),
        super::chain_limit::linear_ratio()
    );
    if let Err(why) = &sims {
        return Ok(not_run("Fig 3.16", claim, why, bca_txt).with_files(&files));
    }
    let within: Vec<&(f64, f64, f64, f64, f64)> =
        rows.iter().filter(|r| r.1 <= 0.13 + 1e-12).collect();
    let max_in = within.iter().map(|r| r.4).fold(0.0f64, f64::max);
    let beyond: Vec<String> = rows
        .iter()
        .filter(|r| r.4 >= 0.08)
        .map(|r| format!("B̃ {} δ {}: {:.1}%", r.0, r.1, 100.0 * r.4))
        .collect();
    let max_all = rows.iter().map(|r| r.4).fold(0.0f64, f64::max);
    let trend: Vec<String> = bs
        .iter()
        .map(|&b| {
            let e: Vec<f64> = rows.iter().filter(|r| r.0 == b).map(|r| r.4).collect();
            format!(
                "B̃ {b}: ε {:.2}% → {:.2}%",
                100.0 * e[0],
                100.0 * e[e.len() - 1]
            )
        })
        .collect();
    Ok(Verdict::new(
        "Fig 3.16",
        claim,
        format!(
            "max ε for δ ≤ 0.13: {:.2}% (need < 8%); max ε over all δ ≤ {}: {:.2}%; points with \
             ε ≥ 8% (where the claim stops holding): {}; from the smallest to the largest δ: {}; \
             {bca_txt}; {}",
            100.0 * max_in,
            scale.deltas.last().unwrap(),
            100.0 * max_all,
            if beyond.is_empty() {
                "none".into()
            } else {
                beyond.join(", ")
            },
            trend.join(", "),
            chain_predict::verdict(&pred_errs, &rows.iter().map(|r| r.4).collect::<Vec<_>>())
        ),
        Status::from_bool(max_in < 0.08),
    )
    .with_files(&files))
}

pub fn fig_3_18(scale: &Scale, dir: &Path, chain: &Result<(), String>) -> Result<Verdict, String> {
    let bs = [1e-5, 4.0, 20.0];
    let specs: Vec<ChainSpec> = bs
        .iter()
        .map(|&b| ChainSpec::new(scale.gravity_n, b, Config::Gravity(scale.g), scale.chain_dt))
        .collect();
    let sims = run_all(&specs, chain);
    let window = 10usize;
    let (skip, tail) = (
        20usize.min(scale.gravity_n / 5),
        10usize.min(scale.gravity_n / 10),
    );
    let mut csv = Csv::new(&[
        "b",
        "window_centre",
        "bca_local_speed",
        "sim_local_speed",
        "rel_error",
        "predicted_local_speed",
        "predicted_rel_error",
    ]);
    let mut series = Vec::new();
    let mut summary = Vec::new();
    let mut ok = Vec::new();
    let (mut pred_errs, mut bca_errs) = (Vec::new(), Vec::new());
    for (i, s) in specs.iter().enumerate() {
        let col = bca::gravity(s.b, scale.g, s.grains);
        let arr: Vec<(usize, f64)> = col
            .grains
            .iter()
            .enumerate()
            .map(|(k, g)| (k, g.arrival))
            .collect();
        let bca_local: Vec<(f64, f64)> = (skip..s.grains - tail - window + 1)
            .map(|lo| {
                (
                    lo as f64 + 0.5 * (window - 1) as f64,
                    speed_of(&arr[lo..lo + window]),
                )
            })
            .collect();
        let sim_local: Vec<(f64, f64)> = match &sims {
            Ok(r) => bca_local
                .iter()
                .map(|(c, _)| {
                    r[i].local_speeds
                        .iter()
                        .find(|(cc, _)| (cc - c).abs() < 1e-9)
                        .map_or(f64::NAN, |v| v.1)
                })
                .zip(bca_local.iter())
                .map(|(v, (c, _))| (*c, v))
                .collect(),
            Err(_) => bca_local.iter().map(|(c, _)| (*c, f64::NAN)).collect(),
        };
        let errs: Vec<f64> = bca_local
            .iter()
            .zip(&sim_local)
            .map(|(b, n)| rel(b.1, n.1))
            .collect();
        let los: Vec<usize> = (skip..s.grains - tail - window + 1).collect();
        let pred = chain_predict::column_local(s.b, scale.g, s.grains, window, &los);
        for (((b, n), e), p) in bca_local.iter().zip(&sim_local).zip(&errs).zip(&pred) {
            let pe = chain_predict::rel(*p, n.1);
            csv.row(vec![f(s.b), f(b.0), f(b.1), f(n.1), f(*e), f(*p), f(pe)]);
            pred_errs.push(pe);
        }
        bca_errs.extend(&errs);
        series.push(Series {
            label: format!("BCA, B̃ = {}", s.b),
            points: bca_local.clone(),
            line: true,
        });
        series.push(chain_predict::series(
            format!("prediction, B̃ = {}", s.b),
            bca_local
                .iter()
                .zip(&pred)
                .map(|(b, p)| (b.0, *p))
                .collect(),
        ));
        if sims.is_ok() {
            series.push(Series {
                label: format!("simulation, B̃ = {}", s.b),
                points: sim_local.clone(),
                line: false,
            });
            let max = errs.iter().copied().fold(0.0f64, f64::max);
            let under5 = errs.iter().filter(|e| **e < 0.05).count() as f64 / errs.len() as f64;
            let third = errs.len() / 3;
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let (top, bottom) = (mean(&errs[..third]), mean(&errs[errs.len() - third..]));
            summary.push(format!(
                "B̃ {}: max {:.2}%, {:.0}% of windows < 5%, mean ε top third {:.2}% → bottom third {:.2}%",
                s.b,
                100.0 * max,
                100.0 * under5,
                100.0 * top,
                100.0 * bottom
            ));
            ok.push((max < 0.10, under5 > 0.5, bottom > top));
        } else {
            summary.push(format!(
                "B̃ {}: BCA local speed {:.4} → {:.4}",
                s.b,
                bca_local.first().map_or(f64::NAN, |v| v.1),
                bca_local.last().map_or(f64::NAN, |v| v.1)
            ));
        }
    }
    let plot = Plot {
        title: format!(
            "Fig 3.18: local pulse speed down a column, g = {:e} (N = {}, windows of {window})",
            scale.g, scale.gravity_n
        ),
        x_label: "grain (window centre; 0 = struck top)".into(),
        y_label: "local speed (grains per unit time)".into(),
        log_x: false,
        log_y: false,
        series,
    };
    let files = write_figure(dir, "fig3_18_speed_vs_depth", &plot, &[], &csv)?;
    let claim = "gravity: BCA error of the local speed < 10%, mostly < 5%, growing toward the \
                 compressed (bottom) end";
    if let Err(why) = &sims {
        return Ok(not_run("Fig 3.18", claim, why, summary.join("; ")).with_files(&files));
    }
    let parts: Vec<bool> = vec![
        ok.iter().all(|o| o.0),
        ok.iter().all(|o| o.1),
        ok.iter().all(|o| o.2),
    ];
    Ok(Verdict::new(
        "Fig 3.18",
        claim,
        format!(
            "windows of {window} grains from grain {skip} to {} (first grains: pulse formation; last: \
             the wall): {}; {}",
            scale.gravity_n - tail,
            summary.join("; "),
            chain_predict::verdict(&pred_errs, &bca_errs)
        ),
        Status::from_parts(&parts),
    )
    .with_files(&files))
}
