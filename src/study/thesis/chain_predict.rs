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

/// Issue 19's bound on the prediction's error.
pub const TARGET: f64 = 5e-3;

/// The prediction drawn next to the BCA on a figure: a line.
pub fn series(label: String, points: Vec<(f64, f64)>) -> crate::study::svg::Series {
    crate::study::svg::Series {
        label,
        points,
        line: true,
    }
}

/// The report's sentence on the prediction: its worst error against the simulation next to
/// the BCA's worst, and whether it meets 0.5 % (NaN errors: not solved or not simulated).
pub fn verdict(pred_errs: &[f64], bca_errs: &[f64]) -> String {
    let worst = |v: &[f64]| v.iter().copied().fold(0.0f64, |m, e| m.max(e));
    let (p, b) = (worst(pred_errs), worst(bca_errs));
    let missing = pred_errs.iter().filter(|e| !e.is_finite()).count();
    let met = missing == 0 && p < TARGET;
    format!(
        "prediction (formation run + exact wave, {} points): max error {:.4}% against the BCA's \
         {:.2}%{} — < {}%: {}",
        pred_errs.len(),
        100.0 * p,
        100.0 * b,
        if missing > 0 {
            format!(", {missing} not predicted")
        } else {
            String::new()
        },
        100.0 * TARGET,
        if met { "met" } else { "NOT met" }
    )
}
