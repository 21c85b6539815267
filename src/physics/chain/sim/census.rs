//! The contacts the steps evaluated, sampled (diagnostic; not part of the state): every
//! `EVERY` steps the islands' contacts are counted from the positions the step left
//! (`engine::closed`), so the kernels count nothing and the cost is one pass over the
//! islands' positions every `EVERY` steps (~0.2 % of a run). `EVERY` is prime, so the samples fall at every
//! phase of the active region's periodic scans (`active::SCAN_EVERY`).

use super::ChainSim;

/// Steps between samples.
pub(crate) const EVERY: u64 = 251;

/// Sums over the sampled steps.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Census {
    pub samples: u64,
    pub closed: u64,
    pub evaluated: u64,
}

impl ChainSim {
    /// After the step(s) that brought the count to `self.steps` (`covered` of them, fused
    /// pairs 2): samples the islands if a multiple of `EVERY` was among them.
    pub(crate) fn census(&mut self, covered: u64) {
        let s = self.steps;
        let hits = s / EVERY - s.saturating_sub(covered) / EVERY;
        if hits == 0 {
            return;
        }
        for &(a, b) in &self.islands {
            let (c, e) = self.core.contact_census(self.span(a, b));
            self.contacts.closed += hits * c;
            self.contacts.evaluated += hits * e;
        }
        self.contacts.samples += hits;
    }

    /// Steps between the census's samples.
    pub fn census_every(&self) -> u64 {
        EVERY
    }

    /// (closed, evaluated) contact-steps so far, estimated from the samples: their means
    /// per sampled step times the steps (None before the first sample).
    pub fn contact_steps(&self) -> Option<(f64, f64)> {
        let c = &self.contacts;
        (c.samples > 0).then(|| {
            let per = self.steps as f64 / c.samples as f64;
            (c.closed as f64 * per, c.evaluated as f64 * per)
        })
    }
}
