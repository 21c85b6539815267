//! How dilute must the gas be for its instantaneous collisions to hold (issue 20): the soft
//! engine at contact durations t0 = t0_thesis, t0/2, t0/4, … at fixed γ·t0 (the same maps),
//! against the event-driven engine, for both collision models, on ensemble averages with
//! standard errors; each with its wall time per unit of simulated time.

use crate::physics::gas::params::{
    DissipationModel, GasEngine, GasObserve, GasParams, unit_contact_time,
};
use crate::physics::gas::{GasSim, GasSummary, Stat};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// The averages the study compares, over the members of one ensemble.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Measured {
    pub q_hot: Stat,
    pub q_cold: Stat,
    pub dis_rate: Stat,
    /// Mean over the profile bins of T = ⟨v²⟩.
    pub mean_t: Stat,
    pub temperature_profile: Vec<Stat>,
    pub diluteness: Stat,
    pub tau_free: Stat,
    pub max_balance_error: f64,
    /// Wall seconds per unit of simulated time, one member on one core.
    pub wall_per_time: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct SoftRow {
    pub t0: f64,
    pub dt: f64,
    pub soft: Measured,
    /// (soft − event)/event and its standard error (both ensembles' errors combined).
    pub rel_q_cold: f64,
    pub rel_q_cold_se: f64,
    pub rel_mean_t: f64,
    pub rel_mean_t_se: f64,
    /// Both differences within 2 standard errors.
    pub agrees: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct ModelStudy {
    pub model: String,
    pub gamma: f64,
    /// γ·t0 of every row (the maps' only parameter).
    pub gamma_t0: f64,
    pub event: Measured,
    pub rows: Vec<SoftRow>,
    /// The smallest t0 again at half the step: the integrator's share of the difference.
    pub integrator_check: Option<SoftRow>,
    /// t0/τ_free below which every row agrees within 2 standard errors (the largest ratio of
    /// an agreeing row with only agreeing rows below it); `None`: not reached.
    pub agrees_below: Option<f64>,
    /// The same for Q_cold alone and for the mean T alone.
    pub q_cold_agrees_below: Option<f64>,
    pub mean_t_agrees_below: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Preset {
    pub name: String,
    pub diluteness: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct DiluteStudy {
    pub scene: String,
    pub grains: usize,
    pub length: f64,
    pub seeds: u64,
    pub t_end: f64,
    /// Soft step as a fraction of t0.
    pub steps_per_contact: f64,
    pub models: Vec<ModelStudy>,
    /// Where the thesis' presets sit (event engine, measured).
    pub presets: Vec<Preset>,
    /// Speed at the thesis' scale (N = L = 1000): event, soft at two t0, the C peer if given.
    pub speed: Vec<super::dilute_speed::SpeedRow>,
    /// A full study was interrupted: what is here is what was finished.
    pub interrupted: bool,
}

const STEPS_PER_CONTACT: f64 = 20.0;

fn rel(a: Stat, b: Stat) -> (f64, f64) {
    let d = (a.mean - b.mean) / b.mean;
    let se = (a.stderr.powi(2) + b.stderr.powi(2)).sqrt() / b.mean.abs();
    (d, se)
}

fn mean_t(s: &GasSummary) -> f64 {
    let p = &s.temperature_profile;
    p.iter().sum::<f64>() / p.len().max(1) as f64
}

/// One ensemble, members in parallel on the global pool, combined in seed order.
fn measure(gas: &GasParams, obs: &GasObserve, seeds: u64, t_end: f64) -> Option<Measured> {
    let runs: Vec<Option<(GasSummary, f64)>> = (1..=seeds)
        .into_par_iter()
        .map(|seed| {
            let start = Instant::now();
            let mut sim = GasSim::new(gas, obs, seed, Some(t_end));
            for k in 1..=100 {
                if crate::run::interrupted() {
                    return None;
                }
                sim.run_until(Some(t_end * k as f64 / 100.0), None);
            }
            Some((sim.summary(), start.elapsed().as_secs_f64()))
        })
        .collect();
    let runs: Vec<(GasSummary, f64)> = runs.into_iter().collect::<Option<_>>()?;
    let stat = |f: &dyn Fn(&GasSummary) -> f64| {
        Stat::of(&runs.iter().map(|r| f(&r.0)).collect::<Vec<_>>())
    };
    let bins = runs[0].0.temperature_profile.len();
    Some(Measured {
        q_hot: stat(&|s| s.q_hot),
        q_cold: stat(&|s| s.q_cold),
        dis_rate: stat(&|s| s.rates.dis),
        mean_t: stat(&mean_t),
        temperature_profile: (0..bins)
            .map(|b| stat(&|s| s.temperature_profile[b]))
            .collect(),
        diluteness: stat(&|s| s.diluteness.unwrap_or(f64::NAN)),
        tau_free: stat(&|s| s.tau_free.unwrap_or(f64::NAN)),
        max_balance_error: runs
            .iter()
            .map(|r| r.0.balance_error.abs())
            .fold(0.0, f64::max),
        wall_per_time: runs.iter().map(|r| r.1).sum::<f64>() / (runs.len() as f64 * t_end),
    })
}

fn soft_row(event: &Measured, soft: Measured, t0: f64, dt: f64) -> SoftRow {
    let (rq, rqs) = rel(soft.q_cold, event.q_cold);
    let (rt, rts) = rel(soft.mean_t, event.mean_t);
    SoftRow {
        t0,
        dt,
        rel_q_cold: rq,
        rel_q_cold_se: rqs,
        rel_mean_t: rt,
        rel_mean_t_se: rts,
        agrees: rq.abs() <= 2.0 * rqs && rt.abs() <= 2.0 * rts,
        soft,
    }
}

/// The largest ratio with agreement there and at every smaller ratio.
fn threshold(rows: &[SoftRow], agrees: &dyn Fn(&SoftRow) -> bool) -> Option<f64> {
    let mut by: Vec<&SoftRow> = rows.iter().collect();
    by.sort_by(|a, b| a.soft.diluteness.mean.total_cmp(&b.soft.diluteness.mean));
    let mut best = None;
    for r in by {
        if !agrees(r) {
            break;
        }
        best = Some(r.soft.diluteness.mean);
    }
    best
}

pub struct Options {
    pub full: bool,
    /// Thesis presets whose ratio is measured (names), run on the event engine.
    pub presets: Vec<String>,
    /// A compiled C event-driven peer to time beside the engines at N = L = 1000.
    pub peer: Option<std::path::PathBuf>,
}

/// The study on `base` (+ `sets`): the scene's γ, walls, N and L, for its model and the other.
pub fn study(
    base: &str,
    sets: &[String],
    opts: &Options,
    progress: &dyn Fn(usize, usize, &str),
) -> Result<DiluteStudy, String> {
    let loaded = crate::scene::load(base, sets).map_err(|e| e.to_string())?;
    let setup = loaded
        .scene
        .gas()
        .ok_or_else(|| format!("{base} is not a gas scene"))?;
    let d = setup.gas.dissipation.ok_or_else(|| {
        format!(
            "{base} is elastic: the study compares the dissipative maps (add [effects.dissipation])"
        )
    })?;
    let scale = if opts.full { 4.0 } else { 1.0 };
    let t_end = loaded.scene.run.t_end.unwrap_or(1000.0) * scale;
    let seeds: u64 = if opts.full { 32 } else { 8 };
    let (min_rows, max_rows) = (5usize, if opts.full { 10 } else { 9 });
    let models = [d.model, other(d.model)];
    let total = models.len() * (max_rows + 2) + opts.presets.len() + 1;
    let mut done = 0usize;
    let mut out = DiluteStudy {
        scene: loaded.scene.name.clone(),
        grains: setup.gas.grains,
        length: setup.gas.length,
        seeds,
        t_end,
        steps_per_contact: STEPS_PER_CONTACT,
        models: Vec::new(),
        presets: Vec::new(),
        speed: Vec::new(),
        interrupted: false,
    };
    let obs = setup.observe.clone();
    'models: for model in models {
        let mut g = setup.gas.clone();
        g.dissipation = Some(crate::physics::gas::params::Dissipation {
            model,
            gamma: d.gamma,
        });
        g.t0 = None;
        let unit = unit_contact_time(g.dissipation);
        g.engine = GasEngine::Event;
        progress(
            done,
            total,
            &format!("{}: event-driven ensemble", model.name()),
        );
        let Some(event) = measure(&g, &obs, seeds, t_end) else {
            out.interrupted = true;
            break;
        };
        done += 1;
        let mut ms = ModelStudy {
            model: model.name().into(),
            gamma: d.gamma,
            gamma_t0: d.gamma * unit,
            event,
            rows: Vec::new(),
            integrator_check: None,
            agrees_below: None,
            q_cold_agrees_below: None,
            mean_t_agrees_below: None,
        };
        g.engine = GasEngine::Soft;
        let mut streak = 0;
        for k in 0..max_rows {
            let t0 = unit / 2f64.powi(k as i32);
            g.t0 = Some(t0);
            g.dt = t0 / STEPS_PER_CONTACT;
            progress(
                done,
                total,
                &format!("{}: soft, t0 = {t0:.4}", model.name()),
            );
            let Some(m) = measure(&g, &obs, seeds, t_end) else {
                out.interrupted = true;
                out.models.push(ms);
                break 'models;
            };
            done += 1;
            let row = soft_row(&ms.event, m, t0, g.dt);
            streak = if row.agrees { streak + 1 } else { 0 };
            ms.rows.push(row);
            if ms.rows.len() >= min_rows && streak >= 2 {
                break;
            }
        }
        if let Some(last) = ms.rows.last() {
            let (t0, dt) = (last.t0, last.dt / 2.0);
            g.t0 = Some(t0);
            g.dt = dt;
            progress(
                done,
                total,
                &format!("{}: soft, t0 = {t0:.4}, dt/2", model.name()),
            );
            if let Some(m) = measure(&g, &obs, seeds, t_end) {
                ms.integrator_check = Some(soft_row(&ms.event, m, t0, dt));
            }
            done += 1;
        }
        ms.agrees_below = threshold(&ms.rows, &|r| r.agrees);
        ms.q_cold_agrees_below =
            threshold(&ms.rows, &|r| r.rel_q_cold.abs() <= 2.0 * r.rel_q_cold_se);
        ms.mean_t_agrees_below =
            threshold(&ms.rows, &|r| r.rel_mean_t.abs() <= 2.0 * r.rel_mean_t_se);
        out.models.push(ms);
    }
    for name in &opts.presets {
        if out.interrupted {
            break;
        }
        progress(done, total, &format!("preset {name}: t0/τ_free"));
        done += 1;
        let Ok(p) = crate::scene::load(name, &[]) else {
            continue;
        };
        let Some(s) = p.scene.gas() else { continue };
        let mut g = s.gas.clone();
        g.engine = GasEngine::Event;
        let t = p.scene.run.t_end.unwrap_or(500.0).min(500.0);
        let mut sim = GasSim::new(&g, &s.observe, 1, Some(t));
        sim.run_until(Some(t), None);
        if let Some(r) = sim.summary().diluteness {
            out.presets.push(Preset {
                name: name.clone(),
                diluteness: r,
            });
        }
    }
    if !out.interrupted {
        progress(done, total, "speed at N = L = 1000");
        match super::dilute_speed::measure(opts.peer.as_deref()) {
            Ok(rows) => out.speed = rows,
            Err(e) if crate::run::interrupted() => {
                let _ = e;
                out.interrupted = true;
            }
            Err(e) => return Err(e),
        }
    }
    Ok(out)
}

fn other(m: DissipationModel) -> DissipationModel {
    match m {
        DissipationModel::MomentumConserving => DissipationModel::MomentumDissipating,
        DissipationModel::MomentumDissipating => DissipationModel::MomentumConserving,
    }
}
