//! Dormand–Prince 8(5,3), the explicit embedded Runge–Kutta pair of Hairer's DOP853, for
//! (x, v)' = (v, a(x)) with step-size control. One difference from Hairer and scipy: the
//! error norm is the maximum over components instead of the root mean square, so grains at
//! rest (error exactly 0) do not dilute it — the tolerance means the same for any N, and an
//! active-region run chooses exactly the steps of the full run.

pub mod tableau;

use super::{Contacts, Span, accel_v, dispatch_simd};
use tableau::{A, B, BHH, E5, STAGES};

/// Stage storage for the whole chain; `ka[0]` holds a(x) of the current state (FSAL).
#[derive(Clone, Debug)]
pub struct DopWork {
    pub kv: Vec<Vec<f64>>,
    pub ka: Vec<Vec<f64>>,
    xs: Vec<f64>,
    xn: Vec<f64>,
    vn: Vec<f64>,
    g: Vec<f64>,
    /// Dissipation rate at each stage (damped contacts; 0 otherwise), `pw[0]` FSAL.
    pub pw: [f64; STAGES],
    /// Energy dissipated over the last attempted step: h Σ b_j pw_j (eighth order).
    pub de: f64,
    /// Energy dissipated before the step (set by the caller; damped contacts only): the
    /// scale of the dissipated energy's own error in the step control.
    pub e_dis: f64,
}

impl DopWork {
    pub fn new(n: usize) -> DopWork {
        let z = || vec![0.0; n];
        DopWork {
            kv: (0..STAGES).map(|_| z()).collect(),
            ka: (0..STAGES).map(|_| z()).collect(),
            xs: z(),
            xn: z(),
            vn: z(),
            g: z(),
            pw: [0.0; STAGES],
            de: 0.0,
            e_dis: 0.0,
        }
    }
}

/// Error tolerances: |err_i| ≤ atol + rtol·max(|y_i|, |y_new_i|).
#[derive(Clone, Copy, Debug)]
pub struct Tol {
    pub rtol: f64,
    pub atol: f64,
}

/// a(x) into `w.ka[0]`: needed once at the start and after every accepted step.
/// a(x) into `w.ka[0]` for contacts whose forces do not depend on velocities (damped
/// ones: [`init_v`]).
pub fn init<C: Contacts>(c: &C, x: &[f64], w: &mut DopWork, span: Span) {
    crate::physics::integrate::accel(c, x, &mut w.ka[0], &mut w.g, span);
}

dispatch_simd! {
    /// a(x, v) and the dissipation rate into `w.ka[0]`, `w.pw[0]`.
    pub fn init_v<C>(c: &C, x: &[f64], v: &[f64], w: &mut DopWork, span: Span) {
        w.pw[0] = accel_v(c, x, v, &mut w.ka[0], &mut w.g, span);
    }
}

dispatch_simd! {
    /// Tries a step of size h; returns the scaled error (≤ 1 means acceptable). `tol = None`
    /// skips the estimate (fixed-step use, for convergence tests) and returns 0. Compiled for
    /// the CPU's vector width (`dispatch_simd`; the same bits).
    // stage index i selects A[i], kv[i], ka[i] together
    #[allow(clippy::needless_range_loop)]
    pub fn attempt<C>(
        c: &C,
        x: &[f64],
        v: &[f64],
        w: &mut DopWork,
        span: Span,
        h: f64,
        tol: Option<Tol>,
    ) -> f64 {
        let (lo, hi) = (span.lo, span.hi);
        let DopWork {
            kv,
            ka,
            xs,
            xn,
            vn,
            g,
            pw,
            de,
            e_dis,
        } = w;
        kv[0][lo..hi].copy_from_slice(&v[lo..hi]);
        for i in 1..STAGES {
            xs[lo..hi].copy_from_slice(&x[lo..hi]);
            let (done, rest) = kv.split_at_mut(i);
            let vi = &mut rest[0];
            vi[lo..hi].copy_from_slice(&v[lo..hi]);
            for &(j, aij) in A[i] {
                let ha = h * aij;
                let (kvj, kaj) = (&done[j][lo..hi], &ka[j][lo..hi]);
                for (s, &d) in xs[lo..hi].iter_mut().zip(kvj) {
                    *s += ha * d;
                }
                for (s, &d) in vi[lo..hi].iter_mut().zip(kaj) {
                    *s += ha * d;
                }
            }
            let (_, ka_rest) = ka.split_at_mut(i);
            pw[i] = accel_v(c, xs, &kv[i], &mut ka_rest[0], g, span);
        }
        xn[lo..hi].copy_from_slice(&x[lo..hi]);
        vn[lo..hi].copy_from_slice(&v[lo..hi]);
        for j in 0..STAGES {
            if B[j] == 0.0 {
                continue;
            }
            let hb = h * B[j];
            for (s, &d) in xn[lo..hi].iter_mut().zip(&kv[j][lo..hi]) {
                *s += hb * d;
            }
            for (s, &d) in vn[lo..hi].iter_mut().zip(&ka[j][lo..hi]) {
                *s += hb * d;
            }
        }
        if C::DAMPED {
            *de = h * (0..STAGES).map(|j| B[j] * pw[j]).sum::<f64>();
        }
        let Some(tol) = tol else { return 0.0 };
        let (mut e5m, mut e3m) = (0.0f64, 0.0f64);
        for k in lo..hi {
            for (y, yn, kk) in [(x[k], xn[k], &*kv), (v[k], vn[k], &*ka)] {
                let (mut e5, mut e3) = (0.0, 0.0);
                for j in 0..STAGES {
                    let kj = kk[j][k];
                    e5 += E5[j] * kj;
                    e3 += B[j] * kj;
                }
                for &(j, b) in &BHH {
                    e3 -= b * kk[j][k];
                }
                let sc = tol.atol + tol.rtol * y.abs().max(yn.abs());
                e5m = e5m.max((e5 / sc).abs());
                e3m = e3m.max((e3 / sc).abs());
            }
        }
        if C::DAMPED {
            // The dissipated energy is a component of the system, E_dis' = P(x, v): its error
            // counts as the others' do, on the scale of E_dis plus the span's kinetic energy (so
            // that it is relative to the energy at stake even before anything was dissipated).
            // The rate has kinks (clipping, the viscous force's jump at closing) that x and v
            // hardly show; this is what makes the step resolve them.
            let ke = 0.5 * v[lo..hi].iter().map(|x| x * x).sum::<f64>();
            let (mut e5, mut e3) = (0.0, 0.0);
            for j in 0..STAGES {
                e5 += E5[j] * pw[j];
                e3 += B[j] * pw[j];
            }
            for &(j, b) in &BHH {
                e3 -= b * pw[j];
            }
            let sc = tol.atol + tol.rtol * (e_dis.abs().max((*e_dis + *de).abs()) + ke);
            e5m = e5m.max((e5 / sc).abs());
            e3m = e3m.max((e3 / sc).abs());
        }
        if e5m == 0.0 && e3m == 0.0 {
            return 0.0;
        }
        let e5s = e5m * e5m;
        h.abs() * e5s / (e5s + 0.01 * e3m * e3m).sqrt()
    }
}

/// Makes the attempted step the current state and refreshes the FSAL acceleration.
pub fn accept<C: Contacts>(c: &C, x: &mut [f64], v: &mut [f64], w: &mut DopWork, span: Span) {
    let (lo, hi) = (span.lo, span.hi);
    x[lo..hi].copy_from_slice(&w.xn[lo..hi]);
    v[lo..hi].copy_from_slice(&w.vn[lo..hi]);
    init_v(c, x, v, w, span);
}

/// Step-size factor after an error estimate `err` (Hairer's safety 0.9, limits 0.2..10;
/// after a rejection it never grows).
pub fn factor(err: f64, rejected: bool) -> f64 {
    let f = if err == 0.0 {
        10.0
    } else {
        0.9 * err.powf(-1.0 / 8.0)
    };
    let f = if f.is_nan() { 0.2 } else { f.clamp(0.2, 10.0) };
    if rejected { f.min(1.0) } else { f }
}
