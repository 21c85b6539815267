//! The active region [lo, hi): grains ahead of it are exactly at rest, grains behind it (sonic
//! vacuum, Gear or Verlet) are in exact free flight. Both are maintained with O(1) work per
//! step, and both reproduce the full-chain run bit for bit:
//!
//! * Ahead: a grain whose every stored value is 0 and whose contacts carry exactly zero force
//!   stays exactly 0 in a step (exact static state: G_j(0) = F(δ) − F(δ) = 0). Disturbances
//!   travel at most a few grains per step (one per force evaluation stage), so keeping the
//!   last `margin` grains of the region all-zero, scanned after each step, guarantees the
//!   contact at `hi` carries exactly 0, as in the full run.
//! * Behind: a grain with open contacts and no stored acceleration/higher derivatives moves
//!   by the same increment every step in the full run too (Gear: r0 += r1 exactly, since
//!   every other term is +0; Verlet: x = fma(dt, v, x)). Grains are frozen in order from the back
//!   when, in addition, the grain behind is no faster (so their gap never closes). Before
//!   each step the contact between the last frozen grain and the region is evaluated at the
//!   predicted positions, exactly as the full run would; if it would carry force, the
//!   frozen grain is thawed (its position replayed increment by increment) first.

use super::ChainSim;
use crate::physics::chain::params::Method;

/// Trailing all-zero grains kept inside the region: more than the distance a disturbance can
/// travel in one step (Gear, Verlet: 1 grain; RK4: 2; DOP853's 12 stages: 6).
pub(crate) fn margin(m: Method) -> usize {
    match m {
        Method::Gear6 | Method::Verlet => 3,
        Method::Rk4 => 5,
        Method::Dop853 => 14,
    }
}

/// Frozen grains stay at least this far behind the pulse.
const FREEZE_LAG: usize = 6;

impl ChainSim {
    pub(crate) fn extend_front(&mut self) {
        if self.hi == self.n {
            return;
        }
        let m = margin(self.integ.method);
        let from = self.hi.saturating_sub(m).max(self.lo);
        if let Some(k) = (from..self.hi).rev().find(|&k| !self.core.is_zero(k)) {
            self.hi = (k + 1 + m).min(self.n);
        }
    }

    /// Exact position of grain k (frozen grains are replayed from their freeze point).
    pub fn position(&self, k: usize) -> f64 {
        if k >= self.lo {
            return self.core.position(k);
        }
        if k + 1 == self.lo {
            return self.tail.boundary;
        }
        let mut x = self.tail.x[k];
        let rate = self.tail.rate[k];
        for _ in self.tail.since[k]..self.steps {
            x = self.core.free_advance(x, rate, self.dt);
        }
        x
    }

    pub(crate) fn freeze_tail(&mut self) {
        if self.in_impact || !self.core.free_when_open() {
            return;
        }
        let dt = self.dt;
        let keep = margin(self.integ.method) + 2;
        while self.lo + FREEZE_LAG < self.tracker.pulse && self.lo + keep < self.hi {
            let k = self.lo;
            let Some(rate) = self.core.free_rate(k) else {
                return;
            };
            let x = self.core.position(k);
            if (x - self.core.position(k + 1)).partial_cmp(&0.0) != Some(std::cmp::Ordering::Less) {
                return;
            }
            let open_behind =
                (self.tail.boundary - x).partial_cmp(&0.0) == Some(std::cmp::Ordering::Less);
            if k > 0 && !(open_behind && self.tail.rate[k - 1] <= rate) {
                return;
            }
            let v = self.core.velocity(k, dt);
            self.tail.since.push(self.steps);
            self.tail.x.push(x);
            self.tail.rate.push(rate);
            self.tail.kinetic += 0.5 * v * v;
            self.tail.boundary = x;
            self.lo += 1;
        }
    }

    /// Before a step: thaw frozen grains while the contact with the region would carry force.
    pub(crate) fn secure_tail_boundary(&mut self) {
        let dt = self.dt;
        while self.lo > 0 {
            let k = self.lo;
            let pl = self
                .core
                .free_advance(self.tail.boundary, self.tail.rate[k - 1], dt);
            let pr = self
                .core
                .predicted_position(k, dt)
                .expect("tail freezing needs a predictor");
            if self.core.contact(k - 1, pl, pr) == 0.0 {
                return;
            }
            let j = k - 1;
            self.core.set_position(j, self.tail.boundary);
            self.lo = j;
            self.tail.since.pop();
            self.tail.x.pop();
            self.tail.rate.pop();
            self.tail.boundary = if j > 0 { self.position(j - 1) } else { 0.0 };
            let s = self.velocity_scale();
            self.tail.kinetic = (0..j)
                .map(|i| {
                    let v = self.core.velocity(i, s);
                    0.5 * v * v
                })
                .sum();
        }
    }
}
