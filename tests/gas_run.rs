//! Whole runs: energy balance closure, determinism, bit-exact restart, ensembles vs threads.

mod gas_support;
use gas_support::*;
use grainline::physics::gas::params::{GasEngine, WallKind};
use grainline::physics::gas::{GasSim, GasState, ensemble};

fn scenes() -> Vec<(
    &'static str,
    grainline::physics::gas::params::GasParams,
    f64,
)> {
    let mut gaussian = gas(200, 200.0, Some((D, 1e-3)), Some((3.0, 6.0)));
    gaussian.walls.as_mut().unwrap().kind = WallKind::Gaussian;
    let mut soft = gas(20, 200.0, Some((M, 0.05)), Some((3.0, 6.0)));
    soft.engine = GasEngine::Soft;
    vec![
        (
            "model M walls",
            gas(1000, 1000.0, Some((M, 1e-4)), Some((3.0, 6.0))),
            500.0,
        ),
        (
            "model D walls",
            gas(1000, 1000.0, Some((D, 1e-4)), Some((3.0, 21.0))),
            500.0,
        ),
        (
            "model M strong",
            gas(100, 100.0, Some((M, 0.5)), Some((3.0, 6.0))),
            500.0,
        ),
        (
            "elastic walls",
            gas(500, 500.0, None, Some((6.0, 3.0))),
            500.0,
        ),
        ("gaussian walls, model D", gaussian, 500.0),
        (
            "closed box model M",
            gas(100, 100.0, Some((M, 0.01)), None),
            500.0,
        ),
        ("soft engine", soft, 200.0),
    ]
}

/// inj − abs − dis − ΔE_kin ≤ 1e-12 of the injected energy (of E_kin0 in a closed box).
#[test]
fn energy_balance_closes_to_1e_12() {
    for (name, g, t_end) in scenes() {
        let mut s = GasSim::new(&g, &observe(), 3, Some(t_end));
        s.run_until(Some(t_end), None);
        let sm = s.summary();
        eprintln!(
            "{name}: balance error {:.2e} after {} collisions",
            sm.balance_error, sm.collisions
        );
        assert!(
            sm.balance_error.abs() <= 1e-12,
            "{name}: {}",
            sm.balance_error
        );
        assert!(sm.collisions > 100, "{name}");
        // The summary's hot/cold view satisfies the same identity.
        let lhs = (sm.e_inj_hot - sm.e_abs_hot) - (sm.e_abs_cold - sm.e_inj_cold) - sm.e_dis;
        assert!(
            (lhs - (sm.e_kin - sm.e_kin0)).abs()
                <= 1e-12 * (sm.e_inj_hot + sm.e_inj_cold).max(sm.e_kin0)
        );
    }
}

/// An elastic closed box keeps its kinetic energy (only its summation order changes).
#[test]
fn elastic_closed_box_conserves_energy() {
    let g = gas(300, 300.0, None, None);
    let mut s = GasSim::new(&g, &observe(), 9, None);
    s.run_until(None, Some(200_000));
    let l = s.ledger();
    assert_eq!((l.e_inj_left, l.e_abs_right, l.e_dis), (0.0, 0.0, 0.0));
    assert!((l.e_kin - l.e_kin0).abs() < 1e-13 * l.e_kin0);
    let x = s.positions();
    assert!(x.windows(2).all(|w| w[0] <= w[1] + 1e-9) && x[0] >= -1e-12 && x[299] <= 300.0 + 1e-12);
}

#[test]
fn same_seed_same_digests_and_different_seed_different() {
    for (name, g, _) in scenes() {
        let run = |seed| {
            let mut s = GasSim::new(&g, &observe(), seed, Some(100.0));
            (0..5000)
                .map(|_| {
                    s.step();
                    s.digest()
                })
                .last()
                .unwrap()
        };
        assert_eq!(run(5), run(5), "{name}");
        assert_ne!(run(5), run(6), "{name}");
    }
}

/// Stop, serialise to JSON and back, continue: every later digest equals the uninterrupted run's.
#[test]
fn restart_from_state_is_bit_exact() {
    for (name, g, _) in scenes() {
        let o = observe();
        let mut a = GasSim::new(&g, &o, 11, Some(200.0));
        a.run_until(Some(37.5), None);
        for _ in 0..777 {
            a.step();
        }
        let text = serde_json::to_string(&a.state()).unwrap();
        let st: GasState = serde_json::from_str(&text).unwrap();
        let mut b = GasSim::from_state(&g, &o, &st);
        assert_eq!(a.digest(), b.digest(), "{name}: digest after restore");
        for k in 0..3000 {
            let (ea, eb) = (a.step(), b.step());
            assert_eq!(ea, eb, "{name}: event {k}");
            assert_eq!(a.digest(), b.digest(), "{name}: digest at event {k}");
        }
        a.run_until(Some(200.0), None);
        b.run_until(Some(200.0), None);
        assert_eq!(a.digest(), b.digest(), "{name}");
        assert_eq!(
            serde_json::to_string(&a.summary()).unwrap(),
            serde_json::to_string(&b.summary()).unwrap()
        );
    }
}

/// Steering mid-run changes what follows and stays in the state.
#[test]
fn steering_walls_and_gamma_mid_run() {
    let g = gas(200, 200.0, Some((M, 1e-3)), Some((3.0, 6.0)));
    let o = observe();
    let mut a = GasSim::new(&g, &o, 2, Some(400.0));
    a.run_until(Some(200.0), None);
    let mid = a.summary();
    let mut b = a.clone();
    b.set_wall_temperatures(12.0, 1.0);
    b.set_gamma(1e-2);
    let st = b.state();
    a.run_until(Some(400.0), None);
    b.run_until(Some(400.0), None);
    let mut c = GasSim::from_state(&g, &o, &st);
    c.run_until(Some(400.0), None);
    assert_eq!(b.digest(), c.digest());
    assert_ne!(a.digest(), b.digest());
    let (sa, sb) = (a.summary(), b.summary());
    assert_eq!(sb.hot_wall, "left");
    assert_eq!(sa.hot_wall, "right");
    // Dissipation per collision after steering: γt0 grew tenfold (the gas also cools, so less than 10x).
    let per = |s: &grainline::physics::gas::GasSummary| {
        (s.e_dis - mid.e_dis) / (s.collisions - mid.collisions) as f64
    };
    assert!(per(&sb) > 2.0 * per(&sa), "{} vs {}", per(&sb), per(&sa));
    assert!(sb.balance_error.abs() < 1e-12);
}

#[test]
fn ensemble_is_identical_with_one_or_two_threads() {
    let g = gas(100, 100.0, Some((M, 1e-3)), Some((3.0, 6.0)));
    let seeds: Vec<u64> = (1..=6).collect();
    let count = std::sync::atomic::AtomicUsize::new(0);
    let progress = |_d: usize| {
        count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    let one = ensemble(&g, &observe(), &seeds, Some(300.0), None, 1, &progress);
    let two = ensemble(&g, &observe(), &seeds, Some(300.0), None, 2, &progress);
    assert_eq!(count.into_inner(), 12);
    assert_eq!(one, two);
    assert_eq!(
        serde_json::to_string(&one).unwrap(),
        serde_json::to_string(&two).unwrap()
    );
    // Each member is the plain single run of its seed.
    let mut s = GasSim::new(&g, &observe(), 4, Some(300.0));
    s.run_until(Some(300.0), None);
    assert_eq!(one.digests[3], s.digest());
    assert!(one.q_cold.stderr > 0.0 && one.temperature_profile.len() == 20);
}

/// Inside running engines, event by event: a collision changes only its two grains, model M
/// keeps their momentum sum (to rounding), model D multiplies it by e^{−γ t0}; 20 000 events
/// per model between thermal walls (γ = 0.01: far from collapse, so no TC-rule collision).
#[test]
fn engine_collisions_keep_or_decay_the_pair_momentum() {
    use grainline::physics::gas::EventKind;
    for model in [M, D] {
        let gamma = 0.01;
        let g = gas(20, 20.0, Some((model, gamma)), Some((3.0, 6.0)));
        let mut s = GasSim::new(&g, &observe(), 5, None);
        let factor = if model == M {
            1.0
        } else {
            (-gamma * model.contact_time(gamma)).exp()
        };
        let mut before = s.velocities();
        let mut collisions = 0;
        for _ in 0..20_000 {
            let ev = s.step();
            let after = s.velocities();
            if let EventKind::Collision { left } = ev.kind {
                collisions += 1;
                let (p0, p1) = (
                    before[left] + before[left + 1],
                    after[left] + after[left + 1],
                );
                let scale = before[left].abs().max(before[left + 1].abs());
                assert!(
                    (p1 - factor * p0).abs() <= 8.0 * f64::EPSILON * scale,
                    "{model:?} event {}: pair momentum {p0} -> {p1}, want ×{factor}",
                    s.events()
                );
                for k in (0..20).filter(|&k| k != left && k != left + 1) {
                    assert_eq!(before[k].to_bits(), after[k].to_bits());
                }
            }
            before = after;
        }
        assert!(collisions > 10_000, "{model:?}: {collisions} collisions");
        assert_eq!(s.summary().collapse.tc_collisions, 0);
    }
}
