//! Plain-data parameters of an O-ring chain run: the physics and the numerical method.
//! Everything is dimensionless (masses 1, unit impact speed on grain 1).

use serde::{Deserialize, Serialize};

/// The chain itself: N grains, contact force `F(d) = d^{3/2} + b d^6` for d > 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainParams {
    /// Number of grains N (≥ 2). Grain 0 is struck.
    pub grains: usize,
    /// B̃, the weight of the d^6 term; 0 runs the pure 3/2-power law.
    pub b: f64,
    /// Constant precompression δ of every contact, held by end forces F(δ). `None` = off.
    pub precompression: Option<f64>,
    /// Gravity g: grain k carries its own weight; static contact force below grain k is (k+1)·g.
    /// Implies the bottom wall. `None` = off.
    pub gravity: Option<f64>,
    /// A rigid wall below the last grain, through the same contact law.
    pub bottom_wall: bool,
    /// Damped contacts (`effects.dissipation`). `None` = conservative.
    #[serde(default)]
    pub dissipation: Option<Dissipation>,
}

/// How a compressed contact is damped: f = max(0, F(d) + γ g(d) ḋ) while d > 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingModel {
    /// g(d) = 1: damping of the relative velocity (the gas' model M on a chain).
    Viscous,
    /// g(d) = d^{1/2}: viscoelastic Hertz contacts (Kuwabara & Kono 1987).
    KuwabaraKono,
}

impl DampingModel {
    pub const ALL: [DampingModel; 2] = [DampingModel::Viscous, DampingModel::KuwabaraKono];
    pub fn name(self) -> &'static str {
        match self {
            DampingModel::Viscous => "viscous",
            DampingModel::KuwabaraKono => "kuwabara-kono",
        }
    }
    pub fn parse(s: &str) -> Option<DampingModel> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// The dissipation effect of a chain: model and γ ≥ 0 (γ = 0 runs the conservative engine).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dissipation {
    pub model: DampingModel,
    pub gamma: f64,
}

/// Which time-stepping method advances the chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Gear's sixth-order predictor-corrector (the thesis' method).
    Gear6,
    /// Velocity Verlet (symplectic, second order).
    Verlet,
    /// Classical fourth-order Runge–Kutta.
    Rk4,
    /// Dormand–Prince 8(5,3) with adaptive step (`tolerance`).
    Dop853,
}

impl Method {
    pub const ALL: [Method; 4] = [Method::Gear6, Method::Verlet, Method::Rk4, Method::Dop853];
    pub fn name(self) -> &'static str {
        match self {
            Method::Gear6 => "gear6",
            Method::Verlet => "verlet",
            Method::Rk4 => "rk4",
            Method::Dop853 => "dop853",
        }
    }
}

/// Gear's first corrector coefficient α0: 3/20 for position-only forces (the thesis'),
/// 3/16 for velocity-dependent forces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Alpha0 {
    #[serde(rename = "3/20")]
    ThreeTwentieths,
    #[serde(rename = "3/16")]
    ThreeSixteenths,
}

impl Alpha0 {
    pub fn value(self) -> f64 {
        match self {
            Alpha0::ThreeTwentieths => 3.0 / 20.0,
            Alpha0::ThreeSixteenths => 3.0 / 16.0,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Alpha0::ThreeTwentieths => "3/20",
            Alpha0::ThreeSixteenths => "3/16",
        }
    }
}

/// Small steps through the non-analytic first impact before switching to the main step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImpactSteps {
    /// Simulated time spent at the small step.
    pub until: f64,
    /// The small step.
    pub dt: f64,
}

/// Numerical method settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntegratorParams {
    pub method: Method,
    /// Fixed step (initial step for the adaptive method).
    pub dt: f64,
    pub alpha0: Alpha0,
    /// Relative tolerance of the adaptive method (absolute = tolerance × 1e-3).
    pub tolerance: f64,
    pub impact: Option<ImpactSteps>,
    /// Integrate only the grains the pulse has reached (plus a margin). Off = every grain.
    pub active_region: bool,
    /// Frames as recordings of schema 1 made them, kept so those files still verify: time
    /// the running sum of the steps, a stop at the first step with t ≥ t_end (~1 step late),
    /// and the energy summed grain by grain. Off (every new run): fixed-step time is n·dt, a
    /// run stops at round(t_end/dt) steps, the energy is summed in lanes (`chain::energy`).
    /// Not a scene key.
    #[serde(skip)]
    pub schema1_frames: bool,
    /// Sonic-vacuum contacts as recordings of schema ≤ 2 computed them: open only at
    /// d ≤ `law::D_MIN`, not at d ≤ `law::CONTACT_FLOOR`, kept so those files still verify.
    /// Off (every new run). Not a scene key.
    #[serde(skip)]
    pub unfloored_contacts: bool,
}

/// What to measure besides the per-step record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainObserve {
    /// Grains skipped at the struck end before the pulse-speed fit starts.
    pub fit_skip: usize,
    /// Grains left out at the far end of the fit (end reflection).
    pub fit_tail: usize,
    /// Window (grains) of the local speed under gravity.
    pub local_window: usize,
    /// Times at which grain momenta are snapshotted.
    pub snapshots: Vec<f64>,
}

impl ChainParams {
    /// Grains just touching, no wall.
    pub fn sonic_vacuum(grains: usize, b: f64) -> ChainParams {
        ChainParams {
            grains,
            b,
            precompression: None,
            gravity: None,
            bottom_wall: false,
            dissipation: None,
        }
    }
    /// Every contact at overlap `delta`, held by end forces F(δ).
    pub fn precompressed(grains: usize, b: f64, delta: f64) -> ChainParams {
        ChainParams {
            precompression: Some(delta),
            ..ChainParams::sonic_vacuum(grains, b)
        }
    }
    /// The same chain with damped contacts.
    pub fn damped(self, model: DampingModel, gamma: f64) -> ChainParams {
        ChainParams {
            dissipation: Some(Dissipation { model, gamma }),
            ..self
        }
    }
    /// A vertical column under gravity `g` on a bottom wall.
    pub fn column(grains: usize, b: f64, g: f64) -> ChainParams {
        ChainParams {
            gravity: Some(g),
            bottom_wall: true,
            ..ChainParams::sonic_vacuum(grains, b)
        }
    }
}

impl IntegratorParams {
    /// `method` with step `dt` and the scene defaults: α0 = 3/20, tolerance 1e-9, no impact
    /// steps, active region on.
    pub fn new(method: Method, dt: f64) -> IntegratorParams {
        IntegratorParams {
            method,
            dt,
            alpha0: Alpha0::ThreeTwentieths,
            tolerance: 1e-9,
            impact: None,
            active_region: true,
            schema1_frames: false,
            unfloored_contacts: false,
        }
    }
}

impl ChainObserve {
    /// The scene defaults for N grains: skip min(20, N/5), leave out min(10, N/10), window 10.
    pub fn for_grains(grains: usize) -> ChainObserve {
        ChainObserve {
            fit_skip: (grains / 5).min(20),
            fit_tail: (grains / 10).min(10),
            local_window: 10,
            snapshots: vec![],
        }
    }

    /// Grains [first, last) of N the pulse-speed fit uses: N minus `fit_skip` at the struck
    /// end and `fit_tail` at the far end.
    pub fn fit_window(&self, n: usize) -> (usize, usize) {
        let first = self.fit_skip.min(n);
        (first, n.saturating_sub(self.fit_tail).max(first))
    }
}
