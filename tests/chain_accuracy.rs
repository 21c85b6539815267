//! Accuracy of the chain integrators against independent truths: convergence orders on a
//! smooth case, energy conservation, Verlet's time reversibility, and the pulse speed
//! against the binary collision approximation's closed form.

#![allow(clippy::needless_range_loop)] // index loops over several parallel arrays read clearer here

use grainline::physics::chain::ChainSim;
use grainline::physics::chain::law::Hertz;
use grainline::physics::chain::load::Uniform;
use grainline::physics::chain::params::{ChainObserve, ChainParams, IntegratorParams, Method};
use grainline::physics::integrate::avec::AVec;
use grainline::physics::integrate::dop853::{self, DopWork};
use grainline::physics::integrate::{Span, rk4, verlet};

/// The smooth case: 8 grains at precompression δ = 4 with the pure 3/2 law. The unit impact
/// moves contacts by < 0.5, so no contact ever opens and the right-hand side is analytic.
const N: usize = 8;
const DELTA: f64 = 4.0;
const T: f64 = 4.0;

fn smooth() -> Uniform<Hertz> {
    Uniform::new(Hertz, DELTA, false)
}

fn init() -> (Vec<f64>, Vec<f64>) {
    let mut v = vec![0.0; N];
    v[0] = 1.0;
    (vec![0.0; N], v)
}

/// Reference: DOP853 with fixed step 1e-3 (error ~1e-20, far below all others).
fn reference() -> Vec<f64> {
    dop_fixed(1e-3)
}

fn dop_fixed(h: f64) -> Vec<f64> {
    let c = smooth();
    let (mut x, mut v) = init();
    let mut w = DopWork::new(N);
    let span = Span::full(N);
    dop853::init(&c, &x, &mut w, span);
    let steps = (T / h).round() as usize;
    for _ in 0..steps {
        dop853::attempt(&c, &x, &v, &mut w, span, h, None);
        dop853::accept(&c, &mut x, &mut v, &mut w, span);
    }
    x.into_iter().chain(v).collect()
}

fn rk4_fixed(h: f64) -> Vec<f64> {
    let c = smooth();
    let (mut x, mut v) = init();
    let mut w = rk4::Rk4Work::new(N);
    for _ in 0..(T / h).round() as usize {
        rk4::step(&c, &mut x, &mut v, &mut w, Span::full(N), h);
    }
    x.into_iter().chain(v).collect()
}

fn verlet_fixed(h: f64) -> Vec<f64> {
    let c = smooth();
    let (mut x, mut v) = init();
    let mut a = vec![0.0; N];
    for _ in 0..(T / h).round() as usize {
        verlet::step(&c, &mut x, &mut v, &mut a, Span::full(N), h);
    }
    x.into_iter().chain(v).collect()
}

/// Positions at t = i·s, i = -M..=M, from the DOP853 reference run forward and backward.
const M: i32 = 5;
fn trajectory(s: f64) -> Vec<Vec<f64>> {
    let c = smooth();
    let mut out = vec![vec![]; (2 * M + 1) as usize];
    for dir in [1.0, -1.0] {
        let (mut x, mut v) = init();
        let mut w = DopWork::new(N);
        let span = Span::full(N);
        dop853::init(&c, &x, &mut w, span);
        out[M as usize] = x.clone();
        let sub = 50;
        for i in 1..=M {
            for _ in 0..sub {
                dop853::attempt(&c, &x, &v, &mut w, span, dir * s / sub as f64, None);
                dop853::accept(&c, &mut x, &mut v, &mut w, span);
            }
            out[(M + dir as i32 * i) as usize] = x.clone();
        }
    }
    out
}

/// Taylor coefficients c_n (in τ = t/s) of each grain's position from a degree-2M fit.
fn taylor(s: f64) -> Vec<[f64; 6]> {
    let traj = trajectory(s);
    let m = (2 * M + 1) as usize;
    (0..N)
        .map(|k| {
            // Solve the Vandermonde system V c = x, V_ij = τ_i^j, τ_i = i - M.
            let mut a: Vec<Vec<f64>> = (0..m)
                .map(|i| {
                    let tau = i as f64 - M as f64;
                    let mut row: Vec<f64> = (0..m).map(|j| tau.powi(j as i32)).collect();
                    row.push(traj[i][k]);
                    row
                })
                .collect();
            for col in 0..m {
                let piv = (col..m)
                    .max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))
                    .unwrap();
                a.swap(col, piv);
                for r in 0..m {
                    if r != col {
                        let f = a[r][col] / a[col][col];
                        for j in col..=m {
                            a[r][j] -= f * a[col][j];
                        }
                    }
                }
            }
            let mut c = [0.0; 6];
            for (n, cn) in c.iter_mut().enumerate() {
                *cn = a[n][m] / a[n][n];
            }
            c
        })
        .collect()
}

/// Gear started from the exact Nordsieck vector (r_n = x^{(n)}(0) dt^n/n!, from a
/// polynomial fit of the reference trajectory): the thesis' start (r2..r5 = 0) is itself an
/// O(dt^3) error in r3 that would show up as a second-order global error.
fn gear_fixed(h: f64) -> Vec<f64> {
    let chain = ChainParams::precompressed(N, 0.0, DELTA);
    let mut integ = IntegratorParams::new(Method::Gear6, h);
    integ.active_region = false;
    let obs = ChainObserve::for_grains(N);
    let s = 0.05;
    let coef = taylor(s);
    let mut st = ChainSim::new(&chain, &integ, &obs).state();
    for (k, c) in coef.iter().enumerate() {
        for n in 0..6 {
            st.arrays[n][k] = c[n] * (h / s).powi(n as i32);
        }
    }
    st.arrays[0][0] = 0.0;
    let mut sim = ChainSim::from_state(&chain, &integ, &obs, &st);
    for _ in 0..(T / h).round() as usize {
        sim.step();
    }
    sim.positions()
        .into_iter()
        .chain(sim.velocities())
        .collect()
}

fn err(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Observed order log2(e(h/2)/e(h/4)) from the two finest steps (errors at h reported too:
/// they show the approach to the asymptotic regime).
fn order(f: impl Fn(f64) -> Vec<f64>, hs: [f64; 3]) -> (f64, [f64; 3]) {
    let r = reference();
    let e = hs.map(|h| err(&f(h), &r));
    ((e[1] / e[2]).log2(), e)
}

#[test]
fn verlet_is_second_order() {
    let (p, e) = order(verlet_fixed, [0.04, 0.02, 0.01]);
    eprintln!("verlet order {p:.3}, errors {e:?}");
    assert!((p - 2.0).abs() < 0.3, "order {p}, errors {e:?}");
}

#[test]
fn rk4_is_fourth_order() {
    let (p, e) = order(rk4_fixed, [0.08, 0.04, 0.02]);
    eprintln!("rk4 order {p:.3}, errors {e:?}");
    assert!((p - 4.0).abs() < 0.3, "order {p}, errors {e:?}");
}

#[test]
fn dop853_is_eighth_order() {
    let (p, e) = order(dop_fixed, [0.4, 0.2, 0.1]);
    eprintln!("dop853 order {p:.3}, errors {e:?}");
    assert!((p - 8.0).abs() < 0.3, "order {p}, errors {e:?}");
}

/// Gear's 6-value corrector for x'' = f(x) has local error O(dt^6) per step in the position
/// (it reproduces Taylor polynomials up to degree 5) and so global order 5, not 6.
#[test]
fn gear6_is_fifth_order_globally() {
    let (p, e) = order(gear_fixed, [0.02, 0.01, 0.005]);
    eprintln!("gear6 order {p:.3}, errors {e:?}");
    assert!((p - 5.0).abs() < 0.3, "order {p}, errors {e:?}");
}

fn run(chain: &ChainParams, method: Method, dt: f64, t_end: f64) -> ChainSim {
    let integ = IntegratorParams {
        tolerance: 1e-10,
        ..IntegratorParams::new(method, dt)
    };
    let mut sim = ChainSim::new(chain, &integ, &ChainObserve::for_grains(chain.grains));
    sim.run_until(t_end, 100).expect("stable");
    sim
}

/// Each integrator conserves the energy of the impact (sonic vacuum, N = 100, t = 60: the
/// pulse is mid-chain) to a level set by its order and step.
#[test]
fn every_integrator_conserves_energy() {
    let chain = ChainParams::sonic_vacuum(100, 1e-5);
    for (m, dt, tol) in [
        (Method::Gear6, 1e-3, 1e-8),
        (Method::Verlet, 2e-4, 1e-8),
        (Method::Rk4, 1e-3, 1e-8),
        (Method::Dop853, 1e-2, 1e-8),
    ] {
        let sim = run(&chain, m, dt, 60.0);
        let s = sim.summary();
        eprintln!(
            "{m:?}: drift {:.3e}, max {:.3e}, steps {}",
            s.energy_drift, s.max_energy_drift, s.steps
        );
        assert_eq!(sim.initial_energy(), 0.5);
        assert!(s.max_energy_drift < tol, "{m:?}: {}", s.max_energy_drift);
    }
}

/// Velocity Verlet run forward then with the velocities reversed returns to the start
/// (to rounding: fused products make each step reversible only up to an ulp).
#[test]
fn verlet_is_time_reversible() {
    let c = smooth();
    let (mut x, mut v) = init();
    let mut a = vec![0.0; N];
    let h = 0.01;
    for _ in 0..1000 {
        verlet::step(&c, &mut x, &mut v, &mut a, Span::full(N), h);
    }
    for vk in &mut v {
        *vk = -*vk;
    }
    for _ in 0..1000 {
        verlet::step(&c, &mut x, &mut v, &mut a, Span::full(N), h);
    }
    let (x0, v0) = init();
    let e = err(&x, &x0).max(
        v.iter()
            .zip(&v0)
            .map(|(p, q)| (p + q).abs())
            .fold(0.0, f64::max),
    );
    assert!(e < 1e-12, "returned within {e}");
}

/// Sonic vacuum, B̃ → 0: the simulated speed is ~2.5% above the binary collision
/// approximation, whose residence time is z_m·(2/5)·B(2/5, 1/2), z_m = (5/8)^{2/5}.
/// Independent check: that closed form (Beta function via Γ from a Lanczos series here).
#[test]
fn sonic_vacuum_speed_is_close_to_the_bca_closed_form() {
    fn ln_gamma(x: f64) -> f64 {
        let g = 7.0;
        let c = [
            0.999_999_999_999_809_9,
            676.520_368_121_885_1,
            -1_259.139_216_722_402_8,
            771.323_428_777_653_1,
            -176.615_029_162_140_6,
            12.507_343_278_686_905,
            -0.138_571_095_265_720_12,
            9.984_369_578_019_572e-6,
            1.505_632_735_149_311_6e-7,
        ];
        let x = x - 1.0;
        let mut a = c[0];
        for (i, ci) in c.iter().enumerate().skip(1) {
            a += ci / (x + i as f64);
        }
        let t = x + g + 0.5;
        0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
    }
    let beta = (ln_gamma(0.4) + ln_gamma(0.5) - ln_gamma(0.9)).exp();
    let zm = (5.0f64 / 8.0).powf(0.4);
    let c_bca = 1.0 / (zm * 0.4 * beta);
    assert!((c_bca - 0.82).abs() < 0.01, "{c_bca}");
    let sim = run(
        &ChainParams::sonic_vacuum(200, 0.0),
        Method::Gear6,
        1e-3,
        200.0,
    );
    let c = sim.summary().pulse_speed.unwrap();
    let rel = (c - c_bca) / c_bca;
    eprintln!("pulse speed {c:.6}, bca {c_bca:.6}, rel {rel:.4}");
    assert!(rel > 0.015 && rel < 0.035, "{c} vs {c_bca}");
}

#[test]
fn aligned_storage_is_zeroed() {
    let a = AVec::zeros(3);
    assert_eq!(&a[..], &[0.0; 3]);
}
