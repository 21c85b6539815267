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

/// Grains either side of an island's end grain that [`end_stages`] steps with it: the end
/// grain's fourth-stage position needs its second-stage acceleration, which needs its
/// neighbours' second-stage velocities (damped contacts), which need their first-stage
/// accelerations: grains within 2. A window edge inside the island (its force cut) first
/// changes the edge grain's second-stage velocity, 3 grains from the end grain.
const REACH: usize = 3;

/// The displacements grain `k`, an end of the island `span`, takes at the four force
/// evaluations of the next [`step`] of `span`, bit for bit as [`step`] computes them, given
/// that its contact with the grain beyond the island's end carries no force in them (which
/// the caller checks stage by stage: the stages before the first forceful one are exact).
/// O(1): only the grains within [`REACH`] of `k` are stepped.
pub fn end_stages<C: super::Contacts>(
    c: &C,
    x: &[f64],
    v: &[f64],
    k: usize,
    span: Span,
    h: f64,
) -> [f64; 4] {
    let lo = span.lo.max(k.saturating_sub(REACH));
    let hi = span.hi.min(k + REACH + 1);
    let m = hi - lo;
    let i = k - lo;
    // The window as a span: the island's right force where the two end together (the chain's
    // end or a grain at rest), none at a cut inside the island (far enough away).
    let win = Span {
        lo,
        hi,
        n: if hi == span.hi { span.n } else { usize::MAX },
    };
    let accel = |u: &[f64], w: &[f64], a: &mut [f64]| {
        let mut g = [0.0; 2 * REACH + 1];
        super::accel_slices(c, u, w, &mut a[..m], &mut g, lo, win);
    };
    let (x, v) = (&x[lo..hi], &v[lo..hi]);
    let hh = 0.5 * h;
    let mut a = [0.0; 2 * REACH + 1];
    let (mut xs, mut vs) = ([0.0; 2 * REACH + 1], [0.0; 2 * REACH + 1]);
    let mut out = [x[i], 0.0, 0.0, 0.0];
    accel(x, v, &mut a);
    for j in 0..m {
        xs[j] = x[j] + hh * v[j];
        vs[j] = v[j] + hh * a[j];
    }
    out[1] = xs[i];
    accel(&xs[..m], &vs[..m], &mut a);
    // Stage 3's position needs stage 2's velocity, stage 4's needs stage 3's.
    out[2] = x[i] + hh * vs[i];
    out[3] = x[i] + h * (v[i] + hh * a[i]);
    out
}
