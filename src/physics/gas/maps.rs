//! The instantaneous binary-collision maps (PHYSICS.md §1), one type per model, so that the
//! event engine is monomorphised per model and an elastic scene carries no dissipation code.
//!
//! Each map returns the post-collision velocities and the energy the collision dissipated,
//! computed from the pre-collision velocities in a cancellation-free form:
//! with S = v1 + v2 and D = v1 − v2, the kinetic energy is (S² + D²)/4, so
//! - model M (S kept, D → −e D):               ΔE = (1 − e²) D² / 4,
//! - model D (S → a S, D → −b D, a = e^{−γt0}, b = e^{−γt0/2}): ΔE = ((1 − a²) S² + (1 − b²) D²) / 4,
//!
//! evaluated, for the ledger, as the exact energy change of the rounded outputs (see `loss`).

use super::params::{Dissipation, DissipationModel};

/// A collision map for a grain pair (1 = left, 2 = right, v1 > v2 when they meet).
pub trait CollisionMap: Clone + Send + Sync + 'static {
    /// Whether the map dissipates (enables the inelastic-collapse machinery).
    const DISSIPATIVE: bool;
    /// (u1, u2, dissipated energy).
    fn collide(&self, v1: f64, v2: f64) -> (f64, f64, f64);
    /// Contact duration t0 of the underlying soft contact.
    fn contact_time(&self) -> f64;
    /// Change γ mid-run (no-op for the elastic map).
    fn set_gamma(&mut self, gamma: f64);
}

/// Kinetic energy lost when (v1, v2) become (u1, u2), for nearly swapping maps (u1 ≈ v2,
/// u2 ≈ v1): ½[(v1 − u2)(v1 + u2) + (v2 − u1)(v2 + u1)]. The differences are of close numbers,
/// hence exact or nearly so, so this is the energy change of the *rounded* output velocities
/// to a relative error ~ε of the loss itself — which makes the ledger close to rounding of
/// the loss, not of the kinetic energy. It equals (1 − e²)D²/4 (model M) and
/// ((1 − a²)S² + (1 − b²)D²)/4 (model D) up to the rounding of u1, u2.
#[inline(always)]
fn loss(v1: f64, v2: f64, u1: f64, u2: f64) -> f64 {
    0.5 * ((v1 - u2) * (v1 + u2) + (v2 - u1) * (v2 + u1))
}

/// Elastic collision of equal masses: the velocities are exchanged.
#[derive(Clone, Copy, Debug)]
pub struct Elastic;

impl CollisionMap for Elastic {
    const DISSIPATIVE: bool = false;
    #[inline(always)]
    fn collide(&self, v1: f64, v2: f64) -> (f64, f64, f64) {
        (v2, v1, 0.0)
    }
    fn contact_time(&self) -> f64 {
        // The undamped harmonic contact of the same spring (γ = 0 of either model).
        std::f64::consts::PI / std::f64::consts::SQRT_2
    }
    fn set_gamma(&mut self, _gamma: f64) {}
}

/// Model M: damping on the relative velocity; momentum conserved, restitution e = exp(−γ t0).
#[derive(Clone, Copy, Debug)]
pub struct ModelM {
    gamma: f64,
    t0: f64,
    e: f64,
}

impl ModelM {
    pub fn new(gamma: f64) -> Self {
        let t0 = DissipationModel::MomentumConserving.contact_time(gamma);
        let e = (-gamma * t0).exp();
        ModelM { gamma, t0, e }
    }
    pub fn restitution(&self) -> f64 {
        self.e
    }
}

impl CollisionMap for ModelM {
    const DISSIPATIVE: bool = true;
    #[inline(always)]
    fn collide(&self, v1: f64, v2: f64) -> (f64, f64, f64) {
        let s = v1 + v2;
        let d = v1 - v2;
        let ed = self.e * d;
        let (u1, u2) = (0.5 * (s - ed), 0.5 * (s + ed));
        (u1, u2, loss(v1, v2, u1, u2))
    }
    fn contact_time(&self) -> f64 {
        self.t0
    }
    fn set_gamma(&mut self, gamma: f64) {
        *self = ModelM::new(gamma);
    }
}

/// Model D: damping on each grain's absolute velocity during contact; momentum decays by e^{−γt0}.
#[derive(Clone, Copy, Debug)]
pub struct ModelD {
    gamma: f64,
    t0: f64,
    /// e^{−γ t0}: factor on the velocity sum.
    a: f64,
    /// e^{−γ t0 / 2}: factor on the (reversed) velocity difference.
    b: f64,
}

impl ModelD {
    pub fn new(gamma: f64) -> Self {
        let t0 = DissipationModel::MomentumDissipating.contact_time(gamma);
        let gt = gamma * t0;
        ModelD {
            gamma,
            t0,
            a: (-gt).exp(),
            b: (-0.5 * gt).exp(),
        }
    }
    /// Momentum factor e^{−γ t0}.
    pub fn momentum_factor(&self) -> f64 {
        self.a
    }
}

impl CollisionMap for ModelD {
    const DISSIPATIVE: bool = true;
    #[inline(always)]
    fn collide(&self, v1: f64, v2: f64) -> (f64, f64, f64) {
        let s = v1 + v2;
        let d = v1 - v2;
        let as_ = self.a * s;
        let bd = self.b * d;
        let (u1, u2) = (0.5 * (as_ - bd), 0.5 * (as_ + bd));
        (u1, u2, loss(v1, v2, u1, u2))
    }
    fn contact_time(&self) -> f64 {
        self.t0
    }
    fn set_gamma(&mut self, gamma: f64) {
        *self = ModelD::new(gamma);
    }
}

impl ModelM {
    pub fn gamma(&self) -> f64 {
        self.gamma
    }
}
impl ModelD {
    pub fn gamma(&self) -> f64 {
        self.gamma
    }
}

/// Apply the scene's map once (for tests and tools): (u1, u2, ΔE).
pub fn collide(dissipation: Option<Dissipation>, v1: f64, v2: f64) -> (f64, f64, f64) {
    match dissipation {
        None => Elastic.collide(v1, v2),
        Some(Dissipation {
            model: DissipationModel::MomentumConserving,
            gamma,
        }) => ModelM::new(gamma).collide(v1, v2),
        Some(Dissipation {
            model: DissipationModel::MomentumDissipating,
            gamma,
        }) => ModelD::new(gamma).collide(v1, v2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dissipation_equals_kinetic_energy_difference() {
        for &(v1, v2) in &[(1.0, -1.0), (3.0, 0.5), (-0.2, -2.0)] {
            for g in [1e-3, 0.3, 1.2] {
                for (u1, u2, de) in [
                    ModelM::new(g).collide(v1, v2),
                    ModelD::new(g).collide(v1, v2),
                ] {
                    let direct = 0.5 * (v1 * v1 + v2 * v2 - u1 * u1 - u2 * u2);
                    assert!(
                        (de - direct).abs() < 1e-14 * (v1 * v1 + v2 * v2),
                        "{g} {v1} {v2}"
                    );
                }
            }
        }
    }
}
