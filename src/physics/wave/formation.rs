//! The formation run behind the prediction: the kicked chain integrated only in a short
//! window that moves with the leading pulse (PHYSICS.md §4), until the pulse is a steady
//! wave — then the exact solitary wave of the amplitude it settled to carries it on — or to
//! the end of the fit window where it never settles (strong precompression, gravity).
//!
//! **Window.** Grains ahead of the pulse are exactly at rest (the static state has zero
//! residual force in the G = F(d) − F(δ) form), so the window starts where the motion has
//! not yet arrived: it reaches `AHEAD` grains past the fastest grain, and further while the
//! precursor there moves faster than 1e-13 of the pulse. Grains more than `BACK` behind the
//! fastest grain are dropped: the grain left last is an end pushed by the static force, as
//! grain 1 is. The cut sends a disturbance forward no faster than the sound speed behind the
//! pulse, which the leading pulse outruns (sonic vacuum: the grains behind are apart;
//! precompressed: the pulse is supersonic, or a linear front that lags c0·t by only ~n^{1/3});
//! `tests/wave_formation.rs` checks that doubling `BACK` and `AHEAD` moves no speed by more
//! than 1e-6.
//!
//! **Integration.** Yoshida's fourth-order symplectic composition of velocity Verlet (three
//! force evaluations a step; symplectic, so the pulse loses no energy to the integrator, as
//! RK4's would, and its amplitude and speed stay put once it has formed), with a fixed step
//! κ/Ω, Ω² = 4F'(d_max) the highest frequency of the lattice at the BCA's largest
//! compression. The time of each grain's velocity maximum (its arrival, as the simulation's
//! `pulse_speed` fit uses it) and each contact's largest strain are located inside a step by
//! the quintic Hermite interpolant of the step's end values, slopes and curvatures (velocity,
//! acceleration, jerk).

use crate::physics::bca;

/// The window and the step: grains kept ahead of the fastest grain (at least) and behind
/// it, and the step in units of the lattice's shortest period / 2π.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tuning {
    pub ahead: usize,
    pub back: usize,
    pub kappa: f64,
}

impl Tuning {
    pub const DEFAULT: Tuning = Tuning {
        ahead: 8,
        back: 20,
        kappa: 0.25,
    };
}
/// First grain at which settling is tested, and the test's window.
const SETTLE_FROM: usize = 40;
const SETTLE_WINDOW: usize = 10;
/// Settled: two successive 10-grain local speeds differ by less than this (relative).
const SETTLE_TOL: f64 = 2e-6;

/// The static load of the chain's contacts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Load {
    /// Every contact at overlap δ (0: sonic vacuum), no wall.
    Uniform(f64),
    /// A column under gravity g: contact j (below grain j, 0-based) carries (j+1)·g; grain
    /// N−1 rests on a wall carrying N·g.
    Gravity(f64),
}

#[derive(Clone, Debug)]
pub struct Formation {
    /// Time of each grain's velocity maximum (0-based; grain 0 at t = 0); NaN beyond the run.
    pub arrival: Vec<f64>,
    /// Largest strain of each contact minus its static overlap; NaN beyond the run.
    pub peak_strain: Vec<f64>,
    /// The grain by which the pulse had settled into a steady wave (uniform load only).
    pub settled: Option<usize>,
    /// The time step and the RK4 steps taken.
    pub dt: f64,
    pub steps: usize,
}

/// One contact's static overlap δ and force F(δ): G(w) = F(δ + w) − F(δ) is exactly 0 at
/// w = 0 (the static state stays at rest), and its round-off, ε·F(δ), is far below the
/// pulse's force even for the weakest pulses of the table (A/δ ≈ 0.004).
#[derive(Clone, Copy, Debug)]
struct Law {
    delta: f64,
    f0: f64,
    b: f64,
}

impl Law {
    fn new(b: f64, delta: f64) -> Law {
        Law {
            delta,
            f0: force(b, delta),
            b,
        }
    }
    fn rise(&self, w: f64) -> f64 {
        force(self.b, self.delta + w) - self.f0
    }
}

/// F(d) = d^{3/2} + B̃ d^6 for d > 0, else 0.
#[inline]
fn force(b: f64, d: f64) -> f64 {
    if d > 0.0 {
        let d2 = d * d;
        d * d.sqrt() + b * d2 * d2 * d2
    } else {
        0.0
    }
}

struct Contacts {
    b: f64,
    load: Load,
    n: usize,
    laws: Vec<Law>,
    wall: Option<Law>,
}

impl Contacts {
    fn new(b: f64, load: Load, n: usize) -> Contacts {
        let wall = match load {
            Load::Gravity(g) => Some(Law::new(b, bca::static_overlap(b, n as f64 * g))),
            Load::Uniform(_) => None,
        };
        Contacts {
            b,
            load,
            n,
            laws: Vec::new(),
            wall,
        }
    }
    fn delta(&self, j: usize) -> f64 {
        match self.load {
            Load::Uniform(d) => d,
            Load::Gravity(g) => bca::static_overlap(self.b, (j + 1) as f64 * g),
        }
    }
    /// Laws of contacts 0..=j ready.
    fn reach(&mut self, j: usize) {
        while self.laws.len() <= j.min(self.n.saturating_sub(2)) && self.laws.len() < self.n - 1 {
            let d = self.delta(self.laws.len());
            self.laws.push(Law::new(self.b, d));
        }
    }
    /// G_j for contact j given the displacements of grains j and j+1 (u_N = 0: the wall).
    /// F'(δ_j + w) for contact j (0 when open).
    fn stiffness(&self, j: usize, w: f64) -> f64 {
        let d = self.overlap(j) + w;
        if d <= 0.0 {
            0.0
        } else {
            1.5 * d.sqrt() + 6.0 * self.b * d.powi(5)
        }
    }
    fn overlap(&self, j: usize) -> f64 {
        if j + 1 < self.n {
            self.laws[j].delta
        } else {
            self.wall.as_ref().map_or(0.0, |w| w.delta)
        }
    }
    fn rise(&self, j: usize, uj: f64, uk: f64) -> f64 {
        if j + 1 < self.n {
            self.laws[j].rise(uj - uk)
        } else {
            self.wall.as_ref().map_or(0.0, |w| w.rise(uj))
        }
    }
}

/// Where the quintic Hermite interpolant of a step (end values y, first derivatives m and
/// second derivatives q, both scaled by the step: m = h y', q = h² y'') has its maximum,
/// given m0 > 0 ≥ m1: the root s in (0, 1] of its derivative (bisection), and its value.
fn hermite_max(y: [f64; 2], m: [f64; 2], q: [f64; 2]) -> (f64, f64) {
    let slope = |s: f64| {
        let (s2, s3, s4) = (s * s, s * s * s, s * s * s * s);
        (y[1] - y[0]) * (30.0 * s2 - 60.0 * s3 + 30.0 * s4)
            + m[0] * (1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4)
            + q[0] * 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4)
            + m[1] * (-12.0 * s2 + 28.0 * s3 - 15.0 * s4)
            + q[1] * 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4)
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..56 {
        let mid = 0.5 * (lo + hi);
        if slope(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let s = 0.5 * (lo + hi);
    let (s2, s3, s4, s5) = (s * s, s.powi(3), s.powi(4), s.powi(5));
    let value = y[0] * (1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5)
        + m[0] * (s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5)
        + q[0] * 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5)
        + y[1] * (10.0 * s3 - 15.0 * s4 + 6.0 * s5)
        + m[1] * (-4.0 * s3 + 7.0 * s4 - 3.0 * s5)
        + q[1] * 0.5 * (s3 - 2.0 * s4 + s5);
    (s, value)
}

/// Yoshida's fourth-order symplectic composition of three velocity-Verlet substeps.
const YOSHIDA: [f64; 3] = {
    // w1 = 1 / (2 − 2^{1/3}), w0 = 1 − 2 w1
    let w1 = 1.351_207_191_959_657_8;
    [w1, 1.0 - 2.0 * w1, w1]
};

struct State {
    u: Vec<f64>,
    v: Vec<f64>,
}

/// Accelerations of grains lo..hi into `a` (indexed like u): G_{lo−1} = 0 (the end left by
/// the dropped grains, or grain 0's), grain hi and beyond at rest.
fn accel(c: &Contacts, u: &[f64], lo: usize, hi: usize, a: &mut [f64]) {
    let mut behind = 0.0;
    for k in lo..hi {
        let next = if k + 1 < hi { u[k + 1] } else { 0.0 };
        let g = c.rise(k, u[k], next);
        a[k] = behind - g;
        behind = g;
    }
}

/// The jerk ȧ_k = F'(d_{k−1}) ḋ_{k−1} − F'(d_k) ḋ_k of grain k in the window.
fn jerk(c: &Contacts, u: &[f64], v: &[f64], lo: usize, hi: usize, k: usize) -> f64 {
    let at = |w: &[f64], j: usize| if j < hi { w[j] } else { 0.0 };
    let contact = |j: usize| {
        let w = u[j] - at(u, j + 1);
        let dd = v[j] - at(v, j + 1);
        c.stiffness(j, w) * dd
    };
    let behind = if k > lo { contact(k - 1) } else { 0.0 };
    behind - contact(k)
}

/// Integrates the kicked chain of `n` grains in the moving window until grain `last`
/// (0-based) has arrived, or (uniform load, `settle`) until the pulse has settled.
pub fn run(b: f64, load: Load, n: usize, last: usize, settle: bool) -> Formation {
    run_tuned(b, load, n, last, settle, Tuning::DEFAULT)
}

/// As `run` with another window or step (for convergence checks).
#[allow(clippy::needless_range_loop)] // grains k and k ± 1 of several arrays at once
pub fn run_tuned(
    b: f64,
    load: Load,
    n: usize,
    last: usize,
    settle: bool,
    tune: Tuning,
) -> Formation {
    let last = last.min(n - 1);
    let mut c = Contacts::new(b, load, n);
    let deepest = match load {
        Load::Uniform(d) => d,
        Load::Gravity(g) => bca::static_overlap(b, n as f64 * g),
    };
    let d_max = if deepest > 0.0 {
        bca::precompressed(b, deepest).z_max
    } else {
        bca::sonic(b).z_max
    };
    let omega = (4.0 * (1.5 * d_max.sqrt() + 6.0 * b * d_max.powi(5))).sqrt();
    let dt = tune.kappa / omega;
    let mut s = State {
        u: vec![0.0; 2],
        v: vec![1.0, 0.0],
    };
    let mut arrival = vec![f64::NAN; n];
    let mut best_v = vec![f64::NEG_INFINITY; n];
    let mut peak = vec![f64::NAN; n];
    arrival[0] = 0.0;
    best_v[0] = 1.0;
    let (mut lo, mut hi) = (0usize, 2usize.min(n));
    c.reach(hi);
    let grow = |s: &mut State, hi: usize| {
        while s.u.len() < hi + 1 {
            s.u.push(0.0);
            s.v.push(0.0);
        }
    };
    grow(&mut s, hi);
    let len = s.u.len();
    let mut a0 = vec![0.0; len];
    let (mut u0, mut v0, mut a_start) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    accel(&c, &s.u, lo, hi, &mut a0);
    let mut t = 0.0;
    let mut steps = 0usize;
    let mut settled = None;
    let mut done_to = 0usize; // arrivals final for grains ≤ done_to
    // a generous bound: the sonic BCA's time to `last` (the slowest chain), many times over
    let t_cap = 50.0 * (last as f64 + 10.0) / bca::sonic(b).speed;
    while t < t_cap {
        u0[lo..hi].copy_from_slice(&s.u[lo..hi]);
        v0[lo..hi].copy_from_slice(&s.v[lo..hi]);
        a_start[lo..hi].copy_from_slice(&a0[lo..hi]);
        for w in YOSHIDA {
            let h = w * dt;
            for k in lo..hi {
                s.v[k] += 0.5 * h * a0[k];
                s.u[k] += h * s.v[k];
            }
            accel(&c, &s.u, lo, hi, &mut a0);
            for k in lo..hi {
                s.v[k] += 0.5 * h * a0[k];
            }
        }
        steps += 1;
        // velocity maxima (a: + → ≤ 0) and strain maxima (ḋ: + → ≤ 0) inside the step
        let h2 = dt * dt;
        for k in lo..hi {
            let (am, ap) = (a_start[k], a0[k]);
            if am > 0.0 && ap <= 0.0 && k > 0 {
                let q = [
                    h2 * jerk(&c, &u0, &v0, lo, hi, k),
                    h2 * jerk(&c, &s.u, &s.v, lo, hi, k),
                ];
                let (sf, val) = hermite_max([v0[k], s.v[k]], [am * dt, ap * dt], q);
                if val > best_v[k] {
                    best_v[k] = val;
                    arrival[k] = t + sf * dt;
                }
            }
            let nx = |w: &[f64]| if k + 1 < hi { w[k + 1] } else { 0.0 };
            let (dm, dp) = (v0[k] - nx(&v0), s.v[k] - nx(&s.v));
            if dm > 0.0 && dp <= 0.0 {
                let y = [u0[k] - nx(&u0), s.u[k] - nx(&s.u)];
                let q = [h2 * (a_start[k] - nx(&a_start)), h2 * (a0[k] - nx(&a0))];
                let (_, val) = hermite_max(y, [dm * dt, dp * dt], q);
                if val > peak[k] || peak[k].is_nan() {
                    peak[k] = val;
                }
            }
        }
        t += dt;
        // the fastest grain, the window's ends
        let kmax = (lo..hi).fold(lo, |m, k| if s.v[k] > s.v[m] { k } else { m });
        let vmax = s.v[kmax];
        let mut new_hi = hi.max((kmax + tune.ahead + 1).min(n));
        grow(&mut s, new_hi);
        while new_hi < n && s.v[new_hi - 1].abs() > 1e-13 * vmax.abs() {
            new_hi += 1;
            grow(&mut s, new_hi);
        }
        let grew = new_hi != hi;
        if grew {
            c.reach(new_hi);
            for vec in [&mut a0, &mut u0, &mut v0, &mut a_start] {
                vec.resize(s.u.len(), 0.0);
            }
            hi = new_hi;
        }
        let new_lo = lo.max(kmax.saturating_sub(tune.back));
        if new_lo != lo || grew {
            lo = new_lo;
            accel(&c, &s.u, lo, hi, &mut a0);
        }
        // arrivals are final for grains well behind the fastest one
        while done_to + 3 < kmax && done_to < last {
            done_to += 1;
            if settle
                && matches!(load, Load::Uniform(_))
                && done_to >= SETTLE_FROM
                && done_to.is_multiple_of(SETTLE_WINDOW)
            {
                let fit = |from: usize| {
                    let pts: Vec<(f64, f64)> = (from..from + SETTLE_WINDOW)
                        .map(|k| (arrival[k], k as f64))
                        .collect();
                    crate::physics::chain::observe::speed_fit(&pts)
                };
                if let (Some(s1), Some(s2)) = (
                    fit(done_to - 2 * SETTLE_WINDOW),
                    fit(done_to - SETTLE_WINDOW),
                ) && ((s2 - s1) / s2).abs() < SETTLE_TOL
                {
                    settled = Some(done_to);
                }
            }
            if settled.is_some() {
                break;
            }
        }
        if settled.is_some() || done_to >= last {
            break;
        }
    }
    let end = settled.unwrap_or(done_to);
    for t in arrival.iter_mut().skip(end + 1) {
        *t = f64::NAN;
    }
    Formation {
        arrival,
        peak_strain: peak,
        settled,
        dt,
        steps,
    }
}
