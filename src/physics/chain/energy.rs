//! The frame energy of one integrated span in one vectorised pass. Every chain frame carries
//! its energy (and the frame digest hashes it), so this pass runs once per recorded step: a
//! running sum in grain order is a chain of dependent additions that no CPU overlaps, and it
//! cost more than the integration step itself. Here the terms go into `LANES` partial sums
//! (grain i into lane i mod LANES), which compile to vector registers, combined pairwise at
//! the end.
//!
//! Rounding: any order of summing m terms is within (m − 1)·ε·Σ|term| of the exact sum (ε =
//! 2^−53, to first order), so this energy and the grain-by-grain one (`Core::energy_reference`)
//! differ by at most 2(m − 1)·ε·Σ|term|; the terms are kinetic energies and contact
//! potentials relative to the static state, all ≥ 0, so Σ|term| is the energy itself (up to
//! rounding): |E_lanes − E_seq| ≤ 2m·ε·E. The bits are deterministic: the same on every CPU
//! and vector width (the lanes are fixed, not the machine's).

use crate::physics::integrate::{Contacts, dispatch_simd};

/// Partial sums per kind of term (two AVX2 registers, one AVX-512 register).
const LANES: usize = 8;

type Lanes<'a> = (
    &'a mut [f64; LANES],
    &'a mut [f64; LANES],
    &'a mut [f64; LANES],
);

/// Terms of grains and contacts `0..full` (a multiple of LANES) into the lanes, in blocks of
/// B computed into scratch by plain loops (which vectorise, square roots included), then
/// added into the lanes in order: the same sums whatever B.
#[inline(always)]
fn blocks<C: Contacts, const B: usize>(
    c: &C,
    u: &[f64],
    v: &[f64],
    inv: f64,
    j0: usize,
    full: usize,
    (ke, pe, pr): Lanes,
) {
    let (mut tk, mut tp, mut tq) = ([0.0f64; B], [0.0f64; B], [0.0f64; B]);
    let mut base = 0;
    while base < full {
        let w = (full - base).min(B);
        let (ub, un, vb) = (
            &u[base..base + w],
            &u[base + 1..base + w + 1],
            &v[base..base + w],
        );
        for i in 0..w {
            let vk = vb[i] * inv;
            tk[i] = 0.5 * vk * vk;
            tq[i] = ub[i] * 0.0;
        }
        for i in 0..w {
            tp[i] = c.potential(j0 + base + i, ub[i] - un[i]);
        }
        for ((k8, p8), q8) in (tk[..w].chunks_exact(LANES))
            .zip(tp[..w].chunks_exact(LANES))
            .zip(tq[..w].chunks_exact(LANES))
        {
            for l in 0..LANES {
                ke[l] += k8[l];
                pe[l] += p8[l];
                pr[l] += q8[l];
            }
        }
        base += w;
    }
}

dispatch_simd! {
    /// `out = [kinetic, potential, probe]` of grains `u[..m]`, `v[..m]` (velocities are
    /// `v·inv`) and their m − 1 inner contacts, contact i being `j0 + i`. The probe is
    /// Σ u·0: NaN if any position is NaN or infinite.
    pub fn lane_sums<C>(c: &C, u: &[f64], v: &[f64], inv: f64, j0: usize, out: &mut [f64; 3]) {
        let m = u.len().min(v.len());
        if m == 0 {
            *out = [0.0; 3];
            return;
        }
        let (mut ke, mut pe, mut pr) = ([0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES]);
        let nc = m - 1;
        let full = nc / LANES * LANES;
        // Short spans (the few dozen grains of a sonic-vacuum front) get small scratch
        // blocks: clearing three 256-term blocks cost more than their terms.
        let lanes = (&mut ke, &mut pe, &mut pr);
        if full <= 32 {
            blocks::<C, 32>(c, u, v, inv, j0, full, lanes);
        } else {
            blocks::<C, 256>(c, u, v, inv, j0, full, lanes);
        }
        let tree = |a: [f64; LANES]| {
            ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]))
        };
        let (mut k, mut p, mut q) = (tree(ke), tree(pe), tree(pr));
        for i in full..nc {
            let vk = v[i] * inv;
            k += 0.5 * vk * vk;
            q += u[i] * 0.0;
            p += c.potential(j0 + i, u[i] - u[i + 1]);
        }
        let vl = v[m - 1] * inv;
        k += 0.5 * vl * vl;
        q += u[m - 1] * 0.0;
        *out = [k, p, q];
    }
}

/// The terms of one span's frame energy as the Gear sweep computes them in passing
/// (`gear6::step_observed`): `k[i]`, `q[i]` for grain lo + i (kinetic, probe) and `p[i]` for
/// contact lo + i, each the very expression [`lane_sums`] evaluates for it. [`Terms::sums`]
/// then adds them in [`lane_sums`]' order (lane i mod LANES below the last full lane, tree,
/// then in order), so the result is the separate pass' bit for bit, without its second
/// sweep over the grains and its square roots.
#[derive(Clone, Debug, Default)]
pub struct Terms {
    pub k: Vec<f64>,
    pub p: Vec<f64>,
    pub q: Vec<f64>,
}

impl Terms {
    /// Room for a span of `m` grains.
    pub fn fit(&mut self, m: usize) {
        if self.k.len() < m {
            self.k.resize(m, 0.0);
            self.p.resize(m, 0.0);
            self.q.resize(m, 0.0);
        }
    }

    /// `[kinetic, potential, probe]` of the first `m` grains' terms, as [`lane_sums`] sums.
    pub fn sums(&self, m: usize) -> [f64; 3] {
        let mut out = [0.0; 3];
        sum_terms(&self.k[..m], &self.p[..m], &self.q[..m], &mut out);
        out
    }
}

dispatch_simd! {
    /// [`Terms::sums`]: the lane order of [`lane_sums`] over stored terms.
    pub fn sum_terms(k: &[f64], p: &[f64], q: &[f64], out: &mut [f64; 3]) {
        let m = k.len();
        if m == 0 {
            *out = [0.0; 3];
            return;
        }
        let nc = m - 1;
        let full = nc / LANES * LANES;
        let (mut ke, mut pe, mut pr) = ([0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES]);
        for ((k8, p8), q8) in (k[..full].chunks_exact(LANES))
            .zip(p[..full].chunks_exact(LANES))
            .zip(q[..full].chunks_exact(LANES))
        {
            for l in 0..LANES {
                ke[l] += k8[l];
                pe[l] += p8[l];
                pr[l] += q8[l];
            }
        }
        let tree = |a: [f64; LANES]| {
            ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]))
        };
        let (mut s, mut t, mut u) = (tree(ke), tree(pe), tree(pr));
        for i in full..nc {
            s += k[i];
            u += q[i];
            t += p[i];
        }
        s += k[m - 1];
        u += q[m - 1];
        *out = [s, t, u];
    }
}
