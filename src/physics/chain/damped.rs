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

/// Contacts per pass of [`Damped`]'s block kernel: the rates of a pass go to a stack
/// buffer, summed into the lanes afterwards (a multiple of `LANES`).
const PASS: usize = 256;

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
        // Two plain loops per pass, as the conservative kernels are written: forces and
        // rates contact by contact (vectorised: no branch, no reduction), then the rates
        // summed into 8 lanes in a fixed order, contact k into lane k mod 8.
        let n = g.len();
        let mut acc = [0.0f64; LANES];
        let mut rate = [0.0f64; PASS];
        let mut p0 = 0;
        while p0 < n {
            let m = (n - p0).min(PASS);
            let (gp, rp) = (&mut g[p0..p0 + m], &mut rate[..m]);
            let (ul, ur) = (&u[p0..p0 + m], &u[p0 + 1..p0 + m + 1]);
            let (wl, wr) = (&w[p0..p0 + m], &w[p0 + 1..p0 + m + 1]);
            if C::VACUUM {
                // As the conservative kernel does: a lane with no contact closed is zeros.
                let mut i = 0;
                while i + LANES <= m {
                    let mut any = false;
                    for l in 0..LANES {
                        any |= ul[i + l] - ur[i + l] > D_MIN;
                    }
                    if any {
                        for l in i..i + LANES {
                            let rd = (wl[l] - wr[l]) * s;
                            (gp[l], rp[l]) = self.one(ul[l] - ur[l], 0.0, rd);
                        }
                    } else {
                        gp[i..i + LANES].fill(0.0);
                        rp[i..i + LANES].fill(0.0);
                    }
                    i += LANES;
                }
                for l in i..m {
                    let rd = (wl[l] - wr[l]) * s;
                    (gp[l], rp[l]) = self.one(ul[l] - ur[l], 0.0, rd);
                }
            } else {
                for l in 0..m {
                    let (d0, f0) = self.c.stat(j0 + p0 + l);
                    let rd = (wl[l] - wr[l]) * s;
                    (gp[l], rp[l]) = self.one(d0 + (ul[l] - ur[l]), f0, rd);
                }
            }
            let mut chunks = rp.chunks_exact(LANES);
            for ch in &mut chunks {
                let ch: &[f64; LANES] = ch.try_into().expect("chunks of LANES");
                acc = std::array::from_fn(|l| acc[l] + ch[l]);
            }
            for (l, x) in chunks.remainder().iter().enumerate() {
                acc[l] += x;
            }
            p0 += m;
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
