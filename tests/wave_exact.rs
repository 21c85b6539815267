//! The exact discrete solitary wave (`grainline::physics::wave`, PHYSICS.md §4) against
//! truths that do not come from the solver: the travelling-wave equation in its differential
//! form, spectral convergence, the exact scalings of pure power laws, the KdV limit, and an
//! independent scipy chain launched from the computed profile (`scripts/wave_check.py`,
//! results stored in `scripts/wave_check.json`).

use grainline::physics::wave::{self, speed_on_grid, with_amplitude};

const CASES: &[(f64, f64, f64)] = &[
    (0.0, 0.0, 1.0),
    (1e-5, 0.0, 0.3),
    (4.0, 0.0, 1.0),
    (20.0, 0.0, 0.5),
    (1e-5, 0.05, 0.005),
    (1e-5, 0.2, 1.0),
    (4.0, 1.0, 0.1),
    (1e-5, 3.0, 0.3),
];

#[test]
fn the_profile_solves_the_travelling_wave_equation() {
    for &(b, delta, a) in CASES {
        let w = with_amplitude(b, delta, a).unwrap();
        assert!(
            w.residual < 1e-11,
            "{b} {delta} {a}: residual {:e}",
            w.residual
        );
        assert!(w.tail < 1e-14, "{b} {delta} {a}: tail {:e}", w.tail);
        assert!(w.momentum_identity < 1e-12, "{b} {delta} {a}");
        let max = w.strain.iter().cloned().fold(f64::MIN, f64::max);
        assert!(
            (max - delta - a).abs() <= 1e-14 * (a + delta),
            "amplitude {max}"
        );
        assert!(w.speed > w.sound_speed && w.energy > 0.0 && w.momentum > 0.0);
    }
}

#[test]
fn the_speed_converges_under_refinement() {
    for &(b, delta, a) in CASES {
        let w = with_amplitude(b, delta, a).unwrap();
        assert!(
            w.refinement_spread < 1e-12,
            "{b} {delta} {a}: {:e}",
            w.refinement_spread
        );
    }
    // spectral in the points per grain: each doubling gains orders of magnitude
    let exact = speed_on_grid(1.0, 4.0, 0.0, 1.0, 32, 32).unwrap();
    let err = |m: usize| (speed_on_grid(1.0, 4.0, 0.0, 1.0, 32, m).unwrap() - exact).abs() / exact;
    let (e2, e4, e8) = (err(2), err(4), err(8));
    assert!(
        e2 > 1e-4 && e4 < e2 / 30.0 && e8 < e4 / 30.0,
        "{e2:e} {e4:e} {e8:e}"
    );
    // the box: too short a box under precompression shows, a long enough one does not
    let long = speed_on_grid(1.0, 1e-5, 0.05, 0.005, 1024, 8).unwrap();
    let short = speed_on_grid(1.0, 1e-5, 0.05, 0.005, 32, 8).unwrap();
    let auto = with_amplitude(1e-5, 0.05, 0.005).unwrap().speed;
    assert!((short - long).abs() / long > 1e-9);
    assert!((auto - long).abs() / long < 1e-13, "{auto} {long}");
}

#[test]
fn pure_power_laws_scale_exactly() {
    // F = d^{3/2}: c ∝ A^{1/4}; F = d^6: c ∝ A^{5/2} (c² ∝ A^{n−1})
    for (hertz, b, power) in [(1.0, 0.0, 0.25), (0.0, 1.0, 2.5)] {
        let k: Vec<f64> = [0.01, 1.0, 50.0]
            .iter()
            .map(|&a| speed_on_grid(hertz, b, 0.0, a, 32, 32).unwrap() / a.powf(power))
            .collect();
        for x in &k {
            assert!((x / k[1] - 1.0).abs() < 1e-12, "{hertz} {b}: {k:?}");
        }
    }
    // the mixed law interpolates: 3/2 power at small A, 6th at large A
    let small = wave::speed(4.0, 0.0, 1e-4).unwrap() / 1e-4f64.powf(0.25);
    let hertz = speed_on_grid(1.0, 0.0, 0.0, 1.0, 32, 32).unwrap();
    assert!((small / hertz - 1.0).abs() < 1e-6);
    let big = wave::speed(4.0, 0.0, 1e2).unwrap() / (2.0 * 1e2f64.powf(2.5));
    let sixth = speed_on_grid(0.0, 1.0, 0.0, 1.0, 32, 32).unwrap();
    assert!((big / sixth - 1.0).abs() < 1e-3, "{big} {sixth}");
}

#[test]
fn weak_pulses_tend_to_the_sound_speed_with_the_kdv_slope() {
    for (b, delta) in [(1e-5f64, 0.2f64), (4.0, 1.0), (0.0, 3.0)] {
        let c02 = 1.5 * delta.sqrt() + 6.0 * b * delta.powi(5);
        let f2 = 0.75 / delta.sqrt() + 30.0 * b * delta.powi(4);
        // (c² − c0²)/A = F''/3 + O(A): extrapolate linearly from two small amplitudes
        let slope = |q: f64| {
            let a = q * delta;
            let c = wave::speed(b, delta, a).unwrap();
            (c * c - c02) / a
        };
        let (s1, s2) = (slope(2e-3), slope(1e-3));
        let limit = 2.0 * s2 - s1;
        assert!(
            (limit / (f2 / 3.0) - 1.0).abs() < 2e-4,
            "{b} {delta}: {limit} vs {}",
            f2 / 3.0
        );
        assert!(
            (s2 / (f2 / 3.0) - 1.0).abs() > 1e-5,
            "the O(A) correction shows"
        );
        let c = wave::speed(b, delta, 1e-3 * delta).unwrap();
        assert!(c > c02.sqrt() && c / c02.sqrt() - 1.0 < 1e-3);
    }
}

#[test]
fn speed_and_amplitude_invert_each_other() {
    for &(b, delta, a) in CASES {
        let c = wave::speed(b, delta, a).unwrap();
        let back = wave::amplitude_for_speed(b, delta, c).unwrap();
        assert!((back / a - 1.0).abs() < 1e-10, "{b} {delta} {a}: {back}");
    }
    assert!(
        wave::amplitude_for_speed(0.0, 1.0, 1.0).is_err(),
        "below c0"
    );
    assert!(with_amplitude(-1.0, 0.0, 1.0).is_err());
    assert!(with_amplitude(0.0, 0.0, 0.0).is_err());
    assert!(with_amplitude(0.0, f64::NAN, 1.0).is_err());
}

fn stored() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/wave_check.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// scripts/wave_check.py: scipy DOP853 chains of 96–320 grains launched from the exact
/// profile carry the pulse 60 grains; the speed of their velocity maxima is the truth here.
#[test]
fn a_chain_launched_from_the_wave_keeps_its_speed() {
    let data = stored();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 20);
    for c in cases {
        let (b, d, a) = (
            c["b"].as_f64().unwrap(),
            c["delta"].as_f64().unwrap(),
            c["amplitude"].as_f64().unwrap(),
        );
        let sim = c["simulated_speed"].as_f64().unwrap();
        let ours = wave::speed(b, d, a).unwrap();
        assert!(
            (ours - sim).abs() / sim < 1e-6,
            "{b} {d} {a}: {ours} vs {sim}"
        );
        assert!(c["shape_error"].as_f64().unwrap() < 1e-6);
    }
}

#[test]
fn the_pure_hertz_prefactor_matches_the_simulation_to_six_digits() {
    let sim = stored()["hertz_prefactor_simulated"].as_f64().unwrap();
    let ours = speed_on_grid(1.0, 0.0, 0.0, 1.0, 32, 32).unwrap();
    assert!((ours - sim).abs() < 5e-7, "{ours} vs {sim}");
    assert_eq!(format!("{ours:.6}"), format!("{sim:.6}"));
}
