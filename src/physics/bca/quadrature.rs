//! Gauss–Legendre nodes and weights for the BCA residence-time integrals, computed once by
//! Newton iteration on the Legendre recurrence (no tables to mistype).

use std::sync::OnceLock;

/// Points of the rule used on each of the two smooth pieces of the residence integral.
/// Both pieces have their nearest singularity at Bernstein-ellipse parameter ρ ≳ 3, so the
/// error ~ ρ^{−2n} is far below round-off for n = 48 (see the module docs of `bca`).
pub const POINTS: usize = 48;

/// A Gauss–Legendre rule on [−1, 1].
pub struct Rule {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}

impl Rule {
    /// The n-point rule. Nodes are the roots of P_n, found by Newton from the Tricomi
    /// initial guess; weights 2 / ((1 − x²) P_n'(x)²).
    pub fn new(n: usize) -> Rule {
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for i in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre(n, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() <= 1e-17 {
                    break;
                }
            }
            let (_, d) = legendre(n, x);
            if d.is_finite() {
                dp = d;
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[i] = -x;
            weights[i] = w;
            nodes[n - 1 - i] = x;
            weights[n - 1 - i] = w;
        }
        if n % 2 == 1 {
            nodes[n / 2] = 0.0;
        }
        Rule { nodes, weights }
    }

    /// ∫_0^len f(u) du.
    pub fn integrate(&self, len: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let h = 0.5 * len;
        let sum: f64 = self
            .nodes
            .iter()
            .zip(&self.weights)
            .map(|(&x, &w)| w * f(h * (1.0 + x)))
            .sum();
        sum * h
    }
}

/// (P_n(x), P_n'(x)) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// The shared rule with `POINTS` nodes.
pub fn rule() -> &'static Rule {
    static RULE: OnceLock<Rule> = OnceLock::new();
    RULE.get_or_init(|| Rule::new(POINTS))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_and_smooth_functions() {
        let r = Rule::new(POINTS);
        let wsum: f64 = r.weights.iter().sum();
        assert!((wsum - 2.0).abs() < 1e-14);
        // degree 2n−1 exact: ∫_0^2 u^95 du = 2^96/96
        let got = r.integrate(2.0, |u| (u / 2.0).powi(95)) * 96.0 / 2.0;
        assert!((got - 1.0).abs() < 1e-13, "{got}");
        let e = r.integrate(1.0, f64::exp);
        assert!((e - (std::f64::consts::E - 1.0)).abs() < 1e-15);
    }
}
