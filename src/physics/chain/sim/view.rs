//! The chain decimated for a view: a terminal shows a few hundred columns, so a live view
//! never needs (nor should copy, 30 times a second) the whole state of a long chain.

use super::ChainSim;

impl ChainSim {
    /// The chain as at most `points` runs of consecutive grains (run k holds grains
    /// [k·N/m, (k+1)·N/m)), each given by its fastest grain: (that grain's displacement, its
    /// velocity), so a pulse a few grains wide is never lost between samples. Grains past
    /// the front are exactly at rest and are not read: O(min(front, N) + points), reading
    /// one stored array, without allocating the state.
    pub fn decimated(&self, points: usize) -> (Vec<f64>, Vec<f64>) {
        let n = self.n;
        let m = points.clamp(1, n);
        let s = self.velocity_scale();
        let arrays = self.core.arrays();
        // The stored velocities: v·dt for Gear (a positive factor, so the same order of
        // |v|), v for the other methods.
        let raw = arrays[1];
        let front = self.hi.min(n);
        let (mut pos, mut vel) = (Vec::with_capacity(m), Vec::with_capacity(m));
        for k in 0..m {
            let (a, b) = (k * n / m, (k + 1) * n / m);
            let run = &raw[a..b.min(front).max(a)];
            // The largest |v| by a loop that vectorises (a select, as `maxpd` computes it;
            // NaNs are passed over), then the first grain that has it.
            let top = run
                .iter()
                .fold(0.0f64, |t, x| if x.abs() > t { x.abs() } else { t });
            let best = a + run.iter().position(|x| x.abs() == top).unwrap_or(0);
            vel.push(self.core.velocity(best, s));
            pos.push(self.position(best));
        }
        (pos, vel)
    }
}
