//! A pulse-speed prediction from the scene alone (B̃, δ or g, the unit kick), without
//! integrating the chain: the exact solitary wave that carries the kick's energy.
//!
//! **Argument.** A unit kick on grain 1 puts energy E = 1/2 into the chain and the leading
//! pulse settles within a few tens of grains into a solitary wave (PHYSICS.md §4) carrying
//! almost all of it (99.4 % at B̃ = 1e-5 in sonic vacuum, more as B̃ grows). The speed is
//! very insensitive to the energy missing: for the 3/2 power E ∝ A^{5/2} and c ∝ A^{1/4}, so
//! c ∝ E^{1/10} and a 0.6 % energy deficit is a 0.06 % speed error; the 6th power gives
//! c ∝ E^{5/14}·… but loses less energy. So c_pred = c(A_E) with E(A_E) = 1/2. (The BCA
//! instead takes the speed of one two-grain collision, 2.5 % off for the 3/2 power.)
//! Where the kick is weak against the precompression (δ ≳ 0.5 for B̃ ≈ 0), the kick radiates
//! a dispersive tail and the solitary wave forms only over hundreds of grains: there the
//! prediction is the asymptotic speed and overestimates what a 200-grain fit measures
//! (`scripts/predict_table.py` measures by how much).
//!
//! Under gravity the contact below grain k (1-based) carries k·g: the local prediction is the
//! wave of energy 1/2 at the local δ_k (adiabatic propagation: the static state's slow
//! variation reflects nothing at this order), computed at a few loads and interpolated in
//! ln(load).

use super::{Precision, Warm, WaveError, for_energy, for_energy_warm};
use crate::physics::bca::static_overlap;
use serde::Serialize;

/// The kick's energy: unit mass, unit speed.
pub const KICK_ENERGY: f64 = 0.5;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Prediction {
    /// Predicted pulse speed, grains per unit time.
    pub speed: f64,
    /// Amplitude of the leading wave (max strain − δ).
    pub amplitude: f64,
    /// Energy given to it.
    pub energy: f64,
    pub delta: f64,
    pub sound_speed: f64,
}

/// Sonic vacuum (δ = 0) or constant precompression δ.
pub fn kicked(b: f64, delta: f64) -> Result<Prediction, WaveError> {
    let (amplitude, speed) = for_energy(b, delta, KICK_ENERGY, Precision::Fast)?;
    let c02 = 1.5 * delta.sqrt() + 6.0 * b * delta.powi(5);
    Ok(Prediction {
        speed,
        amplitude,
        energy: KICK_ENERGY,
        delta,
        sound_speed: c02.sqrt(),
    })
}

/// Local speed prediction of a column: per hop k → k+1 (0-based grains), the predicted
/// speed at the load (k+1)·g of the contact between them; `speed(lo, hi)` fits grain index
/// against the predicted arrival times over grains [lo, hi) like the simulation's fit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ColumnPrediction {
    pub b: f64,
    pub g: f64,
    /// Predicted speed of each hop k → k+1, k = 0..grains−1.
    pub hop_speed: Vec<f64>,
    /// Loads at which waves were solved (the rest interpolated).
    pub nodes: usize,
}

/// Nodes per decade of load for the column's interpolation.
const NODES_PER_DECADE: f64 = 4.0;

pub fn column(b: f64, g: f64, grains: usize) -> Result<ColumnPrediction, WaveError> {
    let (lo, hi) = (g.ln(), ((grains as f64 + 1.0) * g).ln());
    let count =
        (((hi - lo) / std::f64::consts::LN_10 * NODES_PER_DECADE).ceil() as usize).max(3) + 1;
    let mut xs = Vec::with_capacity(count);
    let mut ys = Vec::with_capacity(count);
    // Each node starts from the previous node's wave, and its secant from the amplitude
    // extrapolated linearly in ln(load) from the two before.
    let mut warm: Warm = None;
    let mut guess = None;
    let mut amps: Vec<f64> = Vec::with_capacity(count);
    for i in 0..count {
        let x = lo + (hi - lo) * i as f64 / (count - 1) as f64;
        let delta = static_overlap(b, x.exp());
        if let ([.., a1, a2], Some((_, k))) = (&amps[..], guess) {
            guess = Some((a2 * (a2 / a1), k));
        }
        let (a, c) = for_energy_warm(
            b,
            delta,
            KICK_ENERGY,
            Precision::Fast,
            &mut warm,
            &mut guess,
        )?;
        amps.push(a);
        xs.push(x);
        ys.push(c);
    }
    let hop_speed = (0..grains)
        .map(|k| interpolate(&xs, &ys, ((k + 1) as f64 * g).ln()))
        .collect();
    Ok(ColumnPrediction {
        b,
        g,
        hop_speed,
        nodes: count,
    })
}

impl ColumnPrediction {
    /// Least-squares slope of grain index vs predicted arrival time over grains [lo, hi).
    pub fn speed(&self, lo: usize, hi: usize) -> Option<f64> {
        let hi = hi.min(self.hop_speed.len());
        if hi < lo + 2 {
            return None;
        }
        let mut t = 0.0;
        let mut pts = Vec::with_capacity(hi - lo);
        for k in 0..hi {
            if k >= lo {
                pts.push((t, k as f64));
            }
            t += 1.0 / self.hop_speed[k];
        }
        crate::physics::chain::observe::speed_fit(&pts)
    }
}

/// Cubic Lagrange interpolation on the four nodes around x (uniform nodes, clamped ends).
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    let step = (xs[n - 1] - xs[0]) / (n - 1) as f64;
    let i = (((x - xs[0]) / step).floor() as isize - 1).clamp(0, n as isize - 4) as usize;
    let mut s = 0.0;
    for j in i..i + 4 {
        let mut w = 1.0;
        for m in i..i + 4 {
            if m != j {
                w *= (x - xs[m]) / (xs[j] - xs[m]);
            }
        }
        s += w * ys[j];
    }
    s
}
