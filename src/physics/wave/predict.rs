//! A pulse-speed prediction from the scene alone (B̃, δ or g, the unit kick, the chain's
//! length), without integrating the N-grain chain: a formation run of the leading pulse in
//! a short co-moving window (`formation.rs`), continued by the exact solitary wave of the
//! amplitude the pulse settled to.
//!
//! **Argument.** A unit kick on grain 1 does not make a solitary wave: the leading pulse
//! forms over the first grains, shedding part of the kick's energy into a dispersive tail,
//! and what it sheds depends on the scene — 0.6 % in sonic vacuum at B̃ = 1e-5, 22 % at
//! δ = 0.5, and at strong precompression (δ ≳ 1 for B̃ ≈ 0, δ ≳ 1 for B̃ = 4) the pulse is
//! still forming, or is the lattice's linear dispersive front, over hundreds of grains.
//! No closed formula maps the kick onto the leading pulse in all these regimes (the energy
//! of the kick carried by one wave is right within 0.1 % only in sonic vacuum; the KdV
//! inverse-scattering soliton of the kick's initial data is 0.5–0.8 % off at δ = 1, 3). The
//! formation itself is local: it happens within a few tens of grains of the leading pulse,
//! which outruns everything behind it. So the kicked chain is integrated in a window of
//! ~40 grains that moves with the pulse; once two successive 10-grain local speeds agree to
//! 2e-6 the pulse is a steady wave, and the exact solitary wave of its amplitude (PHYSICS.md
//! §4, to ~1e-9 in c) carries it to the end of the chain. Where it never settles within the
//! chain the window runs to the end of the fit window: the prediction is then the front's
//! speed over the same grains the simulation's `pulse_speed` fits.
//!
//! Under gravity the static overlap grows with depth and no steady wave exists: the window
//! runs through the column, at the local δ_k of each contact, and local speeds are fitted
//! from its arrival times.

use super::formation::{self, Load};
use super::{WaveError, speed_fast};
use crate::physics::chain::observe::speed_fit;
use serde::Serialize;

/// The kick's energy: unit mass, unit speed.
pub const KICK_ENERGY: f64 = 0.5;

/// The simulation's default fit window for `grains` grains: [min(20, N/5), N − min(10, N/10)).
pub fn fit_window(grains: usize) -> (usize, usize) {
    (20.min(grains / 5), grains - 10.min(grains / 10))
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Prediction {
    /// Predicted pulse speed over the fit window, grains per unit time.
    pub speed: f64,
    /// Amplitude of the leading pulse (max strain − δ) where the formation run stopped.
    pub amplitude: f64,
    /// The grain by which the pulse had settled into a steady wave, and that exact wave's
    /// speed (None: still forming at the end of the fit window).
    pub settled_at: Option<usize>,
    pub wave_speed: Option<f64>,
    pub delta: f64,
    pub sound_speed: f64,
    pub grains: usize,
    pub fit_window: (usize, usize),
    /// RK4 steps of the formation run.
    pub steps: usize,
}

/// Sonic vacuum (δ = 0) or constant precompression δ, a chain of `grains` grains, the
/// default fit window.
pub fn kicked(b: f64, delta: f64, grains: usize) -> Result<Prediction, WaveError> {
    if grains < 6 {
        return Err(WaveError::Grains(grains));
    }
    let (lo, hi) = fit_window(grains);
    kicked_fit(b, delta, grains, lo, hi)
}

/// As `kicked`, fitting grains [lo, hi) (0-based).
pub fn kicked_fit(
    b: f64,
    delta: f64,
    grains: usize,
    lo: usize,
    hi: usize,
) -> Result<Prediction, WaveError> {
    let law = super::law::Law::new(b, delta);
    if !(b.is_finite() && b >= 0.0) {
        return Err(WaveError::B(b));
    }
    if !(delta.is_finite() && delta >= 0.0) {
        return Err(WaveError::Delta(delta));
    }
    if grains < 6 {
        return Err(WaveError::Grains(grains));
    }
    // the run does not reach the last four grains (the far end's reflection begins there):
    // chains shorter than 40 grains leave them out of the fit
    let hi = hi.min(grains - 4).max(lo + 2);
    let last = (hi - 1).min(grains - 5);
    let f = formation::run(b, Load::Uniform(delta), grains, last, true);
    let mut arrival = f.arrival.clone();
    let (amplitude, wave_speed) = match f.settled {
        Some(s) => {
            let from = s.saturating_sub(10);
            let peaks = &f.peak_strain[from..s - 1];
            let amp = peaks.iter().sum::<f64>() / peaks.len() as f64;
            let c = speed_fast(b, delta, amp)?;
            for (k, t) in arrival.iter_mut().enumerate().skip(s + 1) {
                *t = f.arrival[s] + (k - s) as f64 / c;
            }
            (amp, Some(c))
        }
        None => (f.peak_strain[last.saturating_sub(3)], None),
    };
    let speed = fit(&arrival, lo, hi).ok_or(WaveError::Formation(hi - 1))?;
    Ok(Prediction {
        speed,
        amplitude,
        settled_at: f.settled,
        wave_speed,
        delta,
        sound_speed: law.c02.sqrt(),
        grains,
        fit_window: (lo, hi),
        steps: f.steps,
    })
}

/// Least-squares slope of grain index vs arrival time over grains [lo, hi); None if a grain
/// there has no arrival.
fn fit(arrival: &[f64], lo: usize, hi: usize) -> Option<f64> {
    let hi = hi.min(arrival.len());
    if hi < lo + 2 {
        return None;
    }
    let pts: Vec<(f64, f64)> = (lo..hi).map(|k| (arrival[k], k as f64)).collect();
    if pts.iter().any(|p| !p.0.is_finite()) {
        return None;
    }
    speed_fit(&pts)
}

/// Local speed prediction of a column: the formation run's arrival time at each grain;
/// `speed(lo, hi)` fits grain index against them over grains [lo, hi) like the simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ColumnPrediction {
    pub b: f64,
    pub g: f64,
    /// Predicted arrival time of each grain (0-based); NaN for the last four, which the run
    /// does not reach (the wall's reflection begins there).
    pub arrival: Vec<f64>,
    pub steps: usize,
}

pub fn column(b: f64, g: f64, grains: usize) -> Result<ColumnPrediction, WaveError> {
    if !(b.is_finite() && b >= 0.0) {
        return Err(WaveError::B(b));
    }
    if !(g.is_finite() && g > 0.0) {
        return Err(WaveError::Delta(g));
    }
    if grains < 6 {
        return Err(WaveError::Grains(grains));
    }
    let f = formation::run(b, Load::Gravity(g), grains, grains - 5, false);
    Ok(ColumnPrediction {
        b,
        g,
        arrival: f.arrival,
        steps: f.steps,
    })
}

impl ColumnPrediction {
    /// Least-squares slope of grain index vs predicted arrival time over grains [lo, hi).
    pub fn speed(&self, lo: usize, hi: usize) -> Option<f64> {
        fit(&self.arrival, lo, hi)
    }
}
