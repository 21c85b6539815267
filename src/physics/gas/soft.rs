//! The soft engine: time-steps the finite-duration contact equations themselves (thesis eqs
//! 2.5/2.7), to measure what the instantaneous-collision assumption costs.
//!
//! Neighbours k, k+1 touch while z = x_k − x_{k+1} > 0 (point grains: overlap = z). Per contact:
//! - model M: force on k is −z − γ(v_k − v_{k+1}), the opposite on k+1;
//! - model D: grain k gets −z − γ v_k, grain k+1 gets +z − γ v_{k+1} (each contact damps the
//!   absolute velocities of its two grains; a free grain is undamped);
//! - elastic: ∓z. The dashpot may pull slightly near the end of a contact, exactly as in the
//!   ODE behind the maps (contact ends when the overlap returns to zero).
//!
//! Stiffness: the unit contact (force z) unless the scene sets `gas.t0`; then the contact is
//! the unit one with time compressed by s = t0_unit/t0 (force s²z, damping γs), so it lasts
//! t0 and gives the same map (γ·t0 unchanged).
//!
//! Integrator: velocity Verlet with the velocity-dependent force evaluated at a predicted
//! end-of-step velocity (one predictor pass): second order, two force sweeps per step.
//! Bookkeeping: a grain with zero force at both ends of a step keeps its velocity bit for bit,
//! so the mechanical-energy change of a step is the sum of per-grain ½(v'−v)(v'+v) over
//! grains in contact plus the change of the contact energy ½z²; its negative is booked as
//! dissipation. The balance therefore closes to rounding (~1e-14), and `e_dis` equals the
//! physical damping work up to the integrator's O(dt²) energy error (in an elastic scene e_dis
//! is that error alone). A grain beyond a thermal wall at the end of a step is re-emitted
//! from the wall (x = 0 or L); a hard wall mirrors it. The contact energy changed by that
//! jump is booked with the wall's absorbed energy, so no energy goes unaccounted.

use super::bits;
use super::common::Common;
use super::ledger::{Ledger, sum};
use super::params::{Dissipation, DissipationModel, GasParams, unit_contact_time};
use super::{Event, EventKind};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoftState {
    #[serde(with = "bits")]
    pub x: Vec<f64>,
    #[serde(with = "bits")]
    pub v: Vec<f64>,
    #[serde(with = "bits")]
    pub a: Vec<f64>,
    pub contact: Vec<bool>,
    pub steps: u64,
}

/// The contact law with its stiffness k and damping: the unit (thesis) contact with time
/// compressed by s = t0_unit/t0, i.e. k = s², γ_eff = γ s (k = 1 exactly without `gas.t0`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Law {
    Elastic(f64),
    M(f64, f64),
    D(f64, f64),
}

impl Law {
    fn stiffness(self) -> f64 {
        match self {
            Law::Elastic(k) | Law::M(k, _) | Law::D(k, _) => k,
        }
    }
}

#[derive(Clone, Debug)]
pub struct SoftEngine {
    law: Law,
    /// The scene's `gas.t0` (kept through γ changes), its model and the unit law's source.
    gas: GasParams,
    dt: f64,
    s: SoftState,
    x0: Vec<f64>,
    v0: Vec<f64>,
    vh: Vec<f64>,
    pub c: Common,
}

fn law(gas: &GasParams, gamma: Option<f64>) -> Law {
    let d = match (gas.dissipation, gamma) {
        (Some(d), Some(gamma)) => Some(Dissipation { gamma, ..d }),
        _ => None,
    };
    let s = gas.t0.map_or(1.0, |t0| unit_contact_time(d) / t0);
    let k = s * s;
    match d {
        Some(Dissipation {
            model: DissipationModel::MomentumConserving,
            gamma,
        }) => Law::M(k, gamma * s),
        Some(Dissipation {
            model: DissipationModel::MomentumDissipating,
            gamma,
        }) => Law::D(k, gamma * s),
        None => Law::Elastic(k),
    }
}

/// Accelerations at (x, v): one specialised loop per law.
fn forces(law: Law, x: &[f64], v: &[f64], a: &mut [f64]) {
    a.iter_mut().for_each(|a| *a = 0.0);
    let n = x.len();
    match law {
        Law::Elastic(c) => {
            for k in 0..n.saturating_sub(1) {
                let z = c * (x[k] - x[k + 1]);
                if z > 0.0 {
                    a[k] -= z;
                    a[k + 1] += z;
                }
            }
        }
        Law::M(c, g) => {
            for k in 0..n.saturating_sub(1) {
                let z = x[k] - x[k + 1];
                if z > 0.0 {
                    let f = c * z + g * (v[k] - v[k + 1]);
                    a[k] -= f;
                    a[k + 1] += f;
                }
            }
        }
        Law::D(c, g) => {
            for k in 0..n.saturating_sub(1) {
                let z = x[k] - x[k + 1];
                if z > 0.0 {
                    let z = c * z;
                    a[k] -= z + g * v[k];
                    a[k + 1] += z - g * v[k + 1];
                }
            }
        }
    }
}

/// The damping force jumps from 0 to γ·Δv when a contact closes (and back when it opens),
/// at a point inside the step that the trapezoidal velocity update cannot see: it weighs the
/// jump by h = dt/2 whatever the fraction f of the step spent in contact, an O(γ dt) error
/// per collision that would make the scheme first order. Locating the crossing of z = 0 by
/// linear interpolation (f = z_on / (z_on − z_off)) and replacing h by f·dt for the damping
/// impulse of that step restores second order (the spring force is continuous there: its
/// kink costs O(dt²) per collision). Only the two grains of a contact that changed state in
/// this step are touched.
fn jump_corrections(law: Law, x0: &[f64], v0: &[f64], x: &[f64], v: &mut [f64], dt: f64) {
    let g = match law {
        Law::Elastic(_) => return,
        Law::M(_, g) | Law::D(_, g) => g,
    };
    for k in 0..x.len().saturating_sub(1) {
        let (z0, z1) = (x0[k] - x0[k + 1], x[k] - x[k + 1]);
        let (on0, on1) = (z0 > 0.0, z1 > 0.0);
        if on0 == on1 {
            continue;
        }
        // Closing: the trapezoid used the end-of-step damping; opening: the start-of-step one.
        let (f, va, vb) = if on1 {
            (z1 / (z1 - z0), v[k], v[k + 1])
        } else {
            (z0 / (z0 - z1), v0[k], v0[k + 1])
        };
        let w = f * dt - 0.5 * dt;
        match law {
            Law::M(..) => {
                let d = g * (va - vb) * w;
                v[k] -= d;
                v[k + 1] += d;
            }
            _ => {
                v[k] -= g * va * w;
                v[k + 1] -= g * vb * w;
            }
        }
    }
}

fn contact_energy(k: f64, x: &[f64]) -> f64 {
    sum(x.windows(2).map(|w| {
        let z = (w[0] - w[1]).max(0.0);
        0.5 * k * z * z
    }))
}

impl SoftEngine {
    pub fn new(gas: &GasParams, x: Vec<f64>, v: Vec<f64>, mut c: Common) -> Self {
        let law = law(gas, gas.dissipation.map(|d| d.gamma));
        let n = x.len();
        let mut a = vec![0.0; n];
        forces(law, &x, &v, &mut a);
        let contact = x.windows(2).map(|w| w[0] > w[1]).collect();
        let s = SoftState {
            x,
            v,
            a,
            contact,
            steps: 0,
        };
        let mut e = SoftEngine {
            law,
            gas: gas.clone(),
            dt: gas.dt,
            s,
            x0: vec![0.0; n],
            v0: vec![0.0; n],
            vh: vec![0.0; n],
            c: Common::clone(&c),
        };
        c.e_kin0 = e.mechanical_energy();
        e.c = c;
        e
    }

    pub fn from_state(gas: &GasParams, gamma: Option<f64>, s: &SoftState, c: Common) -> Self {
        let n = s.x.len();
        SoftEngine {
            law: law(gas, gamma),
            gas: gas.clone(),
            dt: gas.dt,
            s: s.clone(),
            x0: vec![0.0; n],
            v0: vec![0.0; n],
            vh: vec![0.0; n],
            c,
        }
    }

    pub fn state(&self) -> SoftState {
        self.s.clone()
    }

    fn mechanical_energy(&self) -> f64 {
        0.5 * sum(self.s.v.iter().map(|v| v * v)) + contact_energy(self.law.stiffness(), &self.s.x)
    }

    pub fn ledger(&self) -> Ledger {
        self.c.acc.ledger(self.mechanical_energy(), self.c.e_kin0)
    }

    pub fn positions(&self) -> Vec<f64> {
        self.s.x.clone()
    }
    pub fn velocities(&self) -> Vec<f64> {
        self.s.v.clone()
    }
    pub fn grain_count(&self) -> usize {
        self.s.x.len()
    }
    /// Position and velocity of grain `i` now.
    pub fn grain(&self, i: usize) -> (f64, f64) {
        (self.s.x[i], self.s.v[i])
    }

    pub fn set_gamma(&mut self, gamma: f64) {
        self.law = law(&self.gas, Some(gamma));
        forces(self.law, &self.s.x, &self.s.v, &mut self.s.a);
    }

    pub fn step(&mut self) -> Event {
        let (dt, h) = (self.dt, 0.5 * self.dt);
        let s = &mut self.s;
        self.x0.copy_from_slice(&s.x);
        self.v0.copy_from_slice(&s.v);
        for k in 0..s.x.len() {
            s.v[k] += h * s.a[k];
            s.x[k] += dt * s.v[k];
        }
        // Predictor: the damping term needs the end-of-step velocity.
        if let Law::Elastic(_) = self.law {
            forces(self.law, &s.x, &s.v, &mut s.a);
            for (v, a) in s.v.iter_mut().zip(&s.a) {
                *v += h * a;
            }
        } else {
            self.vh.copy_from_slice(&s.v);
            for _ in 0..2 {
                // First pass predicts the end velocity, second uses it in the damping term.
                forces(self.law, &s.x, &s.v, &mut s.a);
                for ((v, vh), a) in s.v.iter_mut().zip(&self.vh).zip(&s.a) {
                    *v = vh + h * a;
                }
            }
        }
        jump_corrections(self.law, &self.x0, &self.v0, &s.x, &mut s.v, dt);
        let dke = sum(s
            .v
            .iter()
            .zip(&self.v0)
            .map(|(v, v0)| 0.5 * (v - v0) * (v + v0)));
        let k = self.law.stiffness();
        let du = sum(s.x.windows(2).zip(self.x0.windows(2)).map(|(w, w0)| {
            let (z, z0) = ((w[0] - w[1]).max(0.0), (w0[0] - w0[1]).max(0.0));
            0.5 * k * (z - z0) * (z + z0)
        }));
        self.c.acc.dis.add(-(dke + du));
        for (k, w) in s.x.windows(2).enumerate() {
            let on = w[0] > w[1];
            if on && !s.contact[k] {
                self.c.collisions += 1;
            }
            s.contact[k] = on;
        }
        s.steps += 1;
        self.c.events += 1;
        self.c.time = s.steps as f64 * dt;
        let n = s.x.len();
        if s.x[0] < 0.0 {
            self.wall(0);
        }
        if self.s.x[n - 1] > self.c.length {
            self.wall(n - 1);
        }
        if self.c.obs.next_sample <= self.c.time {
            self.sample();
        }
        Event {
            kind: EventKind::Step,
            time: self.c.time,
        }
    }

    fn wall(&mut self, k: usize) {
        let left = k == 0;
        let u_before = contact_energy(self.law.stiffness(), &self.s.x);
        let old = self.s.v[k];
        let l = self.c.length;
        let (speed, x) = match self.c.walls.emit(left, &mut self.c.rng) {
            Some(sp) => {
                let inj = if left {
                    &mut self.c.acc.inj_left
                } else {
                    &mut self.c.acc.inj_right
                };
                inj.add(0.5 * sp * sp);
                (sp, if left { 0.0 } else { l })
            }
            None => (
                old.abs(),
                if left {
                    -self.s.x[k]
                } else {
                    2.0 * l - self.s.x[k]
                },
            ),
        };
        self.s.v[k] = if left { speed } else { -speed };
        self.s.x[k] = x;
        let abs = if left {
            &mut self.c.acc.abs_left
        } else {
            &mut self.c.acc.abs_right
        };
        if self.c.walls.emit_is_thermal() {
            abs.add(0.5 * old * old);
        }
        let u_after = contact_energy(self.law.stiffness(), &self.s.x);
        abs.add(u_before - u_after);
        self.c.wall_hits += 1;
        forces(self.law, &self.s.x, &self.s.v, &mut self.s.a);
    }

    fn sample(&mut self) {
        let t = self.c.time;
        let ledger = if self.c.obs.needs_ledger(t) {
            self.ledger()
        } else {
            Default::default()
        };
        self.c
            .obs
            .begin(t, ledger, self.c.collisions, self.c.wall_hits);
        for (x, v) in self.s.x.iter().zip(&self.s.v) {
            self.c.obs.add(x.clamp(0.0, self.c.length), *v);
        }
        self.c.obs.end();
    }

    pub fn run_until(&mut self, t_end: Option<f64>, collisions: Option<u64>) {
        if t_end.is_none() && collisions.is_none() {
            return;
        }
        let c_stop = collisions.unwrap_or(u64::MAX);
        let t_stop = t_end.unwrap_or(f64::INFINITY);
        while self.c.collisions < c_stop && !self.next_passes(t_stop) {
            self.step();
        }
    }

    /// Would one more step take the clock (n·dt) past `t_end`? A relative 1e-12 slack lets
    /// t_end = n·dt itself be reached despite rounding in t_end/dt.
    pub fn next_passes(&self, t_end: f64) -> bool {
        (self.s.steps + 1) as f64 * self.dt > t_end * (1.0 + 1e-12)
    }

    pub fn digest(&self, d: &mut bits::Digest) {
        for k in 0..self.s.x.len() {
            d.f(self.s.x[k]);
            d.f(self.s.v[k]);
            d.f(self.s.a[k]);
        }
        d.word(self.s.steps);
    }
}
