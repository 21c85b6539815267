//! Gear's start for damped chains: the scaled higher derivatives r2..r5 of every grain and
//! e1..e5 of the dissipated energy at t = 0, from a short accurate trajectory (RK4 micro
//! steps), so the predictor-corrector starts on the solution's own Taylor polynomial.
//!
//! Velocity-dependent forces have no closed-form jerk worth writing per law and loading, so
//! the derivatives come from the trajectory: the accelerations a(t) and the dissipation rate
//! P(t) at t = i·dt, i = 0..4 (RK4 with `SUB` steps per dt, error ~ (dt/SUB)^4 · dt),
//! interpolated by the quartic through the five points. Its coefficients in powers of
//! (t/dt) are c_m = y^{(m)}(0) dt^m/m! to O(dt^5), so
//! r_{m+2} = a^{(m)} dt^{m+2}/(m+2)! = c_m dt²/((m+1)(m+2)) and
//! e_{m+1} = P^{(m)} dt^{m+1}/(m+1)! = c_m dt/(m+1).
//! (Conservative chains keep the engine's start, zero r3..r5: the golden recordings.)

use crate::physics::integrate::rk4::{self, Rk4Work};
use crate::physics::integrate::{Contacts, Span, accel_v};

/// RK4 micro steps per dt.
const SUB: usize = 16;

/// Inverse of the Vandermonde matrix of the nodes 0..4: c_m = Σ_i INV[m][i] y(i·dt).
const INV: [[f64; 5]; 5] = [
    [1.0, 0.0, 0.0, 0.0, 0.0],
    [-25.0 / 12.0, 4.0, -3.0, 4.0 / 3.0, -1.0 / 4.0],
    [
        35.0 / 24.0,
        -13.0 / 3.0,
        19.0 / 4.0,
        -7.0 / 3.0,
        11.0 / 24.0,
    ],
    [-5.0 / 12.0, 3.0 / 2.0, -2.0, 7.0 / 6.0, -1.0 / 4.0],
    [1.0 / 24.0, -1.0 / 6.0, 1.0 / 4.0, -1.0 / 6.0, 1.0 / 24.0],
];

/// The start of a damped Gear run: per grain of the span (indexed from `span.lo`)
/// [r2, r3, r4, r5], and e[1..6] of the dissipated energy.
pub(crate) struct Start {
    pub r: Vec<[f64; 4]>,
    pub e: [f64; 5],
}

/// [`Start`] from displacements `u` and velocities `v` (all grains) at t = 0, step `dt`.
pub(crate) fn damped_start<C: Contacts>(c: &C, u: &[f64], v: &[f64], span: Span, dt: f64) -> Start {
    let (n, lo, hi) = (span.n, span.lo, span.hi);
    let m = hi.saturating_sub(lo);
    let (mut x, mut w) = (u.to_vec(), v.to_vec());
    let mut work = Rk4Work::new(n);
    let (mut a, mut g) = (vec![0.0; n], vec![0.0; n]);
    let mut ys = vec![[0.0f64; 5]; m];
    let mut ps = [0.0f64; 5];
    let h = dt / SUB as f64;
    for i in 0..5 {
        if i > 0 {
            for _ in 0..SUB {
                rk4::step(c, &mut x, &mut w, &mut work, span, h);
            }
        }
        ps[i] = accel_v(c, &x, &w, &mut a, &mut g, span);
        for (y, ak) in ys.iter_mut().zip(&a[lo..hi]) {
            y[i] = *ak;
        }
    }
    let coef = |y: &[f64; 5], m: usize| -> f64 { (0..5).map(|i| INV[m][i] * y[i]).sum() };
    let r = ys
        .iter()
        .map(|y| std::array::from_fn(|k| coef(y, k) * dt * dt / ((k + 1) * (k + 2)) as f64))
        .collect();
    let e = std::array::from_fn(|k| coef(&ps, k) * dt / (k + 1) as f64);
    Start { r, e }
}

/// The motion is smooth at t = 0: no contact of the span is closing right then (overlap at
/// or below the floor, grains approaching). Only open-when-free (sonic vacuum) contacts can
/// be; a kicked sonic vacuum's first contact always is: its force jumps from 0 to the right
/// limit γ g ḋ (and d^{3/2} is not analytic at d = 0), so the trajectory has no Taylor
/// polynomial there and a fitted start is worse than Gear's plain one (zero r3..r5).
pub(crate) fn smooth_at_start<C: Contacts>(c: &C, u: &[f64], v: &[f64], span: Span) -> bool {
    if !c.free_when_open() {
        return true;
    }
    let (lo, hi, fl) = (span.lo, span.hi, c.floor());
    let closing = |d: f64, w: f64| d <= fl && w > 0.0;
    let inner = (lo..hi.saturating_sub(1)).any(|j| closing(u[j] - u[j + 1], v[j] - v[j + 1]));
    let wall = hi == span.n && hi > lo && c.end(u[hi - 1]) == 0.0 && closing(u[hi - 1], v[hi - 1]);
    !(inner || wall)
}
