//! Damped chains (PHYSICS.md §3) against independent truths: the energy balance closes, γ = 0
//! reproduces the conservative engine bit for bit, the two-body restitution follows the
//! small-γ Hertz limits derived below, each integrator converges at its order on a smooth
//! damped case, the two-wave structure is found where it is and not where it is not, and
//! the dissipative BCA's recursion is its own two-body table.

use grainline::physics::bca::dissipative::{chain, collision};
use grainline::physics::chain::ChainSim;
use grainline::physics::chain::params::{
    Alpha0, ChainObserve, ChainParams, DampingModel, IntegratorParams, Method,
};

const MODELS: [DampingModel; 2] = [DampingModel::Viscous, DampingModel::KuwabaraKono];

fn integ(method: Method, dt: f64) -> IntegratorParams {
    IntegratorParams {
        alpha0: Alpha0::ThreeSixteenths,
        tolerance: 1e-12,
        ..IntegratorParams::new(method, dt)
    }
}

fn run(chain: &ChainParams, i: &IntegratorParams, t: f64) -> ChainSim {
    let mut sim = ChainSim::new(chain, i, &ChainObserve::for_grains(chain.grains));
    sim.run_until(t, 1000).expect("stable");
    sim
}

fn balance(sim: &ChainSim) -> f64 {
    (sim.initial_energy() - sim.energy() - sim.dissipated()) / sim.initial_energy()
}

#[test]
fn energy_balance_closes_for_each_model_and_method() {
    for model in MODELS {
        let chain = ChainParams::sonic_vacuum(30, 1e-5).damped(model, 0.05);
        for (method, dt, bound) in [
            (Method::Rk4, 5e-4, 1e-9),
            (Method::Gear6, 2.5e-4, 1e-9),
            // E_dis is a component of DOP853's system and of its error norm (the rate's
            // kinks set the step): at tolerance 1e-13 it closes as the fixed-step methods do
            // (before it entered the norm: 1e-6, whatever the tolerance).
            (Method::Dop853, 1e-3, 1e-9),
            // Second order: 1e-6 at this step (1e-9 needs dt ~ 3e-5).
            (Method::Verlet, 2.5e-4, 1e-6),
        ] {
            let mut i = integ(method, dt);
            i.tolerance = 1e-13;
            let sim = run(&chain, &i, 40.0);
            let (b, dis) = (balance(&sim), sim.dissipated());
            // Something was dissipated (else the test could not fail), and it is accounted for.
            assert!(dis > 0.05, "{model:?} {method:?}: E_dis = {dis}");
            assert!(b.abs() < bound, "{model:?} {method:?}: balance {b:e}");
        }
    }
}

/// Verlet is second order: the balance closes to 1e-9 at a converged step, dt = 3e-5 (at
/// dt = 1e-4 it is up to 5.8e-9), on the dissipative presets' chain (sessions/chain-damped-*:
/// N = 100, B̃ = 1e-5, γ = 1e-3, 1e-2, 1e-1, both models, t_end = 150).
#[test]
fn verlet_balance_closes_on_every_preset_at_a_converged_step() {
    for model in MODELS {
        for gamma in [1e-3, 1e-2, 1e-1] {
            let chain = ChainParams::sonic_vacuum(100, 1e-5).damped(model, gamma);
            let sim = run(&chain, &integ(Method::Verlet, 3e-5), 150.0);
            let (b, dis) = (balance(&sim), sim.dissipated());
            eprintln!("{model:?} γ = {gamma}: balance {b:.2e}, E_dis {dis:.4}");
            assert!(dis > 0.03, "{model:?} γ = {gamma}: E_dis = {dis}");
            assert!(b.abs() < 1e-9, "{model:?} γ = {gamma}: balance {b:e}");
        }
    }
}

#[test]
fn zero_gamma_reproduces_the_conservative_engine_bit_for_bit() {
    let loadings = [
        ChainParams::sonic_vacuum(40, 4.0),
        ChainParams::precompressed(40, 1e-5, 0.05),
        ChainParams::column(40, 4.0, 1e-3),
    ];
    for base in loadings {
        for (method, unfloored) in Method::ALL
            .into_iter()
            .flat_map(|m| [(m, false), (m, true)])
        {
            let mut i = IntegratorParams::new(method, 1e-3);
            i.alpha0 = Alpha0::ThreeSixteenths;
            // Damped contacts carry nothing at or below the loading's floor, as conservative
            // ones do: the sonic vacuum's `law::CONTACT_FLOOR` (schema 3), or the law's own
            // clamp with `unfloored_contacts` (schema ≤ 2). Both engines at each floor.
            i.unfloored_contacts = unfloored;
            let a = run(&base, &i, 20.0);
            let b = run(
                &base.clone().damped(DampingModel::KuwabaraKono, 0.0),
                &i,
                20.0,
            );
            let c = run(&base.clone().damped(DampingModel::Viscous, 0.0), &i, 20.0);
            let bits = |s: &ChainSim| {
                (s.positions().iter().chain(&s.velocities()))
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&a), bits(&b), "{method:?} {base:?}");
            assert_eq!(bits(&a), bits(&c), "{method:?} {base:?}");
            assert_eq!(a.steps(), b.steps());
            assert_eq!(b.dissipated(), 0.0);
        }
    }
}

/// ∫_0^1 x^p √(1 − x^{5/2}) dx by the midpoint rule on x = 1 − s², which removes the
/// square-root endpoint (independent of the two-body integrator).
fn moment(p: f64) -> f64 {
    let m = 200_000;
    let h = 1.0 / m as f64;
    (0..m)
        .map(|i| {
            let s = (i as f64 + 0.5) * h;
            let x: f64 = 1.0 - s * s;
            x.powf(p) * (1.0 - x.powf(2.5)).max(0.0).sqrt() * 2.0 * s * h
        })
        .sum()
}

/// Small γ, Hertz contact (B̃ = 0), z'' = −2(z^{3/2} + γ g(z) z'): the energy of relative
/// motion w²/2 + (4/5)z^{5/2} falls by 2γ∫ g w² dt = 4γ ∫_0^{z_m} g √(v² − (8/5)z^{5/2}) dz
/// over the elastic collision (both halves), z_m = (5v²/8)^{2/5}. With e² − 1 = 2ΔE/v²:
/// viscous (g = 1): 1 − e = c γ v^{−1/5}, c = 4 (5/8)^{2/5} ∫_0^1 √(1 − x^{5/2}) dx;
/// Kuwabara–Kono (g = √z): 1 − e = c' γ v^{1/5}, c' = 4 (5/8)^{3/5} ∫_0^1 √x √(1 − x^{5/2}) dx.
#[test]
fn restitution_follows_the_small_gamma_hertz_limits() {
    let c = 4.0 * 0.625f64.powf(0.4) * moment(0.0);
    let c_kk = 4.0 * 0.625f64.powf(0.6) * moment(0.5);
    let gamma = 1e-5;
    for v in [1.0, 0.1, 0.01] {
        let e = collision(0.0, DampingModel::Viscous, gamma, v).restitution;
        let got = (1.0 - e) / (gamma * v.powf(-0.2));
        assert!(
            (got / c - 1.0).abs() < 2e-3,
            "viscous v = {v}: {got} vs c = {c}"
        );
        let e = collision(0.0, DampingModel::KuwabaraKono, gamma, v).restitution;
        let got = (1.0 - e) / (gamma * v.powf(0.2));
        assert!(
            (got / c_kk - 1.0).abs() < 2e-3,
            "kk v = {v}: {got} vs c' = {c_kk}"
        );
    }
}

/// The smooth case of `chain_accuracy.rs` (δ = 4, contacts never open, no clipping) with
/// damping: the error at t = 4 against a fine RK4 run falls at each method's order.
#[test]
fn integrators_converge_at_their_orders_on_a_smooth_damped_chain() {
    for model in MODELS {
        let chain = ChainParams::precompressed(8, 0.0, 4.0).damped(model, 0.05);
        let state = |m: Method, dt: f64| {
            let s = run(&chain, &integ(m, dt), 4.0);
            let mut v = s.positions();
            v.extend(s.velocities());
            v.push(s.dissipated());
            v
        };
        let truth = state(Method::Rk4, 1e-4);
        let err = |m, dt| {
            (state(m, dt).iter().zip(&truth))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        for (m, h, want) in [
            (Method::Verlet, 0.01, 2.0),
            (Method::Rk4, 0.02, 4.0),
            // Started from the solution's Taylor polynomial (`chain::gear_start`; with zero
            // third to fifth derivatives it was globally second order here). Gear6 with
            // α0 = 3/16 is formally below 6 for velocity-dependent forces: 5.0 measured.
            (Method::Gear6, 0.01, 5.0),
        ] {
            let order = (err(m, h) / err(m, h / 2.0)).log2();
            eprintln!("{model:?} {m:?}: order {order:.2}");
            assert!(order > want - 0.3, "{model:?} {m:?}: order {order}");
        }
    }
}

#[test]
fn two_waves_are_found_where_they_appear_and_not_elsewhere() {
    let summary = |gamma: f64| {
        let chain = ChainParams::sonic_vacuum(100, 1e-5).damped(DampingModel::Viscous, gamma);
        run(&chain, &integ(Method::Rk4, 1e-3), 150.0).summary()
    };
    let tw = summary(0.05).decay.unwrap().two_wave;
    let tw = tw.expect("two waves at γ = 0.05");
    assert!(
        tw.appears_at_grain > 5 && tw.appears_at_grain < 80,
        "{tw:?}"
    );
    assert!(
        tw.secondary_speed.unwrap() < tw.primary_speed.unwrap(),
        "{tw:?}"
    );
    for gamma in [0.0, 0.5] {
        let d = summary(gamma).decay.unwrap();
        assert!(d.two_wave.is_none(), "γ = {gamma}: {:?}", d.two_wave);
    }
}

#[test]
fn bca_recursion_is_its_own_two_body_table() {
    for model in MODELS {
        let b = chain(4.0, model, 0.02, 12);
        for w in b.grains.windows(2) {
            let c = collision(4.0, model, 0.02, w[0].velocity);
            assert_eq!(w[0].collision, Some(c));
            assert_eq!(w[1].velocity, c.transmitted);
            assert_eq!(w[1].arrival, w[0].arrival + c.residence);
            assert!(c.transmitted < w[0].velocity && c.restitution < 1.0);
        }
    }
}
