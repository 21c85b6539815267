//! The formation run behind the prediction (`physics::wave::formation`): its arrival times
//! converge with the step (RK4: fourth order) and do not feel the window's size; a settled
//! pulse is the exact solitary wave of its amplitude.

use grainline::physics::chain::observe::speed_fit;
use grainline::physics::wave::formation::{Load, Tuning, run_tuned};
use grainline::physics::wave::{predict, speed_fast};

fn fitted(b: f64, load: Load, n: usize, tune: Tuning) -> f64 {
    let (lo, hi) = predict::fit_window(n);
    let f = run_tuned(b, load, n, hi - 1, false, tune);
    let pts: Vec<(f64, f64)> = (lo..hi).map(|k| (f.arrival[k], k as f64)).collect();
    assert!(pts.iter().all(|p| p.0.is_finite()));
    speed_fit(&pts).unwrap()
}

const CASES: &[(f64, Load)] = &[
    (1e-5, Load::Uniform(0.0)),
    (20.0, Load::Uniform(0.0)),
    (1e-5, Load::Uniform(1.0)),
    (4.0, Load::Uniform(3.0)),
    (1e-5, Load::Gravity(1e-2)),
];

/// The chain each case fits: a 100-grain column, 200 grains otherwise.
fn grains(load: Load) -> usize {
    if matches!(load, Load::Gravity(_)) {
        100
    } else {
        200
    }
}

#[test]
fn the_window_speed_converges_with_the_step_at_fourth_order() {
    let d = Tuning::DEFAULT;
    for &(b, load) in CASES {
        let n = grains(load);
        let c = |k: f64| {
            fitted(
                b,
                load,
                n,
                Tuning {
                    kappa: d.kappa * k,
                    ..d
                },
            )
        };
        let (c1, c2, c4) = (c(1.0), c(0.5), c(0.25));
        let (e1, e2) = ((c1 - c4).abs() / c4, (c2 - c4).abs() / c4);
        println!("{b} {load:?}: rel change {e1:.2e} (step), {e2:.2e} (half step)");
        assert!(e1 < 5e-5, "{b} {load:?}: {e1:e}");
        // fourth order: halving the step cuts the change ~16x (≥ 6x allowed: round-off)
        assert!(e2 < e1 / 6.0 || e1 < 1e-9, "{b} {load:?}: {e1:e} → {e2:e}");
    }
}

#[test]
fn doubling_the_window_changes_no_speed() {
    let d = Tuning::DEFAULT;
    for &(b, load) in CASES {
        let n = grains(load);
        let c1 = fitted(b, load, n, d);
        let wide = Tuning {
            ahead: 2 * d.ahead,
            back: 2 * d.back,
            ..d
        };
        let c2 = fitted(b, load, n, wide);
        let e = (c1 - c2).abs() / c2;
        println!("{b} {load:?}: window change {e:.2e}");
        assert!(e < 1e-6, "{b} {load:?}: {e:e}");
    }
}

#[test]
fn a_settled_pulse_is_the_exact_wave_of_its_amplitude() {
    // a quarter of the default step: the formation run's own error (~1e-5 at the default
    // step) well below what is compared
    let fine = Tuning {
        kappa: Tuning::DEFAULT.kappa / 4.0,
        ..Tuning::DEFAULT
    };
    for &b in &[1e-5, 4.0, 20.0] {
        let f = run_tuned(b, Load::Uniform(0.0), 200, 189, true, fine);
        let s = f.settled.expect("settles in sonic vacuum");
        assert!(s <= 60, "B̃ {b}: settled only by grain {s}");
        let peaks = &f.peak_strain[s - 10..s - 1];
        let amp = peaks.iter().sum::<f64>() / peaks.len() as f64;
        let wave = speed_fast(b, 0.0, amp).unwrap();
        let pts: Vec<(f64, f64)> = (s - 20..s).map(|k| (f.arrival[k], k as f64)).collect();
        let local = speed_fit(&pts).unwrap();
        let e = (local - wave).abs() / wave;
        println!("B̃ {b}: settled by {s}, local {local:.10} exact wave {wave:.10} ({e:.1e})");
        assert!(e < 2e-6, "B̃ {b}: {e:e}");
        // the prediction at the default step: settled as early, its wave as close
        let p = predict::kicked(b, 0.0, 200).unwrap();
        assert!(p.settled_at.is_some_and(|k| k <= 60), "B̃ {b}: {p:?}");
        let ep = (p.wave_speed.unwrap() - wave).abs() / wave;
        assert!(ep < 5e-5, "B̃ {b}: {ep:e}");
    }
}
