//! Colour maps for grains: a diverging map for signed chain velocities (a pulse shows as a
//! red band travelling along grey grains) and a sequential one for gas speeds.

use rerun::Color;

/// Signed value in [-1, 1] → blue (negative) · grey (zero) · red (positive).
pub fn diverging(x: f64) -> Color {
    let x = if x.is_finite() {
        x.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let grey = [150.0, 150.0, 150.0];
    let end = if x >= 0.0 {
        [230.0, 40.0, 30.0]
    } else {
        [30.0, 90.0, 230.0]
    };
    // A square root makes the small velocities ahead of and behind the pulse visible.
    let a = x.abs().sqrt();
    let c = |i: usize| (grey[i] + (end[i] - grey[i]) * a).round() as u8;
    Color::from_rgb(c(0), c(1), c(2))
}

/// Value in [0, 1] → dark blue · teal · yellow (a viridis-like ramp).
pub fn sequential(x: f64) -> Color {
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    const STOPS: [[f64; 3]; 4] = [
        [68.0, 1.0, 84.0],
        [49.0, 104.0, 142.0],
        [53.0, 183.0, 121.0],
        [253.0, 231.0, 37.0],
    ];
    let s = x * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let c = |k: usize| (STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f).round() as u8;
    Color::from_rgb(c(0), c(1), c(2))
}

/// The largest magnitude, or 1 for an all-zero (or empty) slice, so scaling never divides by 0.
pub fn scale(values: &[f64]) -> f64 {
    let m = values
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if m > 0.0 { m } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle() {
        assert_eq!(diverging(0.0), Color::from_rgb(150, 150, 150));
        assert_eq!(diverging(1.0), Color::from_rgb(230, 40, 30));
        assert_eq!(diverging(-5.0), Color::from_rgb(30, 90, 230));
        assert_eq!(diverging(f64::NAN), diverging(0.0));
        assert_eq!(sequential(0.0), Color::from_rgb(68, 1, 84));
        assert_eq!(sequential(1.0), Color::from_rgb(253, 231, 37));
        assert_eq!(scale(&[]), 1.0);
        assert_eq!(scale(&[0.5, -2.0]), 2.0);
    }
}
