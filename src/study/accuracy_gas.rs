//! The gas side of the accuracy study: the soft (finite-duration contact) engine at several
//! steps against the event-driven engine, on ensemble averages with standard errors.

use super::accuracy::{Reference, Row, Study, StudyError, run_variant};

fn num(v: &serde_json::Value, key: &str) -> Option<f64> {
    v.get(key).and_then(|x| x.as_f64())
}

fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let var = if xs.len() > 1 {
        xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (m, (var / n).sqrt())
}

/// Mean temperature over the profile bins.
fn mean_t(s: &serde_json::Value) -> Option<f64> {
    let p = s.get("temperature_profile")?.as_array()?;
    let v: Vec<f64> = p.iter().filter_map(|x| x.as_f64()).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

struct Ensemble {
    q_cold: (f64, f64),
    temp: (f64, f64),
    balance: f64,
    steps: u64,
    wall: f64,
}

fn ensemble(base: &str, sets: &[String], seeds: u64) -> Result<Ensemble, StudyError> {
    let (mut q, mut t, mut bal, mut steps, mut wall) = (Vec::new(), Vec::new(), 0.0f64, 0, 0.0);
    for s in 1..=seeds {
        let mut all = sets.to_vec();
        all.push(format!("run.seed={s}"));
        let (sum, n, w, _) = run_variant(base, &all)?;
        q.push(num(&sum, "q_cold").unwrap_or(f64::NAN));
        t.push(mean_t(&sum).unwrap_or(f64::NAN));
        bal = bal.max(num(&sum, "balance_error").unwrap_or(f64::NAN).abs());
        steps += n;
        wall += w;
    }
    Ok(Ensemble {
        q_cold: mean_se(&q),
        temp: mean_se(&t),
        balance: bal,
        steps,
        wall,
    })
}

pub fn gas(
    base: &str,
    sets: &[String],
    quick: bool,
    progress: &dyn Fn(usize, usize, &str),
) -> Result<Study, StudyError> {
    let loaded = crate::scene::load(base, sets).map_err(|e| StudyError::Scene(e.to_string()))?;
    let g = loaded
        .scene
        .gas()
        .ok_or_else(|| StudyError::Scene(format!("{base} is not a gas scene")))?;
    let seeds = if quick { 8 } else { 32 };
    let t0 = g
        .gas
        .dissipation
        .map_or(std::f64::consts::PI / std::f64::consts::SQRT_2, |d| {
            d.model.contact_time(d.gamma)
        });
    let dts: Vec<f64> = if quick {
        vec![t0 / 10.0, t0 / 40.0]
    } else {
        vec![t0 / 10.0, t0 / 20.0, t0 / 40.0, t0 / 80.0, t0 / 160.0]
    };
    let with = |extra: Vec<String>| -> Vec<String> { sets.iter().cloned().chain(extra).collect() };
    let total = dts.len() + 1;
    progress(0, total, "reference: event-driven ensemble");
    let reference = ensemble(base, &with(vec!["integrator.method=event".into()]), seeds)?;
    let mut rows = vec![Row {
        method: "event".into(),
        dt: None,
        tolerance: None,
        quantity: "q_cold".into(),
        value: reference.q_cold.0,
        error: 0.0,
        error_stderr: Some(reference.q_cold.1 / reference.q_cold.0.abs()),
        energy_drift: None,
        max_energy_drift: None,
        balance_error: Some(reference.balance),
        temperature_error: Some(0.0),
        steps: reference.steps,
        wall_s: reference.wall,
        grain_steps_per_s: None,
        unstable: None,
    }];
    for (i, dt) in dts.iter().enumerate() {
        progress(i + 1, total, &format!("soft engine dt = {dt:.3e}"));
        let e = ensemble(
            base,
            &with(vec![
                "integrator.method=soft".into(),
                format!("integrator.dt={dt}"),
            ]),
            seeds,
        )?;
        let rel = (e.q_cold.0 - reference.q_cold.0) / reference.q_cold.0;
        let se =
            (e.q_cold.1.powi(2) + reference.q_cold.1.powi(2)).sqrt() / reference.q_cold.0.abs();
        rows.push(Row {
            method: "soft".into(),
            dt: Some(*dt),
            tolerance: None,
            quantity: "q_cold".into(),
            value: e.q_cold.0,
            error: rel.abs(),
            error_stderr: Some(se),
            energy_drift: None,
            max_energy_drift: None,
            balance_error: Some(e.balance),
            temperature_error: Some((e.temp.0 - reference.temp.0) / reference.temp.0),
            steps: e.steps,
            wall_s: e.wall,
            grain_steps_per_s: None,
            unstable: None,
        });
    }
    // Orders only from errors that stand clear of their statistical uncertainty (> 3 SE).
    let significant: Vec<Row> = rows[1..]
        .iter()
        .filter(|r| r.error > 3.0 * r.error_stderr.unwrap_or(0.0))
        .cloned()
        .collect();
    let orders = super::accuracy::orders(&significant, 0.0);
    Ok(Study {
        scene: loaded.scene.name.clone(),
        rows,
        reference: Reference {
            method: "event".into(),
            setting: format!("{seeds} seeds"),
            quantity: "q_cold".into(),
            value: reference.q_cold.0,
            self_error: reference.q_cold.1 / reference.q_cold.0.abs(),
            wall_s: reference.wall,
        },
        orders,
    })
}
