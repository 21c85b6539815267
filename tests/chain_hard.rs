//! Hard cases: stiff contacts, deep columns, and steps far too large must either run with
//! bounded energy drift or stop with an `Instability` — never NaN, never a hang.

use grainline::physics::chain::ChainSim;
use grainline::physics::chain::params::{ChainObserve, ChainParams, IntegratorParams, Method};

fn run(
    chain: &ChainParams,
    integ: &IntegratorParams,
    t: f64,
) -> (ChainSim, Result<(), grainline::physics::chain::Instability>) {
    let mut s = ChainSim::new(chain, integ, &ChainObserve::for_grains(chain.grains));
    let r = s.run_until(t, 100);
    (s, r)
}

#[test]
fn stiff_sixth_power_with_strong_precompression_is_stable() {
    let chain = ChainParams::precompressed(200, 20.0, 0.2);
    for m in [Method::Gear6, Method::Verlet, Method::Rk4, Method::Dop853] {
        let (s, r) = run(&chain, &IntegratorParams::new(m, 1e-3), 40.0);
        r.unwrap();
        let sm = s.summary();
        eprintln!(
            "{m:?}: drift {:.2e}, speed {:?}",
            sm.max_energy_drift, sm.pulse_speed
        );
        assert!(sm.max_energy_drift < 1e-5, "{m:?}: {}", sm.max_energy_drift);
    }
}

#[test]
fn deep_column_under_gravity_is_stable() {
    let chain = ChainParams::column(1000, 1e-5, 1e-2);
    let (s, r) = run(&chain, &IntegratorParams::new(Method::Gear6, 1e-3), 150.0);
    r.unwrap();
    let sm = s.summary();
    assert!(sm.max_energy_drift < 1e-6, "{}", sm.max_energy_drift);
    // The pulse speeds up with depth: local speeds increase along the column.
    let ls = &sm.local_speeds;
    assert!(ls.len() > 20);
    assert!(
        ls[ls.len() - 1].1 > ls[5].1,
        "{:?} .. {:?}",
        ls[5],
        ls[ls.len() - 1]
    );
}

#[test]
fn a_step_far_too_large_is_reported_not_hidden() {
    for (name, chain) in [
        ("sonic vacuum", ChainParams::sonic_vacuum(100, 20.0)),
        ("precompression", ChainParams::precompressed(100, 20.0, 0.2)),
        ("gravity", ChainParams::column(100, 4.0, 1e-2)),
    ] {
        for m in [Method::Gear6, Method::Verlet, Method::Rk4] {
            let (s, r) = run(&chain, &IntegratorParams::new(m, 1.5), 3000.0);
            let e = r.expect_err(name);
            eprintln!("{name} {m:?}: {e}");
            assert!(e.step > 0 && e.grain < 100 && !e.reason.is_empty());
            assert!(s.steps() < 3000, "detected late: {}", s.steps());
            assert!(e.to_string().contains("grain"));
        }
    }
}

/// DOP853 adapts instead: a huge initial step is rejected and shrunk, never accepted blindly.
#[test]
fn dop853_shrinks_a_huge_initial_step() {
    let chain = ChainParams::precompressed(100, 20.0, 0.2);
    let (s, r) = run(&chain, &IntegratorParams::new(Method::Dop853, 5.0), 30.0);
    r.unwrap();
    assert!(s.summary().max_energy_drift < 1e-6);
}
