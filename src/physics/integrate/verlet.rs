//! Velocity Verlet (kick–drift–force–kick) as one fused cache-blocked sweep, like Gear's:
//! half kick + drift a block, forces from the new positions, second half kick lagging a grain.
//! Symplectic and time-reversible; second order. Products are fused (`mul_add`, see gear6).
//!
//! With velocity-dependent (damped) forces the new acceleration needs the new velocity,
//! which needs the new acceleration: the damped sweep evaluates the forces at x_{n+1} and
//! the predicted velocity v* = v_n + dt·a_n (= v_{n+1/2} + dt/2·a_n), then kicks with them:
//! an explicit velocity Verlet, still second order (v* is off by O(dt²), the force by
//! O(γ dt²), the velocity by O(γ dt³) a step), no longer symplectic. The dissipation rate at
//! (x_{n+1}, v*) is returned for the caller's trapezoidal rule (second order as well).

use super::{BLOCK, Span, dispatch_simd};

/// Where grain `k` will be after this step's drift (same arithmetic as the sweep).
#[inline]
pub fn predicted_position(x: &[f64], v: &[f64], a: &[f64], k: usize, dt: f64) -> f64 {
    dt.mul_add((0.5 * dt).mul_add(a[k], v[k]), x[k])
}

#[inline(always)]
fn sweep<C: super::Contacts>(
    c: &C,
    x: &mut [f64],
    v: &mut [f64],
    acc: &mut [f64],
    span: Span,
    dt: f64,
    power: &mut f64,
) {
    let (lo, hi) = (span.lo, span.hi);
    if hi <= lo {
        return;
    }
    let hdt = 0.5 * dt;
    let mut fb = [0.0f64; BLOCK + 2];
    let mut carry = 0.0;
    let mut st = lo;
    while st < hi {
        let en = (st + BLOCK).min(hi);
        let c0 = if st > lo { st - 1 } else { lo };
        let nc = en - 1 - c0;
        {
            let (px, pv, pa) = (&mut x[st..en], &mut v[st..en], &acc[st..en]);
            for k in 0..en - st {
                let vh = hdt.mul_add(pa[k], pv[k]);
                pv[k] = vh;
                px[k] = dt.mul_add(vh, px[k]);
            }
        }
        fb[0] = carry;
        if C::DAMPED {
            // The predicted velocities v* = v_{n+1/2} + dt/2·a_n of grains c0..en (none of
            // them kicked yet: the kick below lags the forces by one grain), made in the kernel.
            let (vb, ab) = (&v[c0..en], &acc[c0..en]);
            *power += c.block_va(&mut fb[1..1 + nc], &x[c0..en], vb, ab, hdt, c0);
        } else {
            c.block(&mut fb[1..1 + nc], &x[c0..en], c0);
        }
        {
            let f = &fb[..nc + 1];
            let (qv, qa) = (&mut v[c0..c0 + nc], &mut acc[c0..c0 + nc]);
            for j in 0..nc {
                let a = f[j] - f[j + 1];
                qa[j] = a;
                qv[j] = hdt.mul_add(a, qv[j]);
            }
        }
        if nc > 0 {
            carry = fb[nc];
        }
        st = en;
    }
    let k = hi - 1;
    let right = if C::DAMPED {
        let (f, p) = span.right_force_v(c, x[k], hdt.mul_add(acc[k], v[k]));
        *power += p;
        f
    } else {
        span.right_force(c, x[k])
    };
    let a = carry - right;
    acc[k] = a;
    v[k] = hdt.mul_add(a, v[k]);
}

dispatch_simd! {
    /// One step of the grains in `span`; `acc` holds a(x) of the current positions.
    pub fn step<C>(c: &C, x: &mut [f64], v: &mut [f64], acc: &mut [f64], span: Span, dt: f64) {
        let mut p = 0.0;
        sweep(c, x, v, acc, span, dt, &mut p);
    }
}

dispatch_simd! {
    /// [`step`] for damped contacts (the explicit velocity Verlet of the module docs):
    /// `power` gains the dissipation rate at the new positions and predicted velocities.
    pub fn step_damped<C>(
        c: &C,
        x: &mut [f64],
        v: &mut [f64],
        acc: &mut [f64],
        span: Span,
        dt: f64,
        power: &mut f64,
    ) {
        sweep(c, x, v, acc, span, dt, power);
    }
}
