//! Pulse observables gathered while stepping, touching only the few grains around the pulse:
//! the pulse grain (max velocity, followed by hill-climbing from its last position), arrival
//! times and momentum snapshots; and the fits made from them at the end.
//!
//! Arrival time at grain k: the time its velocity reaches its maximum as the pulse first
//! passes (vertex of the parabola through the largest sample and its two neighbours in
//! time). Successive arrivals are one residence time apart, so the fitted slope is in
//! grains per unit time, comparable with the binary collision approximation's 1/t.

use super::bits;
use serde::{Deserialize, Serialize};

/// Velocity samples of one grain near the pulse: (t, v) before, at and after its maximum.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Peak {
    pub grain: usize,
    #[serde(with = "bits::pair")]
    pub last: [f64; 2],
    #[serde(with = "bits::pair")]
    pub before: [f64; 2],
    #[serde(with = "bits::pair")]
    pub best: [f64; 2],
    #[serde(with = "bits::pair")]
    pub after: [f64; 2],
}

const NONE: [f64; 2] = [f64::NAN, f64::NAN];

fn is_none(p: &[f64; 2]) -> bool {
    p[0].is_nan()
}

impl Peak {
    fn new(grain: usize) -> Peak {
        Peak {
            grain,
            last: NONE,
            before: NONE,
            best: NONE,
            after: NONE,
        }
    }
    fn sample(&mut self, t: f64, v: f64) {
        if is_none(&self.best) || v > self.best[1] {
            self.before = self.last;
            self.best = [t, v];
            self.after = NONE;
        } else if is_none(&self.after) {
            self.after = [t, v];
        }
        self.last = [t, v];
    }
    /// Vertex of the parabola through before/best/after; the best sample if one is missing.
    fn arrival(&self) -> Option<f64> {
        if is_none(&self.best) || is_none(&self.after) {
            return None;
        }
        let (t1, v1) = (self.best[0], self.best[1]);
        if is_none(&self.before) {
            return Some(t1);
        }
        let (t0, v0, t2, v2) = (self.before[0], self.before[1], self.after[0], self.after[1]);
        let (p, q) = ((t1 - t0) * (v1 - v2), (t1 - t2) * (v1 - v0));
        let den = p - q;
        if den == 0.0 || !den.is_finite() {
            return Some(t1);
        }
        let tv = t1 - 0.5 * ((t1 - t0) * p - (t1 - t2) * q) / den;
        Some(if tv.is_finite() { tv.clamp(t0, t2) } else { t1 })
    }
}

/// Grains ahead of / behind the farthest pulse position whose peaks are being followed.
const AHEAD: usize = 2;
const BEHIND: usize = 1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Tracker {
    pub pulse: usize,
    #[serde(with = "bits::one")]
    pub vmax: f64,
    /// Farthest pulse position so far.
    pub front: usize,
    pub open: Vec<Peak>,
    /// Arrival time per grain, NaN = not yet.
    #[serde(with = "bits::vec")]
    pub arrival: Vec<f64>,
    pub next_snapshot: usize,
    pub snapshots: Vec<Snapshot>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Snapshot {
    #[serde(with = "bits::one")]
    pub t: f64,
    #[serde(with = "bits::vec")]
    pub momenta: Vec<f64>,
}

impl Tracker {
    pub fn new(n: usize) -> Tracker {
        Tracker {
            pulse: 0,
            vmax: 1.0,
            front: 0,
            open: (0..=AHEAD.min(n - 1)).map(Peak::new).collect(),
            arrival: vec![f64::NAN; n],
            next_snapshot: 0,
            snapshots: vec![],
        }
    }

    /// After a step: follow the pulse within `0..hi` and sample the peaks near the front.
    pub fn update(&mut self, t: f64, hi: usize, v: &dyn Fn(usize) -> f64) {
        let mut p = self.pulse.min(hi - 1);
        let mut vp = v(p);
        loop {
            if p + 1 < hi && v(p + 1) > vp {
                p += 1;
                vp = v(p);
            } else if p > 0 && v(p - 1) > vp {
                p -= 1;
                vp = v(p);
            } else {
                break;
            }
        }
        self.pulse = p;
        self.vmax = vp;
        if p > self.front {
            self.front = p;
            let n = self.arrival.len();
            while self
                .open
                .first()
                .is_some_and(|pk| pk.grain + BEHIND < self.front)
            {
                let pk = self.open.remove(0);
                self.arrival[pk.grain] = pk.arrival().unwrap_or(f64::NAN);
            }
            let mut g = self.open.last().map_or(0, |pk| pk.grain + 1);
            while g <= (self.front + AHEAD).min(n - 1) {
                self.open.push(Peak::new(g));
                g += 1;
            }
        }
        for pk in &mut self.open {
            pk.sample(t, v(pk.grain));
        }
    }

    /// Arrival times including peaks still followed whose maximum has passed.
    pub fn arrivals(&self) -> Vec<Option<f64>> {
        let mut a: Vec<Option<f64>> = self
            .arrival
            .iter()
            .map(|&x| (!x.is_nan()).then_some(x))
            .collect();
        for pk in &self.open {
            if a[pk.grain].is_none() {
                a[pk.grain] = pk.arrival();
            }
        }
        a
    }
}

/// Least-squares slope of grain index against arrival time (grains per unit time).
pub fn speed_fit(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let m = points.len() as f64;
    let (tm, km) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, k)| (a + t / m, b + k / m));
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), &(t, k)| {
        (a + (t - tm) * (k - km), b + (t - tm) * (t - tm))
    });
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parabolic_peak_is_exact_for_a_parabola() {
        let mut pk = Peak::new(0);
        let f = |t: f64| 1.0 - (t - 0.337).powi(2);
        for i in 0..10 {
            let t = 0.1 * i as f64;
            pk.sample(t, f(t));
        }
        assert!((pk.arrival().unwrap() - 0.337).abs() < 1e-12);
    }

    #[test]
    fn fit_recovers_a_line() {
        let pts: Vec<(f64, f64)> = (0..20).map(|k| (0.5 + k as f64 / 0.82, k as f64)).collect();
        assert!((speed_fit(&pts).unwrap() - 0.82).abs() < 1e-12);
    }
}
