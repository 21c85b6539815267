//! Time-sampled observables (profiles, ⟨ρ²⟩, velocity histogram) kept in time blocks, so the
//! steady-state window after the warm-up can be chosen when the summary is asked for.
//!
//! Samples are taken every `sample_dt` of simulated time (default: ten mean free times,
//! 10 (L/N)/sqrt(T_max), where T_max is the largest of the wall and initial temperatures:
//! about one sample per 5N collisions, a few percent of the run time; closer samples are
//! strongly correlated and add little).
//! Each sample is filed into a block of width `w` (initially t_end/128, or 64 samples
//! when the run length is unknown); when 256 blocks exist, neighbours are merged and `w`
//! doubles. Each block remembers the cumulative ledger at its first sample, so window rates
//! are exact differences of the ledger, and the warm-up cut (warmup_fraction × current time)
//! is resolved to within one block (≤ 1/128 of the run).

use super::bits;
use super::ledger::Ledger;
use super::params::{GasObserve, GasParams};
use serde::{Deserialize, Serialize};

const MAX_BLOCKS: usize = 256;
/// Velocity histogram: bins over [−V, V], V = 5 sqrt(T_max); outliers go to the end bins.
pub const HIST_BINS: usize = 64;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Block {
    /// Block index in units of the current width.
    pub index: u64,
    /// Time of the first sample in the block, and the ledger and counters then.
    #[serde(with = "bits")]
    pub t_first: f64,
    #[serde(with = "bits")]
    pub ledger: Ledger,
    pub collisions: u64,
    pub wall_hits: u64,
    pub samples: u64,
    #[serde(with = "bits")]
    pub t_sum: f64,
    #[serde(with = "bits")]
    pub v2: Vec<f64>,
    pub n: Vec<u64>,
    #[serde(with = "bits")]
    pub rho2: f64,
    pub hist: Vec<u64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observer {
    pub bins: usize,
    #[serde(with = "bits")]
    pub length: f64,
    #[serde(with = "bits")]
    pub warmup_fraction: f64,
    #[serde(with = "bits")]
    pub sample_dt: f64,
    #[serde(with = "bits")]
    pub next_sample: f64,
    /// Index of the next scheduled sample (next_sample = next_k · sample_dt).
    pub next_k: u64,
    pub samples: u64,
    #[serde(with = "bits")]
    pub v_max: f64,
    #[serde(with = "bits")]
    pub width: f64,
    pub blocks: Vec<Block>,
    /// Grains per bin of the sample being taken, and its time.
    #[serde(skip)]
    cur: Vec<u64>,
    #[serde(skip)]
    t_open: f64,
}

impl Observer {
    pub fn new(gas: &GasParams, observe: &GasObserve, t_end: Option<f64>) -> Self {
        let t_max = gas
            .walls
            .map_or(gas.initial_temperature, |w| {
                w.t_left.max(w.t_right).max(gas.initial_temperature)
            })
            .max(1e-300);
        let sample_dt = observe
            .sample_dt
            .unwrap_or(10.0 * (gas.length / gas.grains.max(1) as f64) / t_max.sqrt());
        let width = match t_end {
            Some(t) if t > 0.0 => (t / 128.0).max(sample_dt),
            _ => 64.0 * sample_dt,
        };
        let bins = observe.bins.max(1);
        Observer {
            bins,
            length: gas.length,
            warmup_fraction: observe.warmup_fraction,
            sample_dt,
            next_sample: 0.0,
            next_k: 0,
            samples: 0,
            v_max: 5.0 * t_max.sqrt(),
            width,
            blocks: Vec::new(),
            cur: vec![0; bins],
            t_open: 0.0,
        }
    }

    /// Open a sample of the state at time `t` (≥ `next_sample`), with the ledger and counters then.
    pub fn begin(&mut self, t: f64, ledger: Ledger, collisions: u64, wall_hits: u64) {
        let mut index = (t / self.width) as u64;
        if self.blocks.last().is_none_or(|b| b.index != index) && self.blocks.len() == MAX_BLOCKS {
            self.merge();
            index = (t / self.width) as u64;
        }
        self.t_open = t;
        if self.blocks.last().is_none_or(|b| b.index != index) {
            self.blocks.push(Block {
                index,
                t_first: t,
                ledger,
                collisions,
                wall_hits,
                samples: 0,
                t_sum: 0.0,
                v2: vec![0.0; self.bins],
                n: vec![0; self.bins],
                rho2: 0.0,
                hist: vec![0; HIST_BINS],
            });
        }
        self.cur.clear();
        self.cur.resize(self.bins, 0);
    }

    /// Whether a sample at `t` needs the ledger (first sample of a new block).
    pub fn needs_ledger(&self, t: f64) -> bool {
        let index = (t / self.width) as u64;
        self.blocks.last().is_none_or(|b| b.index != index)
    }

    /// Add one grain of the open sample.
    #[inline(always)]
    pub fn add(&mut self, x: f64, v: f64) {
        let nb = self.bins;
        let b = ((x * (nb as f64 / self.length)) as usize).min(nb - 1);
        let blk = self.blocks.last_mut().expect("begin() opened a block");
        blk.v2[b] += v * v;
        self.cur[b] += 1;
        let h = ((v + self.v_max) / (2.0 * self.v_max) * HIST_BINS as f64)
            .clamp(0.0, (HIST_BINS - 1) as f64);
        blk.hist[h as usize] += 1;
    }

    /// Close the open sample and schedule the next one.
    pub fn end(&mut self) {
        let dx = self.length / self.bins as f64;
        let blk = self.blocks.last_mut().expect("begin() opened a block");
        let mut r2 = 0.0;
        for (acc, &c) in blk.n.iter_mut().zip(&self.cur) {
            *acc += c;
            let rho = c as f64 / dx;
            r2 += rho * rho;
        }
        blk.rho2 += r2 / self.bins as f64;
        blk.samples += 1;
        blk.t_sum += self.t_open;
        self.samples += 1;
        while self.next_sample <= self.t_open {
            self.next_k += 1;
            self.next_sample = self.next_k as f64 * self.sample_dt;
        }
    }

    fn merge(&mut self) {
        self.width *= 2.0;
        let old = std::mem::take(&mut self.blocks);
        for mut b in old {
            b.index /= 2;
            match self.blocks.last_mut() {
                Some(last) if last.index == b.index => {
                    last.samples += b.samples;
                    last.t_sum += b.t_sum;
                    last.rho2 += b.rho2;
                    last.v2.iter_mut().zip(&b.v2).for_each(|(a, x)| *a += x);
                    last.n.iter_mut().zip(&b.n).for_each(|(a, x)| *a += x);
                    last.hist.iter_mut().zip(&b.hist).for_each(|(a, x)| *a += x);
                }
                _ => self.blocks.push(b),
            }
        }
    }

    /// First block of the steady-state window at time `now` (None before any sample).
    pub fn window_start(&self, now: f64) -> Option<usize> {
        if self.blocks.is_empty() {
            return None;
        }
        let cut = self.warmup_fraction * now;
        let i = self
            .blocks
            .iter()
            .position(|b| b.index as f64 * self.width >= cut && b.t_first >= cut)
            .unwrap_or(self.blocks.len() - 1);
        Some(i)
    }

    /// Restore the per-sample scratch after deserialisation.
    pub fn restore(&mut self) {
        self.cur = vec![0; self.bins];
    }
}

/// Profiles and histogram over blocks `from..`.
pub struct WindowStats {
    pub temperature: Vec<f64>,
    pub density: Vec<f64>,
    pub rho2_mean: f64,
    pub hist: Vec<u64>,
    pub samples: u64,
}

impl Observer {
    pub fn window_stats(&self, from: usize) -> WindowStats {
        let mut v2 = vec![0.0; self.bins];
        let mut n = vec![0u64; self.bins];
        let mut hist = vec![0u64; HIST_BINS];
        let (mut samples, mut rho2) = (0u64, 0.0);
        for b in &self.blocks[from..] {
            v2.iter_mut().zip(&b.v2).for_each(|(a, x)| *a += x);
            n.iter_mut().zip(&b.n).for_each(|(a, x)| *a += x);
            hist.iter_mut().zip(&b.hist).for_each(|(a, x)| *a += x);
            samples += b.samples;
            rho2 += b.rho2;
        }
        let dx = self.length / self.bins as f64;
        let s = samples.max(1) as f64;
        WindowStats {
            temperature: v2
                .iter()
                .zip(&n)
                .map(|(&a, &c)| if c > 0 { a / c as f64 } else { 0.0 })
                .collect(),
            density: n.iter().map(|&c| c as f64 / (s * dx)).collect(),
            rho2_mean: rho2 / s,
            hist,
            samples,
        }
    }

    /// ⟨ρ²⟩ per block: (mean sample time, mean ⟨ρ²⟩).
    pub fn rho2_series(&self) -> Vec<(f64, f64)> {
        self.blocks
            .iter()
            .filter(|b| b.samples > 0)
            .map(|b| (b.t_sum / b.samples as f64, b.rho2 / b.samples as f64))
            .collect()
    }
}
