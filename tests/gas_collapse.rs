//! Inelastic collapse: scenes that drive it terminate, detect it and count it.

mod gas_support;
use gas_support::*;
use grainline::physics::gas::GasSim;

fn run(
    g: &grainline::physics::gas::params::GasParams,
    seed: u64,
    t_end: f64,
) -> grainline::physics::gas::GasSummary {
    let mut s = GasSim::new(g, &observe(), seed, Some(t_end));
    // The collision cap is a safety net for the test itself: reaching it would mean a hang.
    s.run_until(Some(t_end), Some(50_000_000));
    assert_eq!(
        s.time(),
        t_end,
        "stopped by the collision cap: collapse not resolved"
    );
    s.summary()
}

/// The preset `sessions/gas-collapse.toml`: N = 10, L = 10, model M, γ = 1 (e = e^{−π} ≈ 0.043 <
/// 7 − 4√3, so three grains already collapse), closed box, t_end = 100.
#[test]
fn preset_collapse_scene_terminates_with_collapses_counted() {
    let g = gas(10, 10.0, Some((M, 1.0)), None);
    let mut total = 0;
    for seed in 1..=5 {
        let s = run(&g, seed, 100.0);
        eprintln!(
            "seed {seed}: {} collisions, {} collapses, {} TC collisions, first {:?}",
            s.collisions,
            s.collapse.count,
            s.collapse.tc_collisions,
            s.collapse.events.first()
        );
        assert!(s.balance_error.abs() < 1e-12);
        total += s.collapse.count;
        for ev in &s.collapse.events {
            assert!(ev.first_grain <= ev.last_grain && ev.last_grain < 10 && ev.collisions > 64);
            // Plain numbers in the report: a time inside the run, a rate that is the count
            // over the span (or none when the collisions took no time).
            assert!(
                ev.time > 0.0 && ev.time <= 100.0,
                "collapse time {}",
                ev.time
            );
            assert!(ev.span >= 0.0 && ev.span <= ev.time, "span {}", ev.span);
            match ev.rate {
                Some(r) => assert_eq!(r, ev.collisions as f64 / ev.span),
                None => assert_eq!(ev.span, 0.0),
            }
        }
    }
    assert!(total > 0, "no collapse detected in the collapse preset");
}

/// Harsher: more grains, denser, stronger damping, both models, also between thermal walls.
#[test]
fn harsher_collapse_scenes_terminate() {
    // Model D damps the momentum of every pair it touches: a dense model-D gas freezes rather
    // than collapses, so there only termination and the balance are required.
    let scenes = [
        (gas(100, 10.0, Some((M, 1.3)), None), true),
        (gas(100, 10.0, Some((D, 1.0)), Some((1.0, 1.0))), false),
        (gas(200, 20.0, Some((M, 1.0)), Some((1.0, 2.0))), true),
    ];
    for (g, collapses) in &scenes {
        let s = run(g, 7, 100.0);
        eprintln!(
            "{:?}: {} collisions, {} collapses, {} TC",
            g.dissipation, s.collisions, s.collapse.count, s.collapse.tc_collisions
        );
        assert!(!collapses || s.collapse.count > 0);
        assert!(s.balance_error.abs() < 1e-12);
    }
}
