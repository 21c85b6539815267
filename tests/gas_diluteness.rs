//! The diluteness parameter `gas.t0`: the event engine's maps depend on γ·t0 only (so its
//! runs are bit for bit the same whatever t0), the soft engine's contacts last t0, and the
//! reported ratio t0/τ_free matches kinetic theory on an elastic gas.

mod gas_support;
use gas_support::*;
use grainline::physics::gas::GasSim;
use grainline::physics::gas::params::GasEngine;

#[test]
fn event_engine_is_bit_identical_for_any_contact_duration_at_fixed_gamma_t0() {
    for model in [M, D] {
        let base = gas(200, 200.0, Some((model, 1e-2)), Some((3.0, 6.0)));
        let o = observe();
        let run = |t0: Option<f64>| {
            let mut g = base.clone();
            g.t0 = t0;
            let mut s = GasSim::new(&g, &o, 7, Some(200.0));
            let mut digests = Vec::new();
            for _ in 0..50 {
                s.run_until(None, Some(s.collisions() + 1000));
                digests.push(s.digest());
            }
            (digests, s.summary())
        };
        let (d_thesis, s_thesis) = run(None);
        for t0 in [2.0, 0.1, 1e-3] {
            let (d, s) = run(Some(t0));
            assert_eq!(d, d_thesis, "{model:?}: frames change with t0 = {t0}");
            assert_eq!(s.q_cold.to_bits(), s_thesis.q_cold.to_bits());
            assert_eq!(s.e_dis.to_bits(), s_thesis.e_dis.to_bits());
            // Only the reported contact duration (and so the ratio) follows t0.
            assert_eq!(s.t0, t0);
            let r = s.diluteness.unwrap() / s_thesis.diluteness.unwrap();
            assert!((r - t0 / s_thesis.t0).abs() < 1e-12 * r);
        }
    }
}

/// Two grains meeting head on in the soft engine: the contact lasts t0 (whatever t0 is), and
/// the outgoing velocities are the map's, the same for every t0 at fixed γ.
#[test]
fn soft_contacts_last_t0_and_give_the_same_map_at_fixed_gamma() {
    for model in [M, D] {
        let gamma = 0.3;
        let unit = model.contact_time(gamma);
        for t0 in [unit, 0.5, 0.05] {
            let mut g = gas(2, 100.0, Some((model, gamma)), None);
            g.engine = GasEngine::Soft;
            g.t0 = Some(t0);
            g.dt = t0 / 4000.0;
            let mut s = GasSim::new(&g, &observe(), 1, None);
            // Place them by hand through a state edit: they meet at t = 0.75 t0 near x = 50.
            let mut st = s.state();
            let soft = st.soft.as_mut().unwrap();
            soft.x = vec![50.0 - 0.75 * t0, 50.0 + 0.375 * t0];
            soft.v = vec![1.0, -0.5];
            soft.a = vec![0.0, 0.0];
            soft.contact = vec![false];
            s = GasSim::from_state(&g, &observe(), &st);
            let (mut start, mut end) = (None, None);
            while end.is_none() && s.time() < 10.0 * t0 {
                s.step();
                let x = s.positions();
                let on = x[0] > x[1];
                if on && start.is_none() {
                    start = Some(s.time());
                }
                if !on && start.is_some() {
                    end = Some(s.time());
                }
            }
            let duration = end.unwrap() - start.unwrap();
            assert!(
                (duration - t0).abs() < 2.0 * g.dt,
                "{model:?} t0 = {t0}: contact lasted {duration}"
            );
            let (u1, u2, _) = grainline::physics::gas::maps::collide(g.dissipation, 1.0, -0.5);
            let v = s.velocities();
            let (e1, e2) = (v[0] - u1, v[1] - u2);
            // Model D: free flight is undamped, so only the contact changes the velocities.
            assert!(
                e1.abs().max(e2.abs()) < 1e-5,
                "{model:?} t0 = {t0}: ({}, {}) vs map ({u1}, {u2})",
                v[0],
                v[1]
            );
        }
    }
}

/// An elastic gas in a hard-walled box is a gas of free particles relabelled at each
/// collision: its velocity set never changes, and two free particles in a reflecting box of
/// length L meet at the rate (|v_i − v_j| + |v_i + v_j|)/(2L). So the mean time between a
/// grain's collisions is known exactly from the initial velocities, and from kinetic theory
/// (Maxwellian at T, density ρ = N/L) it is τ_free = √π / (2 ρ √T) · N/(N − 1).
#[test]
fn diluteness_ratio_matches_kinetic_theory_on_an_elastic_gas() {
    let (n, l, temp) = (1000usize, 1000.0, 2.0);
    let mut g = gas(n, l, None, None);
    g.initial_temperature = temp;
    g.t0 = Some(0.25);
    let o = observe();
    let mut taus = Vec::new();
    for seed in 1..=4 {
        let mut s = GasSim::new(&g, &o, seed, Some(400.0));
        let v = s.velocities();
        let mut pair_rate = 0.0;
        for i in 0..n {
            for j in i + 1..n {
                pair_rate += ((v[i] - v[j]).abs() + (v[i] + v[j]).abs()) / (2.0 * l);
            }
        }
        let tau_exact = n as f64 / (2.0 * pair_rate);
        s.run_until(Some(400.0), None);
        let sum = s.summary();
        let tau = sum.tau_free.unwrap();
        assert!(
            (tau / tau_exact - 1.0).abs() < 0.01,
            "seed {seed}: measured τ_free {tau} vs {tau_exact} from the velocities"
        );
        assert!((sum.diluteness.unwrap() - 0.25 / tau).abs() < 1e-12);
        taus.push(tau);
    }
    // Kinetic theory at the nominal temperature: each seed's sample of N velocities moves
    // ⟨|g|⟩ by ~0.6/√N ≈ 2 % (sd); the mean of 4 seeds within 3 of its sd.
    let rho = n as f64 / l;
    let tau_kt =
        std::f64::consts::PI.sqrt() / (2.0 * rho * temp.sqrt()) * n as f64 / (n - 1) as f64;
    let mean = taus.iter().sum::<f64>() / taus.len() as f64;
    assert!(
        (mean / tau_kt - 1.0).abs() < 3.0 * 0.02 / 2.0,
        "mean τ_free {mean} vs kinetic theory {tau_kt}"
    );
}

#[test]
fn the_event_engine_warns_where_the_study_finds_it_off() {
    let g = grainline::scene::presets::find("gas-m-3-6").unwrap();
    let load = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        grainline::scene::from_text(g.text, "g", "g", &sets)
            .unwrap()
            .warnings
    };
    let dilute = |w: &Vec<String>| w.iter().any(|w| w.contains("t0/τ_free"));
    // The thesis' t0 = 2.22 at density 1, T_cold = 3: t0/τ_free ≈ 4.3.
    assert!(dilute(&load(&[])));
    // 1e-3 is ~0.002 free times; the soft engine integrates the contacts and is not warned.
    assert!(!dilute(&load(&["gas.t0=1e-3"])));
    assert!(!dilute(&load(&["integrator.method=soft"])));
    // Elastic maps are not what the study measured.
    assert!(!dilute(&load(&["effects.dissipation=off"])));
}
