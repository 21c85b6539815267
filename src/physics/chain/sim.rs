//! `ChainSim`: a chain, one integrator, the active region and the observables, stepped one
//! step at a time. Stepping cannot fail; `guard` reports instabilities.

mod active;
mod census;
mod check;
mod clock;
mod frozen;
mod report;
mod restore;
mod view;

pub use report::{ActiveStats, ChainSummary, DissipationReport, Instability};

pub use restore::ChainState;

use super::engine::{self, Core};
use super::observe::{Snapshot, Tracker};
use super::params::{ChainObserve, ChainParams, IntegratorParams, Method};
use crate::physics::integrate::gear6;

/// Fewest grains for which two steps are fused into one pass over memory: below this the
/// Gear arrays (6 × 8 bytes a grain) stay in the core's caches and fusing gains nothing.
const FUSE_MIN: usize = 4096;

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
    /// Scratch: velocities after the first step of a fused pair.
    pub(crate) v1: Vec<f64>,
    /// Step pairs taken fused (diagnostic; not part of the state).
    pub(crate) fused_pairs: u64,
    /// Impact steps before the switch to `integ.dt` (0 without impact steps): fixed-step
    /// time is a pure function of the step count (see [`ChainSim::time_at`]).
    pub(crate) impact_steps: u64,
    /// Points the pulse-speed queries have visited (diagnostic: O(1) per query).
    pub(crate) fit_work: std::cell::Cell<u64>,
    /// Damped contacts (`effects.dissipation`): the engine keeps E_dis.
    pub(crate) damped: Option<super::params::Dissipation>,
    /// Damped runs: the search for the secondary pulse (`chain::decay`).
    pub(crate) secondary: Option<super::decay::Secondary>,
    /// Scratch: the islands an observed step swept (`step_islands`).
    pub(crate) swept: Vec<(usize, usize)>,
    /// Frame energies taken from the sweep (diagnostic; not part of the state).
    pub(crate) fused_energies: u64,
    /// Sampled contact counts (diagnostic; not part of the state: `sim::census`).
    pub(crate) contacts: census::Census,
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
        let floor = core.floor();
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
            frozen: active::Frozen {
                floor,
                ..Default::default()
            },
            tracker: Tracker::new(n, observe.fit_window(n)),
            e0: 0.0,
            e_checked: 0.0,
            max_drift: 0.0,
            grain_steps: 0,
            max_width: hi,
            v1: Vec::new(),
            fused_pairs: 0,
            impact_steps: if in_impact {
                clock::impact_steps(integ.impact.map_or((0.0, 1.0), |i| (i.until, i.dt)))
            } else {
                0
            },
            fit_work: std::cell::Cell::new(0),
            damped: chain.dissipation,
            secondary: chain.dissipation.map(|_| super::decay::Secondary::new(n)),
            swept: Vec::new(),
            fused_energies: 0,
            contacts: census::Census::default(),
        };
        if sim.damped.is_some() {
            let span = sim.span(0, hi);
            sim.core.prime(span, dt);
        }
        sim.e0 = sim.energy();
        sim.e_checked = sim.e0;
        sim.take_snapshots();
        sim
    }

    /// One integrator step (dop853: one accepted step).
    pub fn step(&mut self) {
        self.step_islands(false);
    }

    /// [`ChainSim::step`]; with `observe` (Gear, conservative contacts, lane-summed energy)
    /// each island's sweep also sums its frame energy in passing (`Core::step_observed`):
    /// returns what [`ChainSim::energy`] returns after the step, bit for bit, if nothing
    /// after the sweep changed the islands or the frozen grains (else None).
    pub(crate) fn step_islands(&mut self, observe: bool) -> Option<f64> {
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
        let observe = observe
            && self.integ.method == Method::Gear6
            && self.damped.is_none()
            && !self.integ.schema1_frames;
        // Every island is stepped with the same dt (islands exist only for fixed-step
        // methods; DOP853 and RK4 always have exactly one).
        let (mut taken, mut next) = (self.dt, self.dt);
        // The island sums as `energy_probe` adds them.
        let mut sums = observe.then_some((0.0, 0.0));
        for i in 0..self.islands.len() {
            let (a, b) = self.islands[i];
            if let Some((e, p)) = sums {
                // Gear with conservative contacts always observes; if not, the pass runs.
                sums = (self.core.step_observed(self.span(a, b), self.dt))
                    .map(|(ei, pi)| (e + ei, p + pi));
            } else {
                (taken, next) = self.core.step(self.span(a, b), self.dt);
            }
        }
        if self.damped.is_some() {
            self.core.end_step(taken);
        }
        let width = self.active_width();
        self.grain_steps += width as u64;
        self.steps += 1;
        self.census(1);
        self.t = self.time_after(taken);
        self.dt_last = taken;
        self.dt = next;
        if sums.is_some() {
            let mut swept = std::mem::take(&mut self.swept);
            swept.clear();
            swept.extend_from_slice(&self.islands);
            self.swept = swept;
        }
        let frozen = (self.frozen.count, self.frozen.kinetic.to_bits());
        self.after_step();
        let (e, _) = sums?;
        let same = self.swept == self.islands
            && frozen == (self.frozen.count, self.frozen.kinetic.to_bits());
        same.then_some(e + self.frozen.kinetic)
    }

    /// Per-step work after the integrator: flush, active region, pulse tracking, snapshots.
    fn after_step(&mut self) {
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
        if let Some(sec) = &mut self.secondary {
            // Grains whose primary peak has settled (they settle in grain order).
            let hi = self.tracker.open.first().map_or(self.n, |pk| pk.grain);
            let lo = hi.saturating_sub(super::decay::WINDOW);
            sec.sample(self.t, lo, hi, &|k0, out| core.velocities(k0, out, dt));
        }
        self.take_snapshots();
    }

    /// One step, or two fused ones if `room` allows and it pays; then the guard if due.
    pub(super) fn advance(&mut self, room: bool, guard_every: u64) -> Result<(), Instability> {
        let t_before = self.t;
        let fused = room && self.can_fuse(guard_every) && self.step_pair();
        if !fused {
            self.step();
        }
        if self.t.partial_cmp(&t_before) != Some(std::cmp::Ordering::Greater) {
            return Err(self
                .instability("the step did not advance time (step size underflow or NaN)".into()));
        }
        if guard_every > 0 && self.steps.is_multiple_of(guard_every) {
            self.check()?;
        }
        Ok(())
    }

    /// Two steps can be fused when nothing between them needs the state: Gear past the
    /// impact steps, one island spanning the whole chain (no front to extend, nothing frozen
    /// or to freeze), wide enough to outgrow the caches, the first step not a flush, guard
    /// or snapshot step.
    fn can_fuse(&self, guard_every: u64) -> bool {
        let t1 = self.t + self.dt;
        self.integ.method == Method::Gear6
            && !self.in_impact
            && self.islands.len() == 1
            && self.islands[0] == (0, self.n)
            && self.n >= FUSE_MIN
            && self.frozen.count == 0
            && (!self.integ.active_region || !self.freezing_possible())
            && !(self.steps + 1).is_multiple_of(gear6::FLUSH_EVERY)
            && (guard_every == 0 || !(self.steps + 1).is_multiple_of(guard_every))
            && self
                .observe
                .snapshots
                .get(self.tracker.next_snapshot)
                .is_none_or(|&ts| t1 < ts)
    }

    /// Two steps in one pass (see `gear6::step2`), with every per-step observation made as
    /// [`ChainSim::step`] makes it. False (nothing done) if the engine cannot fuse.
    fn step_pair(&mut self) -> bool {
        let (a, b) = self.islands[0];
        let mut v1 = std::mem::take(&mut self.v1);
        v1.resize(b - a, 0.0);
        if !self.core.step2(self.span(a, b), self.dt, &mut v1) {
            self.v1 = v1;
            return false;
        }
        let dt = self.dt;
        self.grain_steps += 2 * (b - a) as u64;
        self.steps += 1;
        self.t = self.time_after(dt);
        {
            let core = &self.core;
            let v = |k: usize| {
                if (a..b).contains(&k) {
                    v1[k - a] / dt // as `Core::velocity` computes it
                } else {
                    core.velocity(k, dt)
                }
            };
            self.tracker.update(self.t, self.hi, &v);
        }
        self.v1 = v1;
        self.steps += 1;
        self.t = self.time_after(dt);
        self.dt_last = dt;
        self.fused_pairs += 1;
        self.census(2);
        self.after_step();
        true
    }

    /// How many step pairs [`ChainSim::run_until`] / [`ChainSim::run_steps`] fused.
    pub fn fused_pairs(&self) -> u64 {
        self.fused_pairs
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

    /// One step and the frame energy after it: [`ChainSim::step`] then
    /// [`ChainSim::energy`], bit for bit, but the energy summed by the integrator's own sweep
    /// over the islands (plus the kept kinetic energy of the frozen grains) wherever it can
    /// be (Gear, conservative contacts, the islands unchanged by the step's bookkeeping),
    /// else by the separate pass.
    pub fn step_energy(&mut self) -> f64 {
        match self.step_islands(true) {
            Some(e) => {
                self.fused_energies += 1;
                e
            }
            None => self.energy(),
        }
    }

    /// Frame energies [`ChainSim::step_energy`] took from the sweep (diagnostic).
    pub fn fused_energies(&self) -> u64 {
        self.fused_energies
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
            let in_order = self.integ.schema1_frames;
            let (ei, pi) = self
                .core
                .energy(self.span(a, b), self.velocity_scale(), in_order);
            e += ei;
            probe += pi;
        }
        (e + self.frozen.kinetic, probe)
    }

    /// [`ChainSim::energy`] computed the plain way, pass after pass, summed grain by grain:
    /// what tests compare the lane-summed energy with (within `chain::energy`'s bound) and
    /// the schema-1 energy with (bit for bit).
    pub fn energy_reference(&self) -> f64 {
        let s = self.velocity_scale();
        let e: f64 = (self.islands.iter())
            .map(|&(a, b)| self.core.energy_reference(self.span(a, b), s))
            .fold(0.0, |x, y| x + y);
        e + self.frozen.kinetic
    }

    /// Energy the damped contacts have dissipated so far, integrated alongside the motion
    /// with the method's own order (0 without `effects.dissipation`).
    pub fn dissipated(&self) -> f64 {
        self.core.dissipated()
    }

    /// The dissipation effect, if on.
    pub fn dissipation(&self) -> Option<super::params::Dissipation> {
        self.damped
    }

    /// The energy of the unit impact, 1/2.
    pub fn initial_energy(&self) -> f64 {
        self.e0
    }
    /// Still taking the small impact steps.
    pub fn in_impact(&self) -> bool {
        self.in_impact
    }
    /// The least-squares pulse speed over the fit window so far, in O(1) (running sums; the
    /// same points as [`ChainSim::summary`]'s `pulse_speed`).
    pub fn pulse_speed(&self) -> Option<f64> {
        let (speed, _, visited) = self.tracker.pulse_fit();
        self.fit_work.set(self.fit_work.get() + visited as u64);
        speed
    }
    /// Points all pulse-speed queries so far have visited (a diagnostic for tests).
    pub fn fit_work(&self) -> u64 {
        self.fit_work.get()
    }
    pub fn pulse_grain(&self) -> usize {
        self.tracker.pulse
    }
    pub fn max_velocity(&self) -> f64 {
        self.tracker.vmax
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
