//! The binary collision approximation for damped chains (PHYSICS.md §3): the pulse hops
//! from grain to grain by two-grain collisions as in the conservative BCA, but each
//! collision now keeps part of the energy: grain k at speed v hits grain k+1 at rest (no
//! other grains), and the pair's relative coordinate z = x_k − x_{k+1}, w = ż obeys
//!
//! ```text
//! z'' = −2 f(z, w),   f = max(0, F(z) + γ g(z) w) while the contact lasts,   z(0) = 0, w(0) = v
//! ```
//!
//! (viscous: the force starts at the right limit γv). Two events end the phases:
//! - **maximum compression**, w = 0: the residence time τ(v) of the conservative BCA (time
//!   from first touch to maximum compression), whose sum gives the arrival times and whose
//!   inverse is the local pulse speed; at γ = 0 it is the thesis' residence time;
//! - **end of contact**: the first time after maximum compression at which the force is 0
//!   (F(z) + γ g(z) w ≤ 0 with w < 0, or z ≤ 0). From there it stays 0: with no force w is
//!   constant and negative, so z falls and F(z) + γ g(z) w only decreases; the grains fly
//!   apart. Grain k+1 then moves at φ(v) = (v − w_end)/2, grain k at (v + w_end)/2.
//!
//! The recursion v_{k+1} = φ(v_k), t_{k+1} = t_k + τ(v_k) from v_1 = 1, t_1 = 0 predicts
//! every grain's peak velocity and arrival time; 1/τ(v_k) the local speed and v²/2 the
//! pulse energy (all of it on one grain at its peak).
//!
//! **Integration.** Dormand–Prince 8(5,3) with step control (`bca::two_body`) at a relative
//! tolerance of 1e-12 (of v and of the Hertz compression): the steps shrink by themselves
//! where the right-hand side is not smooth (t = 0, F ∝ t^{3/2}; z → 0 at the end of a
//! weakly damped contact) and stay long elsewhere. Events are located by regula falsi on the
//! length of the last step (the right-hand side is smooth between events, so
//! each located event has the method's accuracy). Each collision is integrated again at 1e3 times the
//! tolerance and the difference is reported as its error estimate.

use super::two_body::{Tol, Y, until};
use crate::physics::chain::params::DampingModel;
use serde::Serialize;

/// Relative tolerance of the two-body integration (of the impact speed and the Hertz
/// compression; see `two_body::Tol`).
const TOL: f64 = 1e-12;
/// The error estimate's second run has this times the tolerance (~2.4x longer steps).
const COARSE: f64 = 1e3;

/// One damped two-grain collision.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Collision {
    /// Impact speed v.
    pub v: f64,
    /// φ(v): speed of the struck grain after the contact.
    pub transmitted: f64,
    /// Speed of the striking grain after it.
    pub left: f64,
    /// τ(v): time from first touch to maximum compression.
    pub residence: f64,
    /// Time from first touch to the end of contact.
    pub contact: f64,
    pub z_max: f64,
    /// Coefficient of restitution e = −w_end / v.
    pub restitution: f64,
    /// |φ at h − φ at h/2| + |τ at h − τ at h/2|: the integration's error estimate.
    pub error_estimate: f64,
}

#[derive(Clone, Copy, Debug)]
struct Law {
    b: f64,
    model: DampingModel,
    gamma: f64,
}

impl Law {
    /// F(z) + γ g(z) w clipped at 0, for z > 0 (z = 0 with w > 0: the right limit).
    fn force(&self, z: f64, w: f64) -> f64 {
        if z < 0.0 || (z == 0.0 && w <= 0.0) {
            return 0.0;
        }
        let f = z * z.sqrt() + self.b * z.powi(6);
        let g = match self.model {
            DampingModel::Viscous => 1.0,
            DampingModel::KuwabaraKono => z.sqrt(),
        };
        (f + self.gamma * g * w).max(0.0)
    }
    fn collide(&self, v: f64, t_h: f64, tol: f64) -> (f64, f64, f64, f64, f64) {
        let tol = Tol {
            tol,
            scale: ((0.625 * v * v).powf(0.4), v),
        };
        let rhs = |(z, w): Y| (w, -2.0 * self.force(z, w));
        let (t1, y1, h) = until(&rhs, (0.0, v), 0.0, t_h * 1e-3, tol, &|(_, w)| w);
        // The unclipped force, continued by z once the grains separate (both ≤ 0 at once:
        // Kuwabara–Kono's force vanishes with z; the viscous one is γw < 0 just before).
        let end = |(z, w): Y| {
            if z <= 0.0 {
                return z;
            }
            let f = z * z.sqrt() + self.b * z.powi(6);
            let g = match self.model {
                DampingModel::Viscous => 1.0,
                DampingModel::KuwabaraKono => z.sqrt(),
            };
            f + self.gamma * g * w
        };
        let (t2, (_, w_end), _) = until(&rhs, y1, t1, h, tol, &end);
        ((v - w_end) / 2.0, (v + w_end) / 2.0, t1, t2, y1.0)
    }
}

/// The two-body collision at impact speed `v` > 0.
pub fn collision(b: f64, model: DampingModel, gamma: f64, v: f64) -> Collision {
    let law = Law { b, model, gamma };
    // Hertz half-time: z_m = (5v²/8)^{2/5}, t = 1.4716 z_m / v.
    let t_h = 1.4716 * (0.625 * v * v).powf(0.4) / v;
    let coarse = law.collide(v, t_h, TOL * COARSE);
    let (phi, left, tau, t_end, z_max) = law.collide(v, t_h, TOL);
    Collision {
        v,
        transmitted: phi,
        left,
        residence: tau,
        contact: t_end,
        z_max,
        restitution: (phi - left) / v,
        error_estimate: (coarse.0 - phi).abs() + (coarse.2 - tau).abs(),
    }
}

/// One grain of the dissipative BCA.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BcaGrain {
    /// 1-based, grain 1 struck.
    pub grain: usize,
    /// Predicted peak velocity and arrival time (time of the peak).
    pub velocity: f64,
    pub arrival: f64,
    /// The collision this grain makes with the next (None for the last grain).
    pub collision: Option<Collision>,
    /// Local pulse speed 1/τ(v) (grains per unit time) and pulse energy v²/2.
    pub speed: f64,
    pub energy: f64,
}

/// The recursion along `grains` grains.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DissipativeBca {
    pub b: f64,
    pub model: &'static str,
    pub gamma: f64,
    pub grains: Vec<BcaGrain>,
}

/// v_1 = 1, t_1 = 0, v_{k+1} = φ(v_k), t_{k+1} = t_k + τ(v_k).
pub fn chain(b: f64, model: DampingModel, gamma: f64, grains: usize) -> DissipativeBca {
    chain_from(b, model, gamma, grains, 1.0)
}

/// The recursion from v_1 = `v0`.
pub fn chain_from(
    b: f64,
    model: DampingModel,
    gamma: f64,
    grains: usize,
    v0: f64,
) -> DissipativeBca {
    chain_until(b, model, gamma, grains, v0, f64::INFINITY)
}

/// [`chain_from`] stopped at the first grain the pulse reaches after `t_max` (a run that
/// ends at t_max sees no later arrival): that grain is the last, with no collision.
pub fn chain_until(
    b: f64,
    model: DampingModel,
    gamma: f64,
    grains: usize,
    v0: f64,
    t_max: f64,
) -> DissipativeBca {
    let mut out = Vec::with_capacity(grains.min(4096));
    let (mut v, mut t) = (v0, 0.0);
    for k in 1..=grains {
        let late = t > t_max;
        let c = (k < grains && v > 0.0 && !late).then(|| collision(b, model, gamma, v));
        let speed = c.map_or(f64::NAN, |c| 1.0 / c.residence);
        out.push(BcaGrain {
            grain: k,
            velocity: v,
            arrival: t,
            collision: c,
            speed,
            energy: 0.5 * v * v,
        });
        if let Some(c) = c {
            v = c.transmitted;
            t += c.residence;
        }
        if late {
            break;
        }
    }
    DissipativeBca {
        b,
        model: model.name(),
        gamma,
        grains: out,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_collision_is_the_conservative_bca() {
        for b in [1e-5, 4.0] {
            let c = collision(b, DampingModel::Viscous, 0.0, 1.0);
            let r = crate::physics::bca::sonic(b);
            assert!((c.residence - r.time).abs() < 1e-9 * r.time, "{c:?} {r:?}");
            assert!((c.transmitted - 1.0).abs() < 1e-9);
            assert!((c.z_max - r.z_max).abs() < 1e-9);
        }
    }
}
