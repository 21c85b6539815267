//! Building and checking a chain scene from its flat keys.

use super::{Reader, Warnings, required_f64};
use crate::physics::chain::params::*;
use crate::scene::error::SceneError;
use crate::scene::types::*;

pub(super) fn build_chain(
    r: &Reader,
    run: &RunSettings,
    warnings: &mut Warnings,
) -> Result<ChainSetup, SceneError> {
    let grains = r
        .int("chain.grains")?
        .ok_or_else(|| r.missing("chain.grains", ""))? as usize;
    let b = r.f64("chain.b")?.unwrap_or(0.0);
    let precompression = if r.effect("effects.precompression") {
        Some(required_f64(
            r,
            "effects.precompression.delta",
            " because [effects.precompression] is on",
        )?)
    } else {
        None
    };
    let gravity = if r.effect("effects.gravity") {
        Some(required_f64(
            r,
            "effects.gravity.g",
            " because [effects.gravity] is on",
        )?)
    } else {
        None
    };
    if precompression.is_some() && gravity.is_some() {
        return Err(SceneError::new(
            r.flat.origin_of("effects.gravity"),
            "effects.gravity",
            "effects.precompression and effects.gravity cannot be combined: choose one (set the other off)",
        ));
    }
    let bottom_wall = gravity.is_some() || r.effect("effects.wall");
    let dissipation = if r.effect("effects.dissipation") {
        let model = match r.choice("effects.dissipation.model")? {
            Some(m) => DampingModel::parse(m).ok_or_else(|| {
                SceneError::new(
                    r.flat.origin_of("effects.dissipation.model"),
                    "effects.dissipation.model",
                    format!(
                        "`effects.dissipation.model` = \"{m}\" is a gas model: a chain accepts one of: viscous, kuwabara-kono"
                    ),
                )
            })?,
            None => {
                return Err(r.missing(
                    "effects.dissipation.model",
                    " because [effects.dissipation] is on (chain: viscous or kuwabara-kono)",
                ));
            }
        };
        let gamma = required_f64(
            r,
            "effects.dissipation.gamma",
            " because [effects.dissipation] is on",
        )?;
        Some(Dissipation { model, gamma })
    } else {
        None
    };
    if run.t_end.is_none() {
        return Err(r.missing("run.t_end", " for a chain scene"));
    }
    let method = match r.choice("integrator.method")?.unwrap_or("gear6") {
        "gear6" => Method::Gear6,
        "verlet" => Method::Verlet,
        "rk4" => Method::Rk4,
        "dop853" => Method::Dop853,
        other => {
            return Err(r.refuse(
                "integrator.method",
                format!("`integrator.method` = \"{other}\" is a gas method: a chain accepts one of: gear6, verlet, rk4, dop853"),
            ));
        }
    };
    let dt = r.f64("integrator.dt")?.unwrap_or(1e-3);
    // Damped contacts make forces depend on velocities: Gear's α0 = 3/16 is the default
    // then, and an explicit 3/20 is refused (it is the coefficient for position-only forces).
    let alpha0_default = if dissipation.is_some() {
        "3/16"
    } else {
        "3/20"
    };
    let alpha0 = match r.choice("integrator.alpha0")?.unwrap_or(alpha0_default) {
        "3/16" => Alpha0::ThreeSixteenths,
        _ => Alpha0::ThreeTwentieths,
    };
    if dissipation.is_some() && alpha0 == Alpha0::ThreeTwentieths && method == Method::Gear6 {
        return Err(SceneError::new(
            r.flat.origin_of("integrator.alpha0"),
            "integrator.alpha0",
            "`integrator.alpha0` = \"3/20\": with effects.dissipation the forces depend on velocities and Gear needs α0 = 3/16 (the default then): expected \"3/16\"",
        ));
    }
    let impact = if r.effect("integrator.impact") {
        let until = required_f64(
            r,
            "integrator.impact.until",
            " because [integrator.impact] is on",
        )?;
        let idt = required_f64(
            r,
            "integrator.impact.dt",
            " because [integrator.impact] is on",
        )?;
        if idt > dt {
            return Err(SceneError::new(
                r.flat.origin_of("integrator.impact.dt"),
                "integrator.impact.dt",
                format!(
                    "`integrator.impact.dt` = {idt}: expected a number ≤ integrator.dt = {dt} (it is the small step)"
                ),
            ));
        }
        Some(ImpactSteps { until, dt: idt })
    } else {
        None
    };
    let integrator = IntegratorParams {
        method,
        dt,
        alpha0,
        tolerance: r.f64("integrator.tolerance")?.unwrap_or(1e-9),
        impact,
        active_region: r.bool("integrator.active_region")?.unwrap_or(true),
        schema1_frames: false,
        unfloored_contacts: false,
    };
    if let Some(delta) = precompression {
        // The linearised sound speed sets the stiffest time scale: warn when dt resolves it badly.
        let k = 1.5 * delta.sqrt() + 6.0 * b * delta.powi(5);
        let period = std::f64::consts::PI / k.sqrt();
        if dt > period / 20.0 {
            warnings.push(format!(
                "integrator.dt = {dt} resolves the fastest contact oscillation (period {period:.3e}) with fewer than 20 steps; expect drift"
            ));
        }
    }
    let observe = ChainObserve {
        fit_skip: r
            .int("observe.fit_skip")?
            .map_or((grains / 5).min(20), |v| v as usize),
        fit_tail: r
            .int("observe.fit_tail")?
            .map_or((grains / 10).min(10), |v| v as usize),
        local_window: r.int("observe.local_window")?.unwrap_or(10) as usize,
        snapshots: r.list("observe.snapshots")?.unwrap_or_default(),
    };
    if observe.fit_skip + observe.fit_tail + 2 > grains {
        return Err(SceneError::new(
            r.flat.origin_of("observe.fit_skip"),
            "observe.fit_skip",
            format!(
                "observe.fit_skip + observe.fit_tail = {} leaves fewer than 2 of {grains} grains for the speed fit: expected fit_skip + fit_tail ≤ {}",
                observe.fit_skip + observe.fit_tail,
                grains - 2
            ),
        ));
    }
    Ok(ChainSetup {
        chain: ChainParams {
            grains,
            b,
            precompression,
            gravity,
            bottom_wall,
            dissipation,
        },
        integrator,
        observe,
    })
}
