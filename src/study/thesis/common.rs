//! Shared pieces of the thesis reproduction: verdicts, figure files (SVG + CSV), statistics,
//! scene construction and a step-by-step driver that samples a run's live numbers in time.

use crate::run::engines;
use crate::scene::{self, Scene};
use crate::study::svg::Plot;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// How a figure compares with the thesis' statement.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Status {
    Reproduced,
    Partly,
    NotReproduced,
    /// The figure could not be computed in this build (e.g. no chain engine yet).
    NotRun,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Reproduced => "reproduced",
            Status::Partly => "partly reproduced",
            Status::NotReproduced => "not reproduced",
            Status::NotRun => "not run",
        }
    }
    pub fn from_bool(ok: bool) -> Status {
        if ok {
            Status::Reproduced
        } else {
            Status::NotReproduced
        }
    }
    /// All of `parts` hold → reproduced; some → partly; none → not reproduced.
    pub fn from_parts(parts: &[bool]) -> Status {
        let n = parts.iter().filter(|p| **p).count();
        if n == parts.len() {
            Status::Reproduced
        } else if n > 0 {
            Status::Partly
        } else {
            Status::NotReproduced
        }
    }
}

/// One claim of the thesis set against the numbers computed here.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Verdict {
    /// "Fig 3.14" (or "Figs 3.1-3.2").
    pub figure: String,
    pub claim: String,
    /// The numbers the status was computed from, in words.
    pub measured: String,
    pub status: Status,
    /// Files of the figure (relative to the results folder).
    pub files: Vec<String>,
}

impl Verdict {
    pub fn new(figure: &str, claim: &str, measured: String, status: Status) -> Verdict {
        Verdict {
            figure: figure.into(),
            claim: claim.into(),
            measured,
            status,
            files: Vec::new(),
        }
    }
    pub fn with_files(mut self, files: &[String]) -> Verdict {
        self.files = files.to_vec();
        self
    }
}

/// A CSV table: a header and rows of cells.
#[derive(Clone, Debug, Default)]
pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    pub fn new(header: &[&str]) -> Csv {
        Csv {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }
    pub fn text(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for r in &self.rows {
            s.push_str(&r.join(","));
            s.push('\n');
        }
        s
    }
}

/// A number for a CSV cell (full precision, round-trips).
pub fn f(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        String::new()
    }
}

/// Write `stem.svg` and `stem.csv` into `dir`; returns the two file names.
pub fn write_figure(
    dir: &Path,
    stem: &str,
    plot: &Plot,
    errors: &[Vec<f64>],
    csv: &Csv,
) -> Result<Vec<String>, String> {
    let svg = format!("{stem}.svg");
    let data = format!("{stem}.csv");
    std::fs::write(dir.join(&svg), plot.to_svg_with_errors(errors))
        .map_err(|e| format!("{}: {e}", dir.join(&svg).display()))?;
    std::fs::write(dir.join(&data), csv.text())
        .map_err(|e| format!("{}: {e}", dir.join(&data).display()))?;
    Ok(vec![svg, data])
}

/// Mean and standard error of the mean (0 for a single value).
pub fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (m, 0.0);
    }
    let var = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Least-squares line y = a + b x: (slope b, intercept a, R²).
pub fn linfit(p: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = p.len() as f64;
    if p.len() < 2 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mx = p.iter().map(|q| q.0).sum::<f64>() / n;
    let my = p.iter().map(|q| q.1).sum::<f64>() / n;
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let syy: f64 = p.iter().map(|q| (q.1 - my).powi(2)).sum();
    let b = sxy / sxx;
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    (b, my - b * mx, r2)
}

/// Slope of y(x) with its standard error propagated from the points' standard errors.
pub fn slope_se(p: &[(f64, f64, f64)]) -> (f64, f64) {
    let xy: Vec<(f64, f64)> = p.iter().map(|q| (q.0, q.1)).collect();
    let (b, _, _) = linfit(&xy);
    let n = p.len() as f64;
    let mx = p.iter().map(|q| q.0).sum::<f64>() / n;
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let var: f64 = p
        .iter()
        .map(|q| (q.0 - mx).powi(2) * q.2 * q.2)
        .sum::<f64>()
        / (sxx * sxx);
    (b, var.sqrt())
}

/// Map `f` over `items` on the current rayon pool, results in input order (deterministic).
pub fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    items.par_iter().map(f).collect()
}

/// Dissipation model of the gas.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    M,
    D,
}

impl Model {
    pub fn key(self) -> &'static str {
        match self {
            Model::M => "momentum-conserving",
            Model::D => "momentum-dissipating",
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Model::M => "M",
            Model::D => "D",
        }
    }
    /// Contact duration t0 (PHYSICS.md §1).
    pub fn t0(self, gamma: f64) -> f64 {
        match self {
            Model::M => std::f64::consts::PI / (2.0 - gamma * gamma).sqrt(),
            Model::D => 2.0 * std::f64::consts::PI / (8.0 - gamma * gamma).sqrt(),
        }
    }
}

/// One gas run of the reproduction.
#[derive(Clone, Debug)]
pub struct GasSpec {
    pub model: Model,
    pub grains: usize,
    pub length: f64,
    pub gamma: f64,
    pub t_left: f64,
    pub t_right: f64,
    pub t_init: f64,
    pub t_end: f64,
    pub seed: u64,
    pub warmup_fraction: f64,
    /// Initial positions: "lattice" (density exactly 1) or "random".
    pub placement: &'static str,
}

impl GasSpec {
    pub fn scene(&self) -> Result<Scene, String> {
        self.scene_with(&[])
    }

    /// The scene with `sets` (`KEY=VALUE`, as `--set`) applied on top, e.g. another engine.
    pub fn scene_with(&self, sets: &[String]) -> Result<Scene, String> {
        let text = format!(
            "kind = \"gas\"\nname = \"thesis-gas\"\n\n[gas]\ngrains = {}\nlength = {:?}\n\n\
             [effects.dissipation]\nmodel = \"{}\"\ngamma = {:?}\n\n\
             [effects.walls]\nkind = \"flux-weighted\"\nt_left = {:?}\nt_right = {:?}\n\n\
             [initial]\ntemperature = {:?}\nplacement = \"{}\"\n\n[integrator]\nmethod = \"event\"\n\n\
             [run]\nt_end = {:?}\nseed = {}\n\n[observe]\nwarmup_fraction = {:?}\n",
            self.grains,
            self.length,
            self.model.key(),
            self.gamma,
            self.t_left,
            self.t_right,
            self.t_init,
            self.placement,
            self.t_end,
            self.seed,
            self.warmup_fraction,
        );
        scene::from_text(&text, "<thesis>", "thesis-gas", sets)
            .map(|l| l.scene)
            .map_err(|e| e.to_string())
    }
}

/// A run driven step by step: the final summary and the live numbers every `sample_dt`.
pub struct Driven {
    pub summary: serde_json::Value,
    /// (time, live entries) at the first step at or after each k·sample_dt (and t = 0).
    pub samples: Vec<(f64, Vec<(&'static str, f64)>)>,
    pub steps: u64,
}

/// Build the scene's engine and run it to its stop condition.
pub fn drive(scene: &Scene, sample_dt: Option<f64>) -> Result<Driven, String> {
    let mut sim = engines::build(scene).map_err(|e| e.to_string())?;
    let mut samples = Vec::new();
    let mut next = 0.0;
    let mut steps = 0u64;
    loop {
        if let Some(dt) = sample_dt
            && sim.time() >= next
        {
            samples.push((sim.time(), sim.live()));
            while next <= sim.time() {
                next += dt;
            }
        }
        if sim.finished() {
            break;
        }
        // An atomic load: asked often, so a soft-engine step (O(N)) or a run just started
        // still stops within milliseconds of Ctrl-C / SIGTERM.
        if steps.is_multiple_of(64) && crate::run::interrupted() {
            return Err("interrupted".into());
        }
        sim.step();
        steps += 1;
        if steps.is_multiple_of(4096) {
            sim.guard().map_err(|e| e.to_string())?;
        }
    }
    sim.guard().map_err(|e| e.to_string())?;
    Ok(Driven {
        summary: sim.summary(),
        samples,
        steps,
    })
}

/// A number from a JSON object by key, or by JSON pointer ("/rates/dis") (NaN when missing).
pub fn num(v: &serde_json::Value, key: &str) -> f64 {
    let x = if key.starts_with('/') {
        v.pointer(key)
    } else {
        v.get(key)
    };
    x.and_then(|x| x.as_f64()).unwrap_or(f64::NAN)
}

/// An array of numbers from a JSON object.
pub fn nums(v: &serde_json::Value, key: &str) -> Vec<f64> {
    v.get(key)
        .and_then(|x| x.as_array())
        .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        .unwrap_or_default()
}

/// An array of (x, y) pairs from a JSON object.
pub fn pairs(v: &serde_json::Value, key: &str) -> Vec<(f64, f64)> {
    v.get(key)
        .and_then(|x| x.as_array())
        .map(|a| {
            a.iter()
                .filter_map(|p| {
                    let p = p.as_array()?;
                    Some((p.first()?.as_f64()?, p.get(1)?.as_f64()?))
                })
                .collect()
        })
        .unwrap_or_default()
}

/// "1.23e-4 ± 5.0e-6"-style text.
pub fn pm(m: f64, se: f64) -> String {
    let mut s = String::new();
    let _ = write!(s, "{m:.4} ± {se:.4}");
    s
}
