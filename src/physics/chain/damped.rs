//! Damped contacts (PHYSICS.md §3): while d_j > 0 contact j carries
//! f_j = max(0, F(d_j) + γ g(d_j) ḋ_j), g = 1 (viscous) or d^{1/2} (Kuwabara–Kono), and
//! nothing when open. A wrapper around a static loading, so the conservative kernels never
//! see it: [`Contacts::DAMPED`] is true here only.
//!
//! At γ = 0 every force is the wrapped loading's, bit for bit: f = max(F(d) + 0, 0) = F(d)
//! and F(d) − F(δ) is the same expression the loading evaluates.

use super::law::{D_MIN, DoublePower, Hertz, Law};
use super::load::Loaded;
use crate::physics::integrate::Contacts;

/// g(d) of the damping term, as a type so each model compiles its own kernel.
pub trait Damping: Copy + Send + Sync + 'static {
    /// g at overlap d > D_MIN, given s = √d (the law computed it already).
    fn g(self, s: f64) -> f64;
}

/// A law that also hands back the √d it computes, so Kuwabara–Kono's g = √d costs no
/// second square root. `force_sqrt(d).0` is `Law::force(d)` bit for bit (same operations).
pub trait SqrtLaw: Law {
    /// (F(d), √d) for d > D_MIN, (0, 0) otherwise.
    fn force_sqrt(self, d: f64) -> (f64, f64);
}

#[inline(always)]
fn clamp(d: f64) -> f64 {
    if d > D_MIN { d } else { 0.0 }
}

impl SqrtLaw for Hertz {
    #[inline(always)]
    fn force_sqrt(self, d: f64) -> (f64, f64) {
        let d = clamp(d);
        let s = d.sqrt();
        (d * s, s)
    }
}

impl SqrtLaw for DoublePower {
    #[inline(always)]
    fn force_sqrt(self, d: f64) -> (f64, f64) {
        let d = clamp(d);
        let d3 = d * d * d;
        let s = d.sqrt();
        (self.b.mul_add(d3 * d3, d * s), s)
    }
}

/// g(d) = 1.
#[derive(Clone, Copy, Debug)]
pub struct Viscous;

/// g(d) = d^{1/2}.
#[derive(Clone, Copy, Debug)]
pub struct KuwabaraKono;

impl Damping for Viscous {
    #[inline(always)]
    fn g(self, _s: f64) -> f64 {
        1.0
    }
}

impl Damping for KuwabaraKono {
    #[inline(always)]
    fn g(self, s: f64) -> f64 {
        s
    }
}

/// A loading `C` whose contacts are damped by model `M` with coefficient `gamma`.
#[derive(Clone, Debug)]
pub struct Damped<C, M> {
    pub c: C,
    pub m: M,
    pub gamma: f64,
}

/// Contacts summed per lane of the dissipation rate: an 8-wide accumulator keeps the
/// kernel vectorised (a single running sum would serialise it) and fixes the order.
const LANES: usize = 8;

impl<C: Loaded, M: Damping> Damped<C, M>
where
    C::L: SqrtLaw,
{
    /// (G' of the contact, its dissipation rate) at overlap d = δ + r, static force f0,
    /// relative velocity rd. Branch-free (selects), so the block loop vectorises.
    #[inline(always)]
    fn one(&self, d: f64, f0: f64, rd: f64) -> (f64, f64) {
        let (e, s) = self.c.law().force_sqrt(d);
        let damp = self.gamma * self.m.g(s) * rd;
        let damp = if d > D_MIN { damp } else { 0.0 };
        let f = (e + damp).max(0.0);
        (f - f0, (f - e) * rd)
    }
}

impl<C: Loaded, M: Damping> Contacts for Damped<C, M>
where
    C::L: SqrtLaw,
{
    const DAMPED: bool = true;

    #[inline(always)]
    fn block(&self, g: &mut [f64], u: &[f64], j0: usize) {
        self.c.block(g, u, j0)
    }
    #[inline(always)]
    fn contact(&self, j: usize, ul: f64, ur: f64) -> f64 {
        self.c.contact(j, ul, ur)
    }
    #[inline(always)]
    fn end(&self, u_last: f64) -> f64 {
        self.c.end(u_last)
    }
    fn energy(&self, u: &[f64], j0: usize) -> f64 {
        self.c.energy(u, j0)
    }
    fn end_energy(&self, u_last: f64) -> f64 {
        self.c.end_energy(u_last)
    }
    #[inline(always)]
    fn potential(&self, j: usize, r: f64) -> f64 {
        self.c.potential(j, r)
    }
    fn free_when_open(&self) -> bool {
        self.c.free_when_open()
    }

    #[inline(always)]
    fn block_v(&self, g: &mut [f64], u: &[f64], w: &[f64], s: f64, j0: usize) -> f64 {
        // Lanes of 8 contacts, as the conservative kernels: forces and rates of a lane
        // branch-free (vectorised), the rates added to an 8-wide accumulator (contact k into
        // lane k mod 8, in order: a fixed summation order). Sonic vacuum: a lane with no
        // contact closed is zeros, skipped as the conservative kernel skips it.
        let n = g.len();
        let (ul, ur) = (&u[..n], &u[1..n + 1]);
        let (wl, wr) = (&w[..n], &w[1..n + 1]);
        let mut acc = [0.0f64; LANES];
        let mut i = 0;
        while i + LANES <= n {
            if C::VACUUM {
                let mut any = false;
                for l in 0..LANES {
                    any |= ul[i + l] - ur[i + l] > D_MIN;
                }
                if !any {
                    g[i..i + LANES].fill(0.0);
                    i += LANES;
                    continue;
                }
            }
            let gi = &mut g[i..i + LANES];
            let mut rate = [0.0f64; LANES];
            for l in 0..LANES {
                let k = i + l;
                let (d0, f0) = self.c.stat(j0 + k);
                let rd = (wl[k] - wr[k]) * s;
                (gi[l], rate[l]) = self.one(d0 + (ul[k] - ur[k]), f0, rd);
            }
            acc = std::array::from_fn(|l| acc[l] + rate[l]);
            i += LANES;
        }
        for k in i..n {
            let (d0, f0) = self.c.stat(j0 + k);
            let rd = (wl[k] - wr[k]) * s;
            let (gk, pk) = self.one(d0 + (ul[k] - ur[k]), f0, rd);
            g[k] = gk;
            acc[k - i] += pk;
        }
        let mut p = 0.0;
        for a in acc {
            p += a;
        }
        p
    }

    #[inline(always)]
    fn end_v(&self, u_last: f64, v_last: f64) -> (f64, f64) {
        match self.c.wall_stat() {
            Some((d0, f0)) => self.one(d0 + u_last, f0, v_last),
            None => (0.0, 0.0),
        }
    }
}
