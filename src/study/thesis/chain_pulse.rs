//! Pulse dynamics: momentum of every grain at several times (sonic vacuum Fig 3.12,
//! precompression Fig 3.15, gravity Fig 3.17) and the pulse position against time (Fig 3.13).

use super::Scale;
use super::chain_run::{ChainResult, ChainSpec, Config};
use super::common::{Csv, Status, Verdict, f, linfit, par_map, write_figure};
use crate::study::svg::{Plot, Series};
use std::path::Path;

/// Grains next to the struck end left out of the tail measures (the struck grains rebound).
const TAIL_SKIP: usize = 15;

/// Shape of one momentum snapshot.
#[derive(Clone, Copy, Debug)]
struct Shape {
    peak_grain: usize,
    peak: f64,
    /// RMS width in grains of p² over the grains within 10 of the peak that move forward.
    width: f64,
    /// Momentum carried by the pulse: Σ p over the grains within 5 of the peak.
    momentum: f64,
    /// Largest |p| from grain TAIL_SKIP to 3 grains behind the peak, over the peak (NaN when
    /// that range is empty).
    tail: f64,
    /// The same more than 30 grains behind the peak.
    far_tail: f64,
}

fn max_abs(p: &[f64], lo: usize, hi: usize, peak: f64) -> f64 {
    if hi <= lo {
        return f64::NAN;
    }
    p[lo..hi].iter().map(|v| v.abs()).fold(0.0f64, f64::max) / peak
}

fn shape(p: &[f64]) -> Shape {
    let (k, peak) =
        p.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |a, (i, &v)| {
                if v > a.1 { (i, v) } else { a }
            },
        );
    let near = |r: usize| k.saturating_sub(r)..(k + r + 1).min(p.len());
    let (mut w, mut m1, mut m2) = (0.0, 0.0, 0.0);
    for i in near(10).filter(|&i| p[i] > 0.0) {
        let q = p[i] * p[i];
        w += q;
        m1 += q * i as f64;
        m2 += q * (i * i) as f64;
    }
    let mean = m1 / w;
    Shape {
        peak_grain: k,
        peak,
        width: (m2 / w - mean * mean).max(0.0).sqrt(),
        momentum: near(5).map(|i| p[i]).sum(),
        tail: max_abs(p, TAIL_SKIP, k.saturating_sub(3), peak),
        far_tail: max_abs(p, TAIL_SKIP, k.saturating_sub(30), peak),
    }
}

fn spec(scale: &Scale, config: Config) -> ChainSpec {
    let n = match config {
        Config::Gravity(_) => scale.gravity_n,
        _ => scale.chain_n,
    };
    let mut s = ChainSpec::new(n, 1e-5, config, scale.chain_dt);
    let cross = s.bca_crossing_time();
    s.snapshots = [0.35, 0.55, 0.75, 0.95].iter().map(|x| x * cross).collect();
    s
}

fn profile_figure(
    dir: &Path,
    fig: &str,
    stem: &str,
    what: &str,
    r: &ChainResult,
) -> Result<(Vec<String>, Vec<Shape>), String> {
    let mut csv = Csv::new(&["t", "grain", "momentum"]);
    let mut series = Vec::new();
    let mut shapes = Vec::new();
    for (t, p) in &r.snapshots {
        for (k, v) in p.iter().enumerate() {
            csv.row(vec![f(*t), (k + 1).to_string(), f(*v)]);
        }
        series.push(Series {
            label: format!("t = {t:.1}"),
            points: p
                .iter()
                .enumerate()
                .map(|(k, v)| ((k + 1) as f64, *v))
                .collect(),
            line: true,
        });
        shapes.push(shape(p));
    }
    let plot = Plot {
        title: format!("{fig}: pulse dynamics, {what}"),
        x_label: "grain k (1 = struck)".into(),
        y_label: "momentum".into(),
        log_x: false,
        log_y: false,
        series,
    };
    Ok((write_figure(dir, stem, &plot, &[], &csv)?, shapes))
}

fn describe(shapes: &[Shape]) -> String {
    shapes
        .iter()
        .map(|s| {
            format!(
                "grain {}: peak {:.3}, width {:.3} grains, pulse momentum {:.4}, tail {:.1e}, \
                 far tail {:.1e}",
                s.peak_grain + 1,
                s.peak,
                s.width,
                s.momentum,
                s.tail,
                s.far_tail
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

pub fn run(scale: &Scale, dir: &Path, chain: &Result<(), String>) -> Result<Vec<Verdict>, String> {
    let claims = [
        (
            "Fig 3.12",
            "sonic vacuum: a solitary wave a few grains wide crosses the chain unchanged; the \
             grains behind it return to rest",
        ),
        (
            "Fig 3.13",
            "sonic vacuum: the pulse position grows linearly with time",
        ),
        (
            "Fig 3.15",
            "precompression: a primary pulse wider than the solitary wave, leaving a tail of \
             oscillating grains whose amplitude falls as the tail grows",
        ),
        (
            "Fig 3.17",
            "gravity: a primary pulse with a small tail; behind it the grains return to \
             equilibrium (unlike uniform precompression, whose oscillating tail persists)",
        ),
    ];
    if let Err(why) = chain {
        return Ok(claims
            .iter()
            .map(|(fig, claim)| {
                Verdict::new(
                    fig,
                    claim,
                    format!("simulation not run ({why})"),
                    Status::NotRun,
                )
            })
            .collect());
    }
    let configs = [
        Config::Sonic,
        Config::Precompressed(0.05),
        Config::Gravity(scale.g),
    ];
    let specs: Vec<ChainSpec> = configs.iter().map(|c| spec(scale, *c)).collect();
    let runs: Vec<ChainResult> = par_map(&specs, |s| s.run())
        .into_iter()
        .collect::<Result<_, _>>()?;
    let mut verdicts = Vec::new();
    let (f12, sonic) = profile_figure(
        dir,
        "Fig 3.12",
        "fig3_12_profiles_sonic",
        &format!("sonic vacuum, B̃ = 1e-5, N = {}", specs[0].grains),
        &runs[0],
    )?;
    let narrow = sonic.iter().all(|s| s.width < 2.5);
    let rest = sonic.iter().all(|s| s.tail.is_nan() || s.tail < 0.01);
    let same = {
        let (a, b) = (sonic[0].momentum, sonic[sonic.len() - 1].momentum);
        ((a - b) / a).abs() < 0.01
    };
    verdicts.push(
        Verdict::new(
            claims[0].0,
            claims[0].1,
            format!(
                "{}; RMS width < 2.5 grains: {narrow}; grains from {TAIL_SKIP} to 3 behind the \
                 peak below 1% of it: {rest}; pulse momentum changes < 1% from first to last \
                 snapshot: {same}",
                describe(&sonic)
            ),
            Status::from_parts(&[narrow, rest, same]),
        )
        .with_files(&f12),
    );
    // Fig 3.13: pulse position (grain of the velocity maximum) against its arrival time.
    let r = &runs[0];
    let mut csv = Csv::new(&["grain", "arrival_time"]);
    for (k, t) in &r.arrivals {
        csv.row(vec![(k + 1).to_string(), f(*t)]);
    }
    let (lo, hi) = (r.fit_window.0 as usize, r.fit_window.1 as usize);
    let pts: Vec<(f64, f64)> = r
        .arrivals
        .iter()
        .filter(|(k, _)| *k >= lo && *k < hi)
        .map(|(k, t)| (*t, (*k + 1) as f64))
        .collect();
    let (c, icpt, r2) = linfit(&pts);
    let plot = Plot {
        title: "Fig 3.13: pulse position vs time, sonic vacuum, B̃ = 1e-5".into(),
        x_label: "time t".into(),
        y_label: "grain K of the pulse".into(),
        log_x: false,
        log_y: false,
        series: vec![
            Series {
                label: "simulation".into(),
                points: r
                    .arrivals
                    .iter()
                    .map(|(k, t)| (*t, (*k + 1) as f64))
                    .collect(),
                line: false,
            },
            Series {
                label: format!("fit, c = {c:.5}"),
                points: pts.iter().map(|(t, _)| (*t, icpt + c * t)).collect(),
                line: true,
            },
        ],
    };
    let f13 = write_figure(dir, "fig3_13_position_vs_time", &plot, &[], &csv)?;
    verdicts.push(
        Verdict::new(
            claims[1].0,
            claims[1].1,
            format!(
                "grains {}..{}: linear fit R² = {r2:.8} (need ≥ 0.9999), speed {c:.5} grains per \
                 unit time",
                lo + 1,
                hi
            ),
            Status::from_bool(r2 >= 0.9999),
        )
        .with_files(&f13),
    );
    let (f15, pre) = profile_figure(
        dir,
        "Fig 3.15",
        "fig3_15_profiles_precompressed",
        &format!("precompression δ = 0.05, B̃ = 1e-5, N = {}", specs[1].grains),
        &runs[1],
    )?;
    let wider = pre.iter().zip(&sonic).all(|(p, s)| p.width > s.width);
    let tail = pre.iter().all(|p| p.tail.is_nan() || p.tail > 0.01);
    let tails: Vec<f64> = pre.iter().map(|p| p.tail).filter(|t| !t.is_nan()).collect();
    let fading = tails.len() >= 2 && tails[tails.len() - 1] < tails[0];
    verdicts.push(
        Verdict::new(
            claims[2].0,
            claims[2].1,
            format!(
                "{}; wider than the sonic pulse at every snapshot: {wider}; tail > 1% of the \
                 peak: {tail}; tail amplitude falls from the first to the last snapshot: {fading}",
                describe(&pre)
            ),
            Status::from_parts(&[wider, tail, fading]),
        )
        .with_files(&f15),
    );
    let (f17, grav) = profile_figure(
        dir,
        "Fig 3.17",
        "fig3_17_profiles_gravity",
        &format!(
            "gravity g = {:e}, B̃ = 1e-5, N = {}",
            scale.g, specs[2].grains
        ),
        &runs[2],
    )?;
    let small = grav.iter().all(|g| g.tail.is_nan() || g.tail < 0.05);
    let pairs: Vec<(f64, f64)> = grav
        .iter()
        .zip(&pre)
        .map(|(g, p)| (g.far_tail, p.far_tail))
        .filter(|(g, p)| !g.is_nan() && !p.is_nan())
        .collect();
    let rests = !pairs.is_empty() && pairs.iter().all(|(g, p)| g < p);
    verdicts.push(
        Verdict::new(
            claims[3].0,
            claims[3].1,
            format!(
                "{}; tail < 5% of the peak: {small}; more than 30 grains behind the pulse the \
                 grains are closer to rest than with δ = 0.05 at every snapshot where both are \
                 defined ({}): {rests}",
                describe(&grav),
                pairs
                    .iter()
                    .map(|(g, p)| format!("{g:.1e} vs {p:.1e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Status::from_parts(&[small, rests]),
        )
        .with_files(&f17),
    );
    Ok(verdicts)
}
