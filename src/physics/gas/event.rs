//! The event-driven engine: point grains with lazy per-grain clocks, the N+1 gaps' next event
//! times in an indexed heap, monomorphised over the collision map.
//!
//! Grain k stores (x, v, t): its position x at its own clock t. Gap 0 is wall|grain 0, gap k
//! (1 ≤ k < N) is grain k−1|grain k, gap N is grain N−1|wall. An event touches at most two
//! grains and three gaps, so an event costs O(log N).

use super::bits;
use super::collapse::Collapse;
use super::common::Common;
use super::heap::{Entry, IndexedHeap};
use super::maps::CollisionMap;
use super::{Event, EventKind};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct Grain {
    #[serde(with = "bits")]
    pub x: f64,
    #[serde(with = "bits")]
    pub v: f64,
    #[serde(with = "bits")]
    pub t: f64,
}

impl Grain {
    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        self.x + self.v * (t - self.t)
    }
}

/// Restartable part of the event engine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventState {
    pub grains: Vec<Grain>,
    pub heap: Vec<Entry>,
    pub collapse: Collapse,
}

#[derive(Clone, Debug)]
pub struct EventEngine<M: CollisionMap> {
    pub map: M,
    pub g: Vec<Grain>,
    pub heap: IndexedHeap,
    pub collapse: Collapse,
    pub c: Common,
}

/// Next contact time of `a` (left) and `b` (right, whose clock is `t`), at or after `t`.
#[inline(always)]
fn pair_time(a: &Grain, b: &Grain, t: f64) -> f64 {
    let dv = a.v - b.v;
    if dv > 0.0 {
        let gap = b.at(t) - a.at(t);
        t + if gap > 0.0 { gap / dv } else { 0.0 }
    } else {
        f64::INFINITY
    }
}

impl<M: CollisionMap> EventEngine<M> {
    pub fn new(map: M, x: Vec<f64>, v: Vec<f64>, c: Common) -> Self {
        let n = x.len();
        let g: Vec<Grain> = x
            .iter()
            .zip(&v)
            .map(|(&x, &v)| Grain { x, v, t: 0.0 })
            .collect();
        let collapse = Collapse::new(if M::DISSIPATIVE { n } else { 0 }, map.contact_time());
        let mut e = EventEngine {
            map,
            g,
            heap: IndexedHeap::new(n + 1),
            collapse,
            c,
        };
        for gap in 0..=n {
            let k = e.gap_time(gap, 0.0);
            e.heap.set(gap, k);
        }
        e
    }

    pub fn from_state(map: M, s: &EventState, c: Common) -> Self {
        let n = s.grains.len();
        EventEngine {
            map,
            g: s.grains.clone(),
            heap: IndexedHeap::from_entries(n + 1, s.heap.clone()),
            collapse: s.collapse.clone(),
            c,
        }
    }

    pub fn state(&self) -> EventState {
        EventState {
            grains: self.g.clone(),
            heap: self.heap.entries().to_vec(),
            collapse: self.collapse.clone(),
        }
    }

    fn gap_time(&self, gap: usize, t: f64) -> f64 {
        let n = self.g.len();
        let l = self.c.length;
        if gap == 0 {
            let a = &self.g[0];
            if a.v < 0.0 {
                a.t - a.x / a.v
            } else {
                f64::INFINITY
            }
        } else if gap == n {
            let a = &self.g[n - 1];
            if a.v > 0.0 {
                a.t + (l - a.x) / a.v
            } else {
                f64::INFINITY
            }
        } else {
            pair_time(&self.g[gap - 1], &self.g[gap], t)
        }
    }

    pub fn next_time(&self) -> f64 {
        self.heap.peek().map_or(f64::INFINITY, |e| e.key)
    }

    /// Take every scheduled sample at or before `t`.
    fn sample_until(&mut self, t: f64) {
        while self.c.obs.next_sample <= t {
            let ts = self.c.obs.next_sample;
            let ledger = if self.c.obs.needs_ledger(ts) {
                self.ledger()
            } else {
                Default::default()
            };
            self.c
                .obs
                .begin(ts, ledger, self.c.collisions, self.c.wall_hits);
            for a in &self.g {
                self.c.obs.add(a.at(ts), a.v);
            }
            self.c.obs.end();
        }
    }

    pub fn e_kin(&self) -> f64 {
        0.5 * super::ledger::sum(self.g.iter().map(|a| a.v * a.v))
    }

    pub fn ledger(&self) -> super::ledger::Ledger {
        self.c.acc.ledger(self.e_kin(), self.c.e_kin0)
    }

    pub fn positions(&self) -> Vec<f64> {
        self.g.iter().map(|a| a.at(self.c.time)).collect()
    }

    pub fn velocities(&self) -> Vec<f64> {
        self.g.iter().map(|a| a.v).collect()
    }

    pub fn grain_count(&self) -> usize {
        self.g.len()
    }
    /// Position and velocity of grain `i` now.
    pub fn grain(&self, i: usize) -> (f64, f64) {
        let a = &self.g[i];
        (a.at(self.c.time), a.v)
    }

    /// One event, or, where the next one lies past `t_end` (or none is left), the clock
    /// brought to `t_end` instead: the run never passes `t_end`, its last free flight is cut
    /// there. Nothing left and no finite `t_end`: `Idle`.
    pub fn step(&mut self, t_end: f64) -> Event {
        match self.heap.peek() {
            Some(top) if top.key <= t_end => {
                self.sample_until(top.key);
                self.process(top.id as usize, top.key)
            }
            _ if t_end.is_finite() && self.c.time < t_end => self.stop_at(t_end),
            _ => Event {
                kind: EventKind::Idle,
                time: self.c.time,
            },
        }
    }

    /// The clock (and every sample up to it) at `t_end` with no event: counted as one step,
    /// so the last frame of a run has its own index.
    #[cold]
    fn stop_at(&mut self, t_end: f64) -> Event {
        self.sample_until(t_end);
        self.c.time = t_end;
        self.c.events += 1;
        Event {
            kind: EventKind::Step,
            time: t_end,
        }
    }

    /// Exactly what up to `max` calls of `step` do, stopping once the clock has reached
    /// `t_end` or the count `collisions`: (events processed, idle). The loop of a run that
    /// needs no per-event frames (sweeps, ensembles).
    pub fn advance(&mut self, max: u64, t_end: f64, collisions: u64) -> (u64, bool) {
        let mut k = 0;
        while k < max && self.c.time < t_end && self.c.collisions < collisions {
            match self.heap.peek() {
                Some(top) if top.key <= t_end => {
                    if top.key >= self.c.obs.next_sample {
                        self.sample_until(top.key);
                    }
                    self.process(top.id as usize, top.key);
                }
                _ if t_end.is_finite() => {
                    self.stop_at(t_end);
                }
                _ => return (k, true),
            }
            k += 1;
        }
        (k, false)
    }

    pub fn run_until(&mut self, t_end: Option<f64>, collisions: Option<u64>) {
        if t_end.is_none() && collisions.is_none() {
            return;
        }
        let t_stop = t_end.unwrap_or(f64::INFINITY);
        let c_stop = collisions.unwrap_or(u64::MAX);
        while self.c.collisions < c_stop {
            let Some(top) = self.heap.peek() else { break };
            if top.key > t_stop {
                break;
            }
            if top.key >= self.c.obs.next_sample {
                self.sample_until(top.key);
            }
            self.process(top.id as usize, top.key);
        }
        if let Some(te) = t_end
            && self.c.collisions < c_stop
            && te > self.c.time
        {
            self.sample_until(te);
            self.c.time = te;
        }
    }

    #[inline(always)]
    fn process(&mut self, gap: usize, t: f64) -> Event {
        self.c.time = t;
        self.c.events += 1;
        let n = self.g.len();
        if gap == 0 || gap == n {
            self.wall(gap == 0, t);
            let kind = if gap == 0 {
                EventKind::WallLeft
            } else {
                EventKind::WallRight
            };
            Event { kind, time: t }
        } else {
            self.collide(gap - 1, t);
            Event {
                kind: EventKind::Collision { left: gap - 1 },
                time: t,
            }
        }
    }

    #[inline(always)]
    fn collide(&mut self, i: usize, t: f64) {
        let n = self.g.len();
        let (a, b) = (self.g[i], self.g[i + 1]);
        let xc = a.at(t);
        let (u1, u2) = if M::DISSIPATIVE && self.collapse.collide(i, t) {
            (b.v, a.v)
        } else {
            let (u1, u2, de) = self.map.collide(a.v, b.v);
            if M::DISSIPATIVE {
                self.c.acc.dis.add(de);
            }
            (u1, u2)
        };
        let na = Grain { x: xc, v: u1, t };
        let nb = Grain { x: xc, v: u2, t };
        self.g[i] = na;
        self.g[i + 1] = nb;
        self.c.collisions += 1;
        // The pair itself separates (u1 < u2 for every map): its gap leaves the heap.
        self.heap.set(i + 1, f64::INFINITY);
        let left = if i == 0 {
            if u1 < 0.0 { t - xc / u1 } else { f64::INFINITY }
        } else {
            pair_time(&self.g[i - 1], &na, t)
        };
        self.heap.set(i, left);
        let right = if i + 2 == n {
            if u2 > 0.0 {
                t + (self.c.length - xc) / u2
            } else {
                f64::INFINITY
            }
        } else {
            pair_time(&nb, &self.g[i + 2], t)
        };
        self.heap.set(i + 2, right);
    }

    #[cold]
    #[inline(never)]
    fn wall(&mut self, left: bool, t: f64) {
        let n = self.g.len();
        let k = if left { 0 } else { n - 1 };
        let old = self.g[k].v;
        let speed = match self.c.walls.emit(left, &mut self.c.rng) {
            Some(s) => {
                let (inj, abs) = if left {
                    (&mut self.c.acc.inj_left, &mut self.c.acc.abs_left)
                } else {
                    (&mut self.c.acc.inj_right, &mut self.c.acc.abs_right)
                };
                abs.add(0.5 * old * old);
                inj.add(0.5 * s * s);
                s
            }
            None => old.abs(),
        };
        let x = if left { 0.0 } else { self.c.length };
        self.g[k] = Grain {
            x,
            v: if left { speed } else { -speed },
            t,
        };
        self.c.wall_hits += 1;
        let (wall_gap, inner_gap) = if left { (0, 1) } else { (n, n - 1) };
        self.heap.set(wall_gap, f64::INFINITY);
        let inner = self.gap_time(inner_gap, t);
        self.heap.set(inner_gap, inner);
    }

    pub fn set_gamma(&mut self, gamma: f64) {
        self.map.set_gamma(gamma);
        self.collapse.set_t0(self.map.contact_time());
    }

    pub fn digest(&self, d: &mut bits::Digest) {
        for a in &self.g {
            d.f(a.x);
            d.f(a.v);
            d.f(a.t);
        }
        for e in self.heap.entries() {
            d.f(e.key);
            d.word(e.id as u64);
        }
        d.word(self.collapse.count);
        d.word(self.collapse.tc_collisions);
    }
}
