//! What accuracy costs in time: a work-precision study. Each row runs the scene with one
//! method and step (or tolerance) and measures the error against a converged reference that
//! the study computes itself at a tighter setting than any row.

use crate::run::{Controller, EndReason, RunMeta, engines};
use crate::scene::{self, Scene};
use serde::Serialize;
use std::time::Instant;

#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub method: String,
    /// Step size (fixed-step methods) …
    pub dt: Option<f64>,
    /// … or relative tolerance (adaptive).
    pub tolerance: Option<f64>,
    /// The quantity the error is measured on, e.g. "pulse_speed" or "q_cold".
    pub quantity: String,
    pub value: f64,
    /// Relative error of `value` against the reference.
    pub error: f64,
    /// Standard error of `error` where it is a statistical estimate (gas ensembles).
    pub error_stderr: Option<f64>,
    /// Chain: relative energy drift at the end and its maximum over the run.
    pub energy_drift: Option<f64>,
    pub max_energy_drift: Option<f64>,
    /// Gas: the worst energy-balance residual over the ensemble (injected − absorbed −
    /// dissipated − ΔE_kin, relative), and the relative shift of ⟨T⟩ against the reference.
    pub balance_error: Option<f64>,
    pub temperature_error: Option<f64>,
    pub steps: u64,
    pub wall_s: f64,
    pub grain_steps_per_s: Option<f64>,
    pub unstable: Option<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Reference {
    pub method: String,
    pub setting: String,
    pub quantity: String,
    pub value: f64,
    /// Change of the reference against the next-looser setting: a bound on its own error.
    pub self_error: f64,
    pub wall_s: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Order {
    pub method: String,
    /// Least-squares slope of log(error) vs log(dt) (or −log(tolerance) for adaptive).
    pub order: f64,
    pub points: usize,
    /// The order the method has on smooth problems (for dop853: the exponent of the error
    /// against the tolerance, 1 for a well-calibrated error control).
    pub textbook: Option<f64>,
    /// Why the measured order differs from the textbook one (set when they differ by > 0.3).
    pub note: Option<String>,
}

/// Textbook order of a ladder method and the reason this study expects it to be missed.
fn textbook(method: &str) -> Option<(f64, &'static str)> {
    const CONTACT: &str = "the Hertz force ∝ δ^{3/2} switches on (and off) inside a step at \
        every contact: a t^{3/2} kink that no polynomial step resolves, a fixed number of \
        them per run, so the global error of any method above order 2 falls to ≈ dt^{5/2}";
    let (p, why) = match method {
        m if m.starts_with("gear6") => (5.0, CONTACT),
        m if m.starts_with("rk4") => (4.0, CONTACT),
        m if m.starts_with("verlet") => (2.0, CONTACT),
        "dop853" => (
            1.0,
            "the pulse speed is read from velocity peaks sampled at the accepted steps; \
             dop853's steps (0.1–0.6) leave that reading, not the integration, as the error \
             (its energy drift is far smaller than its pulse-speed error)",
        ),
        "soft" => (
            2.0,
            "the error against the event-driven engine is mostly the soft model's own finite \
             contact duration, which does not vanish as dt → 0",
        ),
        _ => return None,
    };
    Some((p, why))
}

#[derive(Clone, Debug, Serialize)]
pub struct Study {
    pub scene: String,
    pub rows: Vec<Row>,
    pub reference: Reference,
    pub orders: Vec<Order>,
}

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{0}")]
    Scene(String),
    #[error("{0}")]
    Run(String),
}

/// Run `scene` with overrides; return (summary, steps, wall_s, unstable message).
pub fn run_variant(
    base: &str,
    sets: &[String],
) -> Result<(serde_json::Value, u64, f64, Option<String>), StudyError> {
    let loaded = scene::load(base, sets).map_err(|e| StudyError::Scene(e.to_string()))?;
    run_scene(&loaded.scene)
}

pub fn run_scene(
    scene: &Scene,
) -> Result<(serde_json::Value, u64, f64, Option<String>), StudyError> {
    let sim = engines::build(scene).map_err(|e| StudyError::Run(e.to_string()))?;
    let meta = RunMeta {
        scene_toml: String::new(),
        scene_name: scene.name.clone(),
        kind: scene.kind().into(),
        seed: scene.run.seed,
        version: String::new(),
        every: 1,
        keyframe_every: u64::MAX,
    };
    let t0 = Instant::now();
    let end = Controller::new(sim, meta).run(None, None);
    let wall = t0.elapsed().as_secs_f64();
    let unstable = match end.reason {
        EndReason::Unstable(m) => Some(m),
        _ => None,
    };
    Ok((end.summary, end.index, wall, unstable))
}

fn num(v: &serde_json::Value, key: &str) -> Option<f64> {
    v.get(key).and_then(|x| x.as_f64())
}

/// Least-squares slope of log(error) against log(x).
pub fn fit_order(points: &[(f64, f64)]) -> Option<f64> {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, e)| *x > 0.0 && *e > 0.0)
        .map(|(x, e)| (x.ln(), e.ln()))
        .collect();
    if p.len() < 2 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// One fixed-step or adaptive configuration of the chain ladder.
#[derive(Clone, Debug)]
pub struct ChainConfig {
    pub label: String,
    pub sets: Vec<String>,
    pub dt: Option<f64>,
    pub tolerance: Option<f64>,
}

/// The default ladder: every method at four step sizes around the scene's dt (or four
/// tolerances), Gear with both α0 and with small impact steps.
pub fn chain_ladder(dt: f64, quick: bool) -> Vec<ChainConfig> {
    let scales: &[f64] = if quick {
        &[4.0, 2.0, 1.0]
    } else {
        &[8.0, 4.0, 2.0, 1.0, 0.5]
    };
    let mut out = Vec::new();
    let fixed = |label: &str, method: &str, extra: &[&str], out: &mut Vec<ChainConfig>| {
        for s in scales {
            let h = dt * s;
            let mut sets = vec![
                format!("integrator.method={method}"),
                format!("integrator.dt={h}"),
            ];
            sets.extend(
                extra
                    .iter()
                    .map(|e| e.replace("{dt}", &format!("{}", h / 10.0))),
            );
            out.push(ChainConfig {
                label: label.into(),
                sets,
                dt: Some(h),
                tolerance: None,
            });
        }
    };
    fixed(
        "gear6 α0=3/20",
        "gear6",
        &["integrator.alpha0=3/20"],
        &mut out,
    );
    fixed(
        "gear6 α0=3/16",
        "gear6",
        &["integrator.alpha0=3/16"],
        &mut out,
    );
    fixed(
        "gear6 + impact steps",
        "gear6",
        &["integrator.impact.until=2.0", "integrator.impact.dt={dt}"],
        &mut out,
    );
    fixed("verlet", "verlet", &[], &mut out);
    fixed(
        "verlet + impact steps",
        "verlet",
        &["integrator.impact.until=2.0", "integrator.impact.dt={dt}"],
        &mut out,
    );
    fixed("rk4", "rk4", &[], &mut out);
    let tols: &[f64] = if quick {
        &[1e-5, 1e-7, 1e-9]
    } else {
        &[1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
    };
    for t in tols {
        out.push(ChainConfig {
            label: "dop853".into(),
            sets: vec![
                "integrator.method=dop853".into(),
                format!("integrator.tolerance={t}"),
            ],
            dt: None,
            tolerance: Some(*t),
        });
    }
    out
}

/// The reference of the chain study: RK4 at an eighth of the scene's step, four times finer
/// than the finest ladder row, checked against RK4 at a quarter (their difference bounds the
/// reference's own error). Fixed steps, not dop853 at a tight tolerance: the pulse speed is
/// read from velocity peaks sampled at the accepted steps, and dop853's steps (~0.1–0.2) are
/// too coarse for that reading even when the integration itself is converged.
pub const REFERENCE_SCALES: [f64; 2] = [0.25, 0.125];

/// A ladder row's work relative to one run at the scene's step `dt`: force evaluations
/// per step × steps. DOP853's adaptive steps are not known ahead; at the ladder's
/// tolerances they are a few hundred times longer than `dt` (the quick chain study: 388 …
/// 1264 steps of 12 evaluations against 55 000 … 220 000 fixed steps), so a DOP853 row is
/// weighed as one fixed step per `dt` (weighing it as 12 made the ETA three times too long).
fn work_of(c: &ChainConfig, dt: f64) -> f64 {
    let method = c
        .sets
        .iter()
        .find_map(|s| s.strip_prefix("integrator.method="))
        .unwrap_or("gear6");
    let evals = match method {
        "rk4" => 4.0,
        _ => 1.0,
    };
    evals * dt / c.dt.unwrap_or(dt)
}

/// The chain study: the reference (see [`REFERENCE_SCALES`]), then every ladder row, then
/// the BCA as a row.
pub fn chain(
    base: &str,
    sets: &[String],
    quick: bool,
    progress: &dyn Fn(usize, usize, &str),
) -> Result<Study, StudyError> {
    let loaded = scene::load(base, sets).map_err(|e| StudyError::Scene(e.to_string()))?;
    let c = loaded
        .scene
        .chain()
        .ok_or_else(|| StudyError::Scene(format!("{base} is not a chain scene")))?;
    let dt = c.integrator.dt;
    let ladder = chain_ladder(dt, quick);
    let with = |extra: &[String]| -> Vec<String> { sets.iter().chain(extra).cloned().collect() };
    // Progress in units of work (force evaluations, ×1000 of one run at the scene's dt),
    // so the ETA weighs the two fine reference runs for what they cost.
    let [loose_scale, ref_scale] = REFERENCE_SCALES;
    let work: Vec<u64> = [4.0 / loose_scale, 4.0 / ref_scale]
        .into_iter()
        .chain(ladder.iter().map(|c| work_of(c, dt)))
        .map(|w| (w * 1000.0).round().max(1.0) as u64)
        .collect();
    let done = |i: usize| work[..i].iter().sum::<u64>() as usize;
    let total = done(work.len());
    let rk4 = |h: f64| with(&["integrator.method=rk4".into(), format!("integrator.dt={h}")]);
    progress(
        0,
        total,
        &format!("reference check (rk4, dt = {:.3e})", dt * loose_scale),
    );
    let (loose, ..) = run_variant(base, &rk4(dt * loose_scale))?;
    progress(
        done(1),
        total,
        &format!("reference (rk4, dt = {:.3e})", dt * ref_scale),
    );
    let (refsum, _, ref_wall, ref_bad) = run_variant(base, &rk4(dt * ref_scale))?;
    if let Some(m) = ref_bad {
        return Err(StudyError::Run(format!(
            "the reference run was unstable: {m}"
        )));
    }
    let c_ref = num(&refsum, "pulse_speed")
        .ok_or_else(|| StudyError::Run("no pulse_speed in the reference".into()))?;
    let c_loose = num(&loose, "pulse_speed").unwrap_or(f64::NAN);
    let reference = Reference {
        method: "rk4".into(),
        setting: format!(
            "dt {:.3e} (checked against dt {:.3e})",
            dt * ref_scale,
            dt * loose_scale
        ),
        quantity: "pulse_speed".into(),
        value: c_ref,
        self_error: ((c_loose - c_ref) / c_ref).abs(),
        wall_s: ref_wall,
    };
    let mut rows = Vec::new();
    for (i, cfg) in ladder.iter().enumerate() {
        let setting = match (cfg.dt, cfg.tolerance) {
            (Some(h), _) => format!("dt = {h:.3e}"),
            (_, Some(t)) => format!("tolerance = {t:.0e}"),
            _ => String::new(),
        };
        progress(done(i + 2), total, &format!("{} {setting}", cfg.label));
        let (s, steps, wall, unstable) = run_variant(base, &with(&cfg.sets))?;
        let v = num(&s, "pulse_speed").unwrap_or(f64::NAN);
        // The work actually done: grain-steps of the active region where it is on.
        let grain_steps = s
            .get("active")
            .and_then(|a| num(a, "grain_steps"))
            .unwrap_or(num(&s, "grains").unwrap_or(0.0) * steps as f64);
        rows.push(Row {
            method: cfg.label.clone(),
            dt: cfg.dt,
            tolerance: cfg.tolerance,
            quantity: "pulse_speed".into(),
            value: v,
            error: ((v - c_ref) / c_ref).abs(),
            error_stderr: None,
            energy_drift: num(&s, "energy_drift"),
            max_energy_drift: num(&s, "max_energy_drift"),
            balance_error: None,
            temperature_error: None,
            steps,
            wall_s: wall,
            grain_steps_per_s: Some(grain_steps / wall.max(1e-12)),
            unstable,
        });
    }
    // The BCA as a point of its own: its error against the converged simulation, its cost.
    if let Some(bca) = num(&refsum, "bca_speed") {
        let t0 = Instant::now();
        let reps = 100;
        for _ in 0..reps {
            std::hint::black_box(crate::run::engines::bca_speed(&loaded.scene));
        }
        rows.push(Row {
            method: "bca".into(),
            dt: None,
            tolerance: None,
            quantity: "pulse_speed".into(),
            value: bca,
            error: ((bca - c_ref) / c_ref).abs(),
            error_stderr: None,
            energy_drift: None,
            max_energy_drift: None,
            balance_error: None,
            temperature_error: None,
            steps: 0,
            wall_s: t0.elapsed().as_secs_f64() / reps as f64,
            grain_steps_per_s: None,
            unstable: None,
        });
    }
    rows.extend(super::accuracy_wave::prediction_row(&loaded.scene, c_ref));
    let orders = orders(&rows, reference.self_error);
    Ok(Study {
        scene: loaded.scene.name.clone(),
        rows,
        reference,
        orders,
    })
}

/// Measured order per method, from the rows whose error stands clear of the reference's.
pub fn orders(rows: &[Row], floor: f64) -> Vec<Order> {
    let mut methods: Vec<&str> = rows.iter().map(|r| r.method.as_str()).collect();
    methods.dedup();
    methods
        .into_iter()
        .filter(|m| *m != "bca" && *m != "prediction")
        .filter_map(|m| {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.method == m && r.unstable.is_none() && r.error > 10.0 * floor)
                .filter_map(|r| r.dt.or(r.tolerance).map(|x| (x, r.error)))
                .collect();
            fit_order(&pts).map(|order| {
                let tb = textbook(m);
                Order {
                    method: m.to_string(),
                    order,
                    points: pts.len(),
                    textbook: tb.map(|t| t.0),
                    note: tb
                        .filter(|t| (order - t.0).abs() > 0.3)
                        .map(|t| t.1.to_string()),
                }
            })
        })
        .collect()
}

/// Error against wall time, one series per method, log-log.
pub fn plot(study: &Study) -> super::svg::Plot {
    let mut series: Vec<super::svg::Series> = Vec::new();
    for r in &study.rows {
        let label = match study.orders.iter().find(|o| o.method == r.method) {
            Some(o) => format!("{} (order {:.2})", r.method, o.order),
            None => r.method.clone(),
        };
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push((r.wall_s, r.error)),
            None => series.push(super::svg::Series {
                label,
                points: vec![(r.wall_s, r.error)],
                line: r.method != "bca" && r.method != "prediction",
            }),
        }
    }
    super::svg::Plot {
        title: format!(
            "work-precision: {} ({} error vs wall time)",
            study.scene, study.reference.quantity
        ),
        x_label: "wall time [s]".into(),
        y_label: format!("relative error of {}", study.reference.quantity),
        log_x: true,
        log_y: true,
        series,
    }
}
