//! Figs 3.6-3.9: heat flux against the system length L at constant density (walls 3 | 6),
//! with γ fixed (Figs 3.6 D, 3.7 M: the flux falls, dissipation grows) and with γL held
//! constant (Figs 3.8 D, 3.9 M: the flux does not depend on L).

use super::Scale;
use super::common::{
    Csv, GasSpec, Model, Status, Verdict, drive, f, mean_se, num, par_map, slope_se, write_figure,
};
use crate::study::svg::{Plot, Series};
use std::path::Path;

/// Each length runs at least this many time units per unit of length: the memory of the
/// initial state lasts a number of transits L/⟨|v|⟩ and decays only like 1/t, so a run length
/// fixed for all L leaves the longest systems furthest from their steady state (model M,
/// γL = 0.1, L = 1000: Q_cold 0.963 ± 0.028 over [1000, 2000], 0.914 ± 0.013 over
/// [4000, 8000]; L = 50 moves by less than its error).
pub const TIME_PER_LENGTH: f64 = 8.0;

/// Run length of the length series at length `l`.
pub fn t_end(scale: &Scale, l: f64) -> f64 {
    scale.gas_t_end.max(TIME_PER_LENGTH * l)
}

const T_LEFT: f64 = 3.0;
const T_RIGHT: f64 = 6.0;
/// (summary key, CSV/legend name) of the window rates shown.
const RATES: [(&str, &str); 6] = [
    ("q_cold", "Q_cold (flux into the cold wall)"),
    ("q_hot", "Q_hot (flux out of the hot wall)"),
    ("/rates/inj_hot", "injected, hot wall"),
    ("/rates/abs_hot", "absorbed, hot wall"),
    ("/rates/inj_cold", "injected, cold wall"),
    ("/rates/dis", "dissipated"),
];

fn gamma(scale: &Scale, rescaled: bool, length: f64) -> f64 {
    if rescaled {
        scale.gamma * scale.gas_n as f64 / length
    } else {
        scale.gamma
    }
}

fn figure(model: Model, rescaled: bool) -> (&'static str, u32) {
    match (model, rescaled) {
        (Model::D, false) => ("Fig 3.6", 6),
        (Model::M, false) => ("Fig 3.7", 7),
        (Model::D, true) => ("Fig 3.8", 8),
        (Model::M, true) => ("Fig 3.9", 9),
    }
}

pub fn run(scale: &Scale, dir: &Path) -> Result<Vec<Verdict>, String> {
    run_with(scale, dir, &[])
}

/// The length series with `sets` applied to every scene (e.g. the soft engine).
pub fn run_with(scale: &Scale, dir: &Path, sets: &[String]) -> Result<Vec<Verdict>, String> {
    let mut tasks = Vec::new();
    for model in [Model::D, Model::M] {
        for rescaled in [false, true] {
            for &l in &scale.lengths {
                for s in 1..=scale.length_seeds {
                    tasks.push((model, rescaled, l, s));
                }
            }
        }
    }
    let results = par_map(&tasks, |&(model, rescaled, l, seed)| {
        let spec = GasSpec {
            model,
            grains: l.round() as usize,
            length: l,
            gamma: gamma(scale, rescaled, l),
            t_left: T_LEFT,
            t_right: T_RIGHT,
            t_init: (T_LEFT * T_RIGHT).sqrt(),
            t_end: t_end(scale, l),
            seed,
            warmup_fraction: scale.warmup,
            placement: "lattice",
        };
        drive(&spec.scene_with(sets)?, None).map(|d| d.summary)
    });
    let mut by_key: Vec<((Model, bool, f64), Vec<serde_json::Value>)> = Vec::new();
    for (&(m, r, l, _), res) in tasks.iter().zip(results) {
        let res = res?;
        match by_key.last_mut() {
            Some((k, v)) if *k == (m, r, l) => v.push(res),
            _ => by_key.push(((m, r, l), vec![res])),
        }
    }
    let mut verdicts = Vec::new();
    for model in [Model::D, Model::M] {
        for rescaled in [false, true] {
            let (fig, num_fig) = figure(model, rescaled);
            let rows: Vec<&(_, Vec<serde_json::Value>)> = by_key
                .iter()
                .filter(|((m, r, _), _)| *m == model && *r == rescaled)
                .collect();
            let mut csv = Csv::new(&["model", "length", "grains", "gamma", "seeds"]);
            for (k, _) in RATES {
                let k = k.trim_start_matches('/').replace('/', "_");
                csv.header.push(k.clone());
                csv.header.push(format!("{k}_se"));
            }
            let mut stats: Vec<(f64, Vec<(f64, f64)>)> = Vec::new();
            for ((_, _, l), runs) in &rows {
                let st: Vec<(f64, f64)> = RATES
                    .iter()
                    .map(|(k, _)| mean_se(&runs.iter().map(|r| num(r, k)).collect::<Vec<_>>()))
                    .collect();
                let mut row = vec![
                    model.name().into(),
                    f(*l),
                    (l.round() as usize).to_string(),
                    f(gamma(scale, rescaled, *l)),
                    runs.len().to_string(),
                ];
                for (m, se) in &st {
                    row.push(f(*m));
                    row.push(f(*se));
                }
                csv.row(row);
                stats.push((*l, st));
            }
            let series: Vec<Series> = RATES
                .iter()
                .enumerate()
                .map(|(i, (_, label))| Series {
                    label: label.to_string(),
                    points: stats.iter().map(|(l, st)| (*l, st[i].0)).collect(),
                    line: true,
                })
                .collect();
            let errors: Vec<Vec<f64>> = (0..RATES.len())
                .map(|i| stats.iter().map(|(_, st)| st[i].1).collect())
                .collect();
            let plot = Plot {
                title: format!(
                    "{fig}: energy rates vs length, model {}, walls 3|6, {}",
                    model.name(),
                    if rescaled {
                        format!("γL = {:e}", scale.gamma * scale.gas_n as f64)
                    } else {
                        format!("γ = {:e}", scale.gamma)
                    }
                ),
                x_label: "length L (= N, density 1)".into(),
                y_label: "energy per unit time".into(),
                log_x: true,
                log_y: false,
                series,
            };
            let stem = format!(
                "fig3_{num_fig}_flux_vs_length_{}_{}",
                model.name(),
                if rescaled {
                    "gammaL_fixed"
                } else {
                    "gamma_fixed"
                }
            );
            let files = write_figure(dir, &stem, &plot, &errors, &csv)?;
            // Log-log slope of Q_cold against L, with its error from the seeds.
            let lq: Vec<(f64, f64, f64)> = stats
                .iter()
                .map(|(l, st)| (l.ln(), st[0].0.ln(), st[0].1 / st[0].0))
                .collect();
            let (s, se) = slope_se(&lq);
            let first = &stats[0];
            let last = &stats[stats.len() - 1];
            let flux = stats
                .iter()
                .map(|(l, st)| format!("L {l}: {:.4}±{:.4}", st[0].0, st[0].1))
                .collect::<Vec<_>>()
                .join(", ");
            // Where some Q_cold ≤ 0 (no log slope), the slope of Q_cold itself against ln L.
            let lin: Vec<(f64, f64, f64)> = stats
                .iter()
                .map(|(l, st)| (l.ln(), st[0].0, st[0].1))
                .collect();
            let (b, bse) = slope_se(&lin);
            let positive = stats.iter().all(|(_, st)| st[0].0 > 0.0);
            let v = if rescaled {
                let (flat, how) = if positive {
                    let flat = s.abs() < 0.03 || s.abs() < 2.0 * se;
                    (
                        flat,
                        format!(
                            "d ln Q_cold / d ln L = {s:.3} ± {se:.3} (flat if |slope| < 0.03 or within 2 s.e.)"
                        ),
                    )
                } else {
                    (
                        b.abs() < 2.0 * bse,
                        format!(
                            "Q_cold ≤ 0 at some L, so d Q_cold / d ln L = {b:.4} ± {bse:.4} (flat if within 2 s.e.)"
                        ),
                    )
                };
                Verdict::new(
                    fig,
                    &format!(
                        "model {}, γL fixed: the heat flux does not depend on L",
                        model.name()
                    ),
                    format!("Q_cold: {flux}; {how}"),
                    Status::from_bool(flat),
                )
            } else {
                let falls = last.1[0].0 < first.1[0].0 - 2.0 * first.1[0].1.hypot(last.1[0].1);
                let inj_falls = last.1[2].0 < first.1[2].0;
                let dis_grows = last.1[5].0 > first.1[5].0;
                Verdict::new(
                    fig,
                    &format!(
                        "model {}, γ fixed: as L grows the injection and absorption rates fall and \
                         the dissipation grows (the flux falls)",
                        model.name()
                    ),
                    format!(
                        "Q_cold: {flux}; {}; hot-wall \
                         injection {:.4} → {:.4}; dissipation {:.4} → {:.4} (L {} → {})",
                        if positive {
                            format!("d ln Q_cold / d ln L = {s:.3} ± {se:.3}")
                        } else {
                            format!("Q_cold ≤ 0 at some L, d Q_cold / d ln L = {b:.4} ± {bse:.4}")
                        },
                        first.1[2].0,
                        last.1[2].0,
                        first.1[5].0,
                        last.1[5].0,
                        first.0,
                        last.0
                    ),
                    Status::from_parts(&[falls, inj_falls, dis_grows]),
                )
            };
            verdicts.push(v.with_files(&files));
        }
    }
    Ok(verdicts)
}
