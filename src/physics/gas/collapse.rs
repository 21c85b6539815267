//! Inelastic collapse: detect a grain colliding many times within one contact duration and
//! resolve it with a TC-model rule (Luding & McNamara, Granular Matter 1, 113 (1998)).
//!
//! Detection: each grain counts its collisions in tumbling windows of length t0 (the real
//! contact duration). More than `K` collisions inside one window cannot be a sequence of
//! binary contacts (each lasts t0): the grain is in an enduring multi-grain contact, the
//! "collapse" of the instantaneous model. For the rest of that window the grain's collisions
//! are elastic (TC rule: restitution 1 while the real contact would still be on, because
//! an enduring contact does not repeat the binary loss on every touch). A new window starts
//! t0 after the last one began, so the rule switches itself off.
//!
//! Why a count and not plain "less than t0 since the last collision": in the thesis' regime
//! (density 1, T ~ 3..21) a grain's free time (~0.2..0.5) is already shorter than t0 (~2.2),
//! so the plain TC rule would make almost every collision elastic. In a normal gas the count
//! per window is Poisson with mean ≲ 12 there; K = 64 is never reached (P < 1e-20), while a
//! collapse piles up infinitely many collisions and must cross it.

use super::bits;
use serde::{Deserialize, Serialize};

/// Collisions per grain within one contact duration that signal collapse.
pub const K: u32 = 64;
/// Collapse events kept in detail (all are counted).
pub const MAX_REPORTED: usize = 64;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Window {
    #[serde(with = "bits")]
    pub start: f64,
    pub count: u32,
    pub collapsed: bool,
}

/// One detected collapse.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollapseEvent {
    #[serde(with = "bits")]
    pub time: f64,
    /// First and last grain of the cluster (contiguous grains with ≥ K/4 collisions in their
    /// current window).
    pub first_grain: usize,
    pub last_grain: usize,
    /// Collisions of the detecting grain in its window, and the time they took.
    pub collisions: u32,
    #[serde(with = "bits")]
    pub span: f64,
    /// collisions / span (f64::MAX if no time passed at all).
    #[serde(with = "bits")]
    pub rate: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Collapse {
    #[serde(with = "bits")]
    pub t0: f64,
    pub windows: Vec<Window>,
    /// Collapses detected (a grain entering the collapsed state with no collapsed neighbour).
    pub count: u64,
    /// Collisions made elastic by the TC rule.
    pub tc_collisions: u64,
    pub events: Vec<CollapseEvent>,
}

impl Collapse {
    pub fn new(n: usize, t0: f64) -> Self {
        Collapse {
            t0,
            windows: vec![
                Window {
                    start: f64::NEG_INFINITY,
                    ..Default::default()
                };
                n
            ],
            ..Default::default()
        }
    }

    #[inline(always)]
    fn tick(&mut self, g: usize, t: f64) -> bool {
        let w = &mut self.windows[g];
        if t - w.start < self.t0 {
            w.count += 1;
        } else {
            *w = Window {
                start: t,
                count: 1,
                collapsed: false,
            };
        }
        if !w.collapsed && w.count > K {
            w.collapsed = true;
            return true;
        }
        false
    }

    /// Register a collision of grains `i`, `i+1` at `t`; true = resolve it elastically.
    #[inline(always)]
    pub fn collide(&mut self, i: usize, t: f64) -> bool {
        let a = self.tick(i, t);
        let b = self.tick(i + 1, t);
        if a || b {
            self.detected(if a { i } else { i + 1 }, t);
        }
        let elastic = self.windows[i].collapsed || self.windows[i + 1].collapsed;
        self.tc_collisions += elastic as u64;
        elastic
    }

    #[cold]
    fn detected(&mut self, g: usize, t: f64) {
        let active = |w: &Window| t - w.start < self.t0;
        let n = self.windows.len();
        let neighbour_collapsed =
            (g > 0 && self.windows[g - 1].collapsed && active(&self.windows[g - 1]))
                || (g + 1 < n && self.windows[g + 1].collapsed && active(&self.windows[g + 1]));
        if neighbour_collapsed {
            return;
        }
        self.count += 1;
        if self.events.len() >= MAX_REPORTED {
            return;
        }
        let hot = |w: &Window| active(w) && w.count >= K / 4;
        let (mut lo, mut hi) = (g, g);
        while lo > 0 && hot(&self.windows[lo - 1]) {
            lo -= 1;
        }
        while hi + 1 < n && hot(&self.windows[hi + 1]) {
            hi += 1;
        }
        let w = self.windows[g];
        let span = t - w.start;
        self.events.push(CollapseEvent {
            time: t,
            first_grain: lo,
            last_grain: hi,
            collisions: w.count,
            span,
            rate: if span > 0.0 {
                w.count as f64 / span
            } else {
                f64::MAX
            },
        });
    }

    /// Change the contact duration (γ steered mid-run).
    pub fn set_t0(&mut self, t0: f64) {
        self.t0 = t0;
    }
}
