//! The method's own arrays, and the two every method has in some form.

use super::super::energy::Terms;
use crate::physics::integrate::avec::AVec;
use crate::physics::integrate::dop853::{DopWork, Tol};
use crate::physics::integrate::rk4::Rk4Work;

/// The method's own arrays (displacements from the static state, never absolute positions).
// Built once per run and never moved in a hot loop: the size difference costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub(crate) enum MethodState {
    /// Scaled derivatives r_n = x^{(n)} dt^n/n!.
    Gear {
        r: [AVec; 6],
        alpha: [f64; 6],
        /// The sweeps' force scratch (kept here: not zeroed on every step).
        fb: AVec,
        /// The frame energy's terms an observed sweep leaves (`Core::step_observed`).
        terms: Terms,
    },
    Verlet {
        x: AVec,
        v: AVec,
        a: AVec,
    },
    Rk4 {
        x: AVec,
        v: AVec,
        w: Box<Rk4Work>,
    },
    Dop {
        x: AVec,
        v: AVec,
        w: Box<DopWork>,
        tol: Tol,
        fresh: bool,
    },
}

impl MethodState {
    /// (displacements, stored velocities) of every grain: Gear's r0 and r1 (velocities
    /// scaled by dt), the other methods' x and v.
    pub(crate) fn stored(&self) -> (&[f64], &[f64]) {
        match self {
            MethodState::Gear { r, .. } => (&r[0], &r[1]),
            MethodState::Verlet { x, v, .. }
            | MethodState::Rk4 { x, v, .. }
            | MethodState::Dop { x, v, .. } => (x, v),
        }
    }
}
