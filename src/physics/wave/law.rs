//! The contact law written about the far-field overlap δ, cancellation-free: the strain is
//! r = δ + u, and the solver needs G(u) = F(δ+u) − F(δ), its nonlinear part
//! N(u) = G(u) − F'(δ) u and the potential W(u) = V(δ+u) − V(δ) − F(δ) u, all of which are
//! small differences of large numbers when u ≪ δ. With √(δ+u) = r + τ:
//! N = τ²(p + r/2) + B̃ [(δ+u)^6 − δ^6 − 6δ^5 u], p = r + τ, a sum of non-negative terms.

use crate::physics::bca::differences::{binom_tail, g52, h7};

#[derive(Clone, Copy, Debug)]
pub struct Law {
    /// Weight of the 3/2 power: 1 for the O-ring law; 0 leaves the d^6 term alone (tests of
    /// the pure-power scaling).
    pub hertz: f64,
    pub b: f64,
    pub delta: f64,
    r: f64,
    /// F(δ) and F'(δ) = c0².
    pub f0: f64,
    pub c02: f64,
    /// F''(δ) (infinite at δ = 0 for the 3/2 power).
    pub f2: f64,
}

impl Law {
    pub fn new(b: f64, delta: f64) -> Law {
        Law::weighted(1.0, b, delta)
    }

    /// F(d) = hertz·d^{3/2} + b d^6.
    pub fn weighted(hertz: f64, b: f64, delta: f64) -> Law {
        let r = delta.sqrt();
        let f2 = if hertz == 0.0 {
            30.0 * b * delta.powi(4)
        } else {
            hertz * 0.75 / r + 30.0 * b * delta.powi(4)
        };
        Law {
            hertz,
            b,
            delta,
            r,
            f0: hertz * delta * r + b * delta.powi(6),
            c02: hertz * 1.5 * r + 6.0 * b * delta.powi(5),
            f2,
        }
    }

    fn tau(&self, u: f64) -> f64 {
        u / ((self.delta + u).sqrt() + self.r)
    }

    /// N(u) = F(δ+u) − F(δ) − F'(δ) u (contact open for δ + u ≤ 0: F = 0 there).
    pub fn nonlinear(&self, u: f64) -> f64 {
        if self.delta + u <= 0.0 {
            return -self.f0 - self.c02 * u;
        }
        let t = self.tau(u);
        self.hertz * t * t * (self.r + t + 0.5 * self.r) + self.b * binom_tail(self.delta, u, 6, 2)
    }

    /// G(u) = F(δ+u) − F(δ).
    pub fn rise(&self, u: f64) -> f64 {
        self.nonlinear(u) + self.c02 * u
    }

    /// W(u) = V(δ+u) − V(δ) − F(δ) u, V(d) = (2/5) d^{5/2} + (B̃/7) d^7.
    pub fn potential(&self, u: f64) -> f64 {
        if self.delta + u <= 0.0 {
            let v0 = self.hertz * 0.4 * self.delta.powf(2.5) + self.b / 7.0 * self.delta.powi(7);
            return -v0 - self.f0 * u;
        }
        self.hertz * 0.4 * g52(self.r, self.tau(u)) + self.b / 7.0 * h7(self.delta, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms_match_the_naive_law() {
        let f = |b: f64, d: f64| d.powf(1.5) + b * d.powi(6);
        let v = |b: f64, d: f64| 0.4 * d.powf(2.5) + b / 7.0 * d.powi(7);
        for &(b, delta, u) in &[
            (0.0, 0.0, 0.7),
            (4.0, 0.0, 0.3),
            (4.0, 0.2, 0.5),
            (1e-5, 3.0, 0.9),
        ] {
            let l = Law::new(b, delta);
            let g = f(b, delta + u) - f(b, delta);
            assert!((l.rise(u) / g - 1.0).abs() < 1e-12);
            let n = g - l.c02 * u;
            assert!((l.nonlinear(u) / n - 1.0).abs() < 1e-10, "{b} {delta} {u}");
            let w = v(b, delta + u) - v(b, delta) - f(b, delta) * u;
            assert!((l.potential(u) / w - 1.0).abs() < 1e-10);
        }
    }
}
