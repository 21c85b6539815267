//! Classical fourth-order Runge–Kutta for (x, v)' = (v, a(x)), with its scratch arrays.

use super::{Span, accel_v, dispatch_simd};

/// Stage storage, allocated once for the whole chain.
#[derive(Clone, Debug)]
pub struct Rk4Work {
    a: [Vec<f64>; 4],
    vs: [Vec<f64>; 3],
    xs: Vec<f64>,
    g: Vec<f64>,
}

impl Rk4Work {
    pub fn new(n: usize) -> Rk4Work {
        let z = || vec![0.0; n];
        Rk4Work {
            a: [z(), z(), z(), z()],
            vs: [z(), z(), z()],
            xs: z(),
            g: z(),
        }
    }
}

dispatch_simd! {
    /// One RK4 step of the grains in `span`; returns the energy the damped contacts dissipate
    /// in it (the rate integrated with the same weights: fourth order), 0 for conservative
    /// ones. Velocity-dependent forces see each stage's velocity. Compiled for the CPU's
    /// vector width (`dispatch_simd`): the contact loops vectorise and the double power
    /// law's `mul_add` is an instruction, not a library call (the same bits).
    pub fn step<C>(
        c: &C,
        x: &mut [f64],
        v: &mut [f64],
        w: &mut Rk4Work,
        span: Span,
        h: f64,
    ) -> f64 {
        let (lo, hi) = (span.lo, span.hi);
        let Rk4Work { a, vs, xs, g } = w;
        let [a1, a2, a3, a4] = a;
        let [v2, v3, v4] = vs;
        let hh = 0.5 * h;
        let p1 = accel_v(c, x, v, a1, g, span);
        for k in lo..hi {
            xs[k] = x[k] + hh * v[k];
            v2[k] = v[k] + hh * a1[k];
        }
        let p2 = accel_v(c, xs, v2, a2, g, span);
        for k in lo..hi {
            xs[k] = x[k] + hh * v2[k];
            v3[k] = v[k] + hh * a2[k];
        }
        let p3 = accel_v(c, xs, v3, a3, g, span);
        for k in lo..hi {
            xs[k] = x[k] + h * v3[k];
            v4[k] = v[k] + h * a3[k];
        }
        let p4 = accel_v(c, xs, v4, a4, g, span);
        let h6 = h / 6.0;
        for k in lo..hi {
            x[k] += h6 * (v[k] + 2.0 * v2[k] + 2.0 * v3[k] + v4[k]);
            v[k] += h6 * (a1[k] + 2.0 * a2[k] + 2.0 * a3[k] + a4[k]);
        }
        h6 * (p1 + 2.0 * p2 + 2.0 * p3 + p4)
    }
}
