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
    /// The parabola's value at its vertex (the peak velocity); the best sample if a
    /// neighbour is missing or the vertex falls outside the samples.
    fn peak_value(&self) -> Option<f64> {
        let t = self.arrival()?;
        let (t1, v1) = (self.best[0], self.best[1]);
        if is_none(&self.before) || t == t1 {
            return Some(v1);
        }
        let (t0, v0, t2, v2) = (self.before[0], self.before[1], self.after[0], self.after[1]);
        // Lagrange form through the three samples.
        let l0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2));
        let l1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2));
        let l2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1));
        let v = v0 * l0 + v1 * l1 + v2 * l2;
        Some(if v.is_finite() { v.max(v1) } else { v1 })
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
        // Samples out of order only come from a damaged state: never a panic in clamp.
        if den == 0.0 || !den.is_finite() || t0.partial_cmp(&t2).is_none_or(|o| o.is_gt()) {
            return Some(t1);
        }
        let tv = t1 - 0.5 * ((t1 - t0) * p - (t1 - t2) * q) / den;
        Some(if tv.is_finite() { tv.clamp(t0, t2) } else { t1 })
    }
}

/// Grains ahead of / behind the farthest pulse position whose peaks are being followed.
const AHEAD: usize = 2;
const BEHIND: usize = 1;

#[derive(Clone, Debug, Serialize, Deserialize)]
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
    /// The pulse-speed fit over the settled arrivals inside `window`, updated as each one
    /// settles (not part of the state: rebuilt from `arrival` on restore, in the same order).
    #[serde(skip)]
    pub fit: LineFit,
    /// Grains [first, last) the pulse-speed fit uses (`ChainObserve::fit_window`).
    #[serde(skip)]
    pub window: (usize, usize),
    /// Peak velocity per grain as the pulse first passed (the vertex value of the same
    /// parabola as the arrival time), NaN = not yet. Not in the serialised tracker (older
    /// keyframes lack it): damped runs keep it with their state (`ChainSim::state`).
    #[serde(skip)]
    pub peak: Vec<f64>,
}

/// Equal states: the serialised fields (the fit is derived from them).
impl PartialEq for Tracker {
    fn eq(&self, o: &Tracker) -> bool {
        let bits = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        self.pulse == o.pulse
            && self.vmax.to_bits() == o.vmax.to_bits()
            && self.front == o.front
            && self.open == o.open
            && bits(&self.arrival, &o.arrival)
            && self.next_snapshot == o.next_snapshot
            && self.snapshots == o.snapshots
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Snapshot {
    #[serde(with = "bits::one")]
    pub t: f64,
    #[serde(with = "bits::vec")]
    pub momenta: Vec<f64>,
}

impl Tracker {
    pub fn new(n: usize, window: (usize, usize)) -> Tracker {
        Tracker {
            pulse: 0,
            vmax: 1.0,
            front: 0,
            open: (0..=AHEAD.min(n - 1)).map(Peak::new).collect(),
            arrival: vec![f64::NAN; n],
            next_snapshot: 0,
            snapshots: vec![],
            fit: LineFit::default(),
            window,
            peak: vec![f64::NAN; n],
        }
    }

    /// After a restore: the fit of the settled arrivals, added in grain order as `update`
    /// adds them (grains settle in increasing order), so the same bits as the original run.
    /// Ok when every grain index the tracker holds fits a chain of `n` grains.
    pub fn check(&self, n: usize) -> Result<(), String> {
        let bad = self.arrival.len() != n
            || self.pulse >= n
            || self.front >= n
            || self.open.iter().any(|pk| pk.grain >= n)
            || self.snapshots.iter().any(|s| s.momenta.len() > n);
        match bad {
            true => Err(format!("state's pulse tracker does not fit {n} grains")),
            false => Ok(()),
        }
    }

    pub fn rebuild_fit(&mut self, window: (usize, usize)) {
        self.window = window;
        self.fit = LineFit::default();
        let (first, last) = window;
        for k in first..last.min(self.arrival.len()) {
            let t = self.arrival[k];
            if !t.is_nan() {
                self.fit.add(t, k as f64);
            }
        }
    }

    /// The least-squares pulse speed over the window: the settled arrivals' running fit plus
    /// the few peaks still followed whose maximum has passed (the points `arrivals` gives,
    /// in the same grain order). O(1): never walks the history. Also returns the points.
    pub fn pulse_fit(&self) -> (Option<f64>, usize, usize) {
        let (first, last) = self.window;
        let mut fit = self.fit;
        let mut visited = 0;
        for pk in &self.open {
            visited += 1;
            if (first..last).contains(&pk.grain)
                && self.arrival[pk.grain].is_nan()
                && let Some(t) = pk.arrival()
            {
                fit.add(t, pk.grain as f64);
            }
        }
        (fit.slope(), fit.n as usize, visited)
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
                let t = pk.arrival().unwrap_or(f64::NAN);
                self.arrival[pk.grain] = t;
                if let Some(p) = self.peak.get_mut(pk.grain) {
                    *p = pk.peak_value().unwrap_or(f64::NAN);
                }
                if !t.is_nan() && (self.window.0..self.window.1).contains(&pk.grain) {
                    self.fit.add(t, pk.grain as f64);
                }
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

    /// Peak velocities including peaks still followed whose maximum has passed.
    pub fn peaks(&self) -> Vec<Option<f64>> {
        let mut a: Vec<Option<f64>> = (0..self.arrival.len())
            .map(|k| self.peak.get(k).copied().filter(|x| !x.is_nan()))
            .collect();
        for pk in &self.open {
            if a[pk.grain].is_none() {
                a[pk.grain] = pk.peak_value();
            }
        }
        a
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

/// A least-squares line k(t) fitted one point at a time (Welford's updates of the means and
/// of the centred sums: no cancellation of large raw sums, so it agrees with the two-pass
/// fit of [`speed_fit`] to rounding, ~1e-15 relative, however many points and however late).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LineFit {
    pub n: u64,
    mean_t: f64,
    mean_k: f64,
    /// Σ (t − t̄)² and Σ (t − t̄)(k − k̄).
    stt: f64,
    stk: f64,
}

impl LineFit {
    #[inline]
    pub fn add(&mut self, t: f64, k: f64) {
        self.n += 1;
        let m = self.n as f64;
        let dt = t - self.mean_t;
        let dk = k - self.mean_k;
        self.mean_t += dt / m;
        self.mean_k += dk / m;
        self.stt += dt * (t - self.mean_t);
        self.stk += dt * (k - self.mean_k);
    }
    /// The slope dk/dt (None below 2 points or with all times equal).
    pub fn slope(&self) -> Option<f64> {
        (self.n >= 2 && self.stt > 0.0).then(|| self.stk / self.stt)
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
        assert!((pk.peak_value().unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn fit_recovers_a_line() {
        let pts: Vec<(f64, f64)> = (0..20).map(|k| (0.5 + k as f64 / 0.82, k as f64)).collect();
        assert!((speed_fit(&pts).unwrap() - 0.82).abs() < 1e-12);
    }
}
