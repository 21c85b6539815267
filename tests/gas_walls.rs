//! Thermal walls: goodness of fit of the emitted speeds (Kolmogorov–Smirnov, fixed seeds,
//! false-alarm rate 0.1% per test: D_crit = 1.949/√n) and moments within 3 standard errors.

use grainline::physics::gas::params::WallKind;
use grainline::physics::gas::walls::emit_speed;
use grainline::physics::gas::{EventKind, GasSim};
use rand::SeedableRng;
use rand_pcg::Pcg64;
mod gas_support;
use gas_support::*;

/// erf to ~1e-15 (Taylor series for |x| < 3, continued fraction beyond).
fn erf(x: f64) -> f64 {
    if x < 0.0 {
        return -erf(-x);
    }
    if x < 3.0 {
        let (mut term, mut sum, mut n) = (x, x, 0.0);
        while term.abs() > 1e-17 * sum.abs() {
            n += 1.0;
            term *= -x * x / n;
            sum += term / (2.0 * n + 1.0);
        }
        return 2.0 / std::f64::consts::PI.sqrt() * sum;
    }
    // erfc continued fraction (Lentz), converges fast for x ≥ 3.
    let mut f = x;
    for k in (1..60).rev() {
        f = x + (k as f64 / 2.0) / f;
    }
    1.0 - (-x * x).exp() / (std::f64::consts::PI.sqrt() * f)
}

fn ks(mut xs: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    xs.iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            f64::max(f - i as f64 / n, (i + 1) as f64 / n - f)
        })
        .fold(0.0, f64::max)
}

fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, (v / n).sqrt())
}

fn check(kind: WallKind, t: f64, xs: Vec<f64>) {
    let n = xs.len();
    let (cdf, m1, m2): (Box<dyn Fn(f64) -> f64>, f64, f64) = match kind {
        WallKind::FluxWeighted => (
            Box::new(move |v: f64| 1.0 - (-v * v / (2.0 * t)).exp()),
            (std::f64::consts::PI * t / 2.0).sqrt(),
            2.0 * t,
        ),
        WallKind::Gaussian => (
            Box::new(move |v: f64| erf(v / (2.0 * t).sqrt())),
            (2.0 * t / std::f64::consts::PI).sqrt(),
            t,
        ),
    };
    let d = ks(xs.clone(), cdf);
    let crit = 1.949 / (n as f64).sqrt();
    assert!(d < crit, "{kind:?} T={t}: KS D = {d} ≥ {crit}");
    let (a, sa) = mean_se(&xs);
    let (b, sb) = mean_se(&xs.iter().map(|v| v * v).collect::<Vec<_>>());
    assert!(
        (a - m1).abs() < 3.0 * sa,
        "{kind:?}: <|v|> = {a} ± {sa}, want {m1}"
    );
    assert!(
        (b - m2).abs() < 3.0 * sb,
        "{kind:?}: <v²> = {b} ± {sb}, want {m2}"
    );
    eprintln!(
        "{kind:?} T={t}: n={n} KS D={d:.2e} (crit {crit:.2e}); <|v|>={a:.4}±{sa:.4} (want {m1:.4}); <v²>={b:.4}±{sb:.4} (want {m2:.4})"
    );
}

#[test]
fn sampled_wall_speeds_fit_their_distributions() {
    for (kind, t, seed) in [
        (WallKind::FluxWeighted, 3.0, 1u64),
        (WallKind::FluxWeighted, 21.0, 2),
        (WallKind::Gaussian, 6.0, 3),
    ] {
        let mut rng = Pcg64::seed_from_u64(seed);
        check(
            kind,
            t,
            (0..200_000)
                .map(|_| emit_speed(kind, t, &mut rng))
                .collect(),
        );
    }
}

/// The engine's re-emitted grains (speeds read right after each wall event) fit too.
#[test]
fn grains_leaving_the_walls_in_a_run_fit_the_flux_weighted_law() {
    let g = gas(3, 30.0, None, Some((3.0, 6.0)));
    let mut s = GasSim::new(&g, &observe(), 17, None);
    let (mut left, mut right) = (Vec::new(), Vec::new());
    while left.len() < 50_000 || right.len() < 50_000 {
        match s.step().kind {
            EventKind::WallLeft => left.push(s.velocities()[0]),
            EventKind::WallRight => right.push(-s.velocities()[2]),
            _ => {}
        }
    }
    assert!(left.iter().chain(&right).all(|&v| v >= 0.0));
    check(WallKind::FluxWeighted, 3.0, left);
    check(WallKind::FluxWeighted, 6.0, right);
}
