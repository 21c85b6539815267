//! The exact discrete solitary wave of the O-ring chain (PHYSICS.md §4): the strain
//! r(ξ) = d_k(t), ξ = k − c t, with
//!
//! ```text
//! c² r'' = F(r(ξ+1)) − 2F(r(ξ)) + F(r(ξ−1)),   r → δ as |ξ| → ∞,   A = max r − δ
//! ```
//!
//! **Method.** Integrated twice, the equation is c² u = Λ * G(u) (u = r − δ, G(u) = F(δ+u) −
//! F(δ), Λ the unit tent, symbol sinc²(k/2)): the fixed-point form of English & Pego (2005).
//! It is solved on a periodic grid by a Petviashvili-type iteration in Fourier space
//! (Ahnert & Pikovsky, PRE 79, 026209, 2009): the linear part c0² u (c0² = F'(δ)) is
//! inverted exactly, and instead of Petviashvili's stabilising factor the speed is chosen at
//! every iteration so that u(0) = A — the amplitude is the input, c the output (`grid.rs`).
//! The profile is even, the grid symmetric, and each iterate is symmetrised, so the
//! translation mode never grows. The contact law is evaluated without cancellation about δ
//! (`law.rs`), so weak pulses (A ≪ δ) keep full relative precision in c² − c0².
//!
//! **Convergence.** The iteration converges linearly, typically in 20–80 iterations, to
//! round-off. The discretisation converges spectrally in the points per grain m (the strain
//! is analytic in a strip), and the error of the finite box L decays like the tails: super-
//! exponentially in sonic vacuum (r ~ exp(−C (3/2)^|ξ|)... any L ≥ 32 is enough), like
//! e^{−κ|ξ|} with c² κ² = 4 c0² sinh²(κ/2) under precompression, so L is chosen with
//! κ L/2 ≥ 38 (tails below 1e-16 A). Every solve is repeated with 2m and with 2L and the
//! spread of the three speeds is reported (`Wave::refinement`); it is ≤ 1e-13 relative
//! wherever tested. The residual of the travelling-wave equation in its differential form
//! (spectral r'', exact unit shifts) is reported too (`measure.rs`).

pub mod compare;
mod fft;
pub mod formation;
mod grid;
mod inverse;
mod law;
mod measure;
pub mod predict;

pub use inverse::{Warm, amplitude_for_speed, for_energy, for_energy_warm};

use law::Law;
use serde::Serialize;
use thiserror::Error;

/// Points per grain of the base grid (the refinement doubles it).
pub const PER_GRAIN: usize = 16;
/// Most grid points of one solve (2^21: ~100 MB of work arrays at most).
pub const MAX_POINTS: usize = 1 << 21;

#[derive(Clone, Debug, PartialEq, Error)]
pub enum WaveError {
    #[error("b = {0}: expected a finite number ≥ 0")]
    B(f64),
    #[error("delta = {0}: expected a finite number ≥ 0")]
    Delta(f64),
    #[error("amplitude = {0}: expected a finite number > 0")]
    Amplitude(f64),
    #[error("speed = {0}: expected a finite number > the sound speed c0 = √F'(δ) = {1}")]
    Speed(f64, f64),
    #[error(
        "amplitude {amp} is too weak for δ = {delta}: the wave is ~{width:.0} grains wide and needs more than {MAX_POINTS} grid points (accepted: A/δ ≳ 1e-5)"
    )]
    TooWide { amp: f64, delta: f64, width: f64 },
    #[error("grains = {0}: a prediction needs a chain of at least 6 grains")]
    Grains(usize),
    #[error("the formation run did not bring the pulse to grain {0}")]
    Formation(usize),
    #[error(
        "the iteration did not converge (b = {b}, δ = {delta}, A = {amp}; grid L = {length}, m = {per_grain})"
    )]
    NoConvergence {
        b: f64,
        delta: f64,
        amp: f64,
        length: usize,
        per_grain: usize,
    },
}

/// One refinement level: grid and the speed it gives.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Level {
    /// Box length in grains and points per grain.
    pub length: usize,
    pub per_grain: usize,
    pub speed: f64,
    pub iterations: usize,
    /// max |u_{n+1} − u_n| / A at the last iteration.
    pub last_change: f64,
}

/// The solitary wave, on the base grid, with its refinement study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Wave {
    pub b: f64,
    pub delta: f64,
    /// A = max r − δ.
    pub amplitude: f64,
    /// c, grains per unit time.
    pub speed: f64,
    /// √F'(δ): the speed of sound (0 in sonic vacuum).
    pub sound_speed: f64,
    /// Energy above the static state: ∫ [V²/2 + V(r) − V(δ) − F(δ)(r − δ)] dξ (equal to the
    /// sum over grains at any time).
    pub energy: f64,
    /// Σ v_k = ∫ V dξ.
    pub momentum: f64,
    /// |momentum − c ∫ u| / momentum: an identity of the exact wave.
    pub momentum_identity: f64,
    /// Relative residual of c² r'' = Δ₂F(r) on the base grid.
    pub residual: f64,
    /// max |u| / A over the outer tenth of the box.
    pub tail: f64,
    /// max |Δc| / c over the refinement levels.
    pub refinement_spread: f64,
    /// Base grid, 2m, 2L.
    pub refinement: Vec<Level>,
    /// Velocity maximum (grain velocity at the wave's centre-of-velocity).
    pub max_velocity: f64,
    /// Grid: ξ_i = xi0 + i h, i < strain.len().
    #[serde(skip)]
    pub xi0: f64,
    #[serde(skip)]
    pub h: f64,
    /// r(ξ_i) (strain of contact k at ξ = k − ct), increasing ξ.
    #[serde(skip)]
    pub strain: Vec<f64>,
    /// V(ξ_i): velocity of grain k at ξ = k − ct.
    #[serde(skip)]
    pub velocity: Vec<f64>,
}

fn check(b: f64, delta: f64) -> Result<Law, WaveError> {
    if !(b.is_finite() && b >= 0.0) {
        return Err(WaveError::B(b));
    }
    if !(delta.is_finite() && delta >= 0.0) {
        return Err(WaveError::Delta(delta));
    }
    Ok(Law::new(b, delta))
}

/// Tail decay rate κ of a wave of speed c: c κ = 2 c0 sinh(κ/2) (∞ in sonic vacuum).
fn decay_rate(c0: f64, c: f64) -> f64 {
    if c0 == 0.0 {
        return f64::INFINITY;
    }
    let ratio = c / c0;
    if ratio <= 1.0 {
        return 0.0;
    }
    // sinh(x)/x = ratio, x = κ/2: Newton from above (the function is convex, increasing).
    let mut x = (6.0 * (ratio - 1.0)).sqrt().max(2.0 * ratio.ln() + 2.0);
    for _ in 0..100 {
        let f = x.sinh() / x - ratio;
        let d = (x.cosh() * x - x.sinh()) / (x * x);
        let next = x - f / d;
        if next.is_nan() || next <= 0.0 || (next - x).abs() < 1e-15 * x {
            x = next.max(1e-300);
            break;
        }
        x = next;
    }
    2.0 * x
}

/// `Fast`: tails below e^{−FAST_DECADES} A, iteration stopped at a change FAST_TOL·A.
const FAST_DECADES: f64 = 14.0;
const FAST_TOL: f64 = 1e-10;

/// How finely a wave is resolved: `Full` (tails below 1e-16 A, 16 points a grain: c to
/// round-off) or `Fast` (tails below 1e-9 A, 8 points a grain: c to ~1e-9, for predictions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Precision {
    Full,
    Fast,
}

impl Precision {
    fn per_grain(self) -> usize {
        match self {
            Precision::Full => PER_GRAIN,
            Precision::Fast => PER_GRAIN / 2,
        }
    }
    /// Points a grain on a box of `length` grains: a fast solve of a wide wave (box > 64
    /// grains: the wave is many grains wide) needs only 4.
    fn per_grain_at(self, length: usize) -> usize {
        match self {
            Precision::Fast if length > 64 => PER_GRAIN / 4,
            _ => self.per_grain(),
        }
    }
    fn tol(self) -> f64 {
        match self {
            Precision::Full => 1e-14,
            Precision::Fast => FAST_TOL,
        }
    }
    fn decades(self) -> f64 {
        match self {
            Precision::Full => 38.0,
            Precision::Fast => FAST_DECADES,
        }
    }
    /// Stopping tolerance of the secant on ln E.
    fn energy_tol(self) -> f64 {
        match self {
            Precision::Full => 1e-14,
            Precision::Fast => FAST_TOL * 1e4,
        }
    }
}

/// Box length (a power of two ≥ 32) for tails below e^{−decades} A at speed estimate c.
fn box_length(c0: f64, c: f64, p: Precision) -> Option<usize> {
    let kappa = decay_rate(c0, c);
    let half = p.decades() / kappa + 8.0;
    let need = (2.0 * half).max(32.0);
    if !need.is_finite() || need * p.per_grain() as f64 > MAX_POINTS as f64 {
        return None;
    }
    Some((need.ceil() as usize).next_power_of_two())
}

fn grid_speed(law: &Law, amp: f64, length: usize, m: usize) -> Result<grid::GridWave, WaveError> {
    grid_from(law, amp, length, m, None, Precision::Full)
}

fn grid_from(
    law: &Law,
    amp: f64,
    length: usize,
    m: usize,
    init: Option<(&[f64], f64)>,
    p: Precision,
) -> Result<grid::GridWave, WaveError> {
    grid::solve(law, amp, length, m, init, p.tol()).ok_or(WaveError::NoConvergence {
        b: law.b,
        delta: law.delta,
        amp,
        length,
        per_grain: m,
    })
}

/// Speed of the wave of amplitude A on the automatic base grid only (no refinement): the
/// fast path for root finding.
fn quick(law: &Law, amp: f64) -> Result<(f64, usize), WaveError> {
    quick_at(law, amp, Precision::Full).map(|(w, l)| (w.c2.sqrt(), l))
}

fn quick_at(law: &Law, amp: f64, p: Precision) -> Result<(grid::GridWave, usize), WaveError> {
    quick_from(law, amp, p, None)
}

/// As `quick_at`, warm-started from an earlier wave (its profile, amplitude and box).
fn quick_from(
    law: &Law,
    amp: f64,
    p: Precision,
    init: Option<(&[f64], f64, usize)>,
) -> Result<(grid::GridWave, usize), WaveError> {
    let too_wide = || WaveError::TooWide {
        amp,
        delta: law.delta,
        width: (2.0 * law.delta / amp).sqrt(),
    };
    let c0 = law.c02.sqrt();
    let guess = (law.c02 + law.f2.min(1e300) * amp / 3.0).sqrt();
    let mut length = box_length(c0, guess, p).ok_or_else(too_wide)?;
    if let Some((_, _, l)) = init {
        length = length.max(l);
    }
    loop {
        let start = init.and_then(|(u, a, l)| (l == length).then_some((u, a)));
        let w = grid_from(law, amp, length, p.per_grain_at(length), start, p)?;
        let c = w.c2.sqrt();
        let need = box_length(c0, c, p).ok_or_else(too_wide)?;
        if need <= length {
            return Ok((w, length));
        }
        length = need;
    }
}

/// The solitary wave of amplitude A, with the refinement study.
pub fn with_amplitude(b: f64, delta: f64, amp: f64) -> Result<Wave, WaveError> {
    let law = check(b, delta)?;
    if !(amp.is_finite() && amp > 0.0) {
        return Err(WaveError::Amplitude(amp));
    }
    let (_, length) = quick(&law, amp)?;
    let base = grid_speed(&law, amp, length, PER_GRAIN)?;
    let mut levels = vec![Level {
        length,
        per_grain: PER_GRAIN,
        speed: base.c2.sqrt(),
        iterations: base.iterations,
        last_change: base.last_change,
    }];
    for (l, m) in [(length, 2 * PER_GRAIN), (2 * length, PER_GRAIN)] {
        if l * m <= MAX_POINTS {
            let w = grid_speed(&law, amp, l, m)?;
            levels.push(Level {
                length: l,
                per_grain: m,
                speed: w.c2.sqrt(),
                iterations: w.iterations,
                last_change: w.last_change,
            });
        }
    }
    let c = base.c2.sqrt();
    let spread = levels
        .iter()
        .map(|lv| (lv.speed - c).abs() / c)
        .fold(0.0, f64::max);
    let meas = measure::measure(&law, base.c2, amp, &base.u, PER_GRAIN);
    let n = base.u.len();
    let h = 1.0 / PER_GRAIN as f64;
    // FFT order → increasing ξ from −L/2.
    let sorted = |v: &[f64]| -> Vec<f64> { (0..n).map(|i| v[(i + n / 2) % n]).collect() };
    let strain: Vec<f64> = sorted(&base.u).into_iter().map(|x| x + delta).collect();
    let velocity = sorted(&meas.velocity);
    let max_velocity = velocity.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Ok(Wave {
        b,
        delta,
        amplitude: amp,
        speed: c,
        sound_speed: law.c02.sqrt(),
        energy: meas.energy,
        momentum: meas.momentum,
        momentum_identity: (meas.momentum - meas.momentum_from_strain).abs() / meas.momentum,
        residual: meas.residual,
        tail: meas.tail,
        refinement_spread: spread,
        refinement: levels,
        max_velocity,
        xi0: -((n / 2) as f64) * h,
        h,
        strain,
        velocity,
    })
}

/// Speed of the wave of amplitude A for F(d) = hertz·d^{3/2} + b d^6 on one given grid
/// (`length` grains a power of two, `per_grain` points a grain, a power of two): for
/// convergence and scaling studies. `None`: the grid is not of that form, or no convergence.
pub fn speed_on_grid(
    hertz: f64,
    b: f64,
    delta: f64,
    amp: f64,
    length: usize,
    per_grain: usize,
) -> Option<f64> {
    let n = length.checked_mul(per_grain)?;
    if !(n.is_power_of_two() && (2..=MAX_POINTS).contains(&n) && per_grain >= 2) {
        return None;
    }
    if !(hertz >= 0.0 && b >= 0.0 && delta >= 0.0 && amp > 0.0 && hertz + b > 0.0) {
        return None;
    }
    let law = Law::weighted(hertz, b, delta);
    grid::solve(&law, amp, length, per_grain, None, 1e-14).map(|w| w.c2.sqrt())
}

/// Speed c(A) alone, on the base grid (no refinement, no profile): ~1–10 ms.
pub fn speed(b: f64, delta: f64, amp: f64) -> Result<f64, WaveError> {
    let law = check(b, delta)?;
    if !(amp.is_finite() && amp > 0.0) {
        return Err(WaveError::Amplitude(amp));
    }
    Ok(quick(&law, amp)?.0)
}

/// Speed c(A) on the `Fast` base grid (c to ~1e-9): for predictions.
pub fn speed_fast(b: f64, delta: f64, amp: f64) -> Result<f64, WaveError> {
    let law = check(b, delta)?;
    if !(amp.is_finite() && amp > 0.0) {
        return Err(WaveError::Amplitude(amp));
    }
    Ok(quick_at(&law, amp, Precision::Fast)?.0.c2.sqrt())
}
