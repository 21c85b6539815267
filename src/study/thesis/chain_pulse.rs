//! Pulse dynamics: momentum of every grain at several times (sonic vacuum Fig 3.12,
//! precompression Fig 3.15, gravity Fig 3.17) and the pulse position against time (Fig 3.13).

use super::Scale;
use super::chain_run::{ChainResult, ChainSpec, Config};
use super::common::{Csv, Status, Verdict, f, linfit, par_map, write_figure};
use crate::study::svg::{Plot, Series};
use std::path::Path;

/// Shape of one momentum snapshot.
#[derive(Clone, Copy, Debug)]
struct Shape {
    peak_grain: usize,
    peak: f64,
    /// Grains with momentum above half the peak.
    fwhm: usize,
    /// Largest |p| more than 10 grains behind the peak, over the peak.
    tail: f64,
}

fn shape(p: &[f64]) -> Shape {
    let (k, peak) =
        p.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |a, (i, &v)| if v > a.1 { (i, v) } else { a },
        );
    let fwhm = p.iter().filter(|v| **v > 0.5 * peak).count();
    let tail = p[..k.saturating_sub(10)]
        .iter()
        .map(|v| v.abs())
        .fold(0.0f64, f64::max)
        / peak;
    Shape {
        peak_grain: k,
        peak,
        fwhm,
        tail,
    }
}

fn spec(scale: &Scale, config: Config) -> ChainSpec {
    let n = match config {
        Config::Gravity(_) => scale.gravity_n,
        _ => scale.chain_n,
    };
    let mut s = ChainSpec::new(n, 1e-5, config, scale.chain_dt);
    let cross = s.bca_crossing_time();
    s.snapshots = [0.2, 0.4, 0.6, 0.8].iter().map(|x| x * cross).collect();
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
                "peak {:.3} at grain {}, FWHM {} grains, tail {:.1e}",
                s.peak,
                s.peak_grain + 1,
                s.fwhm,
                s.tail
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
            "gravity: a primary pulse with a small tail (smaller than with uniform precompression)",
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
    let narrow = sonic.iter().all(|s| s.fwhm <= 5);
    let rest = sonic.iter().all(|s| s.tail < 0.05);
    let same = {
        let (a, b) = (sonic[0].peak, sonic[sonic.len() - 1].peak);
        ((a - b) / a).abs() < 0.02
    };
    verdicts.push(
        Verdict::new(
            claims[0].0,
            claims[0].1,
            format!(
                "{}; FWHM ≤ 5 grains: {narrow}; tail < 5% of the peak: {rest}; peak changes < 2% \
                 between first and last snapshot: {same}",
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
    let wider = pre.iter().zip(&sonic).all(|(p, s)| p.fwhm > s.fwhm);
    let tail = pre.iter().all(|p| p.tail > 0.01);
    let fading = pre.len() > 2 && pre[pre.len() - 1].tail < pre[1].tail;
    verdicts.push(
        Verdict::new(
            claims[2].0,
            claims[2].1,
            format!(
                "{}; wider than the sonic pulse at every snapshot: {wider}; tail > 1% of the \
                 peak: {tail}; tail amplitude falls from the 2nd to the last snapshot: {fading}",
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
    let smaller = grav.iter().zip(&pre).all(|(g, p)| g.tail < p.tail);
    verdicts.push(
        Verdict::new(
            claims[3].0,
            claims[3].1,
            format!(
                "{}; tail smaller than with δ = 0.05 at every snapshot: {smaller}",
                describe(&grav)
            ),
            Status::from_bool(smaller),
        )
        .with_files(&f17),
    );
    Ok(verdicts)
}
