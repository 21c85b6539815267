//! A census of the contacts a step's kernels evaluate (diagnostic: `sim::census`), read from
//! the positions; the kernels themselves count nothing.

use crate::physics::integrate::Contacts;

/// Contacts whose lanes the sonic vacuum's kernels evaluate: 8 a test (`chain::load`,
/// `chain::damped`); other loadings evaluate every contact.
const LANE: usize = 8;

/// (closed, evaluated) contacts between the grains of `u` (an island's positions): closed
/// carry force (overlap above the floor where open contacts carry exactly nothing, else a
/// nonzero G_j); evaluated are, where open contacts are skipped, those in lanes of 8 from
/// the island's start holding a closed one (the kernels' lanes start at a block's or a
/// pass's start, so this is an estimate), else every contact.
pub(crate) fn count<C: Contacts>(c: &C, u: &[f64], j0: usize) -> (u64, u64) {
    let m = u.len().saturating_sub(1);
    if !c.free_when_open() {
        let closed = (0..m)
            .filter(|&i| c.contact(j0 + i, u[i], u[i + 1]) != 0.0)
            .count();
        return (closed as u64, m as u64);
    }
    let fl = c.floor();
    let (mut closed, mut evaluated) = (0u64, 0u64);
    for l0 in (0..m).step_by(LANE) {
        let l1 = (l0 + LANE).min(m);
        let k = (l0..l1).filter(|&i| u[i] - u[i + 1] > fl).count() as u64;
        closed += k;
        if k > 0 {
            evaluated += (l1 - l0) as u64;
        }
    }
    (closed, evaluated)
}
