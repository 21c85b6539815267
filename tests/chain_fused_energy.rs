//! The frame energy a recorded step takes from the Gear sweep itself (`ChainSim::step_energy`)
//! is the separate pass' (`ChainSim::energy`) bit for bit, and the steps are the same steps:
//! every loading and law, active region on and off, frozen grains and island changes included
//! (where the step's bookkeeping changed the islands the separate pass runs instead).

use grainline::physics::chain::ChainSim;
use grainline::physics::chain::params::{ChainObserve, ChainParams, IntegratorParams, Method};

#[test]
fn fused_frame_energy_is_the_separate_energy_bit_for_bit() {
    let n = 400;
    let chains = [
        ChainParams::sonic_vacuum(n, 1e-5),
        ChainParams::sonic_vacuum(n, 0.0),
        ChainParams {
            bottom_wall: true,
            ..ChainParams::sonic_vacuum(n, 4.0)
        },
        ChainParams::precompressed(n, 20.0, 0.05),
        ChainParams::column(n, 1e-5, 0.01),
    ];
    let (mut fused, mut steps, mut frozen_seen) = (0, 0, false);
    for chain in &chains {
        for (active, dt) in [(true, 0.01), (false, 0.01), (true, 2e-3)] {
            let integ = IntegratorParams {
                active_region: active,
                ..IntegratorParams::new(Method::Gear6, dt)
            };
            let obs = ChainObserve::for_grains(n);
            let mut a = ChainSim::new(chain, &integ, &obs);
            let mut b = ChainSim::new(chain, &integ, &obs);
            for i in 0..6000 {
                let e = a.step_energy();
                b.step();
                let want = b.energy();
                assert_eq!(
                    e.to_bits(),
                    want.to_bits(),
                    "{chain:?} step {i}: {e} {want}"
                );
                assert_eq!(a.energy().to_bits(), want.to_bits(), "{chain:?} step {i}");
                if i % 500 == 0 {
                    assert_eq!(a.digest(), b.digest(), "{chain:?} step {i}");
                }
                steps += 1;
            }
            assert_eq!(a.digest(), b.digest());
            assert_eq!(a.summary(), b.summary());
            frozen_seen |= a.summary().active.frozen > 0;
            fused += a.fused_energies();
        }
    }
    assert!(
        frozen_seen,
        "no run froze grains: the frozen kinetic term went untested"
    );
    // Almost every step sums in the sweep; the island changes fall back to the pass.
    assert!(fused > steps * 9 / 10, "{fused} of {steps} fused");
    assert!(
        fused < steps,
        "no step fell back: the fallback went untested"
    );
}
