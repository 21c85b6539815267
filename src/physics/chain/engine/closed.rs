//! A census of the contacts a step's kernels evaluate (diagnostic: `sim::census`), read from
//! the positions; the kernels themselves count nothing.

use crate::physics::integrate::Contacts;

/// Contacts whose lanes the sonic vacuum's kernels evaluate: 8 a test (`chain::load`,
/// `chain::damped`); other loadings evaluate every contact.
const LANE: usize = 8;

/// (closed, evaluated) contacts between the grains of `u` (an island's positions, the first
/// grain's contact `j0`): closed have their overlap above the floor (`Contacts::closed`);
/// evaluated are, where open contacts are skipped (the sonic vacuum), those in lanes of 8
/// from the island's start holding a closed one (the kernels' lanes start at a block's or a
/// pass's start, so this is an estimate), else every contact.
pub(crate) fn count<C: Contacts>(c: &C, u: &[f64], j0: usize) -> (u64, u64) {
    let m = u.len().saturating_sub(1);
    let (l, r) = (&u[..m], &u[1..m + 1]);
    if !c.free_when_open() {
        let closed = (0..m).filter(|&i| c.closed(j0 + i, l[i], r[i])).count();
        return (closed as u64, m as u64);
    }
    let (mut closed, mut evaluated) = (0u64, 0u64);
    for (i0, (a, b)) in l.chunks(LANE).zip(r.chunks(LANE)).enumerate() {
        let j = j0 + i0 * LANE;
        let mut k = 0u64;
        for i in 0..a.len() {
            k += u64::from(c.closed(j + i, a[i], b[i]));
        }
        closed += k;
        if k > 0 {
            evaluated += a.len() as u64;
        }
    }
    (closed, evaluated)
}
