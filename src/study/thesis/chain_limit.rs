//! Fig 3.16's far end, BCA only: the BCA speed over the sound speed √F'(δ) as δ grows far
//! past the simulated range, tending to 2√2/π ≈ 0.900 (a quarter period of the linearised
//! pair), so the BCA error must approach 1/0.900 − 1 ≈ 11% where the pulse becomes a sound wave.

use super::chain_run::stiffness;
use super::common::{Csv, f, write_figure};
use crate::physics::bca;
use crate::study::svg::{Plot, Series};
use std::path::Path;

/// 2√2/π: BCA speed over sound speed for a linear spring (residence = quarter period).
pub fn linear_ratio() -> f64 {
    2.0 * std::f64::consts::SQRT_2 / std::f64::consts::PI
}

/// Write the curves; returns (files, one line per B̃: ratio at the largest δ).
pub fn write(dir: &Path, bs: &[f64]) -> Result<(Vec<String>, String), String> {
    let deltas: Vec<f64> = (0..=30)
        .map(|i| 10f64.powf(-3.0 + 6.0 * i as f64 / 30.0))
        .collect();
    let mut csv = Csv::new(&["b", "delta", "bca_speed", "sound_speed", "bca_over_sound"]);
    let mut series = Vec::new();
    let mut words = Vec::new();
    for &b in bs {
        let pts: Vec<(f64, f64)> = deltas
            .iter()
            .map(|&d| {
                let c_b = bca::precompressed(b, d).speed;
                let c0 = stiffness(b, d).sqrt();
                csv.row(vec![f(b), f(d), f(c_b), f(c0), f(c_b / c0)]);
                (d, c_b / c0)
            })
            .collect();
        let last = pts[pts.len() - 1];
        words.push(format!(
            "B̃ {b}: c_b/c0 = {:.4} at δ = {:.0e} (implied ε if the pulse moves at c0: {:.1}%)",
            last.1,
            last.0,
            100.0 * (1.0 - 1.0 / last.1).abs()
        ));
        series.push(Series {
            label: format!("B̃ = {b}"),
            points: pts,
            line: true,
        });
    }
    series.push(Series {
        label: "2√2/π".into(),
        points: vec![(deltas[0], linear_ratio()), (deltas[30], linear_ratio())],
        line: true,
    });
    let plot = Plot {
        title: "Fig 3.16 (far end, BCA only): BCA speed / sound speed vs δ".into(),
        x_label: "δ".into(),
        y_label: "c_b / √F'(δ)".into(),
        log_x: true,
        log_y: false,
        series,
    };
    let files = write_figure(dir, "fig3_16_bca_over_sound", &plot, &[], &csv)?;
    Ok((files, words.join("; ")))
}
