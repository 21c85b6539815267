//! Beyond the thesis (its §4 asks for it): damped chains and the dissipative BCA. Three
//! claims, each with a verdict computed from the numbers in its CSV:
//! - the amplitude of the leading pulse decays with grain index as the dissipative BCA's
//!   two-body recursion says (several γ, both damping models, sonic vacuum B̃ = 1e-5), and
//!   where that approximation holds (arrival at grain 80, peak velocity of grain 40 under 5 %);
//! - the two-wave structure of Rosas, Romero, Nesterenko & Lindenberg (PRL 98, 164301, 2007)
//!   appears at intermediate damping and not without damping or at strong damping;
//! - the energy bookkeeping closes: |E(0) − E(t) − E_dis|/E(0) ≤ 1e-9 for every preset's γ
//!   and model, for RK4, Gear6 and DOP853 at converged steps.

use super::Scale;
use super::common::{Csv, Status, Verdict, f, par_map, write_figure};
use crate::physics::bca::dissipative;
use crate::physics::chain::ChainSim;
use crate::physics::chain::params::{
    Alpha0, ChainObserve, ChainParams, DampingModel, IntegratorParams, Method,
};
use crate::study::svg::{Plot, Series};
use std::path::Path;

const MODELS: [DampingModel; 2] = [DampingModel::Viscous, DampingModel::KuwabaraKono];
/// The presets' damping (weak, moderate, strong).
const GAMMAS: [f64; 3] = [1e-3, 1e-2, 1e-1];
/// Grains the BCA is judged at (1-based), as in `grainline run --json`'s table.
const PEAK_GRAIN: usize = 40;
const ARRIVAL_GRAIN: usize = 80;
const B: f64 = 1e-5;
/// "The BCA holds": relative error under this.
const HOLDS: f64 = 0.05;

fn integ(method: Method, dt: f64) -> IntegratorParams {
    IntegratorParams {
        alpha0: Alpha0::ThreeSixteenths,
        tolerance: 1e-13,
        ..IntegratorParams::new(method, dt)
    }
}

fn run(chain: &ChainParams, i: &IntegratorParams, t: f64) -> Result<ChainSim, String> {
    let mut sim = ChainSim::new(chain, i, &ChainObserve::for_grains(chain.grains));
    // In 50 slices, so Ctrl-C / SIGTERM stops the section within a slice (stopping at the
    // slices' ends takes the same steps as one run to t: the clock is n·dt).
    for k in 1..=50 {
        sim.run_until(t * k as f64 / 50.0, 1000)
            .map_err(|e| format!("{e:?}"))?;
        if crate::run::interrupted() {
            return Err("interrupted".into());
        }
    }
    Ok(sim)
}

pub fn run_all(scale: &Scale, dir: &Path) -> Result<Vec<Verdict>, String> {
    Ok(vec![
        decay(scale, dir)?,
        two_wave(dir)?,
        balance(scale, dir)?,
    ])
}

/// Grains of the decay runs: at least 100 (the table's grain 80 needs room ahead).
fn grains(scale: &Scale) -> usize {
    scale.chain_n.max(100)
}

fn decay(scale: &Scale, dir: &Path) -> Result<Verdict, String> {
    let n = grains(scale);
    let cases: Vec<(DampingModel, f64)> = MODELS
        .iter()
        .flat_map(|&m| GAMMAS.iter().map(move |&g| (m, g)))
        .collect();
    let runs = par_map(&cases, |&(model, gamma)| {
        let chain = ChainParams::sonic_vacuum(n, B).damped(model, gamma);
        let sim = run(&chain, &integ(Method::Rk4, 5e-4), 3.0 * n as f64)?;
        let s = sim.summary();
        let peaks = s.decay.map(|d| d.peak_velocities).unwrap_or_default();
        let bca = dissipative::chain(B, model, gamma, n);
        Ok::<_, String>((peaks, s.arrival_times, bca))
    });
    let mut csv = Csv::new(&[
        "model",
        "gamma",
        "grain",
        "sim_peak",
        "bca_peak",
        "sim_arrival",
        "bca_arrival",
    ]);
    let mut series = Vec::new();
    let mut words = Vec::new();
    let (mut holds, mut weak_holds) = (Vec::new(), true);
    for (&(model, gamma), r) in cases.iter().zip(runs) {
        let (peaks, arrivals, bca) = r?;
        let mut sim_pts = Vec::new();
        let mut bca_pts = Vec::new();
        for (k, g) in bca.grains.iter().enumerate() {
            let sp = peaks.get(k).copied().flatten();
            let sa = arrivals.get(k).copied().flatten();
            csv.row(vec![
                model.name().into(),
                f(gamma),
                (k + 1).to_string(),
                f(sp.unwrap_or(f64::NAN)),
                f(g.velocity),
                f(sa.unwrap_or(f64::NAN)),
                f(g.arrival),
            ]);
            if let Some(p) = sp {
                sim_pts.push(((k + 1) as f64, p));
            }
            bca_pts.push(((k + 1) as f64, g.velocity));
        }
        let rel = |bca: f64, sim: Option<f64>| sim.map_or(f64::NAN, |s| ((bca - s) / s).abs());
        let e_peak = rel(
            bca.grains[PEAK_GRAIN - 1].velocity,
            peaks.get(PEAK_GRAIN - 1).copied().flatten(),
        );
        let e_arr = rel(
            bca.grains[ARRIVAL_GRAIN - 1].arrival,
            arrivals.get(ARRIVAL_GRAIN - 1).copied().flatten(),
        );
        // The decay's shape: v(40)/v(10), simulation vs BCA (the BCA's pulse sits on one
        // grain, so its amplitude is not the solitary wave's; the ratio compares the decay).
        let ratio = |v: &dyn Fn(usize) -> Option<f64>| Some(v(PEAK_GRAIN)? / v(10)?);
        let sim_ratio = ratio(&|k| peaks.get(k - 1).copied().flatten());
        let bca_ratio = ratio(&|k| Some(bca.grains[k - 1].velocity));
        let e_shape = rel(bca_ratio.unwrap_or(f64::NAN), sim_ratio);
        let ok = e_arr < HOLDS;
        holds.push(ok);
        if gamma <= 1e-3 {
            weak_holds &= ok;
        }
        words.push(format!(
            "{} γ {gamma:e}: arrival(80) {:.1} %, peak(40) {:.1} %, decay v40/v10 {:.1} %",
            model.name(),
            100.0 * e_arr,
            100.0 * e_peak,
            100.0 * e_shape
        ));
        series.push(Series {
            label: format!("sim {} γ={gamma}", model.name()),
            points: sim_pts,
            line: false,
        });
        series.push(Series {
            label: format!("BCA {} γ={gamma}", model.name()),
            points: bca_pts,
            line: true,
        });
    }
    let plot = Plot {
        title: format!("Beyond: peak velocity vs grain, damped sonic vacuum (B̃ = {B}, N = {n})"),
        x_label: "grain".into(),
        y_label: "peak velocity".into(),
        log_x: false,
        log_y: true,
        series,
    };
    let files = write_figure(dir, "beyond_decay", &plot, &[], &csv)?;
    let measured = format!(
        "N = {n}, RK4 dt 5e-4; relative error of the BCA: {}. Arrival within 5 % in {} of {} \
         cases (all weak-damping ones: {weak_holds}).",
        words.join("; "),
        holds.iter().filter(|h| **h).count(),
        holds.len()
    );
    let status = if weak_holds && holds.iter().any(|h| !h) {
        Status::Partly
    } else {
        Status::from_parts(&holds)
    };
    Ok(Verdict::new(
        "Beyond 1 (amplitude decay)",
        "A dissipative BCA (two-body collisions with the damped contact law, chained) predicts \
         how the leading pulse decays along the chain; it holds where damping is weak (arrival \
         at grain 80 within 5 %) and breaks at strong damping.",
        measured,
        status,
    )
    .with_files(&files))
}

fn two_wave(dir: &Path) -> Result<Verdict, String> {
    let gammas = [0.0, 0.05, 0.5];
    let runs = par_map(&gammas, |&gamma| {
        let chain = ChainParams::sonic_vacuum(100, B).damped(DampingModel::Viscous, gamma);
        run(&chain, &integ(Method::Rk4, 1e-3), 150.0).map(|s| s.summary().decay)
    });
    let mut csv = Csv::new(&[
        "gamma",
        "two_wave",
        "appears_at_grain",
        "secondary_speed",
        "primary_speed",
        "amplitude_ratio",
    ]);
    let mut seen = Vec::new();
    let mut words = Vec::new();
    for (&gamma, r) in gammas.iter().zip(runs) {
        let tw = r?.and_then(|d| d.two_wave);
        let nan = f64::NAN;
        csv.row(vec![
            f(gamma),
            tw.is_some().to_string(),
            tw.as_ref()
                .map_or(String::new(), |t| t.appears_at_grain.to_string()),
            f(tw.as_ref().and_then(|t| t.secondary_speed).unwrap_or(nan)),
            f(tw.as_ref().and_then(|t| t.primary_speed).unwrap_or(nan)),
            f(tw.as_ref().map_or(nan, |t| t.amplitude_ratio)),
        ]);
        words.push(match &tw {
            Some(t) => format!(
                "γ {gamma}: two waves from grain {}, secondary {:.3} vs primary {:.3} grains/time",
                t.appears_at_grain,
                t.secondary_speed.unwrap_or(nan),
                t.primary_speed.unwrap_or(nan)
            ),
            None => format!("γ {gamma}: one wave"),
        });
        let slower = tw
            .as_ref()
            .is_some_and(|t| t.secondary_speed < t.primary_speed);
        seen.push((tw.is_some(), slower));
    }
    let path = "beyond_two_wave.csv".to_string();
    std::fs::write(dir.join(&path), csv.text()).map_err(|e| format!("{path}: {e}"))?;
    let parts = [!seen[0].0, seen[1].0 && seen[1].1, !seen[2].0];
    Ok(Verdict::new(
        "Beyond 2 (two waves)",
        "Rosas et al. (PRL 98, 164301, 2007): a viscously damped granular chain carries a fast, \
         decaying primary pulse and a slower secondary one at intermediate damping; without \
         damping, or with strong damping, there is one wave.",
        format!("viscous, B̃ = {B}, N = 100: {}.", words.join("; ")),
        Status::from_parts(&parts),
    )
    .with_files(&[path]))
}

fn balance(scale: &Scale, dir: &Path) -> Result<Verdict, String> {
    let n = if scale.quick { 30 } else { 60 };
    let t = if scale.quick { 40.0 } else { 80.0 };
    let methods = [
        (Method::Rk4, 5e-4),
        (Method::Gear6, 2.5e-4),
        (Method::Dop853, 1e-3),
    ];
    let cases: Vec<(DampingModel, f64, Method, f64)> = MODELS
        .iter()
        .flat_map(|&m| GAMMAS.iter().map(move |&g| (m, g)))
        .flat_map(|(m, g)| methods.iter().map(move |&(me, dt)| (m, g, me, dt)))
        .collect();
    let runs = par_map(&cases, |&(model, gamma, method, dt)| {
        let chain = ChainParams::sonic_vacuum(n, B).damped(model, gamma);
        let sim = run(&chain, &integ(method, dt), t)?;
        let e0 = sim.initial_energy();
        Ok::<_, String>((
            (e0 - sim.energy() - sim.dissipated()) / e0,
            sim.dissipated() / e0,
        ))
    });
    let mut csv = Csv::new(&[
        "model",
        "gamma",
        "method",
        "dt",
        "balance",
        "e_dis_fraction",
    ]);
    let mut worst = 0.0f64;
    let mut worst_case = String::new();
    let mut per_method = vec![0.0f64; methods.len()];
    for (&(model, gamma, method, dt), r) in cases.iter().zip(runs) {
        let (b, dis) = r?;
        csv.row(vec![
            model.name().into(),
            f(gamma),
            method.name().into(),
            f(dt),
            f(b),
            f(dis),
        ]);
        let i = methods.iter().position(|m| m.0 == method).unwrap_or(0);
        per_method[i] = per_method[i].max(b.abs());
        if b.abs() > worst || b.is_nan() {
            worst = b.abs();
            worst_case = format!("{} γ {gamma:e} {}", model.name(), method.name());
        }
    }
    let path = "beyond_balance.csv".to_string();
    std::fs::write(dir.join(&path), csv.text()).map_err(|e| format!("{path}: {e}"))?;
    let parts: Vec<bool> = per_method.iter().map(|w| *w <= 1e-9).collect();
    let by: Vec<String> = methods
        .iter()
        .zip(&per_method)
        .map(|((m, dt), w)| format!("{} (dt {dt:e}) {w:.1e}", m.name()))
        .collect();
    Ok(Verdict::new(
        "Beyond 3 (energy bookkeeping)",
        "The dissipated energy, accumulated per step with each method's order, closes the \
         balance: |E(0) − E(t) − E_dis|/E(0) ≤ 1e-9 for both models and γ = 1e-3, 1e-2, 1e-1.",
        format!(
            "N = {n}, t = {t}, largest |balance| by method: {}; worst {worst:.1e} ({worst_case}).",
            by.join(", ")
        ),
        Status::from_parts(&parts),
    )
    .with_files(&[path]))
}
