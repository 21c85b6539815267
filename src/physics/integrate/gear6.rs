//! Gear's sixth-order predictor-corrector for x'' = a(x), in scaled (Nordsieck) form, as one
//! fused cache-blocked sweep: predict a block, compute its contact forces from predicted
//! positions, correct it (lagging one grain, whose right contact needs the next block).
//!
//! Scaled derivatives r_n = x^{(n)} dt^n / n!, n = 0..5. Predictor: the Taylor (Pascal)
//! step r_n ← Σ_{m≥n} C(m,n) r_m. Corrector: D = a(x_pred) dt²/2 − r2_pred,
//! r_n ← r_n + α_n D with α = (α0, 251/360, 1, 11/18, 1/6, 1/60); r2 is set to a dt²/2
//! directly (α2 = 1). In the thesis' unscaled form C_{n+1} = α_n n!/dt^n · dt²/2, which gives
//! its C2..C6 and C1 = α0 dt²/2 = 3dt²/40 for α0 = 3/20.
//!
//! Products are fused (`mul_add`: one rounding, exactly specified, so every CPU and every
//! vector width gives the same bits; on CPUs without FMA it is a slow libm call).

use super::avec::AVec;
use super::{BLOCK, Span, dispatch_simd};

/// Scaled 3rd..5th derivatives below this are set to exactly 0 by [`flush`], which the
/// caller runs every [`FLUSH_EVERY`] steps. Without it, a grain in free flight (a = 0) has
/// them decay (the corrector's free-flight map is nilpotent, but rounding leaves residues
/// ~1e-16 of the previous size every 3 steps) into the subnormal range, where they settle
/// in a ±5e-324 limit cycle: ~3x slower arithmetic, and never an exact free flight. In 16
/// steps a value ≥ 1e-150 cannot decay below ~1e-240, so no subnormal ever arises.
/// Legitimate values are ≥ ~1e-110 (forces are 0 or ≥ 1e-75, see `law::D_MIN`), so this
/// changes nothing physical. It replaces the FTZ/DAZ mode the C peer sets (Rust code may
/// not change MXCSR), at ~1/16 of a pass over three arrays.
pub const FLUSH: f64 = 1e-150;
pub const FLUSH_EVERY: u64 = 16;

dispatch_simd! {
    /// Zeroes the numerical dust in r3..r5 of grains lo..hi (vectorised: the baseline build
    /// of this loop was 3% of a dense N = 1000 run).
    pub fn flush(r: &mut [AVec; 6], lo: usize, hi: usize) {
        for rn in &mut r[3..] {
            for x in &mut rn[lo..hi] {
                *x = if x.abs() < FLUSH { 0.0 } else { *x };
            }
        }
    }
}

/// Gear's corrector for a first-order equation e' = P with six scaled derivatives
/// (e_n = e^{(n)} dt^n/n!): the coefficients the dissipated energy is integrated with.
pub const FIRST_ORDER: [f64; 6] = [
    95.0 / 288.0,
    1.0,
    25.0 / 24.0,
    35.0 / 72.0,
    5.0 / 48.0,
    1.0 / 120.0,
];

/// One predictor-corrector step of e' = P for a scalar in scaled form, `p_dt` = P·dt at
/// the predicted state (the same Pascal predictor as the grains').
pub fn first_order_step(e: &mut [f64; 6], p_dt: f64) {
    let x = *e;
    let mut pred = [0.0; 6];
    for (n, pn) in pred.iter_mut().enumerate() {
        let mut s = 0.0;
        for (m, xm) in x.iter().enumerate().skip(n) {
            s += binomial(m, n) * xm;
        }
        *pn = s;
    }
    let d = p_dt - pred[1];
    for n in 0..6 {
        e[n] = FIRST_ORDER[n].mul_add(d, pred[n]);
    }
}

fn binomial(m: usize, n: usize) -> f64 {
    (0..n).fold(1.0, |acc, i| acc * (m - i) as f64 / (i + 1) as f64)
}

/// α for the given α0.
pub fn alphas(alpha0: f64) -> [f64; 6] {
    [
        alpha0,
        251.0 / 360.0,
        1.0,
        11.0 / 18.0,
        1.0 / 6.0,
        1.0 / 60.0,
    ]
}

/// Where grain `k` will be after the predictor (same arithmetic, same bits, as the sweep).
#[inline]
pub fn predicted_position(r: &[AVec; 6], k: usize) -> f64 {
    r[0][k] + r[1][k] + r[2][k] + r[3][k] + r[4][k] + r[5][k]
}

/// Change the step from dt_old to dt_new = q·dt_old: r_n = x^{(n)} dt^n/n! scales as q^n,
/// so the Nordsieck vector keeps describing the same Taylor polynomial.
pub fn rescale(r: &mut [AVec; 6], lo: usize, hi: usize, q: f64) {
    let mut qn = 1.0;
    for rn in r.iter_mut().skip(1) {
        qn *= q;
        for x in &mut rn[lo..hi] {
            *x *= qn;
        }
    }
}

/// Length of the force scratch the sweeps need (see [`step`]).
pub const SCRATCH: usize = BLOCK + 32;

/// Where a sweep's chunk starting at `st` ends: at a multiple of 8 grains (so that every
/// corrector range below starts on a 64-byte line), about `BLOCK` on, or at `hi`.
#[inline(always)]
fn chunk_end(st: usize, hi: usize) -> usize {
    ((st + BLOCK) & !7).min(hi)
}

/// How far a chunk ending at `to` can correct: grain k needs the predicted position of
/// k + 1, so at most to − 1; inside the span, the line-aligned to − 8 (all of it at the end).
#[inline(always)]
fn correct_end(to: usize, hi: usize) -> usize {
    if to == hi { hi - 1 } else { to - 8 }
}

/// One chunk of a fused sweep at one time level: predict grains `from..to`, then compute the
/// forces of contacts `*done..upto` from predicted positions and correct grains `*done..upto`
/// (`upto ≤ to − 1`; on exit `*done = upto`). `carry` is the force of grain `*done`'s left
/// contact on entry and on exit. Every grain gets the same arithmetic whatever the chunking,
/// so any sequence of chunks covering the span gives the same bits. The corrector lags the
/// predictor by a line (8 grains) rather than by the one grain it must: its loads and
/// stores then never straddle cache lines.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn chunk<C: super::Contacts, const OBS: bool>(
    c: &C,
    r: &mut [AVec; 6],
    (from, to, upto): (usize, usize, usize),
    done: &mut usize,
    carry: &mut f64,
    fb: &mut [f64],
    h2: f64,
    al: &[f64; 6],
    (iv, pw): (f64, &mut f64),
    obs: &mut Obs,
) {
    let [r0, r1, r2, r3, r4, r5] = r;
    let (a0, a1, a3, a4, a5) = (al[0], al[1], al[3], al[4], al[5]);
    {
        let n = to - from;
        let (p0, p1, p2) = (&mut r0[from..to], &mut r1[from..to], &mut r2[from..to]);
        let (p3, p4, p5) = (&mut r3[from..to], &mut r4[from..to], &r5[from..to]);
        for k in 0..n {
            let (x0, x1, x2, x3, x4, x5) = (p0[k], p1[k], p2[k], p3[k], p4[k], p5[k]);
            p0[k] = x0 + x1 + x2 + x3 + x4 + x5;
            p1[k] = 5.0f64.mul_add(
                x5,
                4.0f64.mul_add(x4, 3.0f64.mul_add(x3, 2.0f64.mul_add(x2, x1))),
            );
            p2[k] = 10.0f64.mul_add(x5, 6.0f64.mul_add(x4, 3.0f64.mul_add(x3, x2)));
            p3[k] = 10.0f64.mul_add(x5, 4.0f64.mul_add(x4, x3));
            p4[k] = 5.0f64.mul_add(x5, x4);
        }
    }
    let c0 = *done;
    let nc = upto - c0;
    fb[0] = *carry;
    if C::DAMPED {
        // Velocity-dependent forces at the predicted velocities r1/dt.
        *pw += c.block_v(
            &mut fb[1..1 + nc],
            &r0[c0..upto + 1],
            &r1[c0..upto + 1],
            iv,
            c0,
        );
    } else {
        c.block(&mut fb[1..1 + nc], &r0[c0..upto + 1], c0);
    }
    let f = &fb[..nc + 1];
    let (q0, q1, q2) = (&mut r0[c0..upto], &mut r1[c0..upto], &mut r2[c0..upto]);
    let (q3, q4, q5) = (&mut r3[c0..upto], &mut r4[c0..upto], &mut r5[c0..upto]);
    for j in 0..nc {
        let a = f[j] - f[j + 1];
        let ah = a * h2;
        let d = ah - q2[j];
        q0[j] = a0.mul_add(d, q0[j]);
        q1[j] = a1.mul_add(d, q1[j]);
        q2[j] = ah;
        q3[j] = a3.mul_add(d, q3[j]);
        q4[j] = a4.mul_add(d, q4[j]);
        q5[j] = a5.mul_add(d, q5[j]);
    }
    *carry = fb[nc];
    *done = upto;
    if OBS && nc > 0 {
        // Grains c0..upto are final, and so are the contacts among them and the one left of
        // c0: their energy terms while the block is in cache.
        obs.grains(r, c0, upto);
        obs.contacts(c, &r[0], c0.saturating_sub(1).max(obs.lo), upto - 1);
    }
}

/// Where an observed sweep ([`step_observed`]) puts the frame energy's terms, indexed from
/// the span's first grain `lo`: `k`, `q` per grain (½(r1·inv)², r0·0), `p` per contact (its
/// potential at the corrected displacements): the expressions `chain::energy::lane_sums`
/// evaluates, so their lane sums are its bits.
pub struct Obs<'a> {
    pub k: &'a mut [f64],
    pub p: &'a mut [f64],
    pub q: &'a mut [f64],
    pub lo: usize,
    pub inv: f64,
}

impl Obs<'_> {
    #[inline(always)]
    fn grains(&mut self, r: &[AVec; 6], a: usize, b: usize) {
        let (lo, inv) = (self.lo, self.inv);
        let (k, q) = (&mut self.k[a - lo..b - lo], &mut self.q[a - lo..b - lo]);
        let (u, v) = (&r[0][a..b], &r[1][a..b]);
        for i in 0..b - a {
            let vk = v[i] * inv;
            k[i] = 0.5 * vk * vk;
            q[i] = u[i] * 0.0;
        }
    }
    /// Contacts a..b (contact j joins grains j and j + 1).
    #[inline(always)]
    fn contacts<C: super::Contacts>(&mut self, c: &C, u: &[f64], a: usize, b: usize) {
        if b <= a {
            return;
        }
        let lo = self.lo;
        c.potentials(&mut self.p[a - lo..b - lo], &u[a..b + 1], a);
    }
}

/// Corrects the span's last grain (its right contact: the chain's end or a grain at rest).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn last<C: super::Contacts, const OBS: bool>(
    c: &C,
    r: &mut [AVec; 6],
    span: Span,
    carry: f64,
    h2: f64,
    al: &[f64; 6],
    (iv, pw): (f64, &mut f64),
    obs: &mut Obs,
) {
    let k = span.hi - 1;
    let right = if C::DAMPED {
        let (f, p) = span.right_force_v(c, r[0][k], r[1][k] * iv);
        *pw += p;
        f
    } else {
        span.right_force(c, r[0][k])
    };
    let a = carry - right;
    let ah = a * h2;
    let d = ah - r[2][k];
    r[0][k] = al[0].mul_add(d, r[0][k]);
    r[1][k] = al[1].mul_add(d, r[1][k]);
    r[2][k] = ah;
    r[3][k] = al[3].mul_add(d, r[3][k]);
    r[4][k] = al[4].mul_add(d, r[4][k]);
    r[5][k] = al[5].mul_add(d, r[5][k]);
    if OBS {
        obs.grains(r, k, k + 1);
        obs.contacts(c, &r[0], k.saturating_sub(1).max(span.lo), k);
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn sweep<C: super::Contacts, const OBS: bool>(
    c: &C,
    r: &mut [AVec; 6],
    span: Span,
    h2: f64,
    al: &[f64; 6],
    fb: &mut [f64],
    iv: f64,
    pw: &mut f64,
    obs: &mut Obs,
) {
    let (lo, hi) = (span.lo, span.hi);
    if hi <= lo {
        return;
    }
    let (mut carry, mut done, mut st) = (0.0, lo, lo);
    while st < hi {
        let en = chunk_end(st, hi);
        let range = (st, en, correct_end(en, hi));
        chunk::<C, OBS>(
            c,
            r,
            range,
            &mut done,
            &mut carry,
            fb,
            h2,
            al,
            (iv, &mut *pw),
            obs,
        );
        st = en;
    }
    last::<C, OBS>(c, r, span, carry, h2, al, (iv, pw), obs);
}

/// An observer that observes nothing (the sweeps that build no frame).
fn no_obs<'a>() -> Obs<'a> {
    Obs {
        k: &mut [],
        p: &mut [],
        q: &mut [],
        lo: 0,
        inv: 0.0,
    }
}

dispatch_simd! {
    /// One Gear step of the grains in `span`; `h2 = dt²/2`; `fb`: scratch of [`SCRATCH`].
    pub fn step<C>(c: &C, r: &mut [AVec; 6], span: Span, h2: f64, al: &[f64; 6], fb: &mut [f64]) {
        let mut p = 0.0;
        sweep::<C, false>(c, r, span, h2, al, fb, 0.0, &mut p, &mut no_obs());
    }
}

dispatch_simd! {
    /// [`step`] (the same bits) that also leaves the frame energy's terms of the corrected
    /// state in `obs` (see [`Obs`]; its slices hold at least the span's width).
    pub fn step_observed<C>(
        c: &C,
        r: &mut [AVec; 6],
        span: Span,
        h2: f64,
        al: &[f64; 6],
        fb: &mut [f64],
        obs: &mut Obs,
    ) {
        let mut p = 0.0;
        sweep::<C, true>(c, r, span, h2, al, fb, 0.0, &mut p, obs);
    }
}

dispatch_simd! {
    /// [`step`] for damped contacts: forces at the predicted positions and velocities
    /// (`iv = 1/dt` turns r1 into a velocity); `pw` gains the dissipation rate there.
    pub fn step_damped<C>(
        c: &C,
        r: &mut [AVec; 6],
        span: Span,
        h2: f64,
        al: &[f64; 6],
        fb: &mut [f64],
        iv: f64,
        pw: &mut f64,
    ) {
        sweep::<C, false>(c, r, span, h2, al, fb, iv, pw, &mut no_obs());
    }
}

dispatch_simd! {
    /// Two Gear steps of the grains in `span` in one pass over memory (temporal blocking):
    /// the second step's sweep follows the first one, on grains whose first step is
    /// complete, so each grain's arrays are loaded and stored once for both steps while they
    /// are in cache. Bit for bit the same as two calls of [`step`]. `v1` receives the scaled
    /// velocities r1 of the span's grains after the first step (for observers of every
    /// step); `v1.len() ≥ span width`.
    pub fn step2<C>(
        c: &C,
        r: &mut [AVec; 6],
        span: Span,
        h2: f64,
        al: &[f64; 6],
        v1: &mut [f64],
        fb: &mut [f64],
    ) {
        let (lo, hi) = (span.lo, span.hi);
        if hi <= lo {
            return;
        }
        let mut p = 0.0;
        let (mut carry1, mut carry2) = (0.0, 0.0);
        let (mut done1, mut done2) = (lo, lo);
        let (mut s1, mut s2) = (lo, lo);
        while s1 < hi {
            let e1 = chunk_end(s1, hi);
            let range = (s1, e1, correct_end(e1, hi));
            let o = &mut no_obs();
            chunk::<C, false>(c, r, range, &mut done1, &mut carry1, fb, h2, al, (0.0, &mut p), o);
            // First-step values are final for grains lo..done1 (all of them at the end).
            let e2 = if e1 == hi {
                last::<C, false>(c, r, span, carry1, h2, al, (0.0, &mut p), o);
                hi
            } else {
                done1
            };
            if e2 > s2 {
                v1[s2 - lo..e2 - lo].copy_from_slice(&r[1][s2..e2]);
                let u2 = correct_end(e2, hi).max(done2);
                let w = (s2, e2, u2);
                chunk::<C, false>(c, r, w, &mut done2, &mut carry2, fb, h2, al, (0.0, &mut p), o);
                s2 = e2;
            }
            s1 = e1;
        }
        last::<C, false>(c, r, span, carry2, h2, al, (0.0, &mut p), &mut no_obs());
    }
}
