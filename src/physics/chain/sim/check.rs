//! A stored chain state is checked against the scene before a run continues from it: a
//! keyframe read from a file (damaged, or written by something else) must give an error,
//! never an index out of bounds in the integrator.

use super::ChainSim;
use super::restore::ChainState;
use crate::physics::chain::params::{ChainObserve, ChainParams, IntegratorParams};

impl ChainState {
    /// Ok when `self` can continue a run of this chain with this integrator: the sizes of
    /// every array and every grain index it holds fit the chain.
    pub fn check(
        &self,
        chain: &ChainParams,
        integ: &IntegratorParams,
        observe: &ChainObserve,
    ) -> Result<(), String> {
        let n = chain.grains;
        if self.grains != n {
            return Err(format!("state has {} grains, the scene {n}", self.grains));
        }
        if self.method != integ.method {
            return Err("state was made by another integrator than the scene's".into());
        }
        let fresh = ChainSim::new(chain, integ, observe);
        let mut want: Vec<usize> = fresh.core.arrays().iter().map(|a| a.len()).collect();
        if fresh.secondary.is_some() {
            // Damped runs keep their observers' per-grain arrays after the method's: the
            // peak velocities, then the secondary search's five and its next sample time.
            want.extend([n; 6]);
            want.push(1);
        }
        let got: Vec<usize> = self.arrays.iter().map(Vec::len).collect();
        if want != got {
            return Err(format!(
                "state arrays have lengths {got:?}, the method needs {want:?}"
            ));
        }
        let mut end = 0;
        for &(a, b) in &self.islands {
            if a < end || a >= b || b > n {
                return Err(format!(
                    "state island [{a}, {b}) does not fit {n} grains in order"
                ));
            }
            end = b;
        }
        if self.hi > n {
            return Err(format!("state front {} is past the last grain", self.hi));
        }
        if self.frozen_x0.len() != self.frozen.len() || self.frozen_q.len() != self.frozen.len() {
            return Err("state frozen-grain lists differ in length".into());
        }
        if let Some(&(k, ..)) = self.frozen.iter().find(|f| f.0 >= n) {
            return Err(format!("state freezes grain {k} of {n}"));
        }
        self.tracker.check(n)
    }
}
