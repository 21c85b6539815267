//! Energy bookkeeping: cumulative wall exchanges and dissipation, summed with compensation so
//! the balance inj − abs − dis = ΔE_kin closes to ~1e-15 relative after 1e9 events.

use serde::{Deserialize, Serialize};

/// Neumaier-compensated running sum (sum + correction).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Acc {
    #[serde(with = "super::bits")]
    pub sum: f64,
    #[serde(with = "super::bits")]
    pub c: f64,
}

impl Acc {
    #[inline(always)]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.c += (self.sum - t) + x;
        } else {
            self.c += (x - t) + self.sum;
        }
        self.sum = t;
    }
    #[inline(always)]
    pub fn value(&self) -> f64 {
        self.sum + self.c
    }
}

/// Compensated sum of a slice of terms.
pub fn sum(terms: impl Iterator<Item = f64>) -> f64 {
    let mut a = Acc::default();
    for t in terms {
        a.add(t);
    }
    a.value()
}

/// Internal accumulators (part of the restartable state).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Accounts {
    pub inj_left: Acc,
    pub abs_left: Acc,
    pub inj_right: Acc,
    pub abs_right: Acc,
    pub dis: Acc,
}

/// Cumulative energies since the start (left/right walls; hot/cold is decided in the summary).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Ledger {
    pub e_inj_left: f64,
    pub e_abs_left: f64,
    pub e_inj_right: f64,
    pub e_abs_right: f64,
    pub e_dis: f64,
    /// Current mechanical energy (kinetic; the soft engine adds the contact potential).
    pub e_kin: f64,
    /// Mechanical energy at t = 0.
    pub e_kin0: f64,
}

impl Accounts {
    pub fn ledger(&self, e_kin: f64, e_kin0: f64) -> Ledger {
        Ledger {
            e_inj_left: self.inj_left.value(),
            e_abs_left: self.abs_left.value(),
            e_inj_right: self.inj_right.value(),
            e_abs_right: self.abs_right.value(),
            e_dis: self.dis.value(),
            e_kin,
            e_kin0,
        }
    }
}

impl Ledger {
    pub fn injected(&self) -> f64 {
        self.e_inj_left + self.e_inj_right
    }
    pub fn absorbed(&self) -> f64 {
        self.e_abs_left + self.e_abs_right
    }
    /// (inj − abs − dis − ΔE) / inj; relative to the initial energy when nothing was injected
    /// (closed box), and to 1 if both vanish.
    pub fn balance_error(&self) -> f64 {
        let residual = self.injected() - self.absorbed() - self.e_dis - (self.e_kin - self.e_kin0);
        let scale = if self.injected() > 0.0 {
            self.injected()
        } else if self.e_kin0 > 0.0 {
            self.e_kin0
        } else {
            1.0
        };
        residual / scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn compensated_sum_is_exact_where_naive_is_not() {
        let mut a = Acc::default();
        a.add(1e16);
        for _ in 0..1000 {
            a.add(1.0);
        }
        a.add(-1e16);
        assert_eq!(a.value(), 1000.0);
    }
}
