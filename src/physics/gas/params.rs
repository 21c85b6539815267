//! Plain-data parameters of a granular-gas run: grains, collision model, walls, engine.

use serde::{Deserialize, Serialize};

/// How a binary collision dissipates (PHYSICS.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DissipationModel {
    /// Model M: damping on the relative velocity; valid for γ < √2.
    MomentumConserving,
    /// Model D: damping on each grain's absolute velocity; valid for γ < 2√2.
    MomentumDissipating,
}

impl DissipationModel {
    pub fn name(self) -> &'static str {
        match self {
            DissipationModel::MomentumConserving => "momentum-conserving",
            DissipationModel::MomentumDissipating => "momentum-dissipating",
        }
    }
    /// Largest γ for which the grains separate again (exclusive).
    pub fn gamma_limit(self) -> f64 {
        match self {
            DissipationModel::MomentumConserving => std::f64::consts::SQRT_2,
            DissipationModel::MomentumDissipating => 2.0 * std::f64::consts::SQRT_2,
        }
    }
    /// Contact duration t0 for damping γ.
    pub fn contact_time(self, gamma: f64) -> f64 {
        match self {
            DissipationModel::MomentumConserving => {
                std::f64::consts::PI / (2.0 - gamma * gamma).sqrt()
            }
            DissipationModel::MomentumDissipating => {
                2.0 * std::f64::consts::PI / (8.0 - gamma * gamma).sqrt()
            }
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dissipation {
    pub model: DissipationModel,
    pub gamma: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallKind {
    /// Speed drawn from P(v) = (|v|/T) exp(-v²/2T): the correct thermal wall.
    FluxWeighted,
    /// Speed drawn from a half-Gaussian: the known wrong choice (eq 2.16), for contrast.
    Gaussian,
}

impl WallKind {
    pub fn name(self) -> &'static str {
        match self {
            WallKind::FluxWeighted => "flux-weighted",
            WallKind::Gaussian => "gaussian",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Walls {
    pub kind: WallKind,
    pub t_left: f64,
    pub t_right: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Placement {
    /// Uniform random positions, sorted.
    Random,
    /// Evenly spaced.
    Lattice,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GasEngine {
    /// Event-driven, instantaneous binary collisions.
    Event,
    /// Time-stepped finite-duration contacts (harmonic overlap + viscous term).
    Soft,
}

impl GasEngine {
    pub fn name(self) -> &'static str {
        match self {
            GasEngine::Event => "event",
            GasEngine::Soft => "soft",
        }
    }
}

/// The gas itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GasParams {
    pub grains: usize,
    pub length: f64,
    /// `None` = elastic collisions.
    pub dissipation: Option<Dissipation>,
    /// `None` = hard elastic (reflecting) walls: a closed, energy-conserving box.
    pub walls: Option<Walls>,
    pub initial_temperature: f64,
    pub placement: Placement,
    pub engine: GasEngine,
    /// Time step of the soft engine.
    pub dt: f64,
    /// Contact duration t0 (`gas.t0`); `None` = the thesis' unit-stiffness contact,
    /// [`unit_contact_time`]. Only the soft engine reads it: its contacts are the unit ones
    /// with time compressed by s = t0_unit / t0 (stiffness s², damping γ·s), so γ_eff·t0 =
    /// γ·t0_unit and the instantaneous maps, which depend on γ·t0 alone, are unchanged.
    #[serde(default)]
    pub t0: Option<f64>,
}

/// Contact duration of the unit-stiffness contact (the thesis'): model M π/√(2 − γ²), model D
/// 2π/√(8 − γ²), elastic π/√2.
pub fn unit_contact_time(dissipation: Option<Dissipation>) -> f64 {
    dissipation.map_or(std::f64::consts::PI / std::f64::consts::SQRT_2, |d| {
        d.model.contact_time(d.gamma)
    })
}

impl GasParams {
    /// The contact duration t0 in force (the scene's `gas.t0`, or the thesis' value).
    pub fn contact_time(&self) -> f64 {
        self.t0
            .unwrap_or_else(|| unit_contact_time(self.dissipation))
    }
}

/// What to measure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GasObserve {
    /// Bins of the temperature and density profiles.
    pub bins: usize,
    /// Fraction of the run discarded before steady-state averages start.
    pub warmup_fraction: f64,
    /// Sampling interval (simulated time) of profiles and ⟨ρ²⟩; `None` = engine default.
    pub sample_dt: Option<f64>,
}
