//! Positions for displays: frozen free-flying grains are placed by the closed form of their
//! flight (O(1) each) instead of the bit-exact step-by-step replay `position` performs.

use super::ChainSim;

impl ChainSim {
    /// Displacement of every grain, exact for the integrated region and to rounding for the
    /// frozen tail; O(N) whatever the number of steps since a grain froze.
    pub fn display_positions(&self) -> Vec<f64> {
        (0..self.n)
            .map(|k| {
                if k + 1 >= self.lo {
                    return self.position(k);
                }
                let m = self.steps - self.tail.since[k];
                // One exact step, scaled: free flight is linear in the number of steps.
                let one = self.core.free_advance(0.0, self.tail.rate[k], self.dt);
                self.tail.x[k] + one * m as f64
            })
            .collect()
    }
}
