//! The pulse-speed prediction from the exact solitary waves (PHYSICS.md §4) as a column of
//! Figs 3.14, 3.16 and 3.18, next to the BCA: NaN where no wave could be solved.

use crate::physics::wave::predict;

/// Sonic vacuum (δ = 0) or constant precompression δ, a chain of `grains` grains.
pub fn speed(b: f64, delta: f64, grains: usize) -> f64 {
    predict::kicked(b, delta, grains).map_or(f64::NAN, |p| p.speed)
}

/// Column under gravity g: the predicted local speed of the `window` grains from `lo`
/// (0-based), for each `lo` asked.
pub fn column_local(b: f64, g: f64, grains: usize, window: usize, los: &[usize]) -> Vec<f64> {
    match predict::column(b, g, grains) {
        Ok(col) => los
            .iter()
            .map(|&lo| col.speed(lo, lo + window).unwrap_or(f64::NAN))
            .collect(),
        Err(_) => vec![f64::NAN; los.len()],
    }
}

/// |c_pred − c_sim| / c_sim.
pub fn rel(pred: f64, sim: f64) -> f64 {
    ((pred - sim) / sim).abs()
}
