//! Time series for the sparklines: a bounded whole-run history, resampled onto stable time
//! columns (so unchanged columns are not redrawn over SSH), and the honest mapping of signed
//! values onto the unsigned bars a sparkline draws.

/// Samples (t, value), decimated by half when full so the whole run fits in bounded memory.
#[derive(Clone, Debug, Default)]
pub struct History {
    cap: usize,
    samples: Vec<(f64, f64)>,
    /// Each sample is a rate over the time since the one before (heat flow from a ledger
    /// difference), not a value at its instant: columns between two samples take the later one.
    averages: bool,
}

impl History {
    /// Values at their instant (the pulse position): gaps between samples are drawn as the
    /// straight line between them.
    pub fn new(cap: usize) -> Self {
        History {
            cap: cap.max(16),
            samples: Vec::new(),
            averages: false,
        }
    }

    /// Rates over the interval since the previous sample: a gap shows the rate that held
    /// over it.
    pub fn of_averages(cap: usize) -> Self {
        History {
            averages: true,
            ..History::new(cap)
        }
    }
    pub fn push(&mut self, t: f64, v: f64) {
        if !t.is_finite() || !v.is_finite() {
            return;
        }
        if let Some(&(t0, _)) = self.samples.last()
            && t < t0
        {
            // Time went backwards: a restart. Start over.
            self.samples.clear();
        }
        if self.samples.len() >= self.cap {
            let kept: Vec<_> = self.samples.iter().copied().step_by(2).collect();
            self.samples = kept;
        }
        self.samples.push((t, v));
    }
    pub fn clear(&mut self) {
        self.samples.clear();
    }
    pub fn last(&self) -> Option<(f64, f64)> {
        self.samples.last().copied()
    }
    /// The largest value kept (None when empty).
    pub fn max(&self) -> Option<f64> {
        self.samples.iter().map(|s| s.1).reduce(f64::max)
    }
    pub fn len(&self) -> usize {
        self.samples.len()
    }
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// One value per time column over [0, t_last]: the last sample in it; a column with no
    /// sample takes the straight line between the samples either side at its own time (a run
    /// that went faster than the samples came draws a ramp, not a step at the next sample),
    /// or for averages the later sample (the rate that held over the gap).
    /// Column width is a power of two in time, so columns only move when the run doubles in
    /// length. Returns the values and the time span covered.
    pub fn columns(&self, width: usize) -> (Vec<f64>, f64) {
        let Some(&(t_last, _)) = self.samples.last() else {
            return (Vec::new(), 0.0);
        };
        if width == 0 {
            return (Vec::new(), 0.0);
        }
        let t0 = self.samples[0].0.min(0.0);
        let span = (t_last - t0).max(f64::MIN_POSITIVE);
        // Steps of 2^k × {1, 1.25, 1.5, 1.75}: columns fill ≥ 80% of the width and only
        // move when the run grows past the next step.
        let base = span / width as f64;
        let p = 2f64.powf(base.log2().floor());
        let dt = [1.0, 1.25, 1.5, 1.75, 2.0]
            .iter()
            .map(|m| m * p)
            .find(|d| *d >= base)
            .unwrap_or(2.0 * p);
        let n = ((span / dt).floor() as usize + 1).min(width);
        // The sample each column shows, with its time.
        let mut at: Vec<Option<(f64, f64)>> = vec![None; n];
        for &(t, v) in &self.samples {
            let k = (((t - t0) / dt) as usize).min(n - 1);
            at[k] = Some((t, v));
        }
        let mut out = vec![self.samples[0].1; n];
        let mut before: Option<(f64, f64)> = None;
        for k in 0..n {
            if let Some((_, v)) = at[k] {
                out[k] = v;
                before = at[k];
                continue;
            }
            let after = at[k + 1..].iter().flatten().next().copied();
            out[k] = match (before, after) {
                (Some(_), Some((_, vb))) if self.averages => vb,
                (Some((ta, va)), Some((tb, vb))) if tb > ta => {
                    let tk = t0 + (k as f64 + 0.5) * dt;
                    va + (vb - va) * ((tk - ta) / (tb - ta)).clamp(0.0, 1.0)
                }
                (Some((_, va)), _) => va,
                (None, _) => self.samples[0].1,
            };
        }
        (out, n as f64 * dt)
    }
}

/// Bar heights for a sparkline plus the value range they stand for.
#[derive(Clone, Debug, PartialEq)]
pub struct Bars {
    pub data: Vec<u64>,
    /// The value drawn as an empty bar: 0 for non-negative series, the minimum otherwise.
    pub base: f64,
    pub hi: f64,
}

pub const SCALE: u64 = 1000;

/// Non-negative series are drawn from zero (bar height ∝ value); a series that goes negative
/// is drawn from its minimum, and the label says so.
pub fn bars(values: &[f64]) -> Bars {
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, f64::min);
    let hi = finite.fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return Bars {
            data: vec![0; values.len()],
            base: 0.0,
            hi: 0.0,
        };
    }
    let base = if lo >= 0.0 { 0.0 } else { lo };
    // Rounding noise on a constant series is no signal: a span below 1e-9 of the values
    // draws flat instead of stretching the noise over the full height.
    let span = hi - base;
    let span = if span <= 1e-9 * hi.abs().max(base.abs()) {
        0.0
    } else {
        span
    };
    let data = values
        .iter()
        .map(|v| {
            if !v.is_finite() {
                0
            } else if span <= 0.0 {
                SCALE / 2
            } else {
                (((v - base) / span) * SCALE as f64)
                    .round()
                    .clamp(0.0, SCALE as f64) as u64
            }
        })
        .collect();
    Bars { data, base, hi }
}

/// "[0 … 1.23]", or "[-0.5 … 2] from min" for a series drawn from its (negative) minimum.
pub fn range_label(b: &Bars) -> String {
    if b.base < 0.0 {
        format!("[{} … {}] from min", num(b.base), num(b.hi))
    } else {
        format!("[0 … {}]", num(b.hi))
    }
}

/// The smallest 1, 2 or 5 × 10^k at or above `x` (> 0): an axis end that changes rarely.
pub fn nice_ceiling(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 || x.is_infinite() {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&v| v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

/// A compact number: 4 significant digits, scientific outside [1e-3, 1e5).
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "–".into()
        } else if x > 0.0 {
            "∞".into()
        } else {
            "-∞".into()
        };
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{x:.3e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        format!("{m}e{e}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn nice_ceilings_are_one_two_five() {
        use super::nice_ceiling as n;
        assert_eq!(
            (n(65.0), n(100.0), n(101.0), n(300.0)),
            (100.0, 100.0, 200.0, 500.0)
        );
        assert_eq!((n(0.0), n(3.0)), (1.0, 5.0));
    }

    use super::*;

    #[test]
    fn signed_series_are_drawn_from_their_minimum() {
        let b = bars(&[-1.0, 0.0, 1.0]);
        assert_eq!(b.data, vec![0, 500, 1000]);
        assert_eq!(range_label(&b), "[-1 … 1] from min");
        let p = bars(&[0.5, 1.0]);
        assert_eq!(p.data, vec![500, 1000]);
        assert_eq!(range_label(&p), "[0 … 1]");
    }

    #[test]
    fn a_constant_signed_series_with_rounding_noise_draws_flat() {
        let b = bars(&[-0.05, -0.05 + 1e-17, -0.05 - 1e-17, -0.05]);
        assert!(b.data.iter().all(|d| *d == SCALE / 2), "{:?}", b.data);
    }

    #[test]
    fn columns_are_stable_and_bounded() {
        let mut h = History::new(64);
        for i in 0..1000 {
            h.push(i as f64 * 0.1, i as f64);
        }
        let (c, span) = h.columns(40);
        assert!(c.len() <= 40 && span >= 99.9);
        assert!(h.len() <= 64);
        assert!(c.windows(2).all(|w| w[0] <= w[1]));
    }

    /// Three samples of a ramp (a fast run, few status publishes): the columns between them
    /// follow the ramp instead of staying flat and jumping.
    #[test]
    fn sparse_samples_draw_a_ramp_not_a_step() {
        let mut h = History::new(64);
        for t in [0.0, 50.0, 100.0] {
            h.push(t, t);
        }
        let (c, span) = h.columns(20);
        let dt = span / c.len() as f64;
        for (k, v) in c.iter().enumerate() {
            let tk = (k as f64 + 0.5) * dt;
            // Columns with a sample show it; the rest lie on the line v = t.
            assert!((v - tk).abs() <= dt, "column {k}: {v} vs t {tk}");
        }
        // Not a flat run: as many distinct values as columns.
        let mut d = c.clone();
        d.dedup();
        assert_eq!(d.len(), c.len());
    }

    #[test]
    fn numbers_are_compact() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(1234.5678), "1235");
        assert_eq!(num(0.012345), "0.01235");
        assert_eq!(num(1.5e-6), "1.5e-6");
        assert_eq!(num(2.0e6), "2e6");
    }
}
