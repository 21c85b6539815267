//! The three static loadings (sonic vacuum, constant precompression, gravity) as contact
//! models relative to their exact static state: G_j = F(δ_j + u_j − u_{j+1}) − F(δ_j), with
//! the external forces (end forces, weights, wall reaction) cancelled against the static
//! contact forces exactly. At u = 0 every G_j is exactly 0 in floating point, so the loaded
//! initial state has zero acceleration and grains ahead of the pulse never move.
//!
//! Where the static balance (F(δ_k) − F(δ_{k−1}) = external force) holds only to rounding,
//! the dynamics simulated is the one with that rounding residual (~1e-16 relative) removed.

use super::law::{D_MIN, Law, static_overlap};

/// Contacts per skip test in [`Vacuum`]`::block` (one AVX-512 vector).
const LANE: usize = 8;
use crate::physics::integrate::Contacts;

/// A static loading as the damped contacts (`chain::damped`) see it: its law and, per
/// contact, the static overlap δ_j and force F(δ_j) (so d_j = δ_j + u_j − u_{j+1}).
pub trait Loaded: Contacts {
    type L: Law;
    /// Every δ_j is 0 (sonic vacuum): lanes of open contacts can be skipped.
    const VACUUM: bool;
    fn law(&self) -> Self::L;
    fn stat(&self, j: usize) -> (f64, f64);
    /// (δ, F(δ)) of the wall contact; `None` without a wall.
    fn wall_stat(&self) -> Option<(f64, f64)>;
}

impl<L: Law> Loaded for Vacuum<L> {
    type L = L;
    const VACUUM: bool = true;
    #[inline(always)]
    fn law(&self) -> L {
        self.law
    }
    #[inline(always)]
    fn stat(&self, _j: usize) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn wall_stat(&self) -> Option<(f64, f64)> {
        self.wall.then_some((0.0, 0.0))
    }
}

impl<L: Law> Loaded for Uniform<L> {
    type L = L;
    const VACUUM: bool = false;
    #[inline(always)]
    fn law(&self) -> L {
        self.law
    }
    #[inline(always)]
    fn stat(&self, _j: usize) -> (f64, f64) {
        (self.delta, self.fd)
    }
    fn wall_stat(&self) -> Option<(f64, f64)> {
        self.wall.then_some((self.delta, self.fd))
    }
}

impl<L: Law> Loaded for Profile<L> {
    type L = L;
    const VACUUM: bool = false;
    #[inline(always)]
    fn law(&self) -> L {
        self.law
    }
    #[inline(always)]
    fn stat(&self, j: usize) -> (f64, f64) {
        (self.delta[j], self.fd[j])
    }
    fn wall_stat(&self) -> Option<(f64, f64)> {
        self.wall.map(|(d, f, _)| (d, f))
    }
}

/// Grains just touching: G_j = F(u_j − u_{j+1}) for overlaps above `floor`, else exactly 0;
/// an optional wall right of the last grain (through the same floored law).
#[derive(Clone, Debug)]
pub struct Vacuum<L: Law> {
    pub law: L,
    pub wall: bool,
    /// `law::CONTACT_FLOOR` (conservative contacts of schema ≥ 3) or `law::D_MIN` (the law's
    /// own clamp: damped contacts, recordings of schema ≤ 2, bit for bit as they ran).
    pub floor: f64,
}

impl<L: Law> Vacuum<L> {
    /// F(d) above the floor, +0 at or below it (a select: the kernel stays branch-free).
    #[inline(always)]
    fn force(&self, d: f64) -> f64 {
        let f = self.law.force(d);
        if d > self.floor { f } else { 0.0 }
    }
    #[inline(always)]
    fn pot(&self, d: f64) -> f64 {
        let v = self.law.potential(d);
        if d > self.floor { v } else { 0.0 }
    }
}

/// Every contact (and the wall, if any, replacing the far end force) at overlap δ.
#[derive(Clone, Debug)]
pub struct Uniform<L: Law> {
    pub law: L,
    pub delta: f64,
    fd: f64,
    vd: f64,
    pub wall: bool,
}

impl<L: Law> Uniform<L> {
    pub fn new(law: L, delta: f64, wall: bool) -> Self {
        Uniform {
            law,
            delta,
            fd: law.force(delta),
            vd: law.potential(delta),
            wall,
        }
    }
}

/// A static overlap per contact (gravity: contact j carries (j+1)·g, the wall N·g).
#[derive(Clone, Debug)]
pub struct Profile<L: Law> {
    pub law: L,
    pub delta: Vec<f64>,
    fd: Vec<f64>,
    vd: Vec<f64>,
    /// (δ, F(δ), V(δ)) of the wall contact.
    wall: Option<(f64, f64, f64)>,
}

impl<L: Law> Profile<L> {
    /// Column of `n` grains under gravity `g`; with `wall = false` the bottom grain is held
    /// by a constant force N·g instead (its contact potential then is zero).
    pub fn gravity(law: L, n: usize, g: f64, wall: bool) -> Self {
        let delta: Vec<f64> = (0..n.saturating_sub(1))
            .map(|j| static_overlap(law, (j + 1) as f64 * g))
            .collect();
        let fd = delta.iter().map(|&d| law.force(d)).collect();
        let vd = delta.iter().map(|&d| law.potential(d)).collect();
        let wall = wall.then(|| {
            let d = static_overlap(law, n as f64 * g);
            (d, law.force(d), law.potential(d))
        });
        Profile {
            law,
            delta,
            fd,
            vd,
            wall,
        }
    }
    pub fn wall_overlap(&self) -> Option<f64> {
        self.wall.map(|w| w.0)
    }
}

impl<L: Law> Contacts for Vacuum<L> {
    #[inline(always)]
    fn block(&self, g: &mut [f64], u: &[f64], _j0: usize) {
        // Lanes of 8 contacts with none above the floor get exact zeros without the square
        // root (the same bits: F(d) = +0 for d ≤ floor).
        let n = g.len();
        let (ul, ur) = (&u[..n], &u[1..n + 1]);
        let floor = self.floor.max(D_MIN);
        let mut i = 0;
        while i + LANE <= n {
            let (a, b) = (&ul[i..i + LANE], &ur[i..i + LANE]);
            let gi = &mut g[i..i + LANE];
            let mut any = false;
            for l in 0..LANE {
                any |= a[l] - b[l] > floor;
            }
            if any {
                for l in 0..LANE {
                    gi[l] = self.force(a[l] - b[l]);
                }
            } else {
                gi.fill(0.0);
            }
            i += LANE;
        }
        for i in i..n {
            g[i] = self.force(ul[i] - ur[i]);
        }
    }
    #[inline(always)]
    fn contact(&self, _j: usize, ul: f64, ur: f64) -> f64 {
        self.force(ul - ur)
    }
    #[inline(always)]
    fn end(&self, u_last: f64) -> f64 {
        if self.wall { self.force(u_last) } else { 0.0 }
    }
    fn energy(&self, u: &[f64], j0: usize) -> f64 {
        u.windows(2)
            .enumerate()
            .map(|(i, w)| self.potential(j0 + i, w[0] - w[1]))
            .sum()
    }
    #[inline(always)]
    fn potential(&self, _j: usize, r: f64) -> f64 {
        self.pot(r)
    }
    /// As `block`: lanes of 8 contacts none above the floor are +0 without the square root.
    #[inline(always)]
    fn potentials(&self, p: &mut [f64], u: &[f64], _j0: usize) {
        let n = p.len();
        let (ul, ur) = (&u[..n], &u[1..n + 1]);
        let floor = self.floor.max(D_MIN);
        let mut i = 0;
        while i + LANE <= n {
            let (a, b) = (&ul[i..i + LANE], &ur[i..i + LANE]);
            let pi = &mut p[i..i + LANE];
            let mut any = false;
            for l in 0..LANE {
                any |= a[l] - b[l] > floor;
            }
            if any {
                for l in 0..LANE {
                    pi[l] = self.pot(a[l] - b[l]);
                }
            } else {
                pi.fill(0.0);
            }
            i += LANE;
        }
        for i in i..n {
            p[i] = self.pot(ul[i] - ur[i]);
        }
    }
    fn end_energy(&self, u_last: f64) -> f64 {
        if self.wall { self.pot(u_last) } else { 0.0 }
    }
    fn free_when_open(&self) -> bool {
        true
    }
    fn floor(&self) -> f64 {
        self.floor.max(D_MIN)
    }
    fn closed(&self, _j: usize, ul: f64, ur: f64) -> bool {
        ul - ur > self.floor.max(D_MIN)
    }
}

impl<L: Law> Contacts for Uniform<L> {
    #[inline(always)]
    fn block(&self, g: &mut [f64], u: &[f64], _j0: usize) {
        let n = g.len();
        let (ul, ur) = (&u[..n], &u[1..n + 1]);
        let (d0, fd) = (self.delta, self.fd);
        for i in 0..n {
            g[i] = self.law.force(d0 + (ul[i] - ur[i])) - fd;
        }
    }
    #[inline(always)]
    fn contact(&self, _j: usize, ul: f64, ur: f64) -> f64 {
        self.law.force(self.delta + (ul - ur)) - self.fd
    }
    #[inline(always)]
    fn end(&self, u_last: f64) -> f64 {
        if self.wall {
            self.law.force(self.delta + u_last) - self.fd
        } else {
            0.0
        }
    }
    fn energy(&self, u: &[f64], j0: usize) -> f64 {
        u.windows(2)
            .enumerate()
            .map(|(i, p)| self.potential(j0 + i, p[0] - p[1]))
            .sum()
    }
    #[inline(always)]
    fn potential(&self, _j: usize, r: f64) -> f64 {
        self.law.potential(self.delta + r) - self.vd - self.fd * r
    }
    fn end_energy(&self, u_last: f64) -> f64 {
        if self.wall {
            self.law.potential(self.delta + u_last) - self.vd - self.fd * u_last
        } else {
            0.0
        }
    }
    fn free_when_open(&self) -> bool {
        false
    }
    fn closed(&self, _j: usize, ul: f64, ur: f64) -> bool {
        self.delta + (ul - ur) > D_MIN
    }
}

impl<L: Law> Contacts for Profile<L> {
    #[inline(always)]
    fn block(&self, g: &mut [f64], u: &[f64], j0: usize) {
        let n = g.len();
        let (ul, ur) = (&u[..n], &u[1..n + 1]);
        let (d0, fd) = (&self.delta[j0..j0 + n], &self.fd[j0..j0 + n]);
        for i in 0..n {
            g[i] = self.law.force(d0[i] + (ul[i] - ur[i])) - fd[i];
        }
    }
    #[inline(always)]
    fn contact(&self, j: usize, ul: f64, ur: f64) -> f64 {
        self.law.force(self.delta[j] + (ul - ur)) - self.fd[j]
    }
    #[inline(always)]
    fn end(&self, u_last: f64) -> f64 {
        match self.wall {
            Some((d, f, _)) => self.law.force(d + u_last) - f,
            None => 0.0,
        }
    }
    fn energy(&self, u: &[f64], j0: usize) -> f64 {
        u.windows(2)
            .enumerate()
            .map(|(i, p)| self.potential(j0 + i, p[0] - p[1]))
            .sum()
    }
    #[inline(always)]
    fn potential(&self, j: usize, r: f64) -> f64 {
        self.law.potential(self.delta[j] + r) - self.vd[j] - self.fd[j] * r
    }
    fn end_energy(&self, u_last: f64) -> f64 {
        match self.wall {
            Some((d, f, v)) => self.law.potential(d + u_last) - v - f * u_last,
            None => 0.0,
        }
    }
    fn free_when_open(&self) -> bool {
        false
    }
    fn closed(&self, j: usize, ul: f64, ur: f64) -> bool {
        self.delta[j] + (ul - ur) > D_MIN
    }
}
