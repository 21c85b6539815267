//! The simulated leading pulse against the exact solitary wave of the same energy: how close
//! a kicked chain's pulse is to a true solitary wave once it has formed.
//!
//! From the chain's state (displacements u_k, velocities v_k) around the pulse grain p:
//! the pulse's energy E_p = Σ v_k²/2 + Σ W(d_k) over grains and contacts within ±`HALF` of p
//! (for an exact wave this sum is the wave's energy at any phase: the lattice sum of a
//! travelling wave's energy density equals its integral); the exact wave of energy E_p
//! (its amplitude A, speed c); the phase ξ0 that best overlays the wave's strain r(k − ξ0)
//! on the contacts' strains; and the relative L2 differences of strain and velocity.

use super::law::Law;
use super::{Precision, WaveError, for_energy, with_amplitude};
use serde::Serialize;

/// Grains either side of the pulse grain that are compared.
pub const HALF: usize = 10;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PulseVsWave {
    /// The pulse grain (0-based) the comparison is centred on.
    pub grain: usize,
    /// Energy of the pulse within ±HALF grains.
    pub energy: f64,
    /// The exact wave of that energy: amplitude and speed.
    pub amplitude: f64,
    pub wave_speed: f64,
    /// Phase: the wave's ξ = 0 (strain maximum) sits at contact position ξ0.
    pub xi0: f64,
    /// ‖d − r(· − ξ0)‖₂ / ‖r − δ‖₂ over the contacts compared.
    pub strain_l2: f64,
    /// ‖v − V(· − ξ0)‖₂ / ‖V‖₂ over the grains compared.
    pub velocity_l2: f64,
}

/// `u`, `v`: displacement and velocity of every grain; contact k joins grains k and k+1 with
/// static overlap δ. None when the pulse is too near either end to compare.
pub fn compare(
    b: f64,
    delta: f64,
    u: &[f64],
    v: &[f64],
    pulse: usize,
) -> Result<Option<PulseVsWave>, WaveError> {
    let n = u.len();
    if pulse < HALF || pulse + HALF + 1 >= n {
        return Ok(None);
    }
    let law = Law::new(b, delta);
    let (lo, hi) = (pulse - HALF, pulse + HALF);
    let strain = |k: usize| delta + u[k] - u[k + 1];
    let energy: f64 = (lo..=hi).map(|k| 0.5 * v[k] * v[k]).sum::<f64>()
        + (lo..hi)
            .map(|k| law.potential(strain(k) - delta))
            .sum::<f64>();
    let (amplitude, _) = for_energy(b, delta, energy, Precision::Full)?;
    let w = with_amplitude(b, delta, amplitude)?;
    let at = |prof: &[f64], xi: f64| lagrange(prof, (xi - w.xi0) / w.h);
    let misfit = |x0: f64| -> f64 {
        (lo..hi)
            .map(|k| (strain(k) - at(&w.strain, k as f64 - x0)).powi(2))
            .sum()
    };
    // the contact of largest strain, then golden section within a grain of it
    let kmax = (lo..hi)
        .max_by(|&a, &b| strain(a).total_cmp(&strain(b)))
        .unwrap_or(pulse);
    let (mut a, mut bnd) = (kmax as f64 - 1.0, kmax as f64 + 1.0);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (x1, x2) = (bnd - g * (bnd - a), a + g * (bnd - a));
        if misfit(x1) < misfit(x2) {
            bnd = x2;
        } else {
            a = x1;
        }
    }
    let xi0 = 0.5 * (a + bnd);
    let norm_r: f64 = (lo..hi)
        .map(|k| (at(&w.strain, k as f64 - xi0) - delta).powi(2))
        .sum();
    let dv: f64 = (lo..=hi)
        .map(|k| (v[k] - at(&w.velocity, k as f64 - xi0)).powi(2))
        .sum();
    let norm_v: f64 = (lo..=hi)
        .map(|k| at(&w.velocity, k as f64 - xi0).powi(2))
        .sum();
    Ok(Some(PulseVsWave {
        grain: pulse,
        energy,
        amplitude,
        wave_speed: w.speed,
        xi0,
        strain_l2: (misfit(xi0) / norm_r).sqrt(),
        velocity_l2: (dv / norm_v).sqrt(),
    }))
}

/// The fast half of `compare` (for a view refreshed several times a second): the pulse's
/// energy within ±HALF grains and the speed of the exact wave of that energy (`Fast` grids,
/// a few ms), or None when the pulse is too near either end.
pub fn wave_of_pulse(
    b: f64,
    delta: f64,
    u: &[f64],
    v: &[f64],
    pulse: usize,
) -> Result<Option<(f64, f64)>, WaveError> {
    let n = u.len().min(v.len());
    if pulse < HALF || pulse + HALF + 1 >= n {
        return Ok(None);
    }
    let law = Law::new(b, delta);
    let (lo, hi) = (pulse - HALF, pulse + HALF);
    let energy: f64 = (lo..=hi).map(|k| 0.5 * v[k] * v[k]).sum::<f64>()
        + (lo..hi)
            .map(|k| law.potential(u[k] - u[k + 1]))
            .sum::<f64>();
    let (_, speed) = for_energy(b, delta, energy, Precision::Fast)?;
    Ok(Some((energy, speed)))
}

/// Six-point Lagrange interpolation of `p` at fractional index `x` (0 outside, clamped).
fn lagrange(p: &[f64], x: f64) -> f64 {
    let n = p.len() as isize;
    let i0 = x.floor() as isize - 2;
    if i0 < 0 || i0 + 5 >= n {
        return p[x.round().clamp(0.0, (n - 1) as f64) as usize];
    }
    let mut s = 0.0;
    for j in 0..6 {
        let xj = (i0 + j) as f64;
        let mut wgt = 1.0;
        for m in 0..6 {
            if m != j {
                wgt *= (x - (i0 + m) as f64) / (xj - (i0 + m) as f64);
            }
        }
        s += wgt * p[(i0 + j) as usize];
    }
    s
}
