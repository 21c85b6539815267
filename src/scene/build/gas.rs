//! Building and checking a gas scene from its flat keys.

use super::{Reader, Warnings, required_f64};
use crate::physics::gas::params::*;
use crate::scene::error::SceneError;
use crate::scene::types::*;

/// t0/τ_free above which `grainline accuracy gas-dilute` (quick, 8 seeds) finds the soft
/// engine's Q_cold more than 2 standard errors from the event engine's for either model.
pub const DILUTE_LIMIT: f64 = 0.02;

pub(super) fn build_gas(
    r: &Reader,
    run: &RunSettings,
    warnings: &mut Warnings,
) -> Result<GasSetup, SceneError> {
    let grains = r
        .int("gas.grains")?
        .ok_or_else(|| r.missing("gas.grains", ""))? as usize;
    let length = r.f64("gas.length")?.unwrap_or(grains as f64);
    let dissipation = if r.effect("effects.dissipation") {
        let model = match r.choice("effects.dissipation.model")? {
            Some("momentum-conserving") => DissipationModel::MomentumConserving,
            Some("momentum-dissipating") => DissipationModel::MomentumDissipating,
            Some(other) => {
                return Err(SceneError::new(
                    r.flat.origin_of("effects.dissipation.model"),
                    "effects.dissipation.model",
                    format!(
                        "`effects.dissipation.model` = \"{other}\" is a chain model: a gas accepts one of: momentum-conserving, momentum-dissipating"
                    ),
                ));
            }
            None => {
                return Err(r.missing(
                    "effects.dissipation.model",
                    " because [effects.dissipation] is on",
                ));
            }
        };
        let gamma = required_f64(
            r,
            "effects.dissipation.gamma",
            " because [effects.dissipation] is on",
        )?;
        let limit = model.gamma_limit();
        if gamma <= 0.0 || gamma >= limit {
            let (name, bound) = match model {
                DissipationModel::MomentumConserving => {
                    ("model M (momentum-conserving)", "√2 ≈ 1.41421")
                }
                DissipationModel::MomentumDissipating => {
                    ("model D (momentum-dissipating)", "2√2 ≈ 2.82843")
                }
            };
            return Err(SceneError::new(
                r.flat.origin_of("effects.dissipation.gamma"),
                "effects.dissipation.gamma",
                format!(
                    "`effects.dissipation.gamma` = {gamma}: {name} needs 0 < γ < {bound} (otherwise the grains never separate)"
                ),
            ));
        }
        Some(Dissipation { model, gamma })
    } else {
        None
    };
    let walls = if r.effect("effects.walls") {
        let kind = match r.choice("effects.walls.kind")?.unwrap_or("flux-weighted") {
            "gaussian" => WallKind::Gaussian,
            _ => WallKind::FluxWeighted,
        };
        let t_left = required_f64(r, "effects.walls.t_left", " because [effects.walls] is on")?;
        let t_right = required_f64(r, "effects.walls.t_right", " because [effects.walls] is on")?;
        Some(Walls {
            kind,
            t_left,
            t_right,
        })
    } else {
        None
    };
    if let (Some(d), Some(w)) = (dissipation, walls) {
        // Eq 2.15 with t0 restored: heat crosses N grains only if γ t0 ≲ 1 - (T_cold/T_hot)^{1/N}.
        let (hot, cold) = (w.t_left.max(w.t_right), w.t_left.min(w.t_right));
        let bound = 1.0 - (cold / hot).powf(1.0 / grains as f64);
        let gt0 = d.gamma * d.model.contact_time(d.gamma);
        if hot > cold && gt0 > bound {
            warnings.push(format!(
                "γ t0 = {gt0:.3e} exceeds the transport bound 1 - (T_cold/T_hot)^(1/N) = {bound:.3e} (thesis eq 2.15): little heat will cross the gas"
            ));
        }
    }
    let engine = match r.choice("integrator.method")?.unwrap_or("event") {
        "event" => GasEngine::Event,
        "soft" => GasEngine::Soft,
        other => {
            return Err(r.refuse(
                "integrator.method",
                format!("`integrator.method` = \"{other}\" is a chain method: a gas accepts one of: event, soft"),
            ));
        }
    };
    let dt = r.f64("integrator.dt")?.unwrap_or(1e-2);
    let t0_key = r.f64("gas.t0")?;
    let t0 = t0_key.unwrap_or_else(|| unit_contact_time(dissipation));
    if engine == GasEngine::Soft && dt > t0 / 10.0 {
        warnings.push(format!(
            "integrator.dt = {dt} resolves the contact duration t0 = {t0:.3} with fewer than 10 steps"
        ));
    }
    if let (GasEngine::Event, Some(_)) = (engine, dissipation) {
        // Kinetic theory: τ_free = √π / (2ρ√T); T the coldest wall (or the start temperature).
        let temp = walls.map_or(r.f64("initial.temperature")?.unwrap_or(1.0), |w| {
            w.t_left.min(w.t_right)
        });
        let ratio = t0 * 2.0 * (grains as f64 / length) * (temp / std::f64::consts::PI).sqrt();
        if ratio > DILUTE_LIMIT {
            warnings.push(format!(
                "contacts last t0 = {t0:.3}, about {ratio:.2} free times (t0/τ_free, kinetic theory at T = {temp}): the diluteness study (`grainline accuracy gas-dilute`) finds the event engine's fluxes off by more than their error bars above t0/τ_free ≈ {DILUTE_LIMIT}; lower gas.t0 or run integrator.method = \"soft\""
            ));
        }
    }
    if run.t_end.is_none() && run.collisions.is_none() {
        return Err(r.missing("run.t_end", " (or run.collisions) for a gas scene"));
    }
    let gas = GasParams {
        grains,
        length,
        dissipation,
        walls,
        initial_temperature: r.f64("initial.temperature")?.unwrap_or(1.0),
        placement: match r.choice("initial.placement")?.unwrap_or("random") {
            "lattice" => Placement::Lattice,
            _ => Placement::Random,
        },
        engine,
        dt,
        t0: t0_key,
    };
    let observe = GasObserve {
        bins: r.int("observe.bins")?.unwrap_or(20) as usize,
        warmup_fraction: r.f64("observe.warmup_fraction")?.unwrap_or(0.25),
        sample_dt: r.f64("observe.sample_dt")?,
    };
    Ok(GasSetup { gas, observe })
}
