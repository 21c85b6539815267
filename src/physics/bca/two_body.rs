//! A two-component ODE y' = f(y) (the two-body collisions of the dissipative BCA) stepped
//! with the Dormand–Prince 8(5,3) pair of the chain's DOP853 (same tableau, same error
//! norm: the maximum over components) until an event, located by regula falsi on the length
//! of the last step. Eighth order and adaptive: the steps shrink by themselves where the
//! right-hand side is not smooth (a Hertz contact's F ∝ t^{3/2} at first touch) and stay
//! long elsewhere.

use crate::physics::integrate::dop853::tableau::{A, B, BHH, E5, STAGES};

pub type Y = (f64, f64);

/// The tolerance: |err_i| ≤ tol·(scale_i + max(|y_i|, |y_new_i|)).
#[derive(Clone, Copy, Debug)]
pub struct Tol {
    pub tol: f64,
    pub scale: Y,
}

/// One DOP853 step of length h: the new state and the scaled error (≤ 1: acceptable).
#[allow(clippy::needless_range_loop)] // stage index i selects A[i] and k[i] together
pub fn step(f: &dyn Fn(Y) -> Y, y: Y, h: f64, tol: Tol) -> (Y, f64) {
    let mut k = [(0.0, 0.0); STAGES];
    k[0] = f(y);
    for i in 1..STAGES {
        let (mut a, mut b) = y;
        for &(j, aij) in A[i] {
            a += h * aij * k[j].0;
            b += h * aij * k[j].1;
        }
        k[i] = f((a, b));
    }
    let (mut n0, mut n1) = y;
    for j in 0..STAGES {
        n0 += h * B[j] * k[j].0;
        n1 += h * B[j] * k[j].1;
    }
    let mut e5m = 0.0f64;
    let mut e3m = 0.0f64;
    for (c, (y0, yn, s)) in [(y.0, n0, tol.scale.0), (y.1, n1, tol.scale.1)]
        .into_iter()
        .enumerate()
    {
        let comp = |kj: &Y| if c == 0 { kj.0 } else { kj.1 };
        let (mut e5, mut e3) = (0.0, 0.0);
        for j in 0..STAGES {
            e5 += E5[j] * comp(&k[j]);
            e3 += B[j] * comp(&k[j]);
        }
        for &(j, b) in &BHH {
            e3 -= b * comp(&k[j]);
        }
        let sc = tol.tol * (s + y0.abs().max(yn.abs()));
        e5m = e5m.max((e5 / sc).abs());
        e3m = e3m.max((e3 / sc).abs());
    }
    let err = if e5m == 0.0 && e3m == 0.0 {
        0.0
    } else {
        let e5s = e5m * e5m;
        h.abs() * e5s / (e5s + 0.01 * e3m * e3m).sqrt()
    };
    ((n0, n1), err)
}

/// Steps from `y` at `t` (first step `h`) until the event function `ev` (continuous,
/// positive at the start) is ≤ 0; returns the time and state at the event and the step size
/// reached. Within the last step the event is located on the step's length by the Illinois
/// variant of regula falsi (superlinear; a bisection whenever it stalls) to a few ulps.
pub fn until(
    f: &dyn Fn(Y) -> Y,
    mut y: Y,
    mut t: f64,
    mut h: f64,
    tol: Tol,
    ev: &dyn Fn(Y) -> f64,
) -> (f64, Y, f64) {
    let mut rejected = false;
    // A collision takes a few hundred steps; the cap only guards against NaN input.
    for _ in 0..100_000 {
        let (next, err) = step(f, y, h, tol);
        if err > 1.0 && err.is_finite() {
            h *= factor(err).min(1.0);
            rejected = true;
            continue;
        }
        let e_hi = ev(next);
        if e_hi <= 0.0 {
            let hi = locate(&|m| ev(step(f, y, m, tol).0), h, ev(y), e_hi);
            return (t + hi, step(f, y, hi, tol).0, h);
        }
        y = next;
        t += h;
        h *= if rejected {
            factor(err).min(1.0)
        } else {
            factor(err)
        };
        rejected = false;
    }
    (t, y, h)
}

/// The smallest m in (0, h] found with g(m) ≤ 0, given g(0) = g0 > 0 ≥ g(h) = gh.
fn locate(g: &dyn Fn(f64) -> f64, h: f64, g0: f64, gh: f64) -> f64 {
    let (mut lo, mut hi, mut glo, mut ghi) = (0.0, h, g0, gh);
    let mut side = 0i8;
    for _ in 0..200 {
        if hi - lo <= 4.0 * f64::EPSILON * h {
            break;
        }
        let mut m = (lo * ghi - hi * glo) / (ghi - glo);
        if !(m > lo && m < hi) {
            m = 0.5 * (lo + hi);
        }
        let gm = g(m);
        if gm <= 0.0 {
            (hi, ghi) = (m, gm);
            if side == -1 {
                glo *= 0.5;
            }
            side = -1;
        } else {
            (lo, glo) = (m, gm);
            if side == 1 {
                ghi *= 0.5;
            }
            side = 1;
        }
        if gm == 0.0 {
            break;
        }
    }
    hi
}

/// Hairer's step factor (safety 0.9, limits 0.2..10).
fn factor(err: f64) -> f64 {
    if err == 0.0 {
        10.0
    } else {
        (0.9 * err.powf(-1.0 / 8.0)).clamp(0.2, 10.0)
    }
}
