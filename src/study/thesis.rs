//! The thesis' results chapter, reproduced: every figure of §3 (gas and chain) as an SVG plot
//! plus its CSV data, and REPORT.md setting each figure against the thesis' statement with a
//! verdict computed from the numbers. `--quick` scales everything down (and says how).

pub mod beyond;
pub mod beyond_report;
pub mod chain_limit;
pub mod chain_predict;
pub mod chain_pulse;
pub mod chain_run;
pub mod chain_speed;
pub mod common;
pub mod finite_contacts;
pub mod gas_delta;
pub mod gas_ledger;
pub mod gas_length;
pub mod gas_profiles;
pub mod report;

pub use common::{Status, Verdict};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Sizes of every run: the thesis' own where affordable (full mode), smaller in quick mode.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Scale {
    pub quick: bool,
    /// Gas: grains N = length L (density 1), γ, run length, warm-up fraction, seeds.
    pub gas_n: usize,
    pub gamma: f64,
    pub gas_t_end: f64,
    pub warmup: f64,
    pub seeds: u64,
    pub ledger_seeds: u64,
    /// Figs 3.1-3.2 run longer than the others: the memory of the initial temperature in the
    /// wall rates decays only like 1/t (rates over [t/2, t] differ by ≈ 1.6, 0.4, 0.06 for
    /// t = 2000, 8000, 32000 at N = 1000), so the steady-state slopes are read over the second
    /// half of this run.
    pub ledger_t_end: f64,
    pub length_seeds: u64,
    /// ΔT of Fig 3.3, and of the profiles and ⟨ρ²⟩ (Figs 3.4-3.5, 3.10-3.11).
    pub delta_t: Vec<f64>,
    pub profile_dt: Vec<f64>,
    /// Lengths of Figs 3.6-3.9.
    pub lengths: Vec<f64>,
    /// Chain: grains (sonic, precompressed), grains of the column, step, B̃ and δ series, g.
    pub chain_n: usize,
    pub gravity_n: usize,
    pub chain_dt: f64,
    pub b_values: Vec<f64>,
    pub deltas: Vec<f64>,
    pub g: f64,
}

impl Scale {
    pub fn full() -> Scale {
        Scale {
            quick: false,
            gas_n: 1000,
            gamma: 1e-4,
            gas_t_end: 2000.0,
            warmup: 0.5,
            seeds: 8,
            ledger_seeds: 8,
            ledger_t_end: 32000.0,
            length_seeds: 8,
            delta_t: vec![0.0, 0.25, 0.5, 1.0, 2.0, 3.0, 6.0, 9.0, 12.0, 15.0, 18.0],
            profile_dt: vec![3.0, 6.0, 9.0, 12.0, 15.0, 18.0],
            lengths: vec![50.0, 100.0, 200.0, 500.0, 1000.0],
            chain_n: 200,
            gravity_n: 100,
            chain_dt: 1e-3,
            b_values: vec![1e-5, 1e-3, 0.1, 0.5, 1.0, 2.0, 4.0, 10.0, 20.0],
            deltas: vec![
                0.001, 0.005, 0.01, 0.02, 0.05, 0.08, 0.13, 0.2, 0.3, 0.5, 1.0,
            ],
            g: 1e-3,
        }
    }

    /// Quick mode: N = L = 200 with γ = 5e-4 (γN = 0.1 as in the thesis' N = 1000,
    /// γ = 1e-4, so the threshold of eq 2.15 and the dissipation per crossing are the same),
    /// shorter runs, fewer seeds and points; chains of 100 grains.
    pub fn quick() -> Scale {
        Scale {
            quick: true,
            gas_n: 200,
            gamma: 5e-4,
            gas_t_end: 1000.0,
            warmup: 0.5,
            seeds: 6,
            ledger_seeds: 4,
            ledger_t_end: 8000.0,
            length_seeds: 6,
            delta_t: vec![0.0, 0.5, 1.0, 3.0, 9.0, 18.0],
            profile_dt: vec![3.0, 9.0, 18.0],
            lengths: vec![25.0, 50.0, 100.0, 200.0],
            chain_n: 100,
            gravity_n: 100,
            chain_dt: 1e-3,
            b_values: vec![1e-5, 0.1, 1.0, 4.0, 20.0],
            deltas: vec![0.005, 0.05, 0.13, 0.5],
            g: 1e-3,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Options {
    pub quick: bool,
    pub out: PathBuf,
    /// Worker threads (0 = all cores).
    pub jobs: usize,
}

impl Options {
    pub fn default_out(quick: bool) -> PathBuf {
        PathBuf::from(if quick {
            "results/thesis-quick"
        } else {
            "results/thesis"
        })
    }
}

#[derive(Clone, Debug)]
pub struct Outcome {
    pub verdicts: Vec<Verdict>,
    /// The gas claims judged again with contacts lasting t0 (`finite_contacts`).
    pub finite: Vec<Verdict>,
    pub report: PathBuf,
    pub wall_s: f64,
    /// (figure group, wall seconds).
    pub timings: Vec<(String, f64)>,
}

type Group<'a> = (
    &'static str,
    Box<dyn Fn() -> Result<Vec<Verdict>, String> + Sync + 'a>,
);

/// Run every figure into `opts.out`. `progress` is told when each figure group is done.
pub fn run(opts: &Options, progress: &(dyn Fn(&str) + Sync)) -> Result<Outcome, String> {
    let scale = if opts.quick {
        Scale::quick()
    } else {
        Scale::full()
    };
    let dir = opts.out.as_path();
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let chain = chain_run::available();
    let t0 = Instant::now();
    let s = &scale;
    let ch = &chain;
    let groups: Vec<Group> = vec![
        (
            "gas: ΔT ensemble (Figs 3.3-3.5, 3.10-3.11)",
            Box::new(move || gas_delta_all(s, dir)),
        ),
        (
            "gas: lengths (Figs 3.6-3.9)",
            Box::new(move || gas_length::run(s, dir)),
        ),
        (
            finite_contacts::GROUP_DELTA,
            Box::new(move || finite_contacts::delta(s, dir)),
        ),
        (
            finite_contacts::GROUP_LENGTH,
            Box::new(move || finite_contacts::lengths(s, dir)),
        ),
        (
            "gas: wall energies (Figs 3.1-3.2)",
            Box::new(move || gas_ledger::run(s, dir)),
        ),
        (
            "chain: speed vs B̃ (Fig 3.14)",
            Box::new(move || chain_speed::fig_3_14(s, dir, ch).map(|v| vec![v])),
        ),
        (
            "chain: speed vs δ (Fig 3.16)",
            Box::new(move || chain_speed::fig_3_16(s, dir, ch).map(|v| vec![v])),
        ),
        (
            "chain: gravity (Fig 3.18)",
            Box::new(move || chain_speed::fig_3_18(s, dir, ch).map(|v| vec![v])),
        ),
        (
            "chain: pulse dynamics (Figs 3.12, 3.13, 3.15, 3.17)",
            Box::new(move || chain_pulse::run(s, dir, ch)),
        ),
        (
            "beyond the thesis: damped chains",
            Box::new(move || beyond::run_all(s, dir)),
        ),
    ];
    let jobs = if opts.jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        opts.jobs
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
    let results: Vec<(Result<Vec<Verdict>, String>, f64)> = pool.install(|| {
        common::par_map(&groups, |(name, g)| {
            let t = Instant::now();
            let r = g();
            let w = t.elapsed().as_secs_f64();
            progress(&format!("{name}: done in {w:.1} s"));
            (r, w)
        })
    });
    let (mut verdicts, mut finite, mut finite_s) = (Vec::new(), Vec::new(), 0.0);
    let mut timings = Vec::new();
    for ((name, _), (r, w)) in groups.iter().zip(results) {
        let r = r.map_err(|e| format!("{name}: {e}"))?;
        if finite_contacts::is_group(name) {
            finite.extend(r);
            finite_s += w;
        } else {
            verdicts.extend(r);
        }
        timings.push((name.to_string(), w));
    }
    verdicts
        .sort_by(|a, b| report::figure_key(&a.figure).total_cmp(&report::figure_key(&b.figure)));
    finite.sort_by(|a, b| report::figure_key(&a.figure).total_cmp(&report::figure_key(&b.figure)));
    let wall_s = t0.elapsed().as_secs_f64();
    let report = report::write(dir, &scale, &verdicts, chain.as_ref().err())?;
    finite_contacts::append(dir, &scale, &verdicts, &finite, finite_s)?;
    report::write_timings(dir, &timings, wall_s, jobs)?;
    Ok(Outcome {
        verdicts,
        finite,
        report,
        wall_s,
        timings,
    })
}

fn gas_delta_all(scale: &Scale, dir: &Path) -> Result<Vec<Verdict>, String> {
    let points = gas_delta::ensemble(scale)?;
    let mut v = gas_delta::fig_3_3(scale, &points, dir)?;
    v.extend(gas_profiles::fig_3_4_5(scale, &points, dir)?);
    v.extend(gas_profiles::fig_3_10_11(scale, &points, dir)?);
    Ok(v)
}
