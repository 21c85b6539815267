//! Vertical bars drawn cell by cell (eighth blocks), for the grain strip of the chain and the
//! temperature profile of the gas: values downsampled to the width, one column highlighted.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;

const EIGHTHS: [&str; 9] = [" ", "▁", "▂", "▃", "▄", "▅", "▆", "▇", "█"];

/// The largest |value| among the items each of `width` columns covers.
pub fn downsample_max_abs(values: &[f64], width: usize) -> Vec<f64> {
    if width == 0 || values.is_empty() {
        return Vec::new();
    }
    let n = values.len();
    let cols = width.min(n);
    (0..cols)
        .map(|c| {
            let (a, b) = (c * n / cols, ((c + 1) * n / cols).max(c * n / cols + 1));
            values[a..b].iter().fold(
                0.0f64,
                |m, v| if v.is_finite() { m.max(v.abs()) } else { m },
            )
        })
        .collect()
}

/// Which column (of `cols` over `n` items) holds item `i`.
pub fn column_of(i: usize, n: usize, cols: usize) -> usize {
    if n == 0 || cols == 0 {
        0
    } else {
        (i * cols / n).min(cols - 1)
    }
}

/// Draw `values` (each in [0, max]) as bars rising from the bottom of `area`; every value
/// spans `area.width / values.len()` cells (at least one). `highlight` gets `hl` style.
pub fn draw(
    buf: &mut Buffer,
    area: Rect,
    values: &[f64],
    max: f64,
    style: Style,
    highlight: Option<(usize, Style)>,
) {
    if area.is_empty() || values.is_empty() {
        return;
    }
    let cell_w = (area.width as usize / values.len()).max(1);
    let rows = area.height as usize;
    for (i, v) in values.iter().enumerate() {
        let x0 = area.x as usize + i * cell_w;
        if x0 >= (area.x + area.width) as usize {
            break;
        }
        let frac = if max > 0.0 && v.is_finite() {
            (v / max).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut eighths = (frac * (rows * 8) as f64).round() as usize;
        if frac > 1e-3 && eighths == 0 {
            eighths = 1;
        }
        let st = match highlight {
            Some((h, hs)) if h == i => hs,
            _ => style,
        };
        for r in 0..rows {
            let y = area.y as usize + rows - 1 - r;
            let level = eighths.saturating_sub(r * 8).min(8);
            let sym = EIGHTHS[level];
            for dx in 0..cell_w.saturating_sub(usize::from(cell_w > 2)) {
                let x = x0 + dx;
                if x < (area.x + area.width) as usize {
                    buf[(x as u16, y as u16)].set_symbol(sym).set_style(st);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_keeps_the_peak() {
        let mut v = vec![0.0; 1000];
        v[637] = -0.8;
        let d = downsample_max_abs(&v, 50);
        assert_eq!(d.len(), 50);
        assert_eq!(d[column_of(637, 1000, 50)], 0.8);
        assert_eq!(d.iter().filter(|x| **x > 0.0).count(), 1);
    }
}
