//! Collision maps against independent truths: conservation laws per collision (seeded
//! property loops) and a direct RK4 integration of the two-grain contact ODE.

use grainline::physics::gas::maps::{CollisionMap, Elastic, ModelD, ModelM};
use grainline::physics::gas::params::DissipationModel;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Model M conserves momentum; model D multiplies it by e^{−γ t0}: 10⁵ random (γ, v1, v2).
#[test]
fn momentum_conserved_by_model_m_and_decays_by_exp_gamma_t0_in_model_d() {
    let mut rng = Pcg64::seed_from_u64(20240611);
    for _ in 0..100_000 {
        let v1: f64 = rng.random_range(-10.0..10.0);
        let v2: f64 = v1 - rng.random_range(1e-9..10.0);
        let scale = v1.abs().max(v2.abs());
        let gm = rng.random_range(1e-7..0.9999 * std::f64::consts::SQRT_2);
        let (u1, u2, de) = ModelM::new(gm).collide(v1, v2);
        assert!(
            (u1 + u2 - (v1 + v2)).abs() <= 4.0 * f64::EPSILON * scale,
            "M γ={gm} v=({v1},{v2})"
        );
        assert!(u2 >= u1, "M pair must separate");
        assert!(de >= 0.0);
        let gd = rng.random_range(1e-7..0.9999 * 2.0 * std::f64::consts::SQRT_2);
        let m = ModelD::new(gd);
        let t0 = DissipationModel::MomentumDissipating.contact_time(gd);
        let (u1, u2, de) = m.collide(v1, v2);
        let want = (v1 + v2) * (-gd * t0).exp();
        assert!(
            (u1 + u2 - want).abs() <= 8.0 * f64::EPSILON * scale,
            "D γ={gd} v=({v1},{v2})"
        );
        assert!(u2 >= u1 && de >= 0.0);
        // Elastic: exact exchange.
        assert_eq!(Elastic.collide(v1, v2), (v2, v1, 0.0));
    }
}

/// State (x1, z = x1 − x2, v1, w = v1 − v2, W), W the work done by the dashpot. The
/// equations are those of PHYSICS.md written for grain 1 and the overlap, so that an overlap
/// of 1e-17 near γ's limit is still resolved (x1 − x2 from absolute positions would not be).
type S = [f64; 5];

fn rhs(model: DissipationModel, g: f64, s: &S) -> S {
    let [_, z, v1, w, _] = *s;
    let v2 = v1 - w;
    match model {
        // x1'' = −γ(x1' − x2') − (x1 − x2), x2'' = −x1''.
        DissipationModel::MomentumConserving => {
            let a1 = -g * w - z;
            [v1, w, a1, 2.0 * a1, g * w * w]
        }
        // x1'' = −γ x1' − (x1 − x2), x2'' = −γ x2' + (x1 − x2).
        DissipationModel::MomentumDissipating => [
            v1,
            w,
            -g * v1 - z,
            -g * w - 2.0 * z,
            g * (v1 * v1 + v2 * v2),
        ],
    }
}

/// One classical RK4 step; `comp` carries Kahan compensation of the state across steps.
fn rk4(model: DissipationModel, g: f64, s: &S, comp: &mut S, h: f64) -> S {
    let add = |a: &S, b: &S, k: f64| -> S { std::array::from_fn(|i| a[i] + k * b[i]) };
    let k1 = rhs(model, g, s);
    let k2 = rhs(model, g, &add(s, &k1, h / 2.0));
    let k3 = rhs(model, g, &add(s, &k2, h / 2.0));
    let k4 = rhs(model, g, &add(s, &k3, h));
    std::array::from_fn(|i| {
        let y = h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) - comp[i];
        let t = s[i] + y;
        comp[i] = (t - s[i]) - y;
        t
    })
}

/// Integrate from first touch until the overlap returns to zero; the end is located by
/// bisection on the size of a final RK4 step. Returns (u1, u2, dissipated work, contact time).
fn contact(model: DissipationModel, g: f64, v1: f64, v2: f64) -> (f64, f64, f64, f64) {
    let h = 2e-4;
    let mut s: S = [0.0, 0.0, v1, v1 - v2, 0.0];
    let mut comp: S = [0.0; 5];
    let mut k = 0u64;
    loop {
        let mut c = comp;
        let n = rk4(model, g, &s, &mut c, h);
        if n[1] <= 0.0 && k > 0 {
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                let m = rk4(model, g, &s, &mut comp.clone(), mid);
                if m[1] > 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
                if hi - lo < 1e-17 {
                    break;
                }
            }
            let e = rk4(model, g, &s, &mut comp.clone(), 0.5 * (lo + hi));
            return (e[2], e[2] - e[3], e[4], k as f64 * h + 0.5 * (lo + hi));
        }
        s = n;
        comp = c;
        k += 1;
    }
}

#[test]
fn maps_match_the_integrated_contact_equations_to_1e_12() {
    let vels = [
        (1.0, -1.0),
        (2.5, 0.3),
        (-0.2, -3.1),
        (4.0, 3.999),
        (0.7, -2.2),
    ];
    let cases: [(DissipationModel, &[f64]); 2] = [
        (
            DissipationModel::MomentumConserving,
            &[1e-6, 1e-3, 0.1, 0.5, 1.0, 1.3, 1.41, 1.414],
        ),
        (
            DissipationModel::MomentumDissipating,
            &[1e-6, 1e-3, 0.1, 1.0, 2.0, 2.8, 2.828],
        ),
    ];
    let mut worst: f64 = 0.0;
    for (model, gammas) in cases {
        for &g in gammas {
            for &(v1, v2) in &vels {
                let (u1, u2, w, t_end) = contact(model, g, v1, v2);
                let (m1, m2, de) = match model {
                    DissipationModel::MomentumConserving => ModelM::new(g).collide(v1, v2),
                    DissipationModel::MomentumDissipating => ModelD::new(g).collide(v1, v2),
                };
                let scale = f64::max(v1.abs(), v2.abs());
                let err = f64::max((u1 - m1).abs(), (u2 - m2).abs()) / scale;
                worst = worst.max(err);
                assert!(
                    err < 1e-12,
                    "{model:?} γ={g} v=({v1},{v2}): ODE ({u1},{u2}) map ({m1},{m2})"
                );
                let e0 = 0.5 * (v1 * v1 + v2 * v2);
                assert!(
                    (w - de).abs() < 1e-12 * e0,
                    "{model:?} γ={g}: ΔE ODE {w} map {de}"
                );
                let t0 = model.contact_time(g);
                assert!(
                    (t_end - t0).abs() < 1e-9 * t0,
                    "{model:?} γ={g}: contact lasted {t_end}, t0 = {t0}"
                );
            }
        }
    }
    eprintln!("worst relative velocity error map vs ODE: {worst:.2e}");
}
