//! Shared scene builders for the gas integration tests.
#![allow(dead_code)]

use grainline::physics::gas::params::*;

pub fn gas(
    n: usize,
    l: f64,
    diss: Option<(DissipationModel, f64)>,
    walls: Option<(f64, f64)>,
) -> GasParams {
    GasParams {
        grains: n,
        length: l,
        dissipation: diss.map(|(model, gamma)| Dissipation { model, gamma }),
        walls: walls.map(|(t_left, t_right)| Walls {
            kind: WallKind::FluxWeighted,
            t_left,
            t_right,
        }),
        initial_temperature: 1.0,
        placement: Placement::Random,
        engine: GasEngine::Event,
        dt: 1e-2,
        t0: None,
    }
}

pub fn observe() -> GasObserve {
    GasObserve {
        bins: 20,
        warmup_fraction: 0.25,
        sample_dt: None,
    }
}

pub const M: DissipationModel = DissipationModel::MomentumConserving;
pub const D: DissipationModel = DissipationModel::MomentumDissipating;
