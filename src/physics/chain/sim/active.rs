//! The active region: a sorted list of disjoint, non-adjacent *islands* [a, b) of grains that
//! are integrated; the last one (the *front* island) holds the pulse. Grains right of the
//! front island are exactly at rest; grains between islands (sonic vacuum, Gear, Verlet or
//! RK4) are *frozen* in exact free flight. All of it reproduces the full-chain run bit for bit:
//!
//! * Ahead: a grain whose every stored value is 0 and whose contacts carry exactly zero force
//!   stays exactly 0 in a step (exact static state: G_j(0) = F(δ) − F(δ) = 0). Disturbances
//!   travel at most a few grains per step (one per force evaluation stage), so keeping the
//!   last `margin` grains of the front island all-zero, scanned after each step, guarantees
//!   the contact at `hi` carries exactly 0, as in the full run.
//! * Frozen: a grain with no stored acceleration/higher derivatives whose contacts carry
//!   exactly zero force moves by the same floating-point map every step in the full run too
//!   (Gear: r0 ← r0 + r1, since every other term is +0; Verlet: x ← fma(dt, v, x); RK4:
//!   x ← x + h/6·(v + 2v + 2v + v), every stage velocity being v); its other stored values do
//!   not change. That map, x ↦ fl(x + r), is *exactly affine* while x stays
//!   inside one binade [2^e, 2^{e+1}): fl(x + r) = x + q with q = u·round(r/u), u = ulp, as
//!   long as r/u is not a rounding tie (checked by evaluating the map at x and at x with its
//!   last bit flipped: a tie would round the two differently). So a frozen grain is stored
//!   as a *segment* (s0, x0, q, end): after step s ≤ end it is exactly at x0 + (s − s0)·q
//!   (an exact product and sum of multiples of u inside the binade), where `end` keeps the
//!   grain `|k| + 2` ulps away from the binade's edges. Nothing is replayed step by step.
//! * Events: for two adjacent frozen grains the step at which their overlap could first
//!   exceed the contacts' floor is computed from the two affine laws (conservatively: a few
//!   steps and a relative 1e-9 early, less the rounding of the gap; exceeding the floor is
//!   necessary for a nonzero force since F(d) = 0 for d ≤ floor: `Contacts::floor`, the
//!   sonic vacuum's `law::CONTACT_FLOOR`);
//!   a min-heap of such events, and of segment ends, thaws the grains before that step into
//!   a new island (thawing early only costs work: a free grain integrated by the kernel
//!   moves by the same map). Events carry the grains' freeze generations; stale ones are
//!   skipped, so the heap is a pure function of the frozen segments (restores rebuild it).
//! * Island boundaries: before each step, the contact between an island's end grain and its
//!   frozen neighbour is evaluated where the step will evaluate it, exactly as the full run
//!   would (`Core::boundary_free`: Gear and Verlet at the predicted positions, island grain
//!   from the kernel's predictor, frozen grain from its segment; RK4 at each of its four
//!   stages, the island grain's from the grains within 3 of it); if it would carry
//!   force the neighbour is thawed into the island (islands that touch merge). The kernel
//!   integrates each island with exactly-zero boundary forces, which is then the truth.
//! * Freezing: after each step, islands are peeled from their ends (the front island only at
//!   its back, at least `FREEZE_LAG` grains behind the pulse): a grain freezes when it is free
//!   (`Core::free_rate`), every island neighbour's overlap is below the floor, its segment is at
//!   least `MIN_SEGMENT` steps long and no event with a frozen neighbour is due soon.
//!
//! Work per step: O(grains in islands + islands + events due); nothing scans the chain.

use super::ChainSim;
use crate::physics::chain::params::Method;
use crate::physics::integrate::Span;
use std::cmp::Reverse;

pub(crate) use super::frozen::{Frozen, Segment};

/// Trailing all-zero grains kept inside the front island: more than the distance a
/// disturbance can travel in one step (Gear, Verlet: 1 grain; RK4: 2; DOP853's 12 stages: 6).
pub(crate) fn margin(m: Method) -> usize {
    match m {
        Method::Gear6 | Method::Verlet => 3,
        Method::Rk4 => 5,
        Method::Dop853 => 14,
    }
}

/// Frozen grains stay at least this far behind the pulse.
const FREEZE_LAG: usize = 6;
/// Every this many steps the islands are scanned whole (not only peeled at their ends), so a
/// long-lived contact inside the tail cannot keep the free grains behind it integrated.
const SCAN_EVERY: u64 = 32;
/// Islands separated by at most this many frozen grains are merged (the grains between them
/// thawed: always exact, see the module docs), and the whole-island scan only freezes runs
/// longer than this, so the tail is not cut into many tiny islands whose fixed per-step
/// costs (a kernel call, boundary checks) outweigh integrating a few free grains.
const MERGE_GAP: usize = 16;
/// Shortest segment worth freezing a grain for (steps).
const MIN_SEGMENT: u64 = 64;
/// Events are processed this many steps before they are due; a freeze is refused if an
/// event of the grain would be due within `2·LEAD` steps.
const LEAD: u64 = 2;

impl ChainSim {
    /// Integrated grains right now.
    pub(crate) fn active_width(&self) -> usize {
        self.islands.iter().map(|&(a, b)| b - a).sum()
    }

    pub(crate) fn span(&self, a: usize, b: usize) -> Span {
        Span {
            lo: a,
            hi: b,
            n: self.n,
        }
    }

    pub(crate) fn extend_front(&mut self) {
        if self.hi == self.n {
            return;
        }
        let lo = self.islands.last().map_or(0, |i| i.0);
        let m = margin(self.integ.method);
        let from = self.hi.saturating_sub(m).max(lo);
        if let Some(k) = (from..self.hi).rev().find(|&k| !self.core.is_zero(k)) {
            self.hi = (k + 1 + m).min(self.n);
            if let Some(last) = self.islands.last_mut() {
                last.1 = self.hi;
            }
        }
    }

    /// Exact position of grain k (frozen grains from their segment).
    pub fn position(&self, k: usize) -> f64 {
        if self.frozen.frozen(k) {
            self.frozen.seg[k].at(self.steps)
        } else {
            self.core.position(k)
        }
    }

    /// The exact affine free flight of a grain at `x` with rate `rate` from step `now`.
    fn segment(&self, x: f64, rate: f64, now: u64) -> Option<Segment> {
        if !x.is_normal() || !rate.is_finite() {
            return None;
        }
        let dt = self.dt;
        let adv = |y: f64| self.core.free_advance(y, rate, dt);
        let q = adv(x) - x;
        let xp = f64::from_bits(x.to_bits() ^ 1);
        if adv(xp) - xp != q {
            return None; // a rounding tie: the map depends on the last bit
        }
        let bits = x.to_bits();
        let frac = (bits & ((1u64 << 52) - 1)) as f64; // offset in the binade, in ulps
        let u = f64::from_bits(bits & (0x7ffu64 << 52)).abs() * f64::EPSILON;
        let k = q / u;
        if k.fract() != 0.0 || !k.is_finite() {
            return None;
        }
        let ka = if x > 0.0 { k } else { -k };
        let margin = ka.abs() + 2.0;
        let top = (1u64 << 52) as f64 - 1.0;
        let avail = if ka > 0.0 {
            ((top - margin - frac) / ka).floor()
        } else if ka < 0.0 {
            ((frac - margin) / -ka).floor()
        } else {
            1e18
        };
        if avail.is_nan() || avail < MIN_SEGMENT as f64 {
            return None;
        }
        let end = if avail >= 1e18 {
            u64::MAX
        } else {
            now + avail as u64
        };
        Some(Segment {
            s0: now,
            end,
            x0: x,
            q,
        })
    }

    pub(crate) fn freezing_possible(&self) -> bool {
        !self.in_impact && self.core.free_when_open()
    }

    /// Tries to freeze grain k (an end grain of an island); true if it froze.
    fn try_freeze(&mut self, k: usize) -> bool {
        if k + 1 >= self.n {
            return false; // the last grain: its end contact (wall) is not tracked
        }
        let Some(rate) = self.core.free_rate(k) else {
            return false;
        };
        let x = self.core.position(k);
        let fr = &self.frozen;
        // Island (unfrozen) neighbours: contacts that exert no force (overlap at most the
        // floor; NaN refuses).
        let open = |d: f64| d.partial_cmp(&fr.floor) == Some(std::cmp::Ordering::Less);
        if k > 0 && !fr.frozen(k - 1) && !open(self.core.position(k - 1) - x) {
            return false;
        }
        if !fr.frozen(k + 1) && !open(x - self.core.position(k + 1)) {
            return false;
        }
        let now = self.steps;
        let Some(seg) = self.segment(x, rate, now) else {
            return false;
        };
        let v = self.core.velocity(k, self.dt);
        self.frozen.ensure(self.n);
        let fr = &mut self.frozen;
        let old = fr.seg[k];
        fr.seg[k] = seg;
        let soon = now + 2 * LEAD + 2;
        let left = k > 0 && fr.is[k - 1];
        let right = fr.is[k + 1];
        if (left && fr.pair_due(k - 1) <= soon) || (right && fr.pair_due(k) <= soon) {
            fr.seg[k] = old;
            return false;
        }
        fr.is[k] = true;
        fr.generation[k] = fr.generation[k].wrapping_add(1);
        fr.count += 1;
        fr.kinetic += 0.5 * v * v;
        fr.push_end(k);
        if left {
            fr.push_pair(k - 1);
        }
        if right {
            fr.push_pair(k);
        }
        true
    }

    /// Frozen grain k back into the core arrays (its other stored values never changed).
    fn thaw(&mut self, k: usize) {
        let x = self.frozen.seg[k].at(self.steps);
        self.core.set_position(k, x);
        let v = self.core.velocity(k, self.dt);
        let fr = &mut self.frozen;
        fr.is[k] = false;
        fr.generation[k] = fr.generation[k].wrapping_add(1);
        fr.count -= 1;
        fr.kinetic -= 0.5 * v * v;
        if fr.count == 0 {
            fr.kinetic = 0.0;
        }
    }

    /// Thaws grains lo..hi (all frozen) into a new island, merging with touching ones.
    fn thaw_island(&mut self, lo: usize, hi: usize) {
        for k in lo..hi {
            self.thaw(k);
        }
        let i = self.islands.partition_point(|&(a, _)| a < lo);
        self.islands.insert(i, (lo, hi));
        // merge with the next and the previous island if they touch
        if i + 1 < self.islands.len() && self.islands[i + 1].0 == hi {
            self.islands[i].1 = self.islands[i + 1].1;
            self.islands.remove(i + 1);
        }
        if i > 0 && self.islands[i - 1].1 == lo {
            self.islands[i - 1].1 = self.islands[i].1;
            self.islands.remove(i);
        }
    }

    /// Before a step: thaw what the next step needs (due events, forced island boundaries).
    pub(crate) fn secure_boundaries(&mut self) {
        if self.frozen.count == 0 {
            return;
        }
        let next = self.steps + 1;
        while let Some(&Reverse((due, k, kind, g0, g1))) = self.frozen.events.peek() {
            if due > next + LEAD {
                break;
            }
            self.frozen.events.pop();
            let fr = &self.frozen;
            if kind == 0 {
                if fr.is[k] && fr.is[k + 1] && fr.generation[k] == g0 && fr.generation[k + 1] == g1
                {
                    self.thaw_island(k, k + 2);
                }
            } else if fr.is[k] && fr.generation[k] == g0 {
                self.thaw_island(k, k + 1);
            }
        }
        let dt = self.dt;
        let mut i = 0;
        while i < self.islands.len() {
            let last = i + 1 == self.islands.len();
            // left end
            loop {
                let a = self.islands[i].0;
                if a == 0 || !self.frozen.frozen(a - 1) {
                    break;
                }
                let seg = &self.frozen.seg[a - 1];
                let (xf, xn) = (seg.at(self.steps), seg.at(next));
                let span = self.span(a, self.islands[i].1);
                if self.core.boundary_free(span, true, xf, xn, dt) {
                    break;
                }
                let before = self.islands.len();
                self.thaw_island(a - 1, a);
                if self.islands.len() < before {
                    i -= 1; // merged into the previous island
                }
            }
            // right end (the front island borders grains at rest)
            if !last {
                loop {
                    let b = self.islands[i].1;
                    if b >= self.n || !self.frozen.frozen(b) {
                        break;
                    }
                    let seg = &self.frozen.seg[b];
                    let (xf, xn) = (seg.at(self.steps), seg.at(next));
                    let span = self.span(self.islands[i].0, b);
                    if self.core.boundary_free(span, false, xf, xn, dt) {
                        break;
                    }
                    self.thaw_island(b, b + 1);
                }
            }
            i += 1;
        }
    }

    /// Freezes every freezable grain inside the islands, splitting them.
    fn split_scan(&mut self, keep: usize) {
        let old = std::mem::take(&mut self.islands);
        let last = old.len() - 1;
        for (i, &(a, b)) in old.iter().enumerate() {
            let stop = if i == last {
                b.saturating_sub(keep)
                    .min(self.tracker.pulse.saturating_sub(FREEZE_LAG))
            } else {
                b
            };
            let mut start = a;
            let mut k = a;
            while k < stop {
                // a run of grains that could freeze (cheap necessary test first)
                let run_end = (k..stop)
                    .find(|&j| self.core.free_rate(j).is_none())
                    .unwrap_or(stop);
                if run_end - k > MERGE_GAP {
                    for j in k..run_end {
                        if self.try_freeze(j) {
                            if start < j {
                                self.islands.push((start, j));
                            }
                            start = j + 1;
                        }
                    }
                }
                k = run_end + 1;
            }
            if start < b {
                self.islands.push((start, b));
            }
        }
    }

    /// Thaws the frozen grains between islands that are at most `MERGE_GAP` apart.
    fn merge_close_islands(&mut self) {
        let mut i = 0;
        while i + 1 < self.islands.len() {
            let (b, a) = (self.islands[i].1, self.islands[i + 1].0);
            if a - b <= MERGE_GAP && (b..a).all(|k| self.frozen.frozen(k)) {
                self.thaw_island(b, a); // touches both neighbours: one island now
            } else {
                i += 1;
            }
        }
    }

    /// After a step: peel free grains off the islands' ends into frozen flight.
    pub(crate) fn freeze(&mut self) {
        if !self.freezing_possible() || self.integ.method == Method::Dop853 {
            return;
        }
        let keep = margin(self.integ.method) + 2;
        if self.steps.is_multiple_of(SCAN_EVERY) {
            self.split_scan(keep);
        }
        let mut i = 0;
        while i < self.islands.len() {
            let front = i + 1 == self.islands.len();
            loop {
                let (a, b) = self.islands[i];
                // an end close to the previous island stays: the two are to be merged
                let far = i == 0 || a - self.islands[i - 1].1 > MERGE_GAP;
                let ok = if front {
                    a + FREEZE_LAG < self.tracker.pulse && a + keep < b
                } else {
                    a < b
                };
                if !ok || !far || !self.try_freeze(a) {
                    break;
                }
                self.islands[i].0 = a + 1;
            }
            if !front {
                loop {
                    let (a, b) = self.islands[i];
                    let far = self.islands[i + 1].0 - b > MERGE_GAP;
                    if a >= b || !far || !self.try_freeze(b - 1) {
                        break;
                    }
                    self.islands[i].1 = b - 1;
                }
                if self.islands[i].0 >= self.islands[i].1 {
                    self.islands.remove(i);
                    continue;
                }
            }
            i += 1;
        }
        self.merge_close_islands();
    }
}
