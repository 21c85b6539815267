//! What a decaying pulse does in a damped chain: the peak velocity of every grain and its
//! decay with grain index, the energy left in the leading pulse against behind it, and the
//! two-wave structure of Rosas, Romero, Nesterenko & Lindenberg (PRL 98, 164301, 2007): a
//! fast-decaying primary pulse and, behind it, a slower shock-like secondary pulse.
//!
//! The secondary is seen in each grain's velocity after the primary has passed it: the
//! velocity falls, then rises to a second hump. [`Secondary`] samples the grains the
//! primary has left (every [`SAMPLE_DT`] of simulated time, at most [`WINDOW`] grains
//! behind the front) and keeps, per grain, the largest rise after a dip: the hump (v₂, t₂)
//! and the dip v_min before it. A grain *shows the secondary* when the hump has passed
//! (its velocity has fallen back by [`PASSED`]), the dip is at least [`DIP`] below the hump
//! (a distinct wave, not the tail of the primary) and the hump carries at least [`AMPLITUDE`]
//! of the grain's primary peak (not the small oscillating tail a conservative pulse leaves).
//! The structure *appears* at the first grain from which [`RUN`] consecutive grains show it.

use serde::Serialize;

/// Simulated time between samples of the grains behind the primary.
pub const SAMPLE_DT: f64 = 0.01;
/// Grains behind the primary's front that are sampled (bounds the cost on long chains).
pub const WINDOW: usize = 4096;
/// The dip before the hump, relative to the hump: (v₂ − v_min)/v₂ ≥ DIP.
pub const DIP: f64 = 0.05;
/// The hump relative to the grain's primary peak: v₂/v₁ ≥ AMPLITUDE.
pub const AMPLITUDE: f64 = 0.02;
/// The hump has passed once the velocity is back below (1 − PASSED)·v₂.
pub const PASSED: f64 = 0.02;
/// Consecutive grains that must show the secondary for it to count as appeared.
pub const RUN: usize = 5;

/// Per-grain state of the secondary search (NaN = grain not sampled yet).
#[derive(Clone, Debug, Default)]
pub(crate) struct Secondary {
    /// Running minimum since the primary passed, the best rise's dip, hump and its time,
    /// and the last sample.
    pub min: Vec<f64>,
    pub dip: Vec<f64>,
    pub v2: Vec<f64>,
    pub t2: Vec<f64>,
    pub last: Vec<f64>,
    /// Time of the next sample.
    pub next: f64,
}

impl Secondary {
    pub fn new(n: usize) -> Secondary {
        let z = || vec![f64::NAN; n];
        Secondary {
            min: z(),
            dip: z(),
            v2: z(),
            t2: z(),
            last: z(),
            next: 0.0,
        }
    }

    /// Samples grains [lo, hi) (those the primary has passed) if a sample is due at t;
    /// `v(lo, out)` writes the velocities of grains lo, lo + 1, … into `out`.
    pub fn sample(&mut self, t: f64, lo: usize, hi: usize, v: &dyn Fn(usize, &mut [f64])) {
        if t < self.next {
            return;
        }
        self.next = t + SAMPLE_DT;
        let hi = hi.min(self.min.len());
        if lo >= hi {
            return;
        }
        v(lo, &mut self.last[lo..hi]);
        for k in lo..hi {
            let x = self.last[k];
            if self.min[k].is_nan() {
                self.min[k] = x;
                continue;
            }
            if x < self.min[k] {
                self.min[k] = x;
            }
            let rise = x - self.min[k];
            let best = if self.v2[k].is_nan() {
                0.0
            } else {
                self.v2[k] - self.dip[k]
            };
            if rise > best {
                self.v2[k] = x;
                self.t2[k] = t;
                self.dip[k] = self.min[k];
            }
        }
    }

    /// The arrays kept with a damped run's state, in a fixed order (plus `next`).
    pub fn to_arrays(&self) -> Vec<Vec<f64>> {
        let mut out = vec![
            self.min.clone(),
            self.dip.clone(),
            self.v2.clone(),
            self.t2.clone(),
            self.last.clone(),
        ];
        out.push(vec![self.next]);
        out
    }

    pub fn from_arrays(a: &[Vec<f64>]) -> Option<Secondary> {
        let [min, dip, v2, t2, last, next] = a else {
            return None;
        };
        Some(Secondary {
            min: min.clone(),
            dip: dip.clone(),
            v2: v2.clone(),
            t2: t2.clone(),
            last: last.clone(),
            next: *next.first()?,
        })
    }

    /// Does grain k show the secondary (see the module docs), given its primary peak v1?
    pub fn shows(&self, k: usize, v1: f64) -> bool {
        let (v2, dip, last) = (self.v2[k], self.dip[k], self.last[k]);
        !v2.is_nan()
            && v2 > 0.0
            && (v2 - dip) >= DIP * v2
            && v2 >= AMPLITUDE * v1
            && last <= (1.0 - PASSED) * v2
    }
}

/// The two-wave structure of a run, if it appeared.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TwoWave {
    /// First grain (1-based, as the thesis counts) of the first run of RUN grains showing it.
    pub appears_at_grain: usize,
    /// Time of the secondary's hump there.
    pub appears_at_time: f64,
    /// Grains showing it, of those sampled whose hump has passed.
    pub grains_showing: usize,
    /// Least-squares speeds (grains per unit time) of the secondary's humps and of the
    /// primary's peaks over the grains showing it from the appearance on.
    pub secondary_speed: Option<f64>,
    pub primary_speed: Option<f64>,
    /// v₂/v₁ at the last grain showing it.
    pub amplitude_ratio: f64,
}

/// The decay observables of a damped run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Decay {
    /// Peak velocity of each grain as the primary pulse passed (None: not reached).
    pub peak_velocities: Vec<Option<f64>>,
    /// Least-squares slope of ln(peak velocity) against grain index over the fit window
    /// (per grain; the amplitude falls by e over −1/slope grains).
    pub amplitude_log_slope: Option<f64>,
    /// Energy now in the leading pulse (grains around the front whose speed exceeds 5 % of
    /// the front's peak) and behind it, absolute and as fractions of E(0).
    pub leading_energy: f64,
    pub behind_energy: f64,
    pub leading_fraction: f64,
    pub behind_fraction: f64,
    /// The grains [first, last] counted as the leading pulse.
    pub leading_grains: (usize, usize),
    /// The two-wave structure (None: not seen).
    pub two_wave: Option<TwoWave>,
    /// Per grain (1-based) the secondary's hump (time, velocity), where a grain shows it.
    pub secondary: Vec<(usize, f64, f64)>,
}

/// Detects the two-wave structure from the per-grain search and the primary's peaks.
pub(crate) fn two_wave(
    sec: &Secondary,
    peaks: &[Option<f64>],
    arrivals: &[Option<f64>],
) -> (Option<TwoWave>, Vec<(usize, f64, f64)>) {
    let n = peaks.len();
    let shows: Vec<bool> = (0..n)
        .map(|k| peaks[k].is_some_and(|v1| sec.shows(k, v1)))
        .collect();
    let list: Vec<(usize, f64, f64)> = (0..n)
        .filter(|&k| shows[k])
        .map(|k| (k + 1, sec.t2[k], sec.v2[k]))
        .collect();
    let Some(k0) = (0..n.saturating_sub(RUN - 1)).find(|&k| shows[k..k + RUN].iter().all(|&s| s))
    else {
        return (None, list);
    };
    let from: Vec<usize> = (k0..n).filter(|&k| shows[k]).collect();
    let sec_pts: Vec<(f64, f64)> = from.iter().map(|&k| (sec.t2[k], k as f64)).collect();
    let pri_pts: Vec<(f64, f64)> = (from.iter())
        .filter_map(|&k| arrivals[k].map(|t| (t, k as f64)))
        .collect();
    let last = *from.last().expect("k0 shows it");
    let tw = TwoWave {
        appears_at_grain: k0 + 1,
        appears_at_time: sec.t2[k0],
        grains_showing: list.len(),
        secondary_speed: super::observe::speed_fit(&sec_pts),
        primary_speed: super::observe::speed_fit(&pri_pts),
        amplitude_ratio: sec.v2[last] / peaks[last].unwrap_or(f64::NAN),
    };
    (Some(tw), list)
}

/// Slope of ln v against k over grains [lo, hi) with a peak.
pub(crate) fn log_slope(peaks: &[Option<f64>], lo: usize, hi: usize) -> Option<f64> {
    let pts: Vec<(f64, f64)> = (lo..hi.min(peaks.len()))
        .filter_map(|k| peaks[k].filter(|&v| v > 0.0).map(|v| (k as f64, v.ln())))
        .collect();
    // speed_fit fits k against t: here "t" is the grain index and "k" is ln v.
    super::observe::speed_fit(&pts)
}

/// The leading pulse at the end: the run of grains around `front` whose speed exceeds 5 %
/// of the fastest among them.
pub(crate) fn leading_pulse(v: &[f64], front: usize) -> (usize, usize) {
    let n = v.len();
    if n == 0 {
        return (0, 0);
    }
    let front = front.min(n - 1);
    let vmax = v[front].abs();
    let cut = 0.05 * vmax;
    let mut a = front;
    while a > 0 && v[a - 1].abs() > cut {
        a -= 1;
    }
    let mut b = front;
    while b + 1 < n && v[b + 1].abs() > cut {
        b += 1;
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dip_then_a_hump_is_found_and_a_plain_decay_is_not() {
        let mut s = Secondary::new(2);
        // Grain 0: falls from 1 to 0.2, rises to 0.5, falls to 0.3. Grain 1: falls only.
        let f0 = |t: f64| {
            if t < 1.0 {
                1.0 - 0.8 * t
            } else if t < 2.0 {
                0.2 + 0.3 * (t - 1.0)
            } else {
                0.5 - 0.2 * (t - 2.0).min(1.0)
            }
        };
        let f1 = |t: f64| (-t).exp();
        for i in 0..400 {
            let t = i as f64 * SAMPLE_DT;
            s.sample(t, 0, 2, &|_, out: &mut [f64]| {
                out.copy_from_slice(&[f0(t), f1(t)])
            });
        }
        assert!(s.shows(0, 1.0));
        assert!((s.v2[0] - 0.5).abs() < 1e-2 && (s.t2[0] - 2.0).abs() < 0.02);
        assert!(!s.shows(1, 1.0));
    }
}
