//! Damped contacts (PHYSICS.md §3): while d_j > 0 contact j carries
//! f_j = max(0, F(d_j) + γ g(d_j) ḋ_j), g = 1 (viscous) or d^{1/2} (Kuwabara–Kono), and
//! nothing when open. A wrapper around a static loading, so the conservative kernels never
//! see it: [`Contacts::DAMPED`] is true here only.
//!
//! At γ = 0 every force is the wrapped loading's, bit for bit: f = max(F(d) + 0, 0) = F(d)
//! and F(d) − F(δ) is the same expression the loading evaluates. The wrapped loading's floor
//! (`Contacts::floor`: the sonic vacuum's `law::CONTACT_FLOOR`, else the law's clamp) gates
//! the damping too: a contact at or below it carries exactly nothing, so grains at rest
//! behind a pulse freeze as in conservative chains.

use super::law::{DoublePower, Hertz, Law};
use super::load::Loaded;
use crate::physics::integrate::Contacts;

/// g(d) of the damping term, as a type so each model compiles its own kernel.
pub trait Damping: Copy + Send + Sync + 'static {
    /// g at overlap d > D_MIN, given s = √d (the law computed it already).
    fn g(self, s: f64) -> f64;
}

/// A law evaluated from an overlap and its square root, so Kuwabara–Kono's g = √d and the
/// law's d^{3/2} = d·√d share one square root. `force_at(d, d.sqrt())` is `Law::force(d)`
/// bit for bit for d > D_MIN (the same operations).
pub trait SqrtLaw: Law {
    /// F(d) from d > D_MIN (or d = 0, giving +0) and s = √d.
    fn force_at(self, d: f64, s: f64) -> f64;
}

impl SqrtLaw for Hertz {
    #[inline(always)]
    fn force_at(self, d: f64, s: f64) -> f64 {
        d * s
    }
}

impl SqrtLaw for DoublePower {
    #[inline(always)]
    fn force_at(self, d: f64, s: f64) -> f64 {
        let d3 = d * d * d;
        self.b.mul_add(d3 * d3, d * s)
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

/// Contacts summed per lane of the dissipation rate: contact k of a pass adds to lane
/// k mod 8, a fixed summation order that an 8-wide vector add keeps.
const LANES: usize = 8;

/// Contacts per run of the block kernel at most: their rates go to a stack buffer, summed into
/// the lanes after the force loop (a multiple of `LANES`; small, as the buffer is zeroed per
/// call).
const PASS: usize = 64;

impl<C: Loaded, M: Damping> Damped<C, M>
where
    C::L: SqrtLaw,
{
    /// (G of the contact, its dissipation rate) at overlap d = δ + r, static force f0,
    /// relative velocity rd, with no force at or below the floor `fl` (≥ D_MIN). One square
    /// root (F's d^{3/2} = d·√d and g = √d), selects instead of branches (`f > 0 ? f : 0`
    /// is a vector max), so the loops calling it vectorise.
    #[inline(always)]
    fn one(&self, d: f64, f0: f64, rd: f64, fl: f64) -> (f64, f64) {
        let on = d > fl;
        let dc = if on { d } else { 0.0 };
        let s = dc.sqrt();
        let e = self.c.law().force_at(dc, s);
        let damp = self.gamma * self.m.g(s) * rd;
        let t = e + if on { damp } else { 0.0 };
        let f = if t > 0.0 { t } else { 0.0 };
        (f - f0, (f - e) * rd)
    }

    /// Forces `g[k]` and rates `r[k]` of contacts j0..j0 + g.len(), the grains' velocities
    /// (w_k + ca·a_k)·s: one plain loop (the loop vectoriser's shape: no reduction, no
    /// branch); the rates are added to `acc`, contact k into lane k mod 8.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn run<const VA: bool>(
        &self,
        g: &mut [f64],
        r: &mut [f64],
        (u, w, a): (&[f64], &[f64], &[f64]),
        (ca, s): (f64, f64),
        j0: usize,
        acc: &mut [f64; LANES],
    ) {
        let n = g.len();
        let (r, fl) = (&mut r[..n], self.c.floor());
        let (ul, ur) = (&u[..n], &u[1..n + 1]);
        let (wl, wr) = (&w[..n], &w[1..n + 1]);
        let (al, ar) = (&a[..n], &a[1..n + 1]);
        for k in 0..n {
            // Without `VA` the velocities are w·s as they come: no `mul_add`, which is a libm
            // call where the kernel is built without FMA (the scalar fallback).
            let rd = if VA {
                (ca.mul_add(al[k], wl[k]) - ca.mul_add(ar[k], wr[k])) * s
            } else {
                (wl[k] - wr[k]) * s
            };
            let x = ul[k] - ur[k];
            (g[k], r[k]) = if C::VACUUM {
                self.one(x, 0.0, rd, fl)
            } else {
                let (d0, f0) = self.c.stat(j0 + k);
                self.one(d0 + x, f0, rd, fl)
            };
        }
        // In place, lane by lane (the same sums as building a new array of them, which did
        // not vectorise: 3 instructions a contact, a third of the damped contact's cost).
        let mut chunks = r.chunks_exact(LANES);
        for ch in &mut chunks {
            for l in 0..LANES {
                acc[l] += ch[l];
            }
        }
        for (l, x) in chunks.remainder().iter().enumerate() {
            acc[l] += x;
        }
    }

    /// `Contacts::block_v` with velocities (w + ca·a)·s (Verlet: its predicted velocities
    /// v* = v_{n+1/2} + dt/2·a_n made here, only for the contacts that need them).
    #[inline(always)]
    fn kernel<const VA: bool>(
        &self,
        g: &mut [f64],
        (u, w, a): (&[f64], &[f64], &[f64]),
        sc: (f64, f64),
        j0: usize,
    ) -> f64 {
        // Runs of at most PASS contacts: forces and rates in plain vectorised loops, the rates
        // of each run summed into 8 lanes right after it (in order: a fixed summation order,
        // contact k into lane k mod 8 wherever the runs are cut).
        // Sonic vacuum: lanes of 8 contacts none above the floor are zeros (as the
        // conservative kernel skips them, and they dissipate nothing), tested over the whole
        // block as the conservative kernel tests them; the closed lanes between go through the
        // plain loop as runs, so the loop vectoriser sees long loops.
        let n = g.len();
        let fl = self.c.floor();
        let mut acc = [0.0f64; LANES];
        let mut rate = [0.0f64; PASS];
        if C::VACUUM {
            let full = n - n % LANES;
            let mut i = 0;
            while i < full {
                if Self::lane_open(u, i, fl) {
                    g[i..i + LANES].fill(0.0);
                    i += LANES;
                    continue;
                }
                let mut e = i + LANES;
                while e < full && e - i < PASS && !Self::lane_open(u, e, fl) {
                    e += LANES;
                }
                let q = i..e + 1;
                let arrays = (&u[q.clone()], &w[q.clone()], &a[q]);
                self.run::<VA>(&mut g[i..e], &mut rate, arrays, sc, j0 + i, &mut acc);
                i = e;
            }
            let arrays = (&u[full..], &w[full..], &a[full..]);
            self.run::<VA>(&mut g[full..], &mut rate, arrays, sc, j0 + full, &mut acc);
        } else {
            let mut p0 = 0;
            while p0 < n {
                let m = (n - p0).min(PASS);
                let q = p0..p0 + m + 1;
                let arrays = (&u[q.clone()], &w[q.clone()], &a[q]);
                self.run::<VA>(&mut g[p0..p0 + m], &mut rate, arrays, sc, j0 + p0, &mut acc);
                p0 += m;
            }
        }
        let mut p = 0.0;
        for a in acc {
            p += a;
        }
        p
    }

    /// Sonic vacuum: no contact of lane `i..i + LANES` (of the block at `u`) is above the floor.
    #[inline(always)]
    fn lane_open(u: &[f64], i: usize, fl: f64) -> bool {
        let (a, b) = (&u[i..i + LANES], &u[i + 1..i + 1 + LANES]);
        let mut any = false;
        for l in 0..LANES {
            any |= a[l] - b[l] > fl;
        }
        !any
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
    fn closed(&self, j: usize, ul: f64, ur: f64) -> bool {
        self.c.closed(j, ul, ur)
    }

    fn floor(&self) -> f64 {
        self.c.floor()
    }
    fn damping(&self) -> f64 {
        self.gamma
    }

    #[inline(always)]
    fn block_v(&self, g: &mut [f64], u: &[f64], w: &[f64], s: f64, j0: usize) -> f64 {
        self.kernel::<false>(g, (u, w, w), (0.0, s), j0)
    }

    #[inline(always)]
    fn block_va(&self, g: &mut [f64], u: &[f64], v: &[f64], a: &[f64], h: f64, j0: usize) -> f64 {
        self.kernel::<true>(g, (u, v, a), (h, 1.0), j0)
    }

    #[inline(always)]
    fn end_v(&self, u_last: f64, v_last: f64) -> (f64, f64) {
        match self.c.wall_stat() {
            Some((d0, f0)) => self.one(d0 + u_last, f0, v_last, self.c.floor()),
            None => (0.0, 0.0),
        }
    }
}
