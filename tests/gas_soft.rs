//! Event-driven (instantaneous maps) vs soft (time-stepped finite contacts) on a dilute scene.
//!
//! Stated error: statistical, 3 combined standard errors of the two ensembles, plus the
//! finite-contact systematic δ = N t0 sqrt(T_hot) / L (relative): a soft contact holds the two
//! grains near their centre of mass for t0, delaying the energy carrier by ~t0 per collision,
//! and a carrier meets ~N grains per crossing of duration ~L/sqrt(T)). Here δ ≈ 4.5%.
//! The soft integrator's own error (dt = t0/220, O(dt²)) is far below both.

mod gas_support;
use gas_support::*;
use grainline::physics::gas::params::{GasEngine, GasObserve};
use grainline::physics::gas::{GasSim, ensemble};

#[test]
fn event_and_soft_engines_agree_on_a_dilute_gas() {
    let (n, l) = (3usize, 400.0);
    let mut g = gas(n, l, Some((M, 0.05)), Some((3.0, 6.0)));
    g.initial_temperature = 4.0;
    let o = GasObserve {
        bins: 4,
        warmup_fraction: 0.2,
        sample_dt: Some(1.0),
    };
    let seeds: Vec<u64> = (1..=24).collect();
    let t_end = 20_000.0;
    let ev = ensemble(&g, &o, &seeds, Some(t_end), None, 2, &|_| {});
    g.engine = GasEngine::Soft;
    g.dt = 1e-2;
    let so = ensemble(&g, &o, &seeds, Some(t_end), None, 2, &|_| {});
    let t0 = std::f64::consts::PI / (2.0f64 - 0.05 * 0.05).sqrt();
    let delta = n as f64 * t0 * 6.0f64.sqrt() / l;
    let close = |name: &str, a: grainline::physics::gas::Stat, b: grainline::physics::gas::Stat| {
        let tol = 3.0 * (a.stderr.powi(2) + b.stderr.powi(2)).sqrt() + delta * a.mean.abs();
        eprintln!(
            "{name}: event {:.4} ± {:.4}, soft {:.4} ± {:.4}, |diff| {:.4} (allowed {tol:.4})",
            a.mean,
            a.stderr,
            b.mean,
            b.stderr,
            (a.mean - b.mean).abs()
        );
        assert!((a.mean - b.mean).abs() < tol, "{name}");
    };
    close("q_cold", ev.q_cold, so.q_cold);
    close("q_hot", ev.q_hot, so.q_hot);
    close("dissipation rate", ev.dis_rate, so.dis_rate);
    close("collision rate", ev.collision_rate, so.collision_rate);
    let mean_t = |e: &grainline::physics::gas::EnsembleSummary| {
        let k = e.temperature_profile.len() as f64;
        grainline::physics::gas::Stat {
            mean: e.temperature_profile.iter().map(|s| s.mean).sum::<f64>() / k,
            stderr: e
                .temperature_profile
                .iter()
                .map(|s| s.stderr.powi(2))
                .sum::<f64>()
                .sqrt()
                / k,
        }
    };
    close("bulk T", mean_t(&ev), mean_t(&so));
    assert!(so.max_balance_error < 1e-12 && ev.max_balance_error < 1e-12);
    // A single soft run closes its balance too.
    let mut s = GasSim::new(&g, &o, 1, Some(500.0));
    s.run_until(Some(500.0), None);
    assert!(s.summary().balance_error.abs() < 1e-12);
}

/// Density 1 (the thesis' own), contacts shortened with `gas.t0` to t0/τ_free ≈ 0.02: the soft
/// engine agrees with the event engine within 3 combined standard errors plus the systematic
/// the diluteness study measured (Q_cold ≈ −4 × t0/τ_free relative, README "How dilute");
/// at the thesis' t0 (ratio ≈ 0.6 in the soft gas) the same comparison fails, so the
/// agreement is the diluteness, not loose error bars.
#[test]
fn soft_engine_agrees_with_event_engine_once_contacts_are_short() {
    let mut g = gas(20, 20.0, Some((M, 1e-3)), Some((3.0, 6.0)));
    g.initial_temperature = 4.5;
    let o = GasObserve {
        bins: 4,
        warmup_fraction: 0.25,
        sample_dt: Some(0.5),
    };
    let seeds: Vec<u64> = (1..=16).collect();
    let t_end = 400.0;
    let ev = ensemble(&g, &o, &seeds, Some(t_end), None, 2, &|_| {});
    g.engine = GasEngine::Soft;
    let soft_at = |t0: f64| {
        let mut g = g.clone();
        g.t0 = Some(t0);
        g.dt = t0 / 20.0;
        ensemble(&g, &o, &seeds, Some(t_end), None, 2, &|_| {})
    };
    let dilute = soft_at(0.0111);
    let ratio = 2.0 * 0.0111 * dilute.collision_rate.mean / 20.0;
    assert!(ratio < 0.03, "t0/τ_free = {ratio}");
    let off = |s: &grainline::physics::gas::EnsembleSummary| {
        let (a, b) = (s.q_cold, ev.q_cold);
        let tol = 3.0 * (a.stderr.powi(2) + b.stderr.powi(2)).sqrt() + 4.0 * ratio * b.mean.abs();
        eprintln!(
            "q_cold: event {:.4} ± {:.4}, soft {:.4} ± {:.4} (allowed {tol:.4})",
            b.mean, b.stderr, a.mean, a.stderr
        );
        (a.mean - b.mean).abs() > tol
    };
    assert!(!off(&dilute), "short contacts disagree");
    assert!(dilute.max_balance_error < 1e-12);
    assert!(
        off(&soft_at(std::f64::consts::PI / (2.0f64 - 1e-6).sqrt())),
        "thesis t0 agrees"
    );
}
