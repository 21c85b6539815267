//! Cancellation-free differences of the O-ring potential terms, so the BCA radicand keeps full
//! relative precision both near the static overlap δ and near the turning point z_m.
//!
//! Notation: δ = r², a turning point a = δ + A = p², a point w = δ + W = q² (A, W ≥ 0),
//! α = p − r, β = q − r. Every function below is a sum of non-negative terms.

/// Binomial coefficients C(n, j) for n ≤ 7.
const BINOM: [[f64; 8]; 8] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 3.0, 3.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 4.0, 6.0, 4.0, 1.0, 0.0, 0.0, 0.0],
    [1.0, 5.0, 10.0, 10.0, 5.0, 1.0, 0.0, 0.0],
    [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0, 0.0],
    [1.0, 7.0, 21.0, 35.0, 35.0, 21.0, 7.0, 1.0],
];

/// Tail of the binomial expansion: Σ_{j=from}^{n} C(n,j) r^{n−j} x^j, i.e. (r+x)^n minus its
/// Taylor polynomial of degree from−1 in x. Non-negative for r, x ≥ 0. Requires n ≤ 7.
pub fn binom_tail(r: f64, x: f64, n: usize, from: usize) -> f64 {
    (from..=n)
        .map(|j| BINOM[n][j] * r.powi((n - j) as i32) * x.powi(j as i32))
        .sum()
}

/// The 5/2 term: (δ+y)^{5/2} − δ^{5/2} − (5/2) δ^{3/2} y with y = τ(2r + τ), √(δ+y) = r + τ:
/// = τ² (p³ + 2 r p² + 3 r² p + (3/2) r³), p = r + τ.
pub fn g52(r: f64, tau: f64) -> f64 {
    let p = r + tau;
    tau * tau * (((p + 2.0 * r) * p + 3.0 * r * r) * p + 1.5 * r * r * r)
}

/// The 7 term: (δ+y)^7 − δ^7 − 7 δ^6 y.
pub fn h7(delta: f64, y: f64) -> f64 {
    binom_tail(delta, y, 7, 2)
}

/// F(δ+y) − F(δ) for F(d) = d^{3/2} + b d^6, with √(δ+y) = r + τ.
pub fn force_rise(b: f64, r: f64, tau: f64, y: f64) -> f64 {
    let p = r + tau;
    tau * (p * p + p * r + r * r) + b * binom_tail(r * r, y, 6, 1)
}

/// [g52(y_a) − g52(y_w)] / (a − w) = (p⁵ − q⁵)/(p² − q²) − (5/2) r³, written as
/// [(15/2) r³ (α+β) + Σ_{i=0}^{4} ((r+α)^i (r+β)^{4−i} − r⁴ − r³(iα + (4−i)β))] / (p + q),
/// each bracket being u₁(v₁+v₂) + u₂ v + r^i v₂ with u = r^i + u₁ + u₂ (linear, higher parts).
pub fn g52_slope(r: f64, alpha: f64, beta: f64) -> f64 {
    let mut num = 7.5 * r * r * r * (alpha + beta);
    for i in 0..=4usize {
        let k = 4 - i;
        let u1 = if i >= 1 {
            i as f64 * r.powi(i as i32 - 1) * alpha
        } else {
            0.0
        };
        let u2 = binom_tail(r, alpha, i, 2);
        let v1 = if k >= 1 {
            k as f64 * r.powi(k as i32 - 1) * beta
        } else {
            0.0
        };
        let v2 = binom_tail(r, beta, k, 2);
        let v = r.powi(k as i32) + v1 + v2;
        num += u1 * (v1 + v2) + u2 * v + r.powi(i as i32) * v2;
    }
    num / ((r + alpha) + (r + beta))
}

/// [h7(A) − h7(W)] / (A − W) = Σ_{i=0}^{6} a^i w^{6−i} − 7 δ⁶
/// = Σ_i [((δ+A)^i − δ^i) w^{6−i} + δ^i ((δ+W)^{6−i} − δ^{6−i})].
pub fn h7_slope(delta: f64, a_gap: f64, w_gap: f64) -> f64 {
    let w = delta + w_gap;
    (0..=6usize)
        .map(|i| {
            binom_tail(delta, a_gap, i, 1) * w.powi((6 - i) as i32)
                + delta.powi(i as i32) * binom_tail(delta, w_gap, 6 - i, 1)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms_match_naive_away_from_cancellation() {
        let (delta, y_a, y_w) = (0.3_f64, 0.9_f64, 0.4_f64);
        let r = delta.sqrt();
        let tau = |y: f64| (delta + y).sqrt() - r;
        let naive_g = |y: f64| (delta + y).powf(2.5) - delta.powf(2.5) - 2.5 * delta.powf(1.5) * y;
        let naive_h = |y: f64| (delta + y).powi(7) - delta.powi(7) - 7.0 * delta.powi(6) * y;
        assert!((g52(r, tau(y_a)) / naive_g(y_a) - 1.0).abs() < 1e-13);
        assert!((h7(delta, y_a) / naive_h(y_a) - 1.0).abs() < 1e-13);
        let sg = (naive_g(y_a) - naive_g(y_w)) / (y_a - y_w);
        let got = g52_slope(r, tau(y_a), tau(y_w));
        assert!((got / sg - 1.0).abs() < 1e-12, "{got} {sg}");
        let sh = (naive_h(y_a) - naive_h(y_w)) / (y_a - y_w);
        assert!((h7_slope(delta, y_a, y_w) / sh - 1.0).abs() < 1e-12);
        let fr = (delta + y_a).powf(1.5) + 2.0 * (delta + y_a).powi(6)
            - delta.powf(1.5)
            - 2.0 * delta.powi(6);
        assert!((force_rise(2.0, r, tau(y_a), y_a) / fr - 1.0).abs() < 1e-13);
    }
}
