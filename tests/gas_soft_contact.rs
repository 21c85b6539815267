//! The soft engine on its own: one isolated two-grain contact reproduces the instantaneous
//! map's outgoing velocities with an error that falls at the integrator's order (2) as dt
//! shrinks, at the thesis' contact duration and at a short one; its energy balance closes to
//! 1e-12 with stiff contacts too.

mod gas_support;
use gas_support::*;
use grainline::physics::gas::GasSim;
use grainline::physics::gas::maps::collide;
use grainline::physics::gas::params::{GasEngine, GasParams};

/// Grains at rest-frame gap such that they meet `steps + frac` steps after the start, so the
/// contact opens and closes at the same fraction of a step at every dt (t0/dt a whole number).
fn two_grain_error(g: &GasParams, dt: f64, v: (f64, f64)) -> f64 {
    let mut g = g.clone();
    g.dt = dt;
    let t0 = g.contact_time();
    let o = observe();
    let mut s = GasSim::new(&g, &o, 1, None);
    let mut st = s.state();
    let soft = st.soft.as_mut().expect("soft engine");
    let meet = (10.0 + 0.37) * dt;
    let gap = (v.0 - v.1) * meet;
    soft.x = vec![50.0 - gap / 2.0, 50.0 + gap / 2.0];
    soft.v = vec![v.0, v.1];
    soft.a = vec![0.0, 0.0];
    soft.contact = vec![false];
    s = GasSim::from_state(&g, &o, &st);
    let steps = ((meet + 2.0 * t0) / dt).round() as u64;
    for _ in 0..steps {
        s.step();
    }
    let x = s.positions();
    assert!(x[0] < x[1], "contact still on after 2 t0");
    let (u1, u2, _) = collide(g.dissipation, v.0, v.1);
    let w = s.velocities();
    (w[0] - u1).abs().max((w[1] - u2).abs())
}

fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (sx, sy) = pts
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0.ln(), a.1 + p.1.ln()));
    let (mx, my) = (sx / n, sy / n);
    let num: f64 = pts.iter().map(|p| (p.0.ln() - mx) * (p.1.ln() - my)).sum();
    let den: f64 = pts.iter().map(|p| (p.0.ln() - mx).powi(2)).sum();
    num / den
}

#[test]
fn two_grain_contact_reproduces_the_map_at_second_order() {
    for diss in [None, Some((M, 0.3)), Some((D, 0.3))] {
        let mut by_t0 = Vec::new();
        for t0 in [None, Some(0.05)] {
            let mut g = gas(2, 100.0, diss, None);
            g.engine = GasEngine::Soft;
            g.t0 = t0;
            let t0v = g.contact_time();
            let pts: Vec<(f64, f64)> = [40.0, 80.0, 160.0, 320.0]
                .iter()
                .map(|k| {
                    let dt = t0v / k;
                    (dt, two_grain_error(&g, dt, (1.3, -0.4)))
                })
                .collect();
            let order = slope(&pts);
            eprintln!("{diss:?} t0 = {t0v:.4}: {pts:?} order {order:.2}");
            // Elastic: 3 here (the spring force is continuous); damped: 2.
            assert!(
                order > 1.8,
                "{diss:?} t0 = {t0v}: order {order}, errors {pts:?}"
            );
            by_t0.push(pts);
        }
        // At the same steps per contact, a short stiff contact is the thesis' one in compressed
        // time: the same errors.
        for (a, b) in by_t0[0].iter().zip(&by_t0[1]) {
            assert!((a.1 / b.1 - 1.0).abs() < 1e-4, "{diss:?}: {a:?} vs {b:?}");
        }
    }
}

#[test]
fn balance_closes_with_stiff_contacts() {
    for model in [M, D] {
        let mut g = gas(100, 100.0, Some((model, 1e-2)), Some((3.0, 6.0)));
        g.engine = GasEngine::Soft;
        g.t0 = Some(0.1);
        g.dt = 0.1 / 20.0;
        let mut s = GasSim::new(&g, &observe(), 3, Some(200.0));
        s.run_until(Some(200.0), None);
        let sum = s.summary();
        assert!(sum.collisions > 2_000, "{} collisions", sum.collisions);
        assert!(
            sum.balance_error.abs() < 1e-12,
            "{model:?}: balance {}",
            sum.balance_error
        );
    }
}
