//! Everything needed to continue a run bit-exactly, and the state digest.

use super::ChainSim;
use super::active::Segment;
use crate::physics::chain::bits::{self, Digest};
use crate::physics::chain::observe::Tracker;
use crate::physics::chain::params::{ChainObserve, ChainParams, IntegratorParams, Method};
use serde::{Deserialize, Serialize};

/// A full restart point. Floats are stored as their bit patterns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainState {
    pub method: Method,
    pub grains: usize,
    #[serde(with = "bits::one")]
    pub time: f64,
    pub steps: u64,
    #[serde(with = "bits::one")]
    pub dt: f64,
    #[serde(with = "bits::one")]
    pub dt_last: f64,
    pub in_impact: bool,
    /// The method's arrays (Gear: r0..r5; Verlet: x, v, a; RK4: x, v; DOP853: x, v, a).
    #[serde(with = "bits::vecvec")]
    pub arrays: Vec<Vec<f64>>,
    /// Integrated islands [a, b); the last one ends where the grains at rest begin.
    pub islands: Vec<(usize, usize)>,
    pub hi: usize,
    /// Frozen grains: (grain, segment start step, segment end step).
    pub frozen: Vec<(usize, u64, u64)>,
    /// Their segments' x0 and q.
    #[serde(with = "bits::vec")]
    pub frozen_x0: Vec<f64>,
    #[serde(with = "bits::vec")]
    pub frozen_q: Vec<f64>,
    #[serde(with = "bits::one")]
    pub frozen_kinetic: f64,
    pub(super) tracker: Tracker,
    #[serde(with = "bits::one")]
    pub e0: f64,
    #[serde(with = "bits::one")]
    pub e_checked: f64,
    #[serde(with = "bits::one")]
    pub max_drift: f64,
    pub grain_steps: u64,
    pub max_width: usize,
}

impl ChainSim {
    pub fn state(&self) -> ChainState {
        ChainState {
            method: self.integ.method,
            grains: self.n,
            time: self.t,
            steps: self.steps,
            dt: self.dt,
            dt_last: self.dt_last,
            in_impact: self.in_impact,
            arrays: (self.core.arrays().iter().map(|a| a.to_vec()))
                .chain(self.observer_arrays())
                .collect(),
            islands: self.islands.clone(),
            hi: self.hi,
            frozen: self.frozen_list().map(|(k, s)| (k, s.s0, s.end)).collect(),
            frozen_x0: self.frozen_list().map(|(_, s)| s.x0).collect(),
            frozen_q: self.frozen_list().map(|(_, s)| s.q).collect(),
            frozen_kinetic: self.frozen.kinetic,
            tracker: self.tracker.clone(),
            e0: self.e0,
            e_checked: self.e_checked,
            max_drift: self.max_drift,
            grain_steps: self.grain_steps,
            max_width: self.max_width,
        }
    }

    /// Continues from `state`. Panics if the state belongs to another chain size or method.
    pub fn from_state(
        chain: &ChainParams,
        integ: &IntegratorParams,
        observe: &ChainObserve,
        state: &ChainState,
    ) -> ChainSim {
        assert_eq!(
            state.grains, chain.grains,
            "state has {} grains, the chain {}",
            state.grains, chain.grains
        );
        assert_eq!(
            state.method, integ.method,
            "state was made by another method"
        );
        let mut sim = ChainSim::new(chain, integ, observe);
        for (dst, src) in sim.core.arrays_mut().into_iter().zip(&state.arrays) {
            assert_eq!(dst.len(), src.len(), "state array length mismatch");
            dst.copy_from_slice(src);
        }
        sim.t = state.time;
        sim.steps = state.steps;
        sim.dt = state.dt;
        sim.dt_last = state.dt_last;
        sim.in_impact = state.in_impact;
        sim.islands = state.islands.clone();
        sim.hi = state.hi;
        sim.frozen.restore(
            sim.n,
            state
                .frozen
                .iter()
                .zip(state.frozen_x0.iter().zip(&state.frozen_q))
                .map(|(&(k, s0, end), (&x0, &q))| (k, Segment { s0, end, x0, q })),
            state.frozen_kinetic,
        );
        sim.tracker = state.tracker.clone();
        sim.tracker.rebuild_fit(sim.observe.fit_window(sim.n));
        sim.tracker.peak = vec![f64::NAN; sim.n];
        let extra = &state.arrays[sim.core.arrays().len().min(state.arrays.len())..];
        if let (Some(_), [peak, rest @ ..]) = (&sim.secondary, extra)
            && peak.len() == sim.n
        {
            sim.tracker.peak = peak.clone();
            sim.secondary = crate::physics::chain::decay::Secondary::from_arrays(rest)
                .or_else(|| sim.secondary.take());
        }
        sim.e0 = state.e0;
        sim.e_checked = state.e_checked;
        sim.max_drift = state.max_drift;
        sim.grain_steps = state.grain_steps;
        sim.max_width = state.max_width;
        sim
    }

    /// Damped runs: the observers' per-grain arrays kept after the method's (peak
    /// velocities, the secondary search); none for conservative runs, whose state is as before.
    fn observer_arrays(&self) -> Vec<Vec<f64>> {
        match &self.secondary {
            Some(sec) => std::iter::once(self.tracker.peak.clone())
                .chain(sec.to_arrays())
                .collect(),
            None => vec![],
        }
    }

    fn frozen_list(&self) -> impl Iterator<Item = (usize, Segment)> + '_ {
        let f = &self.frozen;
        (0..f.is.len()).filter(|&k| f.is[k]).map(|k| (k, f.seg[k]))
    }

    /// Hash of the physical state: time, step count, step size and every stored value of
    /// every grain (frozen grains at their current, replayed position). Independent of the
    /// active-region bookkeeping, so an active-region run and a full run can be compared.
    pub fn digest(&self) -> u64 {
        let mut h = Digest::default();
        h.f64(self.t);
        h.word(self.steps);
        h.f64(self.dt);
        for (i, a) in self.core.arrays().iter().enumerate() {
            for (k, &x) in a.iter().enumerate() {
                h.f64(if i == 0 && self.frozen.frozen(k) {
                    self.position(k)
                } else {
                    x
                });
            }
        }
        h.finish()
    }
}
