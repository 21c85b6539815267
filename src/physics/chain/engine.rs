//! One integrator's arrays bound to one contact model, behind a small object-safe trait, so
//! the simulation picks the (method × law × loading) combination once at construction and
//! every hot loop below is monomorphised for it.

use crate::physics::integrate::dop853;
use crate::physics::integrate::rk4;
use crate::physics::integrate::{Contacts, Span, gear6, verlet};

mod build;
mod closed;
mod state;
pub(crate) use build::build;
pub(crate) use state::MethodState;

pub(crate) struct Engine<C: Contacts> {
    pub c: C,
    pub m: MethodState,
    /// Damped contacts only (empty otherwise): the dissipated energy's bookkeeping,
    /// `DIS_LEN` values kept with the state (keyframes, digest).
    pub dis: Vec<f64>,
}

/// Layout of `Engine::dis`: [0..6) Gear's scaled derivatives of E_dis (other methods:
/// E_dis in [0]), the rate at the last step's end (Verlet's trapezoid), the rate or energy
/// the islands of the step in progress have added.
const DIS_LEN: usize = 8;
const DIS_PREV: usize = 6;
const DIS_PENDING: usize = 7;

/// What the simulation needs from an engine.
pub(crate) trait Core: Send {
    /// One step of `span` with step `dt` (dop853: an accepted step starting from size `dt`;
    /// returns (step taken, suggested next step)).
    fn step(&mut self, span: Span, dt: f64) -> (f64, f64);
    /// Two steps of `span` with step `dt` in one pass (Gear only; false: not supported,
    /// nothing done). `v1` receives the span's scaled velocities r1 = v·dt after the first.
    fn step2(&mut self, span: Span, dt: f64, v1: &mut [f64]) -> bool;
    /// [`Core::step`] (the same bits) that also returns what [`Core::energy`] (lanes, not
    /// `in_order`) would return for `span` right after it, bit for bit, from the terms the
    /// sweep computed in passing (Gear, conservative contacts; None: not supported, the
    /// step taken plainly).
    fn step_observed(&mut self, span: Span, dt: f64) -> Option<(f64, f64)>;
    fn velocity(&self, k: usize, dt: f64) -> f64;
    /// `out[i]` = [`Core::velocity`] of grain k0 + i, bit for bit, in one loop.
    fn velocities(&self, k0: usize, out: &mut [f64], dt: f64);
    fn position(&self, k: usize) -> f64;
    fn set_position(&mut self, k: usize, x: f64);
    /// Every stored value of grain k is exactly zero (+0 or −0).
    fn is_zero(&self, k: usize) -> bool;
    /// (kinetic + contact potentials of the span, finiteness probe: NaN/inf if any value is),
    /// summed in lanes (`chain::energy`), or grain by grain if `in_order` (schema-1 frames).
    fn energy(&self, span: Span, dt: f64, in_order: bool) -> (f64, f64);
    /// The same energy computed the plain way (kinetic terms, then `Contacts::energy`): the
    /// reference the one-pass `energy` is tested against, bit for bit.
    fn energy_reference(&self, span: Span, dt: f64) -> f64;
    /// If grain k is in exact free flight for this method (no higher derivatives or stored
    /// acceleration), the "rate" that `free_advance` moves it by each step (∝ velocity).
    fn free_rate(&self, k: usize) -> Option<f64>;
    /// One step of exact free flight, bit for bit as the kernel does it.
    fn free_advance(&self, x: f64, rate: f64, dt: f64) -> f64;
    /// Periodic zeroing of numerical dust (Gear's r3..r5; see `gear6::FLUSH`).
    fn flush(&mut self, lo: usize, hi: usize);
    /// The contact between `span`'s end grain (its first if `left`, else its last) and the
    /// frozen grain beyond it, at `xf` now and `xf_next` after the step, carries no force at
    /// any of the next step's force evaluations, as the step of the whole chain computes them
    /// (Gear, Verlet: the predicted positions; RK4: its four stages). False: the frozen grain
    /// must join the island first (DOP853, which never freezes grains: always).
    fn boundary_free(&self, span: Span, left: bool, xf: f64, xf_next: f64, dt: f64) -> bool;
    fn free_when_open(&self) -> bool;
    /// Overlaps at or below this exert no force (`Contacts::floor`).
    fn floor(&self) -> f64;
    /// Step change by the factor q (Gear rescales its scaled derivatives).
    fn rescale(&mut self, lo: usize, hi: usize, q: f64);
    /// Stored arrays, in a fixed order, and their restoration.
    fn arrays(&self) -> Vec<&[f64]>;
    fn arrays_mut(&mut self) -> Vec<&mut [f64]>;
    /// Accelerations of every grain at the current positions (diagnostic, allocates).
    fn accelerations(&self, n: usize) -> Vec<f64>;
    /// Damped contacts: the method's stored accelerations (and rate) at the initial
    /// positions and velocities of `span` (a precompressed contact is damped from t = 0).
    fn prime(&mut self, span: Span, dt: f64);
    /// Damped contacts: finishes the dissipated energy's update once every island has been
    /// stepped by `dt` (the step taken).
    fn end_step(&mut self, dt: f64);
    /// Energy dissipated so far (0 for conservative contacts).
    fn dissipated(&self) -> f64;
    /// Potential of contact j at relative displacement r (`Contacts::potential`), and of
    /// the end contact.
    fn potential(&self, j: usize, r: f64) -> f64;
    fn end_energy(&self, u_last: f64) -> f64;
    /// (closed, evaluated) contacts between the grains of `span` now (`engine::closed`).
    fn contact_census(&self, span: Span) -> (u64, u64);
}

impl<C: Contacts> Core for Engine<C> {
    fn step(&mut self, span: Span, dt: f64) -> (f64, f64) {
        let c = &self.c;
        match &mut self.m {
            MethodState::Gear { r, alpha, fb, .. } => {
                if C::DAMPED {
                    let pw = &mut self.dis[DIS_PENDING];
                    gear6::step_damped(c, r, span, 0.5 * dt * dt, alpha, fb, 1.0 / dt, pw);
                } else {
                    gear6::step(c, r, span, 0.5 * dt * dt, alpha, fb);
                }
                (dt, dt)
            }
            MethodState::Verlet { x, v, a } => {
                if C::DAMPED {
                    verlet::step_damped(c, x, v, a, span, dt, &mut self.dis[DIS_PENDING]);
                } else {
                    verlet::step(c, x, v, a, span, dt);
                }
                (dt, dt)
            }
            MethodState::Rk4 { x, v, w } => {
                let de = rk4::step(c, x, v, w, span, dt);
                if C::DAMPED {
                    self.dis[DIS_PENDING] += de;
                }
                (dt, dt)
            }
            MethodState::Dop {
                x,
                v,
                w,
                tol,
                fresh,
            } => {
                if *fresh {
                    dop853::init_v(c, x, v, w, span);
                    *fresh = false;
                }
                let mut h = dt;
                let mut rejected = false;
                w.e_dis = self.dis.first().copied().unwrap_or(0.0);
                // Stepping cannot fail: after 60 rejections (or a non-finite error) the step
                // is taken anyway and the energy guard reports the trouble.
                for _ in 0..60 {
                    let err = dop853::attempt(c, x, v, w, span, h, Some(*tol));
                    if err <= 1.0 || !err.is_finite() {
                        if C::DAMPED {
                            self.dis[DIS_PENDING] += w.de;
                        }
                        dop853::accept(c, x, v, w, span);
                        return (h, h * dop853::factor(err, rejected));
                    }
                    h *= dop853::factor(err, true);
                    rejected = true;
                }
                dop853::attempt(c, x, v, w, span, h, None);
                if C::DAMPED {
                    self.dis[DIS_PENDING] += w.de;
                }
                dop853::accept(c, x, v, w, span);
                (h, h)
            }
        }
    }
    fn step2(&mut self, span: Span, dt: f64, v1: &mut [f64]) -> bool {
        let MethodState::Gear { r, alpha, fb, .. } = &mut self.m else {
            return false;
        };
        if C::DAMPED {
            return false;
        }
        gear6::step2(&self.c, r, span, 0.5 * dt * dt, alpha, v1, fb);
        true
    }
    fn step_observed(&mut self, span: Span, dt: f64) -> Option<(f64, f64)> {
        let MethodState::Gear {
            r,
            alpha,
            fb,
            terms,
        } = &mut self.m
        else {
            self.step(span, dt);
            return None;
        };
        if C::DAMPED {
            self.step(span, dt);
            return None;
        }
        let m = span.hi.saturating_sub(span.lo);
        terms.fit(m);
        let mut obs = gear6::Obs {
            k: &mut terms.k,
            p: &mut terms.p,
            q: &mut terms.q,
            lo: span.lo,
            inv: 1.0 / dt,
        };
        gear6::step_observed(&self.c, r, span, 0.5 * dt * dt, alpha, fb, &mut obs);
        if m == 0 {
            return Some((0.0, 0.0));
        }
        let [ke, mut pe, probe] = terms.sums(m);
        if span.hi == span.n {
            pe += self.c.end_energy(r[0][span.hi - 1]);
        }
        Some((ke + pe, probe * ke))
    }
    fn velocity(&self, k: usize, dt: f64) -> f64 {
        match &self.m {
            MethodState::Gear { r, .. } => r[1][k] / dt,
            MethodState::Verlet { v, .. }
            | MethodState::Rk4 { v, .. }
            | MethodState::Dop { v, .. } => v[k],
        }
    }
    fn velocities(&self, k0: usize, out: &mut [f64], dt: f64) {
        let q = k0..k0 + out.len();
        match &self.m {
            MethodState::Gear { r, .. } => {
                for (o, &r1) in out.iter_mut().zip(&r[1][q]) {
                    *o = r1 / dt;
                }
            }
            MethodState::Verlet { v, .. }
            | MethodState::Rk4 { v, .. }
            | MethodState::Dop { v, .. } => out.copy_from_slice(&v[q]),
        }
    }
    fn position(&self, k: usize) -> f64 {
        match &self.m {
            MethodState::Gear { r, .. } => r[0][k],
            MethodState::Verlet { x, .. }
            | MethodState::Rk4 { x, .. }
            | MethodState::Dop { x, .. } => x[k],
        }
    }
    fn set_position(&mut self, k: usize, val: f64) {
        match &mut self.m {
            MethodState::Gear { r, .. } => r[0][k] = val,
            MethodState::Verlet { x, .. }
            | MethodState::Rk4 { x, .. }
            | MethodState::Dop { x, .. } => x[k] = val,
        }
    }
    fn is_zero(&self, k: usize) -> bool {
        match &self.m {
            MethodState::Gear { r, .. } => r.iter().all(|a| a[k] == 0.0),
            MethodState::Verlet { x, v, a } => x[k] == 0.0 && v[k] == 0.0 && a[k] == 0.0,
            MethodState::Rk4 { x, v, .. } => x[k] == 0.0 && v[k] == 0.0,
            MethodState::Dop { x, v, w, .. } => x[k] == 0.0 && v[k] == 0.0 && w.ka[0][k] == 0.0,
        }
    }
    fn energy(&self, span: Span, dt: f64, in_order: bool) -> (f64, f64) {
        let (lo, hi) = (span.lo, span.hi);
        if hi <= lo {
            return (0.0, 0.0);
        }
        let inv = match self.m {
            MethodState::Gear { .. } => 1.0 / dt,
            _ => 1.0,
        };
        let (u, v) = self.m.stored();
        // One pass with three independent running sums (kinetic, potential, probe), each
        // in grain order: the same additions in the same order as summing the kinetic terms,
        // then `Contacts::energy` (whose `sum` starts at −0.0), so the same bits, but the
        // three dependency chains overlap instead of following one another (this pass was
        // half of a recorded N = 1000 run).
        let (u, v) = (&u[lo..hi], &v[lo..hi]);
        let c = &self.c;
        if !in_order {
            let mut out = [0.0; 3];
            super::energy::lane_sums(c, u, v, inv, lo, &mut out);
            let [ke, mut pe, probe] = out;
            if hi == span.n {
                pe += c.end_energy(u[u.len() - 1]);
            }
            return (ke + pe, probe * ke);
        }
        let (mut ke, mut probe, mut pe) = (0.0, 0.0, -0.0);
        for i in 0..u.len() - 1 {
            let vk = v[i] * inv;
            ke += 0.5 * vk * vk;
            probe += u[i] * 0.0;
            pe += c.potential(lo + i, u[i] - u[i + 1]);
        }
        let (ul, vl) = (u[u.len() - 1], v[v.len() - 1] * inv);
        ke += 0.5 * vl * vl;
        probe += ul * 0.0;
        if hi == span.n {
            pe += c.end_energy(ul);
        }
        (ke + pe, probe * ke)
    }
    fn energy_reference(&self, span: Span, dt: f64) -> f64 {
        let (lo, hi) = (span.lo, span.hi);
        if hi <= lo {
            return 0.0;
        }
        let inv = match self.m {
            MethodState::Gear { .. } => 1.0 / dt,
            _ => 1.0,
        };
        let mut ke = 0.0;
        for k in lo..hi {
            let vk = self.velocity(k, 1.0) * inv;
            ke += 0.5 * vk * vk;
        }
        let u: Vec<f64> = (lo..hi).map(|k| self.position(k)).collect();
        let mut pe = self.c.energy(&u, lo);
        if hi == span.n {
            pe += self.c.end_energy(u[u.len() - 1]);
        }
        ke + pe
    }
    fn free_rate(&self, k: usize) -> Option<f64> {
        match &self.m {
            MethodState::Gear { r, .. } => r[2..].iter().all(|a| a[k] == 0.0).then(|| r[1][k]),
            MethodState::Verlet { v, a, .. } => (a[k] == 0.0).then(|| v[k]),
            // RK4 stores no acceleration: free while its contacts carry no force, which the
            // freeze and the boundary checks establish.
            MethodState::Rk4 { v, .. } => Some(v[k]),
            MethodState::Dop { .. } => None,
        }
    }
    fn free_advance(&self, x: f64, rate: f64, dt: f64) -> f64 {
        match &self.m {
            // Predictor x0 + x1 + 0 + 0 + 0 + 0, corrector adds α0·0.
            MethodState::Gear { .. } => x + rate,
            // x + h/6·(v + 2v₂ + 2v₃ + v₄) with every stage velocity v + h·0 = v.
            MethodState::Rk4 { .. } => x + (dt / 6.0) * (rate + 2.0 * rate + 2.0 * rate + rate),
            // Drift fma(dt, v + hdt·0, x).
            _ => dt.mul_add(rate, x),
        }
    }
    fn flush(&mut self, lo: usize, hi: usize) {
        if let MethodState::Gear { r, .. } = &mut self.m {
            gear6::flush(r, lo, hi);
        }
    }
    fn boundary_free(&self, span: Span, left: bool, xf: f64, xf_next: f64, dt: f64) -> bool {
        let k = if left { span.lo } else { span.hi - 1 };
        let (j, f) = if left { (k - 1, k - 1) } else { (k, k + 1) };
        let free = |xk: f64, xo: f64| {
            let (ul, ur) = if left { (xo, xk) } else { (xk, xo) };
            self.c.contact(j, ul, ur) == 0.0
        };
        match &self.m {
            MethodState::Gear { r, .. } => free(gear6::predicted_position(r, k), xf_next),
            MethodState::Verlet { x, v, a } => {
                free(verlet::predicted_position(x, v, a, k, dt), xf_next)
            }
            MethodState::Rk4 { x, v, .. } => {
                // The frozen grain's stages: x + c·h·v (its stage velocities are v + h·0).
                let (hh, vf) = (0.5 * dt, v[f]);
                let frozen = [xf, xf + hh * vf, xf + hh * vf, xf + dt * vf];
                let end = rk4::end_stages(&self.c, x, v, k, span, dt);
                end.into_iter().zip(frozen).all(|(xk, xo)| free(xk, xo))
            }
            MethodState::Dop { .. } => false,
        }
    }
    fn free_when_open(&self) -> bool {
        self.c.free_when_open()
    }
    fn floor(&self) -> f64 {
        self.c.floor()
    }
    fn rescale(&mut self, lo: usize, hi: usize, q: f64) {
        if let MethodState::Gear { r, .. } = &mut self.m {
            gear6::rescale(r, lo, hi, q);
            if C::DAMPED {
                let mut qn = 1.0;
                for e in &mut self.dis[1..6] {
                    qn *= q;
                    *e *= qn;
                }
            }
        }
    }
    fn arrays(&self) -> Vec<&[f64]> {
        let mut out: Vec<&[f64]> = match &self.m {
            MethodState::Gear { r, .. } => r.iter().map(|a| &a[..]).collect(),
            MethodState::Verlet { x, v, a } => vec![x, v, a],
            MethodState::Rk4 { x, v, .. } => vec![x, v],
            MethodState::Dop { x, v, w, .. } => vec![x, v, &w.ka[0]],
        };
        if C::DAMPED {
            out.push(&self.dis);
        }
        out
    }
    fn arrays_mut(&mut self) -> Vec<&mut [f64]> {
        let mut out: Vec<&mut [f64]> = match &mut self.m {
            MethodState::Gear { r, .. } => r.iter_mut().map(|a| &mut a[..]).collect(),
            MethodState::Verlet { x, v, a } => vec![x, v, a],
            MethodState::Rk4 { x, v, .. } => vec![x, v],
            MethodState::Dop { x, v, w, .. } => vec![x, v, &mut w.ka[0]],
        };
        if C::DAMPED {
            out.push(&mut self.dis);
        }
        out
    }
    fn accelerations(&self, n: usize) -> Vec<f64> {
        let mut a = vec![0.0; n];
        let mut g = vec![0.0; n];
        let u: Vec<f64> = (0..n).map(|k| self.position(k)).collect();
        crate::physics::integrate::accel(&self.c, &u, &mut a, &mut g, Span::full(n));
        a
    }
    fn prime(&mut self, span: Span, dt: f64) {
        if !C::DAMPED {
            return;
        }
        let n = span.n;
        let vel: Vec<f64> = (0..n).map(|k| self.velocity(k, dt)).collect();
        let u: Vec<f64> = (0..n).map(|k| self.position(k)).collect();
        let (mut a, mut g) = (vec![0.0; n], vec![0.0; n]);
        let p = crate::physics::integrate::accel_v(&self.c, &u, &vel, &mut a, &mut g, span);
        match &mut self.m {
            MethodState::Gear { r, .. }
                if self.c.damping() == 0.0
                    || !super::gear_start::smooth_at_start(&self.c, &u, &vel, span) =>
            {
                // γ = 0: the conservative engine's start (zero r3..r5), bit for bit; a
                // non-smooth start (a contact closing at t = 0: the kicked sonic vacuum) has
                // no Taylor polynomial to start from.
                for k in span.lo..span.hi {
                    r[2][k] = a[k] * (0.5 * dt * dt);
                }
                self.dis[1] = p * dt;
            }
            MethodState::Gear { r, .. } => {
                // The solution's own Taylor polynomial (`chain::gear_start`), not zero
                // higher derivatives: the start error would make the method second order.
                let st = super::gear_start::damped_start(&self.c, &u, &vel, span, dt);
                for (k, rk) in (span.lo..span.hi).zip(&st.r) {
                    for (j, x) in rk.iter().enumerate() {
                        r[2 + j][k] = *x;
                    }
                }
                self.dis[1..6].copy_from_slice(&st.e);
            }
            MethodState::Verlet { a: acc, .. } => {
                acc[span.lo..span.hi].copy_from_slice(&a[span.lo..span.hi]);
                self.dis[DIS_PREV] = p;
            }
            MethodState::Rk4 { .. } | MethodState::Dop { .. } => {}
        }
    }
    fn end_step(&mut self, dt: f64) {
        if !C::DAMPED {
            return;
        }
        let pending = std::mem::take(&mut self.dis[DIS_PENDING]);
        match self.m {
            MethodState::Gear { .. } => {
                let mut e = [0.0; 6];
                e.copy_from_slice(&self.dis[..6]);
                gear6::first_order_step(&mut e, pending * dt);
                self.dis[..6].copy_from_slice(&e);
            }
            MethodState::Verlet { .. } => {
                self.dis[0] += 0.5 * dt * (self.dis[DIS_PREV] + pending);
                self.dis[DIS_PREV] = pending;
            }
            MethodState::Rk4 { .. } | MethodState::Dop { .. } => self.dis[0] += pending,
        }
    }
    fn dissipated(&self) -> f64 {
        if C::DAMPED { self.dis[0] } else { 0.0 }
    }
    fn potential(&self, j: usize, r: f64) -> f64 {
        self.c.potential(j, r)
    }
    fn end_energy(&self, u_last: f64) -> f64 {
        self.c.end_energy(u_last)
    }
    fn contact_census(&self, span: Span) -> (u64, u64) {
        let (u, _) = self.m.stored();
        closed::count(&self.c, &u[span.lo..span.hi], span.lo)
    }
}
