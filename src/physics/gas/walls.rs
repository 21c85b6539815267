//! Thermal walls: the speed a wall gives a grain it re-emits, and the seeded RNG draws behind it.
//!
//! Flux-weighted wall (eq 2.17): P(v) = (v/T) exp(−v²/2T), sampled by inverse transform
//! v = sqrt(−2T ln(1−x)). Gaussian wall (eq 2.16, the known wrong choice): half-normal
//! v = sqrt(T)|N(0,1)|. Absent walls are hard, elastic reflectors (a closed box).

use super::params::{WallKind, Walls};
use rand::RngCore;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// Uniform in [0, 1) with 53 random bits.
#[inline(always)]
pub fn uniform(rng: &mut Pcg64) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// Standard normal by Box–Muller (one value per call: simple and deterministic).
pub fn normal(rng: &mut Pcg64) -> f64 {
    let u1 = uniform(rng);
    let u2 = uniform(rng);
    (-2.0 * (-u1).ln_1p()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Speed (≥ 0) of a grain re-emitted by a wall at temperature `t`.
#[inline]
pub fn emit_speed(kind: WallKind, t: f64, rng: &mut Pcg64) -> f64 {
    match kind {
        WallKind::FluxWeighted => (-2.0 * t * (-uniform(rng)).ln_1p()).sqrt(),
        WallKind::Gaussian => t.sqrt() * normal(rng).abs(),
    }
}

/// What the walls are during a run (temperatures steerable).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum WallSet {
    /// Hard elastic walls: v → −v, no energy exchanged.
    Hard,
    Thermal {
        kind: WallKind,
        #[serde(with = "super::bits")]
        t_left: f64,
        #[serde(with = "super::bits")]
        t_right: f64,
    },
}

impl WallSet {
    pub fn from_params(w: Option<Walls>) -> Self {
        match w {
            None => WallSet::Hard,
            Some(w) => WallSet::Thermal {
                kind: w.kind,
                t_left: w.t_left,
                t_right: w.t_right,
            },
        }
    }
    /// (t_left, t_right); hard walls report (0, 0).
    pub fn temperatures(&self) -> (f64, f64) {
        match *self {
            WallSet::Hard => (0.0, 0.0),
            WallSet::Thermal {
                t_left, t_right, ..
            } => (t_left, t_right),
        }
    }
    /// Whether the left wall is the "hot" one: the one with the higher temperature; on a tie
    /// (and for hard walls) the left wall is called hot.
    pub fn left_is_hot(&self) -> bool {
        let (l, r) = self.temperatures();
        l >= r
    }
    pub fn emit_is_thermal(&self) -> bool {
        matches!(self, WallSet::Thermal { .. })
    }
    /// New inward velocity magnitude at a wall hit, or `None` for a hard reflection.
    #[inline]
    pub fn emit(&self, left: bool, rng: &mut Pcg64) -> Option<f64> {
        match *self {
            WallSet::Hard => None,
            WallSet::Thermal {
                kind,
                t_left,
                t_right,
            } => Some(emit_speed(kind, if left { t_left } else { t_right }, rng)),
        }
    }
}
