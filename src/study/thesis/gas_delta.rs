//! The ΔT ensemble (cold wall T = 3, hot wall 3..21, models M and D, independent seeds) and
//! Fig 3.3 from it: net transport against ΔT, zero below a threshold set by eq 2.15.

use super::Scale;
use super::common::{
    Csv, GasSpec, Model, Status, Verdict, drive, f, mean_se, num, par_map, write_figure,
};
use crate::study::svg::{Plot, Series};
use std::path::Path;

pub const T_COLD: f64 = 3.0;
pub const MODELS: [Model; 2] = [Model::M, Model::D];

/// One (model, hot-wall temperature) point: every seed's summary.
pub struct Point {
    pub model: Model,
    pub t_hot: f64,
    pub runs: Vec<serde_json::Value>,
}

impl Point {
    pub fn dt(&self) -> f64 {
        self.t_hot - T_COLD
    }
    /// Mean and standard error over seeds of a summary number.
    pub fn stat(&self, key: &str) -> (f64, f64) {
        mean_se(&self.runs.iter().map(|r| num(r, key)).collect::<Vec<_>>())
    }
}

/// The scene of one run: the left wall is the cold one (thesis: left 3, right 6..21).
pub fn spec(scale: &Scale, model: Model, t_hot: f64, seed: u64) -> GasSpec {
    GasSpec {
        model,
        grains: scale.gas_n,
        length: scale.gas_n as f64,
        gamma: scale.gamma,
        t_left: T_COLD,
        t_right: t_hot,
        t_init: (T_COLD * t_hot).sqrt(),
        t_end: scale.gas_t_end,
        seed,
        warmup_fraction: scale.warmup,
        placement: "lattice",
    }
}

/// Run every (model, T_hot, seed) of the ensemble.
pub fn ensemble(scale: &Scale) -> Result<Vec<Point>, String> {
    ensemble_with(scale, &[])
}

/// The ensemble with `sets` applied to every scene (e.g. the soft engine).
pub fn ensemble_with(scale: &Scale, sets: &[String]) -> Result<Vec<Point>, String> {
    let mut hots: Vec<f64> = scale.delta_t.iter().map(|d| T_COLD + d).collect();
    for d in &scale.profile_dt {
        if !hots.iter().any(|h| (h - T_COLD - d).abs() < 1e-12) {
            hots.push(T_COLD + d);
        }
    }
    hots.sort_by(f64::total_cmp);
    let tasks: Vec<(Model, f64, u64)> = MODELS
        .iter()
        .flat_map(|&m| {
            hots.iter()
                .flat_map(move |&h| (1..=scale.seeds).map(move |s| (m, h, s)))
        })
        .collect();
    let results = par_map(&tasks, |&(m, h, s)| {
        drive(&spec(scale, m, h, s).scene_with(sets)?, None).map(|d| d.summary)
    });
    let mut points: Vec<Point> = Vec::new();
    for (&(model, t_hot, _), r) in tasks.iter().zip(results) {
        let r = r?;
        match points.last_mut() {
            Some(p) if p.model == model && p.t_hot == t_hot => p.runs.push(r),
            _ => points.push(Point {
                model,
                t_hot,
                runs: vec![r],
            }),
        }
    }
    Ok(points)
}

/// ΔT at which Q_cold first turns positive (linear interpolation), from points sorted by ΔT.
/// `None`: already positive at the smallest ΔT, or never positive.
fn crossing(pts: &[(f64, f64)]) -> Option<f64> {
    let first = pts.iter().position(|p| p.1 > 0.0)?;
    if first == 0 {
        return None;
    }
    let (a, b) = (pts[first - 1], pts[first]);
    Some(a.0 + (b.0 - a.0) * (0.0 - a.1) / (b.1 - a.1))
}

/// Eq 2.15 with t0 restored: heat crosses N grains when γ t0 ≤ 1 − (T_cold/T_hot)^{1/N},
/// i.e. T_hot ≥ T_cold (1 − γ t0)^{−N}. Returns the threshold ΔT.
pub fn eq_2_15(model: Model, gamma: f64, grains: usize) -> f64 {
    let gt = gamma * model.t0(gamma);
    T_COLD * ((-(grains as f64)) * (1.0 - gt).ln()).exp() - T_COLD
}

pub fn fig_3_3(scale: &Scale, points: &[Point], dir: &Path) -> Result<Vec<Verdict>, String> {
    let mut csv = Csv::new(&[
        "model",
        "t_cold",
        "t_hot",
        "delta_t",
        "q_cold",
        "q_cold_se",
        "q_hot",
        "q_hot_se",
        "dissipation_rate",
        "dissipation_rate_se",
        "e_t_rate",
        "e_t_rate_se",
        "seeds",
    ]);
    let mut series = Vec::new();
    let mut errors = Vec::new();
    let mut verdicts = Vec::new();
    let in_series = |p: &Point| scale.delta_t.iter().any(|d| (p.dt() - d).abs() < 1e-12);
    for model in MODELS {
        let pts: Vec<&Point> = points
            .iter()
            .filter(|p| p.model == model && in_series(p))
            .collect();
        let mut q = Vec::new();
        let mut qe = Vec::new();
        for p in &pts {
            let qc = p.stat("q_cold");
            let (qh, dis, et) = (p.stat("q_hot"), p.stat("/rates/dis"), p.stat("net_flux"));
            csv.row(vec![
                model.name().into(),
                f(T_COLD),
                f(p.t_hot),
                f(p.dt()),
                f(qc.0),
                f(qc.1),
                f(qh.0),
                f(qh.1),
                f(dis.0),
                f(dis.1),
                f(et.0),
                f(et.1),
                p.runs.len().to_string(),
            ]);
            q.push((p.dt(), qc.0));
            qe.push(qc.1);
        }
        let predicted = eq_2_15(model, scale.gamma, scale.gas_n);
        let measured = crossing(&q);
        let (q0, q0e) = (q[0].1, qe[0]);
        let (qm, qme) = (q[q.len() - 1].1, qe[q.len() - 1]);
        let below = q0 < 2.0 * q0e;
        let above = qm > 2.0 * qme;
        let near = measured.is_some_and(|m| m / predicted < 3.0 && predicted / m < 3.0);
        let measured_txt = measured.map_or("none found".into(), |m| format!("{m:.3}"));
        verdicts.push(Verdict::new(
            "Fig 3.3",
            &format!(
                "model {}: no net transport (no heat reaches the cold wall, Q_cold ≤ 0) below a \
                 threshold ΔT set by eq 2.15",
                model.name()
            ),
            format!(
                "Q_cold = {q0:.4} ± {q0e:.4} at ΔT = {:.2}, {qm:.4} ± {qme:.4} at ΔT = {:.0}; \
                 sign change at ΔT ≈ {measured_txt}; eq 2.15 (with t0) predicts ΔT* = \
                 {predicted:.3} (agreement required within a factor 3: it is a rough bound)",
                q[0].0,
                q[q.len() - 1].0
            ),
            Status::from_parts(&[below && above && measured.is_some(), near]),
        ));
        series.push(Series {
            label: format!("model {} Q_cold", model.name()),
            points: q,
            line: true,
        });
        errors.push(qe);
    }
    let plot = Plot {
        title: format!(
            "Fig 3.3: heat reaching the cold wall vs ΔT (T_cold = 3, N = {}, γ = {:e})",
            scale.gas_n, scale.gamma
        ),
        x_label: "ΔT = T_hot − T_cold".into(),
        y_label: "Q_cold (energy per unit time)".into(),
        log_x: false,
        log_y: false,
        series,
    };
    let files = write_figure(dir, "fig3_3_net_transport", &plot, &errors, &csv)?;
    Ok(verdicts.into_iter().map(|v| v.with_files(&files)).collect())
}
