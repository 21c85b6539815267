//! After (or during) a gas run: is its *measured* diluteness ratio t0/τ_free (the run's own
//! collision rate) above the ratio where the diluteness study (`grainline accuracy
//! gas-dilute`, README "How dilute the gas must be") finds the event-driven engine off by more
//! than its error bars? The scene check before a run estimates the ratio from kinetic theory;
//! this one uses what the run measured.

use crate::physics::gas::params::{DissipationModel, GasEngine, GasParams};

/// Measured t0/τ_free above which the study finds the event engine off by more than 2
/// standard errors, per model, and what is off there.
pub fn limit(model: DissipationModel) -> (f64, &'static str) {
    match model {
        // Q_cold within 2 s.e. up to 0.065, but the mean temperature is off at every ratio
        // studied down to 0.016 (+6.5 % ± 2.2 % there).
        DissipationModel::MomentumConserving => (0.016, "its mean temperature"),
        // Q_cold within 2 s.e. only up to 0.018 (the mean temperature at every ratio).
        DissipationModel::MomentumDissipating => (0.018, "its heat flux Q_cold"),
    }
}

/// The limit that applies to a run of `gas` (event engine, dissipative), else `None`.
pub fn applies(gas: &GasParams) -> Option<(f64, &'static str)> {
    match (gas.engine, gas.dissipation) {
        (GasEngine::Event, Some(d)) => Some(limit(d.model)),
        _ => None,
    }
}

/// Whether a measured `ratio` is above the limit for `gas`.
pub fn above(gas: &GasParams, ratio: Option<f64>) -> bool {
    matches!((applies(gas), ratio), (Some((l, _)), Some(r)) if r > l)
}

/// The warning for a finished (or stopped) run whose measured ratio is above the limit.
pub fn warning(gas: &GasParams, ratio: Option<f64>) -> Option<String> {
    let (lim, what) = applies(gas)?;
    let r = ratio.filter(|r| *r > lim)?;
    let model = gas.dissipation.map_or("", |d| match d.model {
        DissipationModel::MomentumConserving => "model M",
        DissipationModel::MomentumDissipating => "model D",
    });
    Some(format!(
        "measured t0/τ_free = {r:.3} is above {lim}, where the diluteness study finds the \
         event engine's {model} ({what}) off by more than its error bars: the instantaneous \
         collisions do not hold at this density; integrator.method = \"soft\" integrates the \
         contacts themselves (gas.t0 sets how long they last)"
    ))
}

/// The TUI's cell: the ratio, flagged when above the limit.
pub fn cell(gas: &GasParams, ratio: Option<f64>, num: impl Fn(f64) -> String) -> Option<String> {
    let r = ratio?;
    Some(match applies(gas) {
        Some((lim, _)) if r > lim => format!("{} > {lim}!", num(r)),
        _ => num(r),
    })
}
