//! Frozen grains: their exact affine free flights (segments) and the heap of steps at which
//! a gap between two of them could close or a segment ends (see `active` for the proof).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A frozen grain's exact free flight: after step s (s0 ≤ s ≤ end) it is at x0 + (s − s0)·q.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Segment {
    pub s0: u64,
    pub end: u64,
    pub x0: f64,
    pub q: f64,
}

impl Segment {
    #[inline]
    pub fn at(&self, s: u64) -> f64 {
        debug_assert!(s >= self.s0 && s <= self.end);
        self.x0 + (s - self.s0) as f64 * self.q
    }
}

/// (due step, grain, kind 0 = pair (grain, grain+1) / 1 = segment end, generations).
type Event = (u64, usize, u8, u32, u32);

/// Per-grain frozen state (allocated when the first grain freezes).
#[derive(Clone, Debug, Default)]
pub(crate) struct Frozen {
    pub seg: Vec<Segment>,
    pub is: Vec<bool>,
    pub generation: Vec<u32>,
    pub count: usize,
    /// Σ ½v² of the frozen grains.
    pub kinetic: f64,
    /// (due step, grain, kind 0 = pair (grain, grain+1) / 1 = segment end, gens).
    pub events: BinaryHeap<Reverse<Event>>,
    /// Overlaps at or below this exert no force (`Contacts::floor`).
    pub floor: f64,
}

impl Frozen {
    #[inline]
    pub fn frozen(&self, k: usize) -> bool {
        self.is.get(k).copied().unwrap_or(false)
    }
    pub(super) fn ensure(&mut self, n: usize) {
        if self.is.is_empty() {
            self.seg = vec![Segment::default(); n];
            self.is = vec![false; n];
            self.generation = vec![0; n];
        }
    }
    /// Earliest step at which the overlap of frozen grains i and i+1 could exceed the floor
    /// (a force needs fl(u_i − u_{i+1}) > floor, so the exact difference > floor; `slack`
    /// bounds the rounding of the computed d0).
    pub(super) fn pair_due(&self, i: usize) -> u64 {
        let (a, b) = (self.seg[i], self.seg[i + 1]);
        let s = a.s0.max(b.s0);
        if s > a.end.min(b.end) {
            return s;
        }
        let (xa, xb) = (a.at(s), b.at(s));
        let slack = 2.0 * f64::EPSILON * (xa.abs() + xb.abs());
        let room = self.floor - (xa - xb) - slack;
        if room <= 0.0 {
            return s;
        }
        let dq = a.q - b.q;
        if dq <= 0.0 {
            return u64::MAX;
        }
        let t = (room / dq) * (1.0 - 1e-9);
        if t >= 1e18 {
            return u64::MAX;
        }
        (s + t.floor() as u64).saturating_sub(3)
    }
    pub(super) fn push_pair(&mut self, i: usize) {
        let due = self.pair_due(i);
        if due != u64::MAX {
            self.events.push(Reverse((
                due,
                i,
                0,
                self.generation[i],
                self.generation[i + 1],
            )));
        }
    }
    pub(super) fn push_end(&mut self, k: usize) {
        let due = self.seg[k].end;
        if due != u64::MAX {
            self.events
                .push(Reverse((due, k, 1, self.generation[k], 0)));
        }
    }
    /// Sets the frozen grains (a restore) and rebuilds the event heap from their segments.
    pub fn restore(
        &mut self,
        n: usize,
        frozen: impl Iterator<Item = (usize, Segment)>,
        kinetic: f64,
    ) {
        *self = Frozen {
            floor: self.floor,
            ..Frozen::default()
        };
        for (k, s) in frozen {
            self.ensure(n);
            self.seg[k] = s;
            self.is[k] = true;
            self.generation[k] = 1;
            self.count += 1;
        }
        self.kinetic = kinetic;
        self.rebuild_events();
    }

    fn rebuild_events(&mut self) {
        self.events.clear();
        for k in 0..self.is.len() {
            if self.is[k] {
                self.push_end(k);
                if k + 1 < self.is.len() && self.is[k + 1] {
                    self.push_pair(k);
                }
            }
        }
    }
}
