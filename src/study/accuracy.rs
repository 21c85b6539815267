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
    pub energy_drift: Option<f64>,
    pub max_energy_drift: Option<f64>,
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

/// The chain study: reference by dop853 at the two tightest tolerances (their difference
/// bounds the reference's own error), then every ladder row, then the BCA as a row.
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
    let ladder = chain_ladder(c.integrator.dt, quick);
    let with = |extra: &[String]| -> Vec<String> { sets.iter().chain(extra).cloned().collect() };
    let total = ladder.len() + 2;
    progress(0, total, "reference (dop853, tolerance 1e-12)");
    let (loose, ..) = run_variant(
        base,
        &with(&[
            "integrator.method=dop853".into(),
            "integrator.tolerance=1e-11".into(),
        ]),
    )?;
    progress(1, total, "reference (dop853, tolerance 1e-13)");
    let (refsum, _, ref_wall, ref_bad) = run_variant(
        base,
        &with(&[
            "integrator.method=dop853".into(),
            "integrator.tolerance=1e-13".into(),
        ]),
    )?;
    if let Some(m) = ref_bad {
        return Err(StudyError::Run(format!(
            "the reference run was unstable: {m}"
        )));
    }
    let c_ref = num(&refsum, "pulse_speed")
        .ok_or_else(|| StudyError::Run("no pulse_speed in the reference".into()))?;
    let c_loose = num(&loose, "pulse_speed").unwrap_or(f64::NAN);
    let reference = Reference {
        method: "dop853".into(),
        setting: "tolerance 1e-13".into(),
        quantity: "pulse_speed".into(),
        value: c_ref,
        self_error: ((c_loose - c_ref) / c_ref).abs(),
        wall_s: ref_wall,
    };
    let mut rows = Vec::new();
    for (i, cfg) in ladder.iter().enumerate() {
        progress(
            i + 2,
            total,
            &format!(
                "{} {}",
                cfg.label,
                cfg.sets.last().cloned().unwrap_or_default()
            ),
        );
        let (s, steps, wall, unstable) = run_variant(base, &with(&cfg.sets))?;
        let v = num(&s, "pulse_speed").unwrap_or(f64::NAN);
        let grains = num(&s, "grains").unwrap_or(0.0);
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
            steps,
            wall_s: wall,
            grain_steps_per_s: Some(grains * steps as f64 / wall.max(1e-12)),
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
            steps: 0,
            wall_s: t0.elapsed().as_secs_f64() / reps as f64,
            grain_steps_per_s: None,
            unstable: None,
        });
    }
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
        .filter(|m| *m != "bca")
        .filter_map(|m| {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.method == m && r.unstable.is_none() && r.error > 10.0 * floor)
                .filter_map(|r| r.dt.or(r.tolerance).map(|x| (x, r.error)))
                .collect();
            fit_order(&pts).map(|order| Order {
                method: m.to_string(),
                order,
                points: pts.len(),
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
                line: r.method != "bca",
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
