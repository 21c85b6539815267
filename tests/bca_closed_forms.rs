//! BCA against closed forms and limits: the pure 3/2 law (Beta function), the pure 6-power
//! scaling limit, δ → 0 continuity, the harmonic limit of huge δ, and the gravity bookkeeping.

use grainline::physics::bca::{self, BcaError, contact_force};

/// Γ(x) for x > 0.5 by the Lanczos approximation (g = 7, 9 terms; relative error ≲ 2e-15).
fn gamma(x: f64) -> f64 {
    const P: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let t = x + 7.5;
    let s: f64 = P[0] + (1..9).map(|i| P[i] / (x + i as f64)).sum::<f64>();
    (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * s
}

fn beta(a: f64, b: f64) -> f64 {
    gamma(a) * gamma(b) / gamma(a + b)
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// B = 0, δ = 0: R = 1 − (8/5) z^{5/2}, so z_m = (5/8)^{2/5} and with u = (z/z_m)^{5/2},
/// t = z_m ∫_0^1 (2/5) u^{−3/5} (1−u)^{−1/2} du = z_m (2/5) B(2/5, 1/2).
#[test]
fn pure_three_halves_law_is_a_beta_function() {
    let z_m = 0.625f64.powf(0.4);
    let t = z_m * 0.4 * beta(0.4, 0.5);
    // mpmath (dps 60, scripts/bca_reference.py): B(2/5,1/2) = 3.6790939804058808217272341251,
    // t = 1.21941878235276343710185005343
    assert!(rel(beta(0.4, 0.5), 3.679_093_980_405_881) < 1e-14);
    assert!(rel(t, 1.219_418_782_352_763_4) < 1e-14);
    let got = bca::sonic(0.0);
    assert!(rel(got.z_max, z_m) < 1e-15, "{} {z_m}", got.z_max);
    assert!(
        rel(got.time, t) < 1e-12,
        "{} {t} {:e}",
        got.time,
        rel(got.time, t)
    );
    assert!(rel(got.speed, 1.0 / t) < 1e-12);
}

/// B → ∞ (sonic): with z = (7/(4B))^{1/7} u the 3/2 term becomes O(B^{−5/14}) and
/// t B^{1/7} → (7/4)^{1/7} (1/7) B(1/7, 1/2). Relative correction ≈ (8/5) z_m^{5/2}·O(1).
#[test]
fn pure_sixth_power_scaling_limit() {
    let c7 = 1.75f64.powf(1.0 / 7.0) * beta(1.0 / 7.0, 0.5) / 7.0;
    // mpmath: 1.28421402735811749286606922057
    assert!(rel(c7, 1.284_214_027_358_117_5) < 1e-14);
    for b in [1e30, 1e40, 1e50] {
        let r = bca::sonic(b);
        let scale = (1.75 / b).powf(1.0 / 7.0);
        let correction = 1.6 * r.z_max.powf(2.5);
        assert!(rel(r.z_max, scale) < 2.0 * correction + 4e-15, "B={b}");
        let e = rel(r.time * b.powf(1.0 / 7.0), c7);
        assert!(
            e < 2.0 * correction + 1e-14,
            "B={b}: {e:e} vs {correction:e}"
        );
    }
}

/// δ → 0: t(δ) = t(0) − δ + c δ^{3/2} + o(δ^{3/2}) (the integrand is 1 at z = 0 and the
/// load 4δ^{3/2} z is the leading change of R). The coefficient c must settle to a constant,
/// which needs ~1e-16 absolute accuracy at δ = 1e-8.
#[test]
fn precompression_is_continuous_at_zero() {
    for b in [0.0, 1e-5, 4.0, 20.0] {
        let t0 = bca::sonic(b).time;
        let c: Vec<f64> = [1e-4, 1e-6, 1e-8]
            .iter()
            .map(|&d| (bca::precompressed(b, d).time - t0 + d) / d.powf(1.5))
            .collect();
        assert!(c[0].abs() < 10.0, "B={b}: {c:?}");
        assert!(
            (c[1] - c[2]).abs() < 1e-3 * c[2].abs().max(1.0),
            "B={b}: {c:?}"
        );
        assert!(
            (c[0] - c[2]).abs() < 0.05 * c[2].abs().max(1.0),
            "B={b}: {c:?}"
        );
    }
}

/// δ ≫ 1: the collision is a quarter period of z'' = −2F'(δ)(z − δ), t → π / (2√(2F'(δ))),
/// with relative correction O(y_m/δ). A naive radicand would lose all digits here
/// (δ^{5/2} = 1e15 against the kinetic term 1).
#[test]
fn huge_precompression_tends_to_the_harmonic_quarter_period() {
    for (b, delta) in [(0.0, 1e6), (1e-5, 1e3), (4.0, 1e2)] {
        let f1: f64 = 1.5 * f64::sqrt(delta) + 6.0 * b * f64::powi(delta, 5);
        let omega = (2.0 * f1).sqrt();
        let harmonic = std::f64::consts::FRAC_PI_2 / omega;
        let r = bca::precompressed(b, delta);
        let y_m = r.z_max - delta;
        // anharmonic corrections are O(F''/F' · y_m) ≤ 5 y_m/δ (the d^6 term)
        assert!(rel(y_m, 1.0 / omega) < 8.0 * y_m / delta, "B={b} δ={delta}");
        let e = rel(r.time, harmonic);
        assert!(
            e < 8.0 * y_m / delta,
            "B={b} δ={delta}: {e:e} vs {:e}",
            y_m / delta
        );
        // the general entry point sees a load F(δ) that is only rounded: same answer
        let general = bca::residence(b, delta, contact_force(b, delta));
        assert!(rel(general.time, r.time) < 1e-12);
    }
}

#[test]
fn residence_decreases_with_precompression_and_b() {
    let mut last = f64::INFINITY;
    for i in 0..40 {
        let t = bca::precompressed(1e-5, i as f64 * 0.05).time;
        assert!(t < last);
        last = t;
    }
    let mut last = f64::INFINITY;
    for b in [0.0, 1e-5, 1e-2, 1.0, 4.0, 20.0, 1e3] {
        let t = bca::sonic(b).time;
        assert!(t < last);
        last = t;
    }
}

/// Grain k = 1..N carries k·g; arrival at grain k is Σ_{j<k} t_j; deeper grains are more
/// compressed, so the local speed grows with depth.
#[test]
fn gravity_bookkeeping() {
    for (b, g, n) in [(1e-5, 1e-3, 100), (4.0, 1e-2, 1000), (20.0, 1e-4, 50)] {
        let col = bca::gravity(b, g, n);
        assert_eq!(col.grains.len(), n);
        let mut sum = 0.0;
        for (i, gr) in col.grains.iter().enumerate() {
            assert_eq!(gr.grain, i + 1);
            assert_eq!(gr.load, (i + 1) as f64 * g);
            // one ulp of δ moves F by up to 6 ulps (d^6), plus the rounding of F itself
            assert!(rel(contact_force(b, gr.delta), gr.load) < 16.0 * f64::EPSILON);
            assert_eq!(gr.arrival, sum);
            sum += gr.residence;
            assert_eq!(gr.speed, 1.0 / gr.residence);
            let direct = bca::residence(b, gr.delta, gr.load);
            assert_eq!(direct.time, gr.residence);
            if i > 0 {
                let up = &col.grains[i - 1];
                assert!(gr.delta > up.delta && gr.speed > up.speed, "k={}", i + 1);
            }
        }
        assert_eq!(col.total_time, sum);
        assert!(col.grains[0].speed > bca::sonic(b).speed);
    }
    let flat = bca::gravity(4.0, 0.0, 3);
    assert!(
        flat.grains
            .iter()
            .all(|g| g.residence == bca::sonic(4.0).time)
    );
}

#[test]
fn static_overlap_inverts_the_force() {
    for b in [0.0, 1e-5, 4.0, 20.0, 1e6] {
        for load in [1e-12, 1e-3, 0.5, 1.0, 10.0, 1e6] {
            let d = bca::static_overlap(b, load);
            let e = rel(contact_force(b, d), load);
            assert!(e < 16.0 * f64::EPSILON, "b={b} load={load}: {e:e}");
        }
        assert_eq!(bca::static_overlap(b, 0.0), 0.0);
    }
}

#[test]
fn bad_inputs_are_reported() {
    assert_eq!(bca::check(-1.0, 0.0, 0.0), Err(BcaError::B(-1.0)));
    assert!(matches!(
        bca::check(1.0, f64::NAN, 0.0),
        Err(BcaError::Delta(_))
    ));
    assert!(matches!(
        bca::check(1.0, 0.1, f64::INFINITY),
        Err(BcaError::Load(_))
    ));
    assert!(bca::check(0.0, 0.0, 0.0).is_ok());
}

#[test]
#[should_panic(expected = "delta must be finite and >= 0")]
fn bad_inputs_panic_in_the_solvers() {
    bca::precompressed(1.0, -0.1);
}

#[test]
fn results_serialize() {
    let r = serde_json::to_value(bca::sonic(4.0)).unwrap();
    assert!(r["time"].as_f64().unwrap() > 0.0 && r["z_max"].is_f64() && r["speed"].is_f64());
    let g = serde_json::to_value(bca::gravity(1e-5, 1e-3, 2)).unwrap();
    assert_eq!(g["grains"][1]["grain"], 2);
    assert!(g["grains"][1]["arrival"].as_f64().unwrap() > 0.0);
}
