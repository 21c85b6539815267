//! `ChainSim`: a chain, one integrator, the active region and the observables, stepped one
//! step at a time. Stepping cannot fail; `guard` reports instabilities.

mod active;
mod report;
mod restore;

pub use report::{ActiveStats, ChainSummary, Instability};
pub use restore::ChainState;

use super::engine::{self, Core};
use super::observe::{Snapshot, Tracker};
use super::params::{ChainObserve, ChainParams, IntegratorParams, Method};
use crate::physics::integrate::gear6;

/// Relative energy deviation from E0 beyond which `guard` reports an instability.
pub const GUARD_TOLERANCE: f64 = 0.05;

/// A running chain simulation (see the module docs of `physics::chain`).
pub struct ChainSim {
    pub(crate) integ: IntegratorParams,
    pub(crate) observe: ChainObserve,
    pub(crate) core: Box<dyn Core>,
    pub(crate) n: usize,
    pub(crate) t: f64,
    pub(crate) steps: u64,
    /// Step in use (Gear: the scaling of its derivatives); dop853: the next trial step.
    pub(crate) dt: f64,
    pub(crate) dt_last: f64,
    /// Still taking the small impact steps.
    pub(crate) in_impact: bool,
    /// Integrated islands [a, b), sorted, disjoint, non-adjacent; the last ends at `hi`.
    pub(crate) islands: Vec<(usize, usize)>,
    /// End of the front island: grains from here on are exactly at rest.
    pub(crate) hi: usize,
    pub(crate) frozen: active::Frozen,
    pub(crate) tracker: Tracker,
    pub(crate) e0: f64,
    pub(crate) e_checked: f64,
    pub(crate) max_drift: f64,
    pub(crate) grain_steps: u64,
    pub(crate) max_width: usize,
}

impl ChainSim {
    pub fn new(chain: &ChainParams, integ: &IntegratorParams, observe: &ChainObserve) -> ChainSim {
        assert!(
            chain.grains >= 2,
            "a chain needs at least 2 grains, got {}",
            chain.grains
        );
        assert!(
            integ.dt > 0.0 && integ.dt.is_finite(),
            "integrator.dt must be > 0, got {}",
            integ.dt
        );
        let n = chain.grains;
        let mut core = engine::build(chain, integ);
        let in_impact = integ.impact.is_some_and(|i| i.until > 0.0 && i.dt > 0.0)
            && integ.method != Method::Dop853;
        let dt = if in_impact {
            integ.impact.map_or(integ.dt, |i| i.dt)
        } else {
            integ.dt
        };
        // Unit impact on grain 0; Gear stores the scaled velocity v·dt.
        let v0 = if integ.method == Method::Gear6 {
            dt
        } else {
            1.0
        };
        core.arrays_mut()[1][0] = v0;
        let hi = if integ.active_region {
            (1 + active::margin(integ.method)).min(n)
        } else {
            n
        };
        let mut sim = ChainSim {
            integ: integ.clone(),
            observe: ChainObserve {
                snapshots: sorted(&observe.snapshots),
                ..observe.clone()
            },
            core,
            n,
            t: 0.0,
            steps: 0,
            dt,
            dt_last: dt,
            in_impact,
            islands: vec![(0, hi)],
            hi,
            frozen: active::Frozen::default(),
            tracker: Tracker::new(n),
            e0: 0.0,
            e_checked: 0.0,
            max_drift: 0.0,
            grain_steps: 0,
            max_width: hi,
        };
        sim.e0 = sim.energy();
        sim.e_checked = sim.e0;
        sim.take_snapshots();
        sim
    }

    /// One integrator step (dop853: one accepted step).
    pub fn step(&mut self) {
        if self.in_impact && self.t >= self.integ.impact.map_or(0.0, |i| i.until) {
            // Leave the impact steps: Gear's r_n = x^{(n)} dt^n/n! are rescaled by
            // (dt_new/dt_old)^n so they describe the same Taylor polynomial.
            let q = self.integ.dt / self.dt;
            for &(a, b) in &self.islands {
                self.core.rescale(a, b, q);
            }
            self.dt = self.integ.dt;
            self.in_impact = false;
        }
        self.secure_boundaries();
        // Every island is stepped with the same dt (islands exist only for fixed-step
        // methods; DOP853 and RK4 always have exactly one).
        let (mut taken, mut next) = (self.dt, self.dt);
        for i in 0..self.islands.len() {
            let (a, b) = self.islands[i];
            (taken, next) = self.core.step(self.span(a, b), self.dt);
        }
        let width = self.active_width();
        self.grain_steps += width as u64;
        self.t += taken;
        self.steps += 1;
        self.dt_last = taken;
        self.dt = next;
        if self.steps.is_multiple_of(gear6::FLUSH_EVERY) {
            for &(a, b) in &self.islands {
                self.core.flush(a, b);
            }
        }
        if self.integ.active_region {
            self.extend_front();
            self.freeze();
            self.max_width = self.max_width.max(self.active_width());
        }
        let (core, dt) = (&self.core, self.velocity_scale());
        self.tracker
            .update(self.t, self.hi, &|k| core.velocity(k, dt));
        self.take_snapshots();
    }

    /// Steps until t ≥ t_end, checking the guard every `guard_every` steps (0: only at the
    /// end) and whenever a step fails to advance time.
    pub fn run_until(&mut self, t_end: f64, guard_every: u64) -> Result<(), Instability> {
        while self.t < t_end {
            let t_before = self.t;
            self.step();
            if self.t.partial_cmp(&t_before) != Some(std::cmp::Ordering::Greater) {
                return Err(self.instability(
                    "the step did not advance time (step size underflow or NaN)".into(),
                ));
            }
            if guard_every > 0 && self.steps.is_multiple_of(guard_every) {
                self.check()?;
            }
        }
        self.check()
    }

    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The step in use (dop853: the last accepted step).
    pub fn dt(&self) -> f64 {
        if self.integ.method == Method::Dop853 {
            self.dt_last
        } else {
            self.dt
        }
    }
    pub fn grains(&self) -> usize {
        self.n
    }

    fn velocity_scale(&self) -> f64 {
        self.dt
    }

    /// Total energy relative to the exact static state: kinetic + contact potentials + the
    /// work of the external loads (end forces, weights, wall), summed over the active region
    /// plus the frozen grains (whose contacts are open, so only kinetic). O(active grains).
    pub fn energy(&self) -> f64 {
        self.energy_probe().0
    }

    fn energy_probe(&self) -> (f64, f64) {
        let (mut e, mut probe) = (0.0, 0.0);
        for &(a, b) in &self.islands {
            let (ei, pi) = self.core.energy(self.span(a, b), self.velocity_scale());
            e += ei;
            probe += pi;
        }
        (e + self.frozen.kinetic, probe)
    }

    /// The energy of the unit impact, 1/2.
    pub fn initial_energy(&self) -> f64 {
        self.e0
    }
    pub fn pulse_grain(&self) -> usize {
        self.tracker.pulse
    }
    pub fn max_velocity(&self) -> f64 {
        self.tracker.vmax
    }

    /// Finite state and |E − E0| ≤ GUARD_TOLERANCE·E0. Costs one pass over the active region.
    pub fn guard(&self) -> Result<(), Instability> {
        self.guard_energy().map(|_| ())
    }

    fn guard_energy(&self) -> Result<f64, Instability> {
        let (e, probe) = self.energy_probe();
        if !e.is_finite() || !probe.is_finite() {
            return Err(self.instability_with(e, "non-finite state".into()));
        }
        let dev = (e - self.e0) / self.e0;
        if dev.abs() > GUARD_TOLERANCE {
            return Err(self.instability_with(
                e,
                format!("energy deviates by {:.3e} relative (limit {GUARD_TOLERANCE:.0e}): step too large?", dev),
            ));
        }
        Ok(e)
    }

    /// `guard` plus bookkeeping of the largest drift seen.
    fn check(&mut self) -> Result<(), Instability> {
        let e = self.guard_energy()?;
        self.max_drift = self.max_drift.max(((e - self.e0) / self.e0).abs());
        self.e_checked = e;
        Ok(())
    }

    fn instability(&self, reason: String) -> Instability {
        self.instability_with(self.energy(), reason)
    }

    fn instability_with(&self, e: f64, reason: String) -> Instability {
        let scale = self.velocity_scale();
        let bad = |k: usize| {
            let v = self.core.velocity(k, scale);
            if v.is_finite() && self.core.position(k).is_finite() {
                v.abs()
            } else {
                f64::INFINITY
            }
        };
        let grain = (self.islands.iter().flat_map(|&(a, b)| a..b))
            .max_by(|&a, &b| bad(a).total_cmp(&bad(b)))
            .unwrap_or(0);
        Instability {
            step: self.steps,
            time: self.t,
            grain,
            energy_before: self.e_checked,
            energy_after: e,
            reason,
        }
    }

    /// Displacement of every grain from its static position.
    pub fn positions(&self) -> Vec<f64> {
        (0..self.n).map(|k| self.position(k)).collect()
    }

    /// Velocity (= momentum) of every grain.
    pub fn velocities(&self) -> Vec<f64> {
        let s = self.velocity_scale();
        (0..self.n).map(|k| self.core.velocity(k, s)).collect()
    }

    /// Accelerations of every grain at the current positions (for checking static states).
    pub fn accelerations(&self) -> Vec<f64> {
        self.core.accelerations(self.n)
    }

    fn take_snapshots(&mut self) {
        while let Some(&ts) = self.observe.snapshots.get(self.tracker.next_snapshot) {
            if self.t < ts {
                break;
            }
            let momenta = self.velocities();
            self.tracker.snapshots.push(Snapshot { t: self.t, momenta });
            self.tracker.next_snapshot += 1;
        }
    }
}

fn sorted(v: &[f64]) -> Vec<f64> {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v
}
