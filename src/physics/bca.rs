//! Binary collision approximation (BCA) of a pulse in the O-ring chain: the pulse hops from
//! grain to grain by two-grain collisions, so its speed is one over the residence time of a
//! single collision (PHYSICS.md §2).
//!
//! For the pair (k, k+1) with z = x_k − x_{k+1}, relative speed v0 = 1 at z = δ and a load f:
//!
//! ```text
//! z'² = R(z) = 1 + (8/5)(δ^{5/2} − z^{5/2}) + (4B/7)(δ^7 − z^7) + 4f(z − δ),   t = ∫_δ^{z_m} dz/√R
//! ```
//!
//! **Variables.** Everything is written in y = z − δ and e = f − F(δ) (0 for precompression and
//! gravity), R̃(y) = 1 − (8/5) g(y) − (4B/7) h(y) + 4 e y with the Taylor remainders
//! g = (δ+y)^{5/2} − δ^{5/2} − (5/2)δ^{3/2}y and h = (δ+y)^7 − δ^7 − 7δ^6 y evaluated as sums
//! of non-negative terms (`differences`), so nothing cancels for any δ.
//!
//! **Bracket for z_m.** R̃'' = −4F'(δ+y) < 0: R̃ is concave, R̃(0) = 1 and R̃'(y) = 4(e − ΔF(y))
//! with ΔF(y) = F(δ+y) − F(δ) increasing without bound. So R̃ increases up to y* (ΔF(y*) = e,
//! y* = 0 when e ≤ 0), then decreases to −∞: there is exactly one root y_m > y*, with
//! R̃(y*) ≥ 1 > 0; doubling a step from y* reaches R̃ < 0 in finitely many steps. Newton
//! started at the right end of the bracket never leaves it (the tangent of a concave function
//! lies above it, so each iterate stays ≥ y_m) and decreases monotonically; it stops when a
//! step no longer decreases y, i.e. at full double precision. A bisection guard covers the
//! degenerate cases.
//!
//! **Quadrature.** Split at y_h = y_m/2. By concavity R̃ ≥ 1/2 on [0, y_h].
//! - Lower piece: z = (r + τ)², r = √δ, τ ∈ [0, √(δ+y_h) − r], dz = 2(r+τ)dτ. In τ the
//!   integrand is analytic even for δ = 0 (z^{5/2} = (r+τ)^5), which removes the branch point
//!   at z = 0 that would otherwise spoil Gauss–Legendre for δ = 0 or δ ≪ 1.
//! - Upper piece: y = y_m − s², s ∈ [0, √(y_m − y_h)], dy/√R̃ = 2 ds/√Q(s) with
//!   Q(s) = (R̃(y) − R̃(y_m))/s², written with divided differences (`g52_slope`, `h7_slope`)
//!   so that Q(0) = 4(F(z_m) − f) > 0 is reached without cancellation.
//!
//! The nearest singularities of both integrands (the other turning point, the roots of R̃ in
//! the complex plane, z = 0) sit at Bernstein parameter ρ ≈ 3.4 or more, so a 48-point rule on
//! each piece has truncation error ~ρ^{−96}: the result is limited by round-off (≈1e-15).

pub(crate) mod differences;
pub mod dissipative;
mod quadrature;
mod two_body;

use differences::{force_rise, g52, g52_slope, h7, h7_slope};
use serde::Serialize;
use thiserror::Error;

/// Contact force F(d) = d^{3/2} + b d^6 for d > 0, 0 otherwise (no tension).
pub fn contact_force(b: f64, d: f64) -> f64 {
    if d > 0.0 {
        let d3 = d * d * d;
        d * d.sqrt() + b * d3 * d3
    } else {
        0.0
    }
}

/// One two-grain collision of the BCA.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Residence {
    /// Residence time t = ∫_δ^{z_m} dz / z'.
    pub time: f64,
    /// Maximum compression z_m (root of the radicand).
    pub z_max: f64,
    /// Pulse speed 1/t, grains per unit time.
    pub speed: f64,
}

/// One grain of a gravity-loaded column in the BCA. Indexing is PHYSICS.md's: grain k = 1 is
/// struck (top); the contact below grain k carries the load k·g statically. In the 0-based
/// indexing of `ChainParams`, this is grain k − 1 (whose contact below carries (k−1+1)·g).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GravityGrain {
    /// k, 1-based.
    pub grain: usize,
    /// Static force on the contact below grain k: k·g.
    pub load: f64,
    /// Static overlap δ_k of that contact, F(δ_k) = k·g.
    pub delta: f64,
    /// Maximum compression of the collision (k, k+1) through that contact.
    pub z_max: f64,
    /// Residence time t_k of the pulse on grain k (collision k → k+1, load f = k·g).
    pub residence: f64,
    /// Arrival time of the pulse at grain k: Σ_{j<k} t_j (grain 1 is struck at t = 0).
    pub arrival: f64,
    /// Local speed 1/t_k, grains per unit time.
    pub speed: f64,
}

/// BCA of a vertical column under gravity.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GravityBca {
    pub b: f64,
    pub g: f64,
    /// Grains k = 1..=N in order.
    pub grains: Vec<GravityGrain>,
    /// Σ_k t_k: arrival time one grain past the last entry. (Grain N's entry treats its contact
    /// as a grain-grain collision; the wall itself is not modelled by the BCA.)
    pub total_time: f64,
}

/// Inputs the BCA cannot take.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum BcaError {
    #[error("b must be finite and >= 0, got {0}")]
    B(f64),
    #[error("delta must be finite and >= 0, got {0}")]
    Delta(f64),
    #[error("load/force must be finite and >= 0, got {0}")]
    Load(f64),
}

/// Validate (b, δ, f) before calling the functions below, which panic on bad input.
pub fn check(b: f64, delta: f64, f: f64) -> Result<(), BcaError> {
    if !(b.is_finite() && b >= 0.0) {
        return Err(BcaError::B(b));
    }
    if !(delta.is_finite() && delta >= 0.0) {
        return Err(BcaError::Delta(delta));
    }
    if !(f.is_finite() && f >= 0.0) {
        return Err(BcaError::Load(f));
    }
    Ok(())
}

fn assert_ok(b: f64, delta: f64, f: f64) {
    if let Err(e) = check(b, delta, f) {
        panic!("bca: {e}");
    }
}

/// Residence time of the pulse on one grain for overlap δ at the start of the collision and
/// load f (f = F(δ) for precompression; f = k g with F(δ_k) = k g under gravity). v0 = 1.
/// Panics unless `check(b, delta, f)` is Ok.
pub fn residence(b: f64, delta: f64, f: f64) -> Residence {
    assert_ok(b, delta, f);
    Collision::new(b, delta, f - contact_force(b, delta)).solve()
}

/// Sonic vacuum: δ = 0, f = 0.
pub fn sonic(b: f64) -> Residence {
    assert_ok(b, 0.0, 0.0);
    Collision::new(b, 0.0, 0.0).solve()
}

/// Constant precompression δ, held by f = F(δ) (exactly: the excess load is taken as 0).
pub fn precompressed(b: f64, delta: f64) -> Residence {
    assert_ok(b, delta, 0.0);
    Collision::new(b, delta, 0.0).solve()
}

/// Static overlap δ with F(δ) = load, to full double precision. F is increasing and convex,
/// so Newton from the right end of the bracket [0, min(load^{2/3}, (load/b)^{1/6})] (each
/// term alone reaches the load there) decreases monotonically onto the root.
pub fn static_overlap(b: f64, load: f64) -> f64 {
    assert_ok(b, 0.0, load);
    if load == 0.0 {
        return 0.0;
    }
    let mut hi = load.powf(2.0 / 3.0);
    if b > 0.0 {
        hi = hi.min((load / b).powf(1.0 / 6.0));
    }
    while contact_force(b, hi) < load {
        hi *= 1.0 + 4.0 * f64::EPSILON; // powf round-off only
    }
    let mut d = hi;
    for _ in 0..200 {
        let slope = 1.5 * d.sqrt() + 6.0 * b * d.powi(5);
        let next = d - (contact_force(b, d) - load) / slope;
        if next.is_nan() || next >= d || next <= 0.0 {
            break;
        }
        d = next;
    }
    d
}

/// BCA of a gravity column: grains k = 1..=grains, local δ_k, t_k, arrival times and speeds.
pub fn gravity(b: f64, g: f64, grains: usize) -> GravityBca {
    assert_ok(b, 0.0, g);
    let mut arrival = 0.0;
    let mut out = Vec::with_capacity(grains);
    for k in 1..=grains {
        let load = k as f64 * g;
        let delta = static_overlap(b, load);
        let res = residence(b, delta, load);
        out.push(GravityGrain {
            grain: k,
            load,
            delta,
            z_max: res.z_max,
            residence: res.time,
            arrival,
            speed: res.speed,
        });
        arrival += res.time;
    }
    GravityBca {
        b,
        g,
        grains: out,
        total_time: arrival,
    }
}

/// One collision in the variables y = z − δ, excess load e = f − F(δ).
struct Collision {
    b: f64,
    delta: f64,
    r: f64,
    excess: f64,
}

impl Collision {
    fn new(b: f64, delta: f64, excess: f64) -> Collision {
        Collision {
            b,
            delta,
            r: delta.sqrt(),
            excess,
        }
    }

    /// τ = √(δ+y) − √δ without cancellation.
    fn tau(&self, y: f64) -> f64 {
        y / ((self.delta + y).sqrt() + self.r)
    }

    /// R̃(y) from τ (y = τ(2r + τ)).
    fn radicand_tau(&self, tau: f64) -> f64 {
        let y = tau * (2.0 * self.r + tau);
        1.0 - 1.6 * g52(self.r, tau) - (4.0 * self.b / 7.0) * h7(self.delta, y)
            + 4.0 * self.excess * y
    }

    /// R̃'(y) = 4(e − ΔF(y)).
    fn slope(&self, y: f64) -> f64 {
        4.0 * (self.excess - force_rise(self.b, self.r, self.tau(y), y))
    }

    /// Q(s) = R̃(y_m − s²)/s² at y = y_m − s², cancellation-free.
    fn q(&self, y_m: f64, y: f64) -> f64 {
        let alpha = self.tau(y_m);
        let beta = self.tau(y);
        1.6 * g52_slope(self.r, alpha, beta) + (4.0 * self.b / 7.0) * h7_slope(self.delta, y_m, y)
            - 4.0 * self.excess
    }

    /// Left end of the root bracket: where R̃ stops increasing (y* ≥ 0).
    fn y_star(&self) -> f64 {
        if self.excess > 0.0 {
            let f = contact_force(self.b, self.delta) + self.excess;
            (static_overlap(self.b, f) - self.delta).max(0.0)
        } else {
            0.0
        }
    }

    /// The turning point y_m = z_m − δ.
    fn turning_point(&self) -> f64 {
        let r = |y: f64| self.radicand_tau(self.tau(y));
        let mut lo = self.y_star();
        // Scale of y_m: (8/5) y^{5/2} = 1, (4B/7) y^7 = 1, or 2F'(δ) y² = 1 (stiff, linear).
        let f1 = 1.5 * self.r + 6.0 * self.b * self.delta.powi(5);
        let mut step = 0.625f64.powf(0.4);
        if self.b > 0.0 {
            step = step.min((1.75 / self.b).powf(1.0 / 7.0));
        }
        if f1 > 0.0 {
            step = step.min((0.5 / f1).sqrt());
        }
        let mut hi = lo + step;
        while r(hi) >= 0.0 {
            lo = hi;
            step *= 2.0;
            hi = lo + step;
        }
        // Newton from the right end: for a concave decreasing radicand every iterate stays
        // ≥ y_m and the sequence decreases; it ends when rounding stops the decrease.
        let mut y = hi;
        for _ in 0..1000 {
            let val = r(y);
            if val >= 0.0 {
                return y;
            }
            let next = y - val / self.slope(y);
            if next.is_nan() || next >= y {
                return y;
            }
            if next <= lo {
                break; // cannot happen in exact arithmetic; fall back to bisection
            }
            y = next;
        }
        let mut hi = y;
        while hi - lo > f64::EPSILON * hi {
            let mid = 0.5 * (lo + hi);
            if r(mid) >= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    fn solve(&self) -> Residence {
        let y_m = self.turning_point();
        let y_h = 0.5 * y_m;
        let rule = quadrature::rule();
        let t_len = self.tau(y_h);
        let lower = rule.integrate(t_len, |tau| {
            2.0 * (self.r + tau) / self.radicand_tau(tau).sqrt()
        });
        let s_len = (y_m - y_h).sqrt();
        let upper = rule.integrate(s_len, |s| 2.0 / self.q(y_m, y_m - s * s).sqrt());
        let time = lower + upper;
        Residence {
            time,
            z_max: self.delta + y_m,
            speed: 1.0 / time,
        }
    }
}
