//! `grainline sweep`: parameter sweeps and seed ensembles on all cores, resumable, with a
//! SLURM job-array mode and a merge step.

use super::progress::Progress;
use super::{CliResult, Failure};
use crate::study::{plan, slurm, sweep};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

#[derive(Debug, clap::Args)]
#[command(
    after_help = "Examples:\n  grainline sweep gas-profile --seeds 1000 --jobs 2   (the thesis profile ensemble)\n  grainline sweep chain-sonic-b1e-5 --vary chain.b=1e-5,1,4,20\n  grainline sweep gas-m-3-6 --vary effects.walls.t_right=6:21:6 --seeds 10\n  grainline sweep gas-m-length-100 --vary gas.grains+gas.length=100,200,500 --emit-slurm sweep.sbatch\n  grainline sweep --merge sessions/runs/sweep-gas-m-3-6"
)]
pub struct SweepArgs {
    /// Scene file or preset name (not needed with --merge).
    #[arg(required_unless_present = "merge")]
    pub scene: Option<String>,
    /// An axis: `key=v1,v2,…`, `key=a:b:n` (n values a..b), `key=a:b:n:log`; keys joined by
    /// `+` take the same value (`gas.grains+gas.length=100,200`). Repeat to cross axes.
    #[arg(long = "vary", value_name = "KEY=VALUES")]
    pub vary: Vec<String>,
    /// Override a scene key for every point. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Run points estimated beyond 1e12 steps or events (same as `--set run.allow_long=true`).
    #[arg(long)]
    pub allow_long: bool,
    /// Independent seeds per point (run.seed = base-seed, base-seed+1, …).
    #[arg(long, default_value_t = 1)]
    pub seeds: u64,
    #[arg(long, default_value_t = 1)]
    pub base_seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Results folder (default sessions/runs/sweep-<scene>). Rerunning resumes.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only this point (what a SLURM array task does).
    #[arg(long)]
    pub task: Option<usize>,
    /// Write a SLURM job-array script instead of running.
    #[arg(long, value_name = "FILE.sbatch")]
    pub emit_slurm: Option<PathBuf>,
    /// SLURM time limit per array task.
    #[arg(long, default_value = "01:00:00")]
    pub time_limit: String,
    /// Join the result files of a sweep folder into results.csv/json.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["emit_slurm", "task"])]
    pub merge: Option<PathBuf>,
    /// Print the table as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn main(args: &SweepArgs) -> CliResult {
    if let Some(dir) = &args.merge {
        let (_, table) = sweep::merge(dir).map_err(|e| Failure::Input(e.into()))?;
        return print(&table, args.json, dir);
    }
    let scene = args.scene.clone().expect("clap requires a scene");
    let axes = args
        .vary
        .iter()
        .map(|v| plan::parse_axis(v))
        .collect::<Result<Vec<_>, _>>()?;
    if args.seeds == 0 {
        return Err(Failure::Input(anyhow::anyhow!(
            "--seeds 0: expected a whole number ≥ 1"
        )));
    }
    let plan = plan::Plan {
        scene: scene.clone(),
        sets: args
            .sets
            .iter()
            .cloned()
            .chain(args.allow_long.then(|| "run.allow_long=true".to_string()))
            .collect(),
        axes,
        seeds: args.seeds,
        base_seed: args.base_seed,
    };
    let Some(tasks) = plan.task_count() else {
        return Err(Failure::Input(anyhow::anyhow!(
            "the sweep has more than 1e9 tasks (points × --seeds): expected at most 1e9; split it into several sweeps"
        )));
    };
    // Planning lists every task (~32 bytes each) before the first runs.
    if let Some(limit) = crate::scene::budget::memory_limit()
        && tasks as f64 * 32.0 > limit.bytes
    {
        return Err(Failure::Input(anyhow::anyhow!(
            "the sweep has {tasks} tasks (points × --seeds), whose plan needs about {} of memory, more than the {} this process may use ({}): split it into several sweeps",
            crate::scene::budget::bytes(tasks as f64 * 32.0),
            crate::scene::budget::bytes(limit.bytes),
            limit.source
        )));
    }
    if args
        .base_seed
        .checked_add(args.seeds)
        .is_none_or(|s| s > i64::MAX as u64)
    {
        return Err(Failure::Input(anyhow::anyhow!(
            "--base-seed {} + --seeds {}: the seeds must stay ≤ 9223372036854775807 (the largest run.seed)",
            args.base_seed,
            args.seeds
        )));
    }
    let stop = Arc::new(AtomicBool::new(false));
    super::run::install_signals(&stop)?;
    sweep::check(&plan, &stop).map_err(|e| Failure::Input(e.into()))?;
    let stem: String = scene
        .rsplit('/')
        .next()
        .unwrap_or(&scene)
        .trim_end_matches(".toml")
        .to_string();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("sessions/runs/sweep-{stem}")));
    sweep::prepare(&plan, &out).map_err(|e| Failure::Input(e.into()))?;
    let n_points = plan.points().len();
    if let Some(file) = &args.emit_slurm {
        let exe = std::env::current_exe()
            .map_err(|e| anyhow::anyhow!("cannot find the grainline binary: {e}"))?;
        let out_abs = std::fs::canonicalize(&out).unwrap_or(out.clone());
        std::fs::write(file, slurm::script(&plan, &exe, &out_abs, &args.time_limit))
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", file.display()))?;
        eprintln!(
            "wrote {} ({n_points} array tasks); submit with `sbatch {}`, then `grainline sweep --merge {}`",
            file.display(),
            file.display(),
            out_abs.display()
        );
        return Ok(());
    }
    if let Some(t) = args.task
        && t >= n_points
    {
        return Err(Failure::Input(anyhow::anyhow!(
            "--task {t}: the sweep has {n_points} points (0..{})",
            n_points - 1
        )));
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let progress = Mutex::new(Progress::new(&format!("sweep {stem}")));
    let only = args.task.map(|t| vec![t]);
    let ran = sweep::run(&plan, &out, jobs, only.as_deref(), &stop, &|done, total| {
        progress.lock().expect("lock").update(
            done as f64 / total.max(1) as f64,
            &format!("{done}/{total} runs"),
        );
    })
    .map_err(|e| Failure::Input(e.into()))?;
    progress.lock().expect("lock").done();
    if stop.load(std::sync::atomic::Ordering::Relaxed) {
        eprintln!(
            "interrupted: finished runs are kept in {}; run the same command again to resume",
            out.display()
        );
        return Ok(());
    }
    if ran == 0 && args.task.is_none() {
        eprintln!(
            "the sweep in {} was already complete ({} runs): nothing to run; its results below",
            out.display(),
            n_points as u64 * plan.seeds
        );
    } else {
        eprintln!("{ran} runs done in {}", out.display());
    }
    if args.task.is_some() {
        return Ok(());
    }
    let (_, table) = sweep::merge(&out).map_err(|e| Failure::Input(e.into()))?;
    print(&table, args.json, &out)
}

fn print(table: &crate::study::table::Table, json: bool, dir: &std::path::Path) -> CliResult {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&table.to_json()).expect("json")
        );
    } else {
        print_points(table);
        print_profiles(table);
        eprintln!(
            "the full table (every field, profiles too): {}/results.csv",
            dir.display()
        );
    }
    if table.missing_tasks > 0 {
        eprintln!(
            "note: {} runs have no result yet (rerun the sweep to resume)",
            table.missing_tasks
        );
    }
    Ok(())
}

/// The headline observables a sweep row shows, whichever the table has.
const HEADLINE: [(&str, &str); 8] = [
    ("pulse_speed", "pulse speed"),
    ("bca_speed", "BCA speed"),
    ("rel_error", "error vs BCA"),
    ("energy_drift", "energy drift"),
    ("q_hot", "Q_hot"),
    ("q_cold", "Q_cold"),
    ("rates.dis", "dissipation"),
    ("balance_error", "balance error"),
];

/// One row per point: the varied keys' values, then each headline observable as
/// mean ± standard error over the seeds (~4 significant digits).
fn print_points(table: &crate::study::table::Table) {
    use crate::tui::series::num;
    let points: std::collections::BTreeSet<usize> = table.rows.iter().map(|r| r.point).collect();
    let sets = |p: usize| {
        table
            .rows
            .iter()
            .find(|r| r.point == p)
            .map_or(Vec::new(), |r| r.sets.clone())
    };
    let keys: Vec<String> = points
        .iter()
        .next()
        .map(|&p| sets(p))
        .unwrap_or_default()
        .iter()
        .map(|s| s.split_once('=').map_or(s.clone(), |(k, _)| k.to_string()))
        .collect();
    let fields: Vec<(&str, &str)> = HEADLINE
        .iter()
        .copied()
        .filter(|(f, _)| points.iter().any(|&p| table.get(p, f).is_some()))
        .collect();
    let seeds = points
        .iter()
        .find_map(|&p| table.rows.iter().find(|r| r.point == p).map(|r| r.n))
        .unwrap_or(0);
    let mut rows: Vec<Vec<String>> = vec![
        std::iter::once("point".to_string())
            .chain(keys.iter().cloned())
            .chain(fields.iter().map(|(_, label)| {
                if seeds > 1 {
                    format!("{label} ± s.e.")
                } else {
                    label.to_string()
                }
            }))
            .collect(),
    ];
    for &p in &points {
        let mut row = vec![p.to_string()];
        row.extend(
            sets(p)
                .iter()
                .map(|s| s.split_once('=').map_or(s.clone(), |(_, v)| v.to_string())),
        );
        for (f, _) in &fields {
            row.push(table.get(p, f).map_or("–".into(), |r| {
                if r.n > 1 {
                    format!("{} ± {}", num(r.mean), num(r.stderr))
                } else {
                    num(r.mean)
                }
            }));
        }
        rows.push(row);
    }
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..cols)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    for r in &rows {
        let line: Vec<String> = r
            .iter()
            .zip(&widths)
            .map(|(s, w)| format!("{s}{}", " ".repeat(w - s.chars().count())))
            .collect();
        println!("{}", line.join("  ").trim_end());
    }
    println!(
        "({} point{}, {seeds} seed{} each; rel. error as a fraction)",
        points.len(),
        if points.len() == 1 { "" } else { "s" },
        if seeds == 1 { "" } else { "s" }
    );
}

/// Gas points: the time-averaged ensemble temperature (and density) profile per bin with its
/// standard error over the seeds, and the worst balance error of any run.
fn print_profiles(table: &crate::study::table::Table) {
    let points: std::collections::BTreeSet<usize> = table.rows.iter().map(|r| r.point).collect();
    for p in points {
        let bin = |field: &str, b: usize| table.get(p, &format!("{field}[{b}]"));
        let bins = (0..)
            .take_while(|&b| bin("temperature_profile", b).is_some())
            .count();
        if bins == 0 {
            continue;
        }
        let sets = table
            .rows
            .iter()
            .find(|r| r.point == p)
            .map_or(String::new(), |r| r.sets.join(" "));
        let n = bin("temperature_profile", 0).map_or(0, |r| r.n);
        let window = |f: &str| table.get(p, f).map_or(f64::NAN, |r| r.mean);
        println!(
            "\npoint {p} {sets}: temperature profile T = <v²>, time average over [{:.0}, {:.0}], mean ± s.e. over {n} seeds",
            window("warmup"),
            window("warmup") + window("window"),
        );
        println!(
            "{:>4} {:>7} {:>10} {:>9} {:>10} {:>9}",
            "bin", "x/L", "T", "s.e.", "density", "s.e."
        );
        for b in 0..bins {
            let (t, d) = (bin("temperature_profile", b), bin("density_profile", b));
            println!(
                "{b:>4} {:>7.4} {:>10.5} {:>9.5} {:>10.5} {:>9.5}",
                (b as f64 + 0.5) / bins as f64,
                t.map_or(f64::NAN, |r| r.mean),
                t.map_or(f64::NAN, |r| r.stderr),
                d.map_or(f64::NAN, |r| r.mean),
                d.map_or(f64::NAN, |r| r.stderr),
            );
        }
        if let Some(r) = table.get(p, "balance_error") {
            println!(
                "largest |balance_error| of the {} runs: {:.2e}",
                r.n, r.max_abs
            );
        }
    }
}
