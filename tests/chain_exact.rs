//! Bit-level guarantees of the chain engine: exact static states, the active region being
//! identical to integrating every grain, and bit-exact restarts.

use grainline::physics::chain::params::{
    ChainObserve, ChainParams, DampingModel, IntegratorParams, Method,
};
use grainline::physics::chain::{ChainSim, ChainState};
use grainline::physics::integrate::set_simd;

fn sim(chain: &ChainParams, method: Method, dt: f64, active: bool) -> ChainSim {
    let integ = IntegratorParams {
        active_region: active,
        ..IntegratorParams::new(method, dt)
    };
    let obs = ChainObserve {
        snapshots: vec![5.0, 20.0],
        ..ChainObserve::for_grains(chain.grains)
    };
    ChainSim::new(chain, &integ, &obs)
}

fn cases(n: usize) -> Vec<(&'static str, ChainParams)> {
    vec![
        ("sonic vacuum", ChainParams::sonic_vacuum(n, 1e-5)),
        (
            "sonic vacuum B=4 wall",
            ChainParams {
                bottom_wall: true,
                dissipation: None,
                ..ChainParams::sonic_vacuum(n, 4.0)
            },
        ),
        ("precompression", ChainParams::precompressed(n, 4.0, 0.1)),
        ("gravity", ChainParams::column(n, 1e-5, 1e-3)),
    ]
}

#[test]
fn static_states_have_exactly_zero_acceleration() {
    for (name, chain) in cases(500) {
        for m in Method::ALL {
            let s = sim(&chain, m, 1e-3, false);
            let a = s.accelerations();
            assert!(
                a.iter().all(|&x| x == 0.0),
                "{name} {m:?}: {:?}",
                a.iter().find(|&&x| x != 0.0)
            );
            assert_eq!(s.energy(), 0.5, "{name}");
        }
    }
}

/// Ahead of the pulse grains stay exactly at rest (no creeping precursor, no subnormals).
#[test]
fn grains_ahead_stay_exactly_at_rest_and_no_subnormals_appear() {
    for (name, chain) in cases(400) {
        let mut s = sim(&chain, Method::Gear6, 1e-3, false);
        s.run_until(60.0, 100).unwrap();
        let p = s.pulse_grain();
        let st = s.state();
        for a in &st.arrays {
            assert!(
                a[p + 20..].iter().all(|&x| x == 0.0),
                "{name}: motion far ahead of the pulse at {p}"
            );
            assert!(
                !a.iter().any(|x| x.is_subnormal()),
                "{name}: subnormal in the state"
            );
        }
    }
}

/// The active region (front cut + exact free flight of the tail) gives the same bits as
/// integrating all N = 2000 grains, for every configuration and method, including the state
/// digest after the pulse has run ~100 grains and the summaries.
#[test]
fn active_region_is_bit_identical_to_the_full_chain() {
    for (name, chain) in cases(2000) {
        for (m, dt, t) in [
            (Method::Gear6, 1e-3, 100.0),
            (Method::Verlet, 1e-3, 80.0),
            (Method::Rk4, 4e-3, 30.0),
            (Method::Dop853, 1e-2, 30.0),
        ] {
            let mut full = sim(&chain, m, dt, false);
            let mut act = sim(&chain, m, dt, true);
            full.run_until(t, 100).unwrap();
            act.run_until(t, 100).unwrap();
            assert_eq!(full.steps(), act.steps(), "{name} {m:?}");
            assert_eq!(full.digest(), act.digest(), "{name} {m:?}");
            assert_eq!(full.positions(), act.positions(), "{name} {m:?}");
            let (sf, sa) = (full.summary(), act.summary());
            assert_eq!(sf.arrival_times, sa.arrival_times, "{name} {m:?}");
            assert_eq!(sf.snapshots, sa.snapshots, "{name} {m:?}");
            assert!(
                sa.active.work_fraction < 0.2,
                "{name} {m:?}: {:?}",
                sa.active
            );
            if name.starts_with("sonic") && matches!(m, Method::Gear6 | Method::Verlet) {
                eprintln!("{name} {m:?}: {:?}", sa.active);
            }
        }
    }
}

/// Every method's kernels, conservative and damped (the double power law's `mul_add`, the
/// damped kernel's square roots and selects), vector and scalar builds alike.
#[test]
fn simd_and_scalar_kernels_give_the_same_bits() {
    let pre = ChainParams::precompressed(300, 4.0, 0.1);
    let chains = [
        pre.clone(),
        pre.damped(DampingModel::Viscous, 0.05),
        ChainParams::sonic_vacuum(300, 4.0).damped(DampingModel::KuwabaraKono, 0.05),
    ];
    for chain in &chains {
        for m in Method::ALL {
            let mut a = sim(chain, m, 1e-3, false);
            a.run_until(20.0, 0).unwrap();
            set_simd(false);
            let mut b = sim(chain, m, 1e-3, false);
            b.run_until(20.0, 0).unwrap();
            set_simd(true);
            assert_eq!(a.digest(), b.digest(), "{m:?} {chain:?}");
        }
    }
}

/// state() → JSON → from_state() and N more steps == N more steps straight, bit for bit,
/// with the active region on (frozen tail and all) and with impact steps pending.
#[test]
fn state_round_trip_is_bit_exact() {
    for (name, chain) in cases(600) {
        for m in Method::ALL {
            let mut integ = IntegratorParams::new(m, 2e-3);
            integ.impact = Some(grainline::physics::chain::params::ImpactSteps {
                until: 30.0,
                dt: 5e-4,
            });
            let obs = ChainObserve {
                snapshots: vec![10.0, 40.0],
                ..ChainObserve::for_grains(600)
            };
            let mut a = ChainSim::new(&chain, &integ, &obs);
            a.run_until(20.0, 50).unwrap();
            let json = serde_json::to_string(&a.state()).unwrap();
            let st: ChainState = serde_json::from_str(&json).unwrap();
            let mut b = ChainSim::from_state(&chain, &integ, &obs, &st);
            assert_eq!(a.digest(), b.digest(), "{name} {m:?}");
            a.run_until(60.0, 50).unwrap();
            b.run_until(60.0, 50).unwrap();
            assert_eq!(a.digest(), b.digest(), "{name} {m:?}");
            assert_eq!(a.summary(), b.summary(), "{name} {m:?}");
        }
    }
}

/// Switching from the impact step to the main step rescales Gear's derivatives: the
/// result must agree with a run at the small step throughout (to the method's accuracy).
#[test]
fn gear_impact_steps_switch_consistently() {
    let chain = ChainParams::sonic_vacuum(100, 1e-5);
    let mut integ = IntegratorParams::new(Method::Gear6, 1e-2);
    integ.impact = Some(grainline::physics::chain::params::ImpactSteps {
        until: 5.0,
        dt: 1e-3,
    });
    let mut a = ChainSim::new(&chain, &integ, &ChainObserve::for_grains(100));
    a.run_until(60.0, 100).unwrap();
    let mut b = sim(&chain, Method::Gear6, 1e-3, true);
    b.run_until(a.time(), 100).unwrap();
    let (sa, sb) = (a.summary(), b.summary());
    assert!(sa.max_energy_drift < 1e-7, "{}", sa.max_energy_drift);
    let rel = (sa.pulse_speed.unwrap() / sb.pulse_speed.unwrap() - 1.0).abs();
    assert!(rel < 1e-5, "{rel}");
}

/// A whole crossing of a sonic-vacuum chain (and, with a wall, the reflection), long enough
/// for the tail behind the pulse to break up into frozen grains in exact free flight and
/// small islands of grains that meet again (scheduled thawing): the active-region run stays
/// bit-identical to the full run at every checkpoint, and a restore from a state with a
/// frozen tail continues bit-exactly.
#[test]
fn frozen_tail_and_islands_are_bit_identical_over_a_crossing() {
    use grainline::physics::chain::params::ImpactSteps;
    let n = 2000;
    let cases = [
        ("sonic vacuum", ChainParams::sonic_vacuum(n, 1e-5)),
        (
            "sonic vacuum B=4 wall",
            ChainParams {
                bottom_wall: true,
                dissipation: None,
                ..ChainParams::sonic_vacuum(n, 4.0)
            },
        ),
    ];
    for (name, chain) in cases {
        for (m, dt, idt) in [
            (Method::Gear6, 1e-2, 1e-3),
            (Method::Verlet, 2e-3, 2e-4),
            (Method::Rk4, 1e-2, 1e-3),
        ] {
            // RK4 integrates the whole chain four times a step in the full run: a shorter run.
            let t_max = if m == Method::Rk4 { 1600.0 } else { 2800.0 };
            let obs = ChainObserve {
                snapshots: vec![500.0, 2000.0],
                ..ChainObserve::for_grains(n)
            };
            let integ = |active| IntegratorParams {
                active_region: active,
                impact: Some(ImpactSteps {
                    until: 2.0,
                    dt: idt,
                }),
                ..IntegratorParams::new(m, dt)
            };
            let mut full = ChainSim::new(&chain, &integ(false), &obs);
            let mut act = ChainSim::new(&chain, &integ(true), &obs);
            let (mut max_frozen, mut max_islands) = (0, 0);
            let mut restored: Option<ChainSim> = None;
            let mut t = 0.0;
            while t < t_max {
                t += 200.0;
                full.run_until(t, 0).unwrap();
                act.run_until(t, 0).unwrap();
                assert_eq!(full.digest(), act.digest(), "{name} {m:?} t={t}");
                let a = act.summary().active;
                max_frozen = max_frozen.max(a.frozen);
                max_islands = max_islands.max(a.islands);
                if let Some(r) = restored.as_mut() {
                    r.run_until(t, 0).unwrap();
                    assert_eq!(full.digest(), r.digest(), "{name} {m:?} restored, t={t}");
                    assert_eq!(act.summary(), r.summary(), "{name} {m:?} restored, t={t}");
                }
                if t == 1200.0 {
                    let st: ChainState =
                        serde_json::from_str(&serde_json::to_string(&act.state()).unwrap())
                            .unwrap();
                    restored = Some(ChainSim::from_state(&chain, &integ(true), &obs, &st));
                }
            }
            assert_eq!(full.positions(), act.positions(), "{name} {m:?}");
            assert_eq!(full.velocities(), act.velocities(), "{name} {m:?}");
            let (sf, sa) = (full.summary(), act.summary());
            assert_eq!(sf.arrival_times, sa.arrival_times, "{name} {m:?}");
            assert_eq!(sf.snapshots, sa.snapshots, "{name} {m:?}");
            eprintln!(
                "{name} {m:?}: max frozen {max_frozen}, max islands {max_islands}, {:?}",
                sa.active
            );
            // Gear at dt = 1e-2 leaves a tail whose contacts all open: nearly every grain
            // freezes. Verlet at dt = 2e-3 leaves many ulp-sized overlaps (a slow contact
            // "gas" at ~1e-15 speeds) that stay integrated: identical bits, smaller savings.
            if m == Method::Gear6 || (m == Method::Rk4 && name == "sonic vacuum") {
                assert!(max_frozen > n / 2, "{name} {m:?}: only {max_frozen} frozen");
                assert!(
                    sa.active.work_fraction < 0.1,
                    "{name} {m:?}: {:?}",
                    sa.active
                );
            }
        }
    }
}

/// Damped contacts (both models) in the sonic vacuum: the active region, whose frozen grains
/// and island boundaries (RK4: checked at each of its four stages) see velocity-dependent
/// forces, gives the bits of integrating every grain, for every fixed-step method: positions,
/// velocities, every other stored value of the method, arrival times. The dissipated energy
/// is summed island by island, so its rounding differs: it agrees to 1e-12 relative.
#[test]
fn damped_active_region_is_bit_identical_to_the_full_chain() {
    use grainline::physics::chain::params::Alpha0;
    let n = 1200;
    let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for model in [DampingModel::Viscous, DampingModel::KuwabaraKono] {
        let chain = ChainParams::sonic_vacuum(n, 1e-5).damped(model, 0.01);
        // (method, dt, index of the dissipated energy's array: after the method's own)
        for (m, dt, dis) in [
            (Method::Gear6, 1e-2, 6),
            (Method::Verlet, 2e-3, 3),
            (Method::Rk4, 1e-2, 2),
        ] {
            let integ = |active| IntegratorParams {
                active_region: active,
                alpha0: Alpha0::ThreeSixteenths,
                ..IntegratorParams::new(m, dt)
            };
            let obs = ChainObserve::for_grains(n);
            let mut full = ChainSim::new(&chain, &integ(false), &obs);
            let mut act = ChainSim::new(&chain, &integ(true), &obs);
            for t in [100.0, 300.0, 600.0, 900.0] {
                full.run_until(t, 0).unwrap();
                act.run_until(t, 0).unwrap();
                let what = format!("{model:?} {m:?} t={t}");
                assert_eq!(full.steps(), act.steps(), "{what}");
                assert_eq!(bits(&full.positions()), bits(&act.positions()), "{what}");
                assert_eq!(bits(&full.velocities()), bits(&act.velocities()), "{what}");
                // Stored values other than positions (frozen grains' positions live in their
                // segments) and the dissipated energy's bookkeeping.
                let (sf, sa) = (full.state(), act.state());
                for k in 1..dis {
                    assert_eq!(bits(&sf.arrays[k]), bits(&sa.arrays[k]), "{what} array {k}");
                }
                let (ef, ea) = (full.dissipated(), act.dissipated());
                assert!(
                    ef > 0.0 && (ef - ea).abs() <= 1e-12 * ef,
                    "{what}: {ef} vs {ea}"
                );
            }
            let (sf, sa) = (full.summary(), act.summary());
            assert_eq!(sf.arrival_times, sa.arrival_times, "{model:?} {m:?}");
            eprintln!("{model:?} {m:?}: {:?}", sa.active);
            assert!(
                sa.active.work_fraction < 0.5,
                "{model:?} {m:?}: the active region saved little: {:?}",
                sa.active
            );
        }
    }
}

/// Two steps fused into one pass over memory (long dense chains) give the bits of two
/// single steps: state, arrival times, snapshots, energy checks.
#[test]
fn fused_step_pairs_are_bit_identical_to_single_steps() {
    use grainline::physics::chain::params::Alpha0;
    for (name, chain) in cases(5000) {
        for alpha0 in [Alpha0::ThreeTwentieths, Alpha0::ThreeSixteenths] {
            for active in [false, true] {
                let integ = IntegratorParams {
                    active_region: active,
                    alpha0,
                    ..IntegratorParams::new(Method::Gear6, 2e-3)
                };
                let obs = ChainObserve {
                    snapshots: vec![5.0, 20.0],
                    ..ChainObserve::for_grains(chain.grains)
                };
                let mut fused = ChainSim::new(&chain, &integ, &obs);
                fused.run_until(30.0, 100).unwrap();
                let mut single = ChainSim::new(&chain, &integ, &obs);
                while single.time() < 30.0 {
                    single.step();
                }
                let what = format!("{name} {alpha0:?} active {active}");
                // Fused only where the whole chain is integrated (active region off here;
                // on, the front island has not reached the end by t = 30).
                assert_eq!(fused.fused_pairs() > 0, !active, "{what}");
                assert_eq!(fused.steps(), single.steps(), "{what}");
                assert_eq!(fused.digest(), single.digest(), "{what}");
                assert_eq!(fused.positions(), single.positions(), "{what}");
                assert_eq!(fused.velocities(), single.velocities(), "{what}");
                let (a, b) = (fused.summary(), single.summary());
                assert_eq!(a.arrival_times, b.arrival_times, "{what}");
                assert_eq!(a.snapshots, b.snapshots, "{what}");
                assert_eq!(a.pulse_speed, b.pulse_speed, "{what}");
            }
        }
    }
}
