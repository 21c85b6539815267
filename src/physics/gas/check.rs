//! A stored gas state is checked against the scene before a run continues from it: a
//! keyframe read from a file (damaged, or written by something else) must give an error,
//! never an index out of bounds in an engine or the observer.

use super::GasState;
use super::observe::HIST_BINS;
use super::params::{GasObserve, GasParams};

impl GasState {
    /// Ok when `self` can continue a run of this gas: exactly one engine's state, every
    /// per-grain list the scene's size, the event queue over the scene's gaps (each at most
    /// once), the observer's bins the scene's.
    pub fn check(&self, gas: &GasParams, observe: &GasObserve) -> Result<(), String> {
        let n = gas.grains;
        let sized = |what: &str, len: usize, want: usize| match len == want {
            true => Ok(()),
            false => Err(format!(
                "state's {what} has {len} entries, the scene needs {want}"
            )),
        };
        match (&self.event, &self.soft) {
            (Some(ev), None) => {
                sized("grain list", ev.grains.len(), n)?;
                let mut seen = vec![false; n + 1];
                for e in &ev.heap {
                    let id = e.id as usize;
                    if id > n || std::mem::replace(&mut seen[id], true) {
                        return Err(format!(
                            "state's event queue names gap {id} twice or of {n}"
                        ));
                    }
                }
                sized("collapse windows", ev.collapse.windows.len(), n)?;
            }
            (None, Some(s)) => {
                sized("positions", s.x.len(), n)?;
                sized("velocities", s.v.len(), n)?;
                sized("accelerations", s.a.len(), n)?;
                sized("contact list", s.contact.len(), n.saturating_sub(1))?;
            }
            _ => return Err("state holds not exactly one engine's state".into()),
        }
        let obs = &self.common.obs;
        sized("profile bins", obs.bins, observe.bins)?;
        for b in &obs.blocks {
            sized("profile block", b.v2.len(), obs.bins)?;
            sized("profile block counts", b.n.len(), obs.bins)?;
            sized("velocity histogram", b.hist.len(), HIST_BINS)?;
        }
        Ok(())
    }
}
