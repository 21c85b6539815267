//! Contact laws as types, so the pure 3/2 law compiles without any d^6 code, and the robust
//! inverse F(δ) = load that gives the static overlaps.

/// Overlaps at or below this count as "no contact". Far below anything physical (a force of
/// 1e-75 next to an impact of 1), it keeps every nonzero intermediate a normal number: the
/// decaying precursor ahead of a sonic-vacuum front would otherwise pass through subnormals,
/// which cost ~3x in the hot loop (the C peer flushes them to zero with FTZ/DAZ instead).
/// With d > 1e-50 both d^{3/2} ≥ 1e-75 and d^6 ≥ 1e-300 stay normal.
pub const D_MIN: f64 = 1e-50;

/// Overlaps at or below this exert no force in the conservative sonic-vacuum contacts
/// (`load::Vacuum`, recordings of schema ≥ 3). Behind a solitary wave the grains come to
/// rest just touching, and at small steps (dt = 1e-3) what is left of their gaps is rounding
/// noise: overlaps of ~1e-14 at displacements ~1.35 (a few hundred ulps), relative speeds of
/// ~1e-14, so forces of ~1e-21 that never vanish. Those contacts kept the whole tail
/// integrated (the active region grew with the run). A collision at relative speed w reaches
/// the overlap (5w²/8)^{2/5}: w = 1e-14 gives 5e-12, so with this floor the noise never
/// touches and the tail freezes exactly as it does at dt = 1e-2.
///
/// What it costs, stated and tested (tests/chain_floor.rs): a contact below the floor
/// carries at most F(floor) ≈ 1e-15 and stores at most V(floor) ≈ 4e-26 (B̃ ≤ 1e6), so the
/// floored energy differs from the unfloored one by at most (N − 1)·V(floor) (a relative
/// 8e-20 for N = 10^6, E0 = 1/2), which every summary reports (`active.floor_energy_bound`).
pub const CONTACT_FLOOR: f64 = 1e-10;

/// A contact force law F(d) (d = overlap) with its potential V, V' = F.
pub trait Law: Copy + Send + Sync + 'static {
    /// F(d) for d > D_MIN, exactly 0 otherwise (no tension). Branch-free (a select).
    fn force(self, d: f64) -> f64;
    /// V(d) = ∫_0^d F, 0 for d ≤ D_MIN.
    fn potential(self, d: f64) -> f64;
    /// dF/dd, for Newton's method.
    fn stiffness(self, d: f64) -> f64;
}

/// F(d) = d^{3/2}: Hertz's law, B̃ = 0.
#[derive(Clone, Copy, Debug)]
pub struct Hertz;

/// F(d) = d^{3/2} + b d^6: the O-ring double power law.
#[derive(Clone, Copy, Debug)]
pub struct DoublePower {
    pub b: f64,
}

#[inline(always)]
fn clamp(d: f64) -> f64 {
    if d > D_MIN { d } else { 0.0 }
}

impl Law for Hertz {
    #[inline(always)]
    fn force(self, d: f64) -> f64 {
        let d = clamp(d);
        d * d.sqrt()
    }
    #[inline(always)]
    fn potential(self, d: f64) -> f64 {
        let d = clamp(d);
        0.4 * d * d * d.sqrt()
    }
    fn stiffness(self, d: f64) -> f64 {
        1.5 * clamp(d).sqrt()
    }
}

impl Law for DoublePower {
    #[inline(always)]
    fn force(self, d: f64) -> f64 {
        let d = clamp(d);
        let d3 = d * d * d;
        self.b.mul_add(d3 * d3, d * d.sqrt())
    }
    #[inline(always)]
    fn potential(self, d: f64) -> f64 {
        let d = clamp(d);
        let d3 = d * d * d;
        0.4 * d * d * d.sqrt() + (self.b / 7.0) * (d3 * d3 * d)
    }
    fn stiffness(self, d: f64) -> f64 {
        let d = clamp(d);
        1.5 * d.sqrt() + 6.0 * self.b * d * d * d * d * d
    }
}

/// The overlap δ ≥ 0 with F(δ) = load, to full precision: Newton steps kept inside a
/// shrinking bracket [lo, hi] (bisection when Newton leaves it), stopped when the bracket is
/// two adjacent floats. Returns whichever bracket end has the smaller residual.
pub fn static_overlap<L: Law>(law: L, load: f64) -> f64 {
    assert!(
        load.is_finite() && load >= 0.0,
        "static load must be finite and ≥ 0, got {load}"
    );
    if load == 0.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0_f64, load.powf(2.0 / 3.0).max(1.0));
    while law.force(hi) < load {
        lo = hi;
        hi *= 2.0;
    }
    let mut x = load.powf(2.0 / 3.0).clamp(lo, hi);
    for _ in 0..400 {
        let r = law.force(x) - load;
        if r == 0.0 {
            return x;
        }
        if r < 0.0 {
            lo = lo.max(x)
        } else {
            hi = hi.min(x)
        }
        let k = law.stiffness(x);
        let mut next = x - r / k;
        if !(next > lo && next < hi) || k <= 0.0 {
            next = 0.5 * (lo + hi);
        }
        if next == x || next <= lo || next >= hi {
            break;
        }
        x = next;
    }
    let (rl, rh) = ((law.force(lo) - load).abs(), (law.force(hi) - load).abs());
    let (rx, best) = if rl < rh { (rl, lo) } else { (rh, hi) };
    if (law.force(x) - load).abs() <= rx {
        x
    } else {
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_overlap_inverts_the_law_to_an_ulp() {
        for &load in &[1e-9, 1e-3, 0.0123, 1.0, 7.5, 1e3] {
            let x = static_overlap(Hertz, load);
            assert!(
                (x - load.powf(2.0 / 3.0)).abs() <= 4.0 * f64::EPSILON * x,
                "{load}: {x}"
            );
            let law = DoublePower { b: 20.0 };
            let x = static_overlap(law, load);
            let up = f64::from_bits(x.to_bits() + 1);
            let down = f64::from_bits(x.to_bits() - 1);
            let r = (law.force(x) - load).abs();
            assert!(r <= (law.force(up) - load).abs() && r <= (law.force(down) - load).abs());
        }
    }

    #[test]
    fn no_tension_and_no_subnormals() {
        assert_eq!(Hertz.force(-1.0), 0.0);
        assert_eq!(Hertz.force(1e-60), 0.0);
        let f = DoublePower { b: 1.0 }.force(2e-50);
        assert!(f.is_normal());
    }
}
