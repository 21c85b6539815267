//! The elastic limit against its exact solution.
//!
//! Derivation. Equal masses colliding elastically exchange velocities, so relabelling grains
//! at every collision turns the gas into N independent "quasi-particles" that fly from wall to
//! wall. A quasi-particle leaves the left wall with speed u ~ P_L(u) = (u/T_L) e^{−u²/2T_L},
//! crosses in L/u, is absorbed at the right wall, leaves it with w ~ P_R, crosses back in L/w:
//! a renewal cycle. With ⟨1/u⟩ = ∫ (1/T) e^{−u²/2T} du = sqrt(π/(2T)), the mean cycle time is
//!     τ = L sqrt(π/2) (T_L^{−1/2} + T_R^{−1/2}).
//! Per cycle the right wall absorbs ⟨u²⟩/2 = T_L and injects ⟨w²⟩/2 = T_R, so (renewal–reward)
//! the heat reaching the right wall per unit time is N (T_L − T_R)/τ, i.e. with ρ = N/L
//!     q = ρ sqrt(2/π) (T_L − T_R) / (T_L^{−1/2} + T_R^{−1/2}) = ρ sqrt(2 T_L T_R / π) (√T_L − √T_R).
//! Time-weighting the flights (weight L/u) turns the flux-weighted P_L into a half-Maxwellian
//! at T_L, carried a fraction c_L = T_L^{−1/2}/(T_L^{−1/2} + T_R^{−1/2}) of the time; a
//! quasi-particle spends equal time at every x, so everywhere
//!     T(x) = ⟨v²⟩ = c_L T_L + c_R T_R = sqrt(T_L T_R)   (flat).
//! Walls 3 | 6, ρ = 1: q = sqrt(36/π)(√6 − √3) = 2.4286, T = √18 = 4.2426.
//!
//! Statistics: 24 seeds, N = L = 50, t_end = 20000 (≈ 320 cycle times), warm-up the first
//! half (the initial state at T = √18 is forgotten like 1/t through the slow grains; at
//! t = 10⁴ the leftover is ~0.2%, below the standard error ~0.4%).

mod gas_support;
use gas_support::*;
use grainline::physics::gas::ensemble;
use grainline::physics::gas::params::GasObserve;

#[test]
fn elastic_gas_has_flat_profile_at_geometric_mean_and_exact_heat_flux() {
    let (tl, tr) = (3.0f64, 6.0f64);
    let mut g = gas(50, 50.0, None, Some((tl, tr)));
    g.initial_temperature = (tl * tr).sqrt();
    let o = GasObserve {
        bins: 10,
        warmup_fraction: 0.5,
        sample_dt: Some(1.0),
    };
    let seeds: Vec<u64> = (100..124).collect();
    let e = ensemble(&g, &o, &seeds, Some(20_000.0), None, 2, &|_| {});
    let q_exact = (2.0 * tl * tr / std::f64::consts::PI).sqrt() * (tr.sqrt() - tl.sqrt());
    let t_exact = (tl * tr).sqrt();
    // Left (T = 3) is cold here: heat reaching it per unit time; the hot wall gives the same.
    eprintln!(
        "q_cold = {:.4} ± {:.4}, q_hot = {:.4} ± {:.4}, exact {q_exact:.4}",
        e.q_cold.mean, e.q_cold.stderr, e.q_hot.mean, e.q_hot.stderr
    );
    assert!(
        (e.q_cold.mean - q_exact).abs() < 2.0 * e.q_cold.stderr,
        "q_cold"
    );
    assert!(
        (e.q_hot.mean - q_exact).abs() < 2.0 * e.q_hot.stderr,
        "q_hot"
    );
    // Flat profile: the bin average within 2 standard errors, and the bins jointly consistent
    // with flatness (χ² over 10 bins below its 99.9% point, 29.6).
    let n = e.temperature_profile.len() as f64;
    let mean = e.temperature_profile.iter().map(|s| s.mean).sum::<f64>() / n;
    let se = (e
        .temperature_profile
        .iter()
        .map(|s| s.stderr * s.stderr)
        .sum::<f64>())
    .sqrt()
        / n;
    let chi2: f64 = e
        .temperature_profile
        .iter()
        .map(|s| ((s.mean - t_exact) / s.stderr).powi(2))
        .sum();
    eprintln!(
        "T = {mean:.4} ± {se:.4} (bins {:?}), exact {t_exact:.4}, χ² = {chi2:.1}",
        e.temperature_profile
            .iter()
            .map(|s| (s.mean * 1e3).round() / 1e3)
            .collect::<Vec<_>>()
    );
    assert!((mean - t_exact).abs() < 2.0 * se, "mean T");
    assert!(chi2 < 29.6, "profile not flat: χ² = {chi2}");
    assert!(e.max_balance_error < 1e-12);
}
