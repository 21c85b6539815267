//! The sonic vacuum's contact floor (`chain::law::CONTACT_FLOOR`): behind the pulse, at small
//! steps, the grains come to rest touching with overlaps of rounding size; below the floor
//! those contacts exert no force, so the tail freezes and the work per step stays the pulse's
//! width however long the run. What the floor may change is stated and checked here: the
//! energy by at most N·V(floor) at any instant, the observables against the unfloored run
//! (how recordings of schema ≤ 2 ran) to the stated tolerances.

use grainline::physics::chain::ChainSim;
use grainline::physics::chain::law::CONTACT_FLOOR;
use grainline::physics::chain::params::{ChainObserve, ChainParams, IntegratorParams, Method};

fn run(n: usize, b: f64, dt: f64, unfloored: bool) -> ChainSim {
    let integ = IntegratorParams {
        unfloored_contacts: unfloored,
        ..IntegratorParams::new(Method::Gear6, dt)
    };
    let chain = ChainParams::sonic_vacuum(n, b);
    ChainSim::new(&chain, &integ, &ChainObserve::for_grains(n))
}

/// At dt = 1e-3 the unfloored tail stays integrated (the defect: the active width grows with
/// the pulse's distance); floored, it freezes and the width stays that of the pulse.
#[test]
fn the_tail_behind_the_pulse_freezes_at_small_steps() {
    let (n, dt, t_end) = (2000, 1e-3, 600.0);
    let mut floored = run(n, 1e-5, dt, false);
    let mut unfloored = run(n, 1e-5, dt, true);
    floored.run_until(t_end, 1000).unwrap();
    unfloored.run_until(t_end, 1000).unwrap();
    let (f, u) = (floored.summary().active, unfloored.summary().active);
    let pulse = floored.pulse_grain();
    assert!(pulse > 450, "pulse at {pulse}");
    eprintln!("floored {f:?}\nunfloored {u:?}");
    assert!(
        u.hi - u.lo > pulse / 2,
        "unfloored tail froze after all: {u:?} (the test no longer shows the defect)"
    );
    assert!(f.hi - f.lo < 40 && f.max_width < 60, "floored: {f:?}");
    assert!(f.frozen > pulse - 40, "floored: {f:?}");
    assert_eq!(f.contact_floor, CONTACT_FLOOR);
    assert!(f.floor_energy_bound > 0.0 && f.floor_energy_bound < 1e-20);
}

/// The unfloored energy, computed here from the state by the law's closed form over every
/// contact, differs from the run's (floored) energy by at most the reported bound
/// N·V(floor)/E0 plus the rounding of the two sums (2m·ε·E, m ≤ 2N terms).
#[test]
fn the_floored_energy_is_within_the_reported_bound_of_the_unfloored_one() {
    let (n, b) = (1500, 1e-5);
    let mut sim = run(n, b, 1e-3, false);
    let v_law = |d: f64| {
        if d > 0.0 {
            0.4 * d * d * d.sqrt() + b / 7.0 * d.powi(7)
        } else {
            0.0
        }
    };
    let mut below_seen = 0;
    for t in [100.0, 300.0, 600.0] {
        sim.run_until(t, 1000).unwrap();
        let (u, v) = (sim.positions(), sim.velocities());
        let ke: f64 = v.iter().map(|x| 0.5 * x * x).sum();
        let pe: f64 = u.windows(2).map(|w| v_law(w[0] - w[1])).sum();
        below_seen += (u.windows(2))
            .filter(|w| w[0] - w[1] > 0.0 && w[0] - w[1] <= CONTACT_FLOOR)
            .count();
        let e = sim.energy();
        let s = sim.summary();
        let rounding = 2.0 * (2 * n) as f64 * (f64::EPSILON / 2.0) * 1.01 * e;
        let bound = s.active.floor_energy_bound * sim.initial_energy() + rounding;
        assert!(
            ((ke + pe) - e).abs() <= bound,
            "t = {t}: unfloored {} floored {e} bound {bound}",
            ke + pe
        );
    }
    assert!(
        below_seen > 0,
        "no contact ever sat below the floor: the bound went untested"
    );
}

/// The floor changes what the run measures by far less than the method's own error: the
/// pulse speed to 1e-12 relative, the arrival times to 1e-9, the energy to 1e-12 of E0 (the
/// Gear drift itself is ~1e-9 here), against the unfloored run.
#[test]
fn the_floor_leaves_the_observables_as_the_unfloored_run_has_them() {
    for b in [1e-5, 0.0, 4.0] {
        let mut f = run(800, b, 2e-3, false);
        let mut u = run(800, b, 2e-3, true);
        f.run_until(700.0, 1000).unwrap();
        u.run_until(700.0, 1000).unwrap();
        let (sf, su) = (f.summary(), u.summary());
        let (cf, cu) = (sf.pulse_speed.unwrap(), su.pulse_speed.unwrap());
        assert!(((cf - cu) / cu).abs() < 1e-12, "B = {b}: {cf} vs {cu}");
        assert_eq!(sf.fit_points, su.fit_points, "B = {b}");
        for (a, c) in sf.arrival_times.iter().zip(&su.arrival_times) {
            match (a, c) {
                (Some(a), Some(c)) => assert!((a - c).abs() < 1e-9, "B = {b}: {a} vs {c}"),
                (None, None) => {}
                _ => panic!("B = {b}: arrivals differ: {a:?} vs {c:?}"),
            }
        }
        let de = (f.energy() - u.energy()).abs() / f.initial_energy();
        assert!(de < 1e-12, "B = {b}: energies differ by {de:e}");
        assert!(sf.energy_drift.abs() > 100.0 * de, "B = {b}: {sf:?}");
    }
}
