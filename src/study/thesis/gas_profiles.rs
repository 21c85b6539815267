//! From the ΔT ensemble: temperature profiles T = ⟨v²⟩ in 20 bins (Figs 3.4-3.5: linear in
//! the bulk, heated near the walls) and clustering ⟨ρ²⟩ against time (Figs 3.10-3.11: larger,
//! and growing with ΔT, in model M).

use super::Scale;
use super::common::{
    Csv, Model, Status, Verdict, f, linfit, mean_se, nums, pairs, slope_se, write_figure,
};
use super::gas_delta::{Point, T_COLD};
use crate::study::svg::{Plot, Series};
use std::path::Path;

fn fig_of_profile(model: Model) -> &'static str {
    match model {
        Model::D => "Fig 3.4",
        Model::M => "Fig 3.5",
    }
}

fn fig_of_rho2(model: Model) -> &'static str {
    match model {
        Model::D => "Fig 3.10",
        Model::M => "Fig 3.11",
    }
}

fn profile_points<'a>(scale: &Scale, points: &'a [Point], model: Model) -> Vec<&'a Point> {
    points
        .iter()
        .filter(|p| p.model == model && scale.profile_dt.iter().any(|d| (p.dt() - d).abs() < 1e-12))
        .collect()
}

/// Per bin: (mean, se) of T over seeds.
fn profile(p: &Point) -> Vec<(f64, f64)> {
    let per: Vec<Vec<f64>> = p
        .runs
        .iter()
        .map(|r| nums(r, "temperature_profile"))
        .collect();
    let bins = per.iter().map(Vec::len).min().unwrap_or(0);
    (0..bins)
        .map(|b| mean_se(&per.iter().map(|v| v[b]).collect::<Vec<_>>()))
        .collect()
}

/// What a profile says about the thesis' claims.
struct Shape {
    slope: f64,
    slope_se: f64,
    /// χ²/dof of the bulk line with the seeds' standard errors, and its 3σ bound for a line.
    chi2: f64,
    chi2_bound: f64,
    /// End bins above the bulk line extrapolated to them: (excess, se) at the cold and hot wall.
    excess: [(f64, f64); 2],
    /// Bulk bins strictly between the wall temperatures.
    between: bool,
    /// Middle bin minus the chord through the bulk's end bins, with its s.e.: where the
    /// line fails, this says whether the profile bends (< 0: convex, sagging below the chord).
    sag: (f64, f64),
}

fn shape(prof: &[(f64, f64)], length: f64, t_hot: f64) -> Shape {
    let b = prof.len();
    let x = |i: usize| (i as f64 + 0.5) * length / b as f64;
    let edge = (b / 10).max(1);
    let bulk: Vec<(f64, f64)> = (edge..b - edge).map(|i| (x(i), prof[i].0)).collect();
    let (slope, icpt, _) = linfit(&bulk);
    let fit = |xx: f64| icpt + slope * xx;
    let chi: f64 = (edge..b - edge)
        .map(|i| ((prof[i].0 - fit(x(i))) / prof[i].1.max(1e-12)).powi(2))
        .sum();
    let dof = (bulk.len() - 2) as f64;
    let with_se: Vec<(f64, f64, f64)> = (edge..b - edge)
        .map(|i| (x(i), prof[i].0, prof[i].1))
        .collect();
    Shape {
        slope,
        slope_se: slope_se(&with_se).1,
        chi2: chi / dof,
        chi2_bound: 1.0 + 3.0 * (2.0 / dof).sqrt(),
        excess: [
            (prof[0].0 - fit(x(0)), prof[0].1),
            (prof[b - 1].0 - fit(x(b - 1)), prof[b - 1].1),
        ],
        between: (edge..b - edge).all(|i| prof[i].0 > T_COLD && prof[i].0 < t_hot),
        sag: {
            let (a, z, m) = (prof[edge], prof[b - 1 - edge], prof[b / 2]);
            (
                m.0 - 0.5 * (a.0 + z.0),
                (m.1 * m.1 + 0.25 * (a.1 * a.1 + z.1 * z.1)).sqrt(),
            )
        },
    }
}

pub fn fig_3_4_5(scale: &Scale, points: &[Point], dir: &Path) -> Result<Vec<Verdict>, String> {
    let mut verdicts = Vec::new();
    for model in [Model::D, Model::M] {
        let fig = fig_of_profile(model);
        let pts = profile_points(scale, points, model);
        let mut csv = Csv::new(&["model", "delta_t", "bin", "x", "temperature", "se", "seeds"]);
        let (mut series, mut errors, mut shapes) = (Vec::new(), Vec::new(), Vec::new());
        for p in &pts {
            let prof = profile(p);
            let b = prof.len();
            let x = |i: usize| (i as f64 + 0.5) * scale.gas_n as f64 / b as f64;
            for (i, (m, se)) in prof.iter().enumerate() {
                csv.row(vec![
                    model.name().into(),
                    f(p.dt()),
                    i.to_string(),
                    f(x(i)),
                    f(*m),
                    f(*se),
                    p.runs.len().to_string(),
                ]);
            }
            series.push(Series {
                label: format!("ΔT = {}", p.dt()),
                points: prof.iter().enumerate().map(|(i, v)| (x(i), v.0)).collect(),
                line: true,
            });
            errors.push(prof.iter().map(|v| v.1).collect::<Vec<_>>());
            shapes.push((p.dt(), shape(&prof, scale.gas_n as f64, p.t_hot)));
        }
        let plot = Plot {
            title: format!(
                "{fig}: temperature profiles, model {}, T_left = 3 (N = {}, {} seeds)",
                model.name(),
                scale.gas_n,
                scale.seeds
            ),
            x_label: "position x".into(),
            y_label: "T = ⟨v²⟩".into(),
            log_x: false,
            log_y: false,
            series,
        };
        let stem = format!(
            "fig3_{}_temperature_profiles_{}",
            if model == Model::D { 4 } else { 5 },
            model.name()
        );
        let files = write_figure(dir, &stem, &plot, &errors, &csv)?;
        let lin: Vec<bool> = shapes.iter().map(|s| s.1.chi2 < s.1.chi2_bound).collect();
        let rising = shapes.iter().all(|s| s.1.slope > 0.0);
        let between = shapes.iter().all(|s| s.1.between);
        let detail = shapes
            .iter()
            .map(|(d, s)| {
                format!(
                    "ΔT {d}: χ²/dof {:.2} (line if < {:.2}), slope {:.2e} ± {:.1e}, middle bin \
                     vs chord {:+.3} ± {:.3}, bulk between walls {}",
                    s.chi2, s.chi2_bound, s.slope, s.slope_se, s.sag.0, s.sag.1, s.between
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        let mut parts = lin.clone();
        parts.push(rising);
        verdicts.push(
            Verdict::new(
                fig,
                &format!(
                    "model {}: the temperature profile is linear in the bulk (Fourier), rising \
                     toward the hot wall",
                    model.name()
                ),
                format!(
                    "line through the central 80% of the bins, error bars from the seeds: \
                     {detail}; all slopes > 0: {rising}; all bulks between the wall \
                     temperatures: {between}"
                ),
                Status::from_parts(&parts),
            )
            .with_files(&files),
        );
        let ex: Vec<String> = shapes
            .iter()
            .map(|(d, s)| {
                format!(
                    "ΔT {d}: cold {:+.3}±{:.3}, hot {:+.3}±{:.3}",
                    s.excess[0].0, s.excess[0].1, s.excess[1].0, s.excess[1].1
                )
            })
            .collect();
        let sig = |e: (f64, f64)| e.0 > 2.0 * e.1;
        let last = &shapes[shapes.len() - 1].1;
        let first = &shapes[0].1;
        let heated = sig(last.excess[0]) && sig(last.excess[1]);
        let grows = last.excess[0].0 + last.excess[1].0 > first.excess[0].0 + first.excess[1].0;
        verdicts.push(
            Verdict::new(
                fig,
                &format!(
                    "model {}: the walls heat the grains next to them (end bins above the bulk \
                     line), more so as ΔT grows",
                    model.name()
                ),
                format!(
                    "end-bin excess over the bulk line: {}; both ends > 2 s.e. at the largest \
                     ΔT: {heated}; total excess grows from smallest to largest ΔT: {grows}",
                    ex.join("; ")
                ),
                Status::from_parts(&[heated, grows]),
            )
            .with_files(&files),
        );
    }
    Ok(verdicts)
}

/// ⟨ρ²⟩(t) averaged over seeds block by block: (mean block time, mean, se).
fn rho2_series(p: &Point) -> Vec<(f64, f64, f64)> {
    let per: Vec<Vec<(f64, f64)>> = p.runs.iter().map(|r| pairs(r, "rho2")).collect();
    let n = per.iter().map(Vec::len).min().unwrap_or(0);
    (0..n)
        .map(|i| {
            let t = mean_se(&per.iter().map(|v| v[i].0).collect::<Vec<_>>()).0;
            let (m, se) = mean_se(&per.iter().map(|v| v[i].1).collect::<Vec<_>>());
            (t, m, se)
        })
        .collect()
}

pub fn fig_3_10_11(scale: &Scale, points: &[Point], dir: &Path) -> Result<Vec<Verdict>, String> {
    let mut verdicts = Vec::new();
    let mut means: Vec<Vec<(f64, f64, f64)>> = Vec::new();
    for model in [Model::D, Model::M] {
        let fig = fig_of_rho2(model);
        let pts = profile_points(scale, points, model);
        let mut csv = Csv::new(&["model", "delta_t", "t", "rho2", "se"]);
        let mut series = Vec::new();
        let mut rises = Vec::new();
        let mut m_of_dt = Vec::new();
        for p in &pts {
            let s = rho2_series(p);
            for (t, m, se) in &s {
                csv.row(vec![model.name().into(), f(p.dt()), f(*t), f(*m), f(*se)]);
            }
            let w = p.stat("rho2_mean");
            m_of_dt.push((p.dt(), w.0, w.1));
            let first = s.first().map_or(f64::NAN, |v| v.1);
            rises.push(w.0 > first);
            series.push(Series {
                label: format!("ΔT = {}", p.dt()),
                points: s.iter().map(|v| (v.0, v.1)).collect(),
                line: true,
            });
        }
        let plot = Plot {
            title: format!(
                "{fig}: ⟨ρ²⟩ vs time, model {}, T_left = 3 (N = {}, {} seeds)",
                model.name(),
                scale.gas_n,
                scale.seeds
            ),
            x_label: "time t".into(),
            y_label: "⟨ρ²⟩ (20 bins)".into(),
            log_x: false,
            log_y: false,
            series,
        };
        let stem = format!(
            "fig3_{}_rho2_{}",
            if model == Model::D { 10 } else { 11 },
            model.name()
        );
        let mut files = write_figure(dir, &stem, &plot, &[], &csv)?;
        let mut wcsv = Csv::new(&["model", "delta_t", "rho2_window_mean", "se"]);
        for (d, m, se) in &m_of_dt {
            wcsv.row(vec![model.name().into(), f(*d), f(*m), f(*se)]);
        }
        let wname = format!("{stem}_window.csv");
        std::fs::write(dir.join(&wname), wcsv.text()).map_err(|e| e.to_string())?;
        files.push(wname);
        let (b, bse) = slope_se(&m_of_dt);
        let all_rise = rises.iter().all(|r| *r);
        // An unclustered gas of N grains in B bins: ⟨ρ²⟩ = ρ̄² (1 + (B − 1)/N), ρ̄ = 1.
        let bins = pts
            .first()
            .map_or(20, |p| nums(&p.runs[0], "density_profile").len()) as f64;
        let ideal = 1.0 + (bins - 1.0) / scale.gas_n as f64;
        let summary = m_of_dt
            .iter()
            .map(|(d, m, se)| {
                format!(
                    "ΔT {d}: {m:.4}±{se:.4} ({:+.2}% over an unclustered gas)",
                    100.0 * (m / ideal - 1.0)
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        let trend = format!("slope d⟨ρ²⟩/dΔT = {b:.2e} ± {bse:.1e}");
        let (claim, ok) = match model {
            Model::D => (
                "model D: ⟨ρ²⟩ rises to a plateau; ΔT does not influence the clustering",
                vec![all_rise, b.abs() < 3.0 * bse.max(1e-12)],
            ),
            Model::M => (
                "model M: ⟨ρ²⟩ rises to a plateau and grows with ΔT",
                vec![all_rise, b > 2.0 * bse],
            ),
        };
        verdicts.push(
            Verdict::new(
                fig,
                claim,
                format!(
                    "steady-state ⟨ρ²⟩ (window after warm-up): {summary}; {trend}; above its \
                     first block for every ΔT: {all_rise}"
                ),
                Status::from_parts(&ok),
            )
            .with_files(&files),
        );
        means.push(m_of_dt);
    }
    // M larger than D, point by point.
    let (d, m) = (&means[0], &means[1]);
    let larger: Vec<bool> = d.iter().zip(m).map(|(a, b)| b.1 > a.1).collect();
    let n_larger = larger.iter().filter(|x| **x).count();
    verdicts.push(Verdict::new(
        "Figs 3.10-3.11",
        "model M reaches larger ⟨ρ²⟩ (more clustering) than model D",
        format!(
            "⟨ρ²⟩_M > ⟨ρ²⟩_D at {n_larger} of {} ΔT values (largest ΔT: M {:.4} vs D {:.4})",
            larger.len(),
            m.last().map_or(f64::NAN, |v| v.1),
            d.last().map_or(f64::NAN, |v| v.1)
        ),
        Status::from_parts(&larger),
    ));
    Ok(verdicts)
}
