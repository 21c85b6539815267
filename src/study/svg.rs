//! A small log-log / linear line-and-point plot written as SVG: enough for work-precision
//! diagrams and the thesis figures, with no plotting dependency.

use std::fmt::Write;

#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Draw lines between points (else markers only).
    pub line: bool,
}

#[derive(Clone, Debug)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
}

const COLORS: &[&str] = &[
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
    "#7f7f7f", "#bcbd22",
];

fn nice_ticks(lo: f64, hi: f64, log: bool) -> Vec<f64> {
    if log {
        let (a, b) = (lo.floor() as i32, hi.ceil() as i32);
        let step = ((b - a) / 8).max(1);
        return (a..=b).step_by(step as usize).map(f64::from).collect();
    }
    let span = (hi - lo).max(1e-300);
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 8.0)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step {
        out.push(t);
        t += step;
    }
    out
}

fn fmt_tick(v: f64, log: bool) -> String {
    if log {
        format!("1e{}", v as i32)
    } else if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.1e}")
    } else {
        format!("{}", (v * 1e6).round() / 1e6)
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Plot {
    pub fn to_svg(&self) -> String {
        self.to_svg_with_errors(&[])
    }

    /// As `to_svg`, with vertical error bars: `errors[i][j]` is the half-height of the bar on
    /// point j of series i (a missing or empty entry draws none).
    pub fn to_svg_with_errors(&self, errors: &[Vec<f64>]) -> String {
        let err = |i: usize, j: usize| {
            errors
                .get(i)
                .and_then(|e| e.get(j))
                .copied()
                .filter(|e| e.is_finite() && *e > 0.0)
        };
        // The legend's margin grows with its longest label (≈ 7 px a character at 12 px).
        let longest = self
            .series
            .iter()
            .map(|s| s.label.chars().count())
            .max()
            .unwrap_or(0);
        let mr = (36.0 + 7.0 * longest as f64).max(200.0);
        let (w, h, ml, mt, mb) = (560.0 + mr, 480.0, 80.0, 40.0, 60.0);
        let tx = |v: f64| if self.log_x { v.log10() } else { v };
        let ty = |v: f64| if self.log_y { v.log10() } else { v };
        let pts: Vec<(f64, f64)> = self
            .series
            .iter()
            .enumerate()
            .flat_map(|(i, s)| {
                s.points.iter().enumerate().flat_map(move |(j, &(x, y))| {
                    let e = err(i, j).unwrap_or(0.0);
                    [(x, y - e), (x, y), (x, y + e)]
                })
            })
            .filter(|(x, y)| {
                x.is_finite()
                    && y.is_finite()
                    && (!self.log_x || *x > 0.0)
                    && (!self.log_y || *y > 0.0)
            })
            .map(|(x, y)| (tx(x), ty(y)))
            .collect();
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in &pts {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        if pts.is_empty() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |a: f64, b: f64| {
            if b - a < 1e-12 {
                (a - 0.5, b + 0.5)
            } else {
                (a - 0.04 * (b - a), b + 0.04 * (b - a))
            }
        };
        (x0, x1) = pad(x0, x1);
        (y0, y1) = pad(y0, y1);
        let px = |x: f64| ml + (x - x0) / (x1 - x0) * (w - ml - mr);
        let py = |y: f64| h - mb - (y - y0) / (y1 - y0) * (h - mt - mb);
        let mut s = String::new();
        let _ = write!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"22\" font-size=\"15\" text-anchor=\"middle\">{}</text>",
            (ml + w - mr) / 2.0,
            esc(&self.title)
        );
        let _ = writeln!(
            s,
            "<rect x=\"{ml}\" y=\"{mt}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
            w - ml - mr,
            h - mt - mb
        );
        for t in nice_ticks(x0, x1, self.log_x) {
            if t < x0 || t > x1 {
                continue;
            }
            let x = px(t);
            let _ = writeln!(
                s,
                "<line x1=\"{x:.1}\" y1=\"{mt}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
                h - mb,
                h - mb + 16.0,
                fmt_tick(t, self.log_x)
            );
        }
        for t in nice_ticks(y0, y1, self.log_y) {
            if t < y0 || t > y1 {
                continue;
            }
            let y = py(t);
            let _ = writeln!(
                s,
                "<line x1=\"{ml}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                w - mr,
                ml - 6.0,
                y + 4.0,
                fmt_tick(t, self.log_y)
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            (ml + w - mr) / 2.0,
            h - 18.0,
            esc(&self.x_label)
        );
        let _ = writeln!(
            s,
            "<text transform=\"translate(18,{}) rotate(-90)\" text-anchor=\"middle\">{}</text>",
            (mt + h - mb) / 2.0,
            esc(&self.y_label)
        );
        for (i, ser) in self.series.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let p: Vec<(f64, f64)> = ser
                .points
                .iter()
                .filter(|(x, y)| {
                    x.is_finite()
                        && y.is_finite()
                        && (!self.log_x || *x > 0.0)
                        && (!self.log_y || *y > 0.0)
                })
                .map(|(x, y)| (px(tx(*x)), py(ty(*y))))
                .collect();
            if ser.line && p.len() > 1 {
                let d: Vec<String> = p.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
                let _ = writeln!(
                    s,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"1.5\"/>",
                    d.join(" ")
                );
            }
            for (j, &(x, y)) in ser.points.iter().enumerate() {
                let Some(e) = err(i, j) else { continue };
                let (lo, hi) = (y - e, y + e);
                if !(x.is_finite() && y.is_finite())
                    || (self.log_x && x <= 0.0)
                    || (self.log_y && lo <= 0.0)
                {
                    continue;
                }
                let (bx, b0, b1) = (px(tx(x)), py(ty(lo)), py(ty(hi)));
                let _ = writeln!(
                    s,
                    "<line x1=\"{bx:.1}\" y1=\"{b0:.1}\" x2=\"{bx:.1}\" y2=\"{b1:.1}\" stroke=\"{c}\"/>"
                );
            }
            for (x, y) in &p {
                let _ = writeln!(
                    s,
                    "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"{c}\"/>"
                );
            }
            let ly = mt + 14.0 + 18.0 * i as f64;
            let _ = writeln!(
                s,
                "<circle cx=\"{}\" cy=\"{ly}\" r=\"4\" fill=\"{c}\"/><text x=\"{}\" y=\"{}\">{}</text>",
                w - mr + 14.0,
                w - mr + 24.0,
                ly + 4.0,
                esc(&ser.label)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}
