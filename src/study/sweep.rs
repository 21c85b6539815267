//! Running a sweep plan: every (point, seed) task on a pool of threads, each result in its
//! own file (so a killed sweep resumes where it stopped, and cluster array tasks can share a
//! folder), then one tidy table of means and standard errors that depends only on the plan.

use super::plan::Plan;
use super::table::{self, Table};
use crate::run::{Controller, EndReason, RunMeta, engines};
use crate::scene;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("point {point} ({sets}): {msg}")]
    Scene {
        point: usize,
        sets: String,
        msg: String,
    },
    #[error("{0}: {1}")]
    Io(PathBuf, String),
    #[error("{0}")]
    Other(String),
}

/// One finished task.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TaskResult {
    pub point: usize,
    pub seed: u64,
    pub sets: Vec<String>,
    pub summary: serde_json::Value,
}

fn io(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io(path.to_path_buf(), e.to_string())
}

pub fn task_path(dir: &Path, point: usize, seed: u64) -> PathBuf {
    dir.join("tasks").join(format!("p{point:05}-s{seed}.json"))
}

/// Validate every point before anything runs (returns early once `stop` is set).
pub fn check(plan: &Plan, stop: &AtomicBool) -> Result<(), SweepError> {
    for (i, p) in plan.points().iter().enumerate() {
        if stop.load(Ordering::Relaxed) {
            return Ok(());
        }
        let mut sets = plan.sets.clone();
        sets.extend(p.iter().cloned());
        scene::load(&plan.scene, &sets).map_err(|e| SweepError::Scene {
            point: i,
            sets: p.join(" "),
            msg: e.to_string(),
        })?;
    }
    Ok(())
}

/// Write the plan (merge and resume read it back; a different plan in the folder is refused).
pub fn prepare(plan: &Plan, dir: &Path) -> Result<(), SweepError> {
    std::fs::create_dir_all(dir.join("tasks")).map_err(|e| io(dir, e))?;
    std::fs::create_dir_all(dir.join("timings")).map_err(|e| io(dir, e))?;
    let path = dir.join("plan.json");
    let text = serde_json::to_string_pretty(plan).expect("plan serialises");
    if let Ok(old) = std::fs::read_to_string(&path) {
        let old: Plan = serde_json::from_str(&old).map_err(|e| io(&path, e))?;
        if &old != plan {
            return Err(SweepError::Other(format!(
                "{} holds a different sweep: choose another --out folder (or remove it)",
                dir.display()
            )));
        }
        return Ok(());
    }
    std::fs::write(&path, text).map_err(|e| io(&path, e))
}

/// Run one task to the end. `None` when it was interrupted (nothing is written then).
pub fn run_task(
    plan: &Plan,
    point: usize,
    seed_index: u64,
    stop: &Arc<AtomicBool>,
) -> Result<Option<(TaskResult, f64)>, SweepError> {
    let sets_p = plan.points()[point].clone();
    let seed = plan.seed(seed_index);
    let mut sets = plan.sets.clone();
    sets.extend(sets_p.iter().cloned());
    sets.push(format!("run.seed={seed}"));
    let loaded = scene::load(&plan.scene, &sets).map_err(|e| SweepError::Scene {
        point,
        sets: sets_p.join(" "),
        msg: e.to_string(),
    })?;
    let sim = engines::build(&loaded.scene).map_err(|e| SweepError::Other(e.to_string()))?;
    let meta = RunMeta {
        scene_toml: String::new(),
        scene_name: loaded.scene.name.clone(),
        kind: loaded.scene.kind().into(),
        seed,
        version: env!("CARGO_PKG_VERSION").into(),
        every: 1,
        keyframe_every: u64::MAX,
    };
    let mut ctl = Controller::new(sim, meta);
    ctl.stop = Arc::clone(stop);
    let end = ctl.run(None, None);
    match end.reason {
        EndReason::Interrupted => Ok(None),
        EndReason::Finished | EndReason::Unstable(_) => {
            let mut summary = end.summary.clone();
            if let Some(o) = summary.as_object_mut() {
                // Wall-clock timing (kept as the task's wall time): tables stay deterministic.
                o.remove("phases");
                if let EndReason::Unstable(m) = &end.reason {
                    o.insert("unstable".into(), m.clone().into());
                }
            }
            Ok(Some((
                TaskResult {
                    point,
                    seed,
                    sets: sets_p,
                    summary,
                },
                end.wall_s,
            )))
        }
    }
}

fn write_atomic(path: &Path, text: &str) -> Result<(), SweepError> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

/// A rough relative cost of one run of `scene`, to start the largest tasks first (so the
/// last task to finish is a short one and no thread idles at the end of a sweep with unequal
/// points): chain grains × steps; gas collisions ≈ N × density × thermal speed × t_end
/// (or the collision limit); soft gas N × steps.
pub fn cost(scene: &scene::Scene) -> f64 {
    if let Some(c) = scene.chain() {
        let t = scene.run.t_end.unwrap_or(1.0);
        return c.chain.grains as f64 * t / c.integrator.dt;
    }
    let Some(g) = scene.gas() else { return 1.0 };
    let p = &g.gas;
    let n = p.grains as f64;
    let t_wall = p
        .walls
        .map_or(p.initial_temperature, |w| w.t_left.max(w.t_right));
    let t = scene.run.t_end.unwrap_or(1.0);
    match p.engine {
        crate::physics::gas::params::GasEngine::Event => scene.run.collisions.map_or_else(
            || n * (n / p.length.max(1e-12)) * t_wall.max(1e-12).sqrt() * t,
            |c| c as f64,
        ),
        _ => n * t / p.dt.max(1e-12),
    }
}

/// Run the tasks of `points` (all when `None`) that have no result yet, on `jobs` threads,
/// largest first (see [`cost`]; the order changes no result). `progress(done, total)` is
/// called from worker threads.
pub fn run(
    plan: &Plan,
    dir: &Path,
    jobs: usize,
    points: Option<&[usize]>,
    stop: &Arc<AtomicBool>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<usize, SweepError> {
    let all: Vec<usize> = (0..plan.points().len()).collect();
    let pts = points.unwrap_or(&all);
    // Which tasks have no result yet: one file look-up each, so a huge plan takes a while;
    // a stop is honoured here too (nothing has run, nothing is lost).
    let mut todo: Vec<(usize, u64)> = Vec::new();
    for (i, (p, s)) in pts
        .iter()
        .flat_map(|&p| (0..plan.seeds).map(move |s| (p, s)))
        .enumerate()
    {
        if i % 1024 == 0 && stop.load(Ordering::Relaxed) {
            return Ok(0);
        }
        if !task_path(dir, p, plan.seed(s)).exists() {
            todo.push((p, s));
        }
    }
    let costs: Vec<f64> = plan
        .points()
        .iter()
        .map(|p| {
            let mut sets = plan.sets.clone();
            sets.extend(p.iter().cloned());
            scene::load(&plan.scene, &sets).map_or(1.0, |l| cost(&l.scene))
        })
        .collect();
    // Stable: equal costs keep (point, seed) order.
    todo.sort_by(|a, b| costs[b.0].total_cmp(&costs[a.0]));
    let total = todo.len();
    let done = AtomicUsize::new(0);
    let first_error: std::sync::Mutex<Option<SweepError>> = std::sync::Mutex::new(None);
    // A plain work queue: `jobs` threads take the next task in cost order.
    let next = AtomicUsize::new(0);
    let worker = || {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(&(p, s)) = todo.get(i) else { break };
            if stop.load(Ordering::Relaxed) || first_error.lock().expect("lock").is_some() {
                break;
            }
            let r = run_task(plan, p, s, stop).and_then(|res| {
                if let Some((res, wall)) = res {
                    let text = serde_json::to_string(&res).expect("result serialises");
                    write_atomic(&task_path(dir, p, res.seed), &text)?;
                    let tpath = dir
                        .join("timings")
                        .join(format!("p{p:05}-s{}.json", res.seed));
                    write_atomic(
                        &tpath,
                        &serde_json::json!({"point": p, "seed": res.seed, "wall_s": wall})
                            .to_string(),
                    )?;
                }
                Ok(())
            });
            if let Err(e) = r {
                first_error.lock().expect("lock").get_or_insert(e);
                stop.store(true, Ordering::Relaxed);
            }
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(n, total);
        }
    };
    std::thread::scope(|sc| {
        let handles: Vec<_> = (0..jobs.max(1).min(total.max(1)))
            .map(|_| {
                std::thread::Builder::new()
                    .name("sweep-worker".into())
                    .spawn_scoped(sc, worker)
            })
            .collect();
        for h in handles {
            if let Err(e) = h {
                first_error
                    .lock()
                    .expect("lock")
                    .get_or_insert(SweepError::Other(format!(
                        "cannot start {jobs} worker threads: {e}"
                    )));
            }
        }
    });
    if let Some(e) = first_error.into_inner().expect("lock") {
        return Err(e);
    }
    Ok(total)
}

/// Join every task file of the folder into the table (and timings.csv).
pub fn merge(dir: &Path) -> Result<(Plan, Table), SweepError> {
    let ppath = dir.join("plan.json");
    let text = std::fs::read_to_string(&ppath)
        .map_err(|e| io(&ppath, format!("{e} (is this a sweep folder?)")))?;
    let plan: Plan = serde_json::from_str(&text).map_err(|e| io(&ppath, e))?;
    let mut results = Vec::new();
    let mut missing = 0;
    for (p, _) in plan.points().iter().enumerate() {
        for s in 0..plan.seeds {
            let path = task_path(dir, p, plan.seed(s));
            match std::fs::read_to_string(&path) {
                Ok(t) => {
                    results.push(serde_json::from_str::<TaskResult>(&t).map_err(|e| io(&path, e))?)
                }
                Err(_) => missing += 1,
            }
        }
    }
    let table = table::aggregate(&plan, &results, missing);
    let mut timings = String::from("point,seed,wall_s\n");
    for (p, _) in plan.points().iter().enumerate() {
        for s in 0..plan.seeds {
            let path = dir
                .join("timings")
                .join(format!("p{p:05}-s{}.json", plan.seed(s)));
            if let Ok(t) = std::fs::read_to_string(&path)
                && let Ok(v) = serde_json::from_str::<serde_json::Value>(&t)
            {
                timings.push_str(&format!("{p},{},{}\n", plan.seed(s), v["wall_s"]));
            }
        }
    }
    std::fs::write(dir.join("timings.csv"), timings).map_err(|e| io(dir, e))?;
    std::fs::write(dir.join("results.csv"), table.to_csv()).map_err(|e| io(dir, e))?;
    std::fs::write(
        dir.join("results.json"),
        serde_json::to_string_pretty(&table.to_json()).expect("json"),
    )
    .map_err(|e| io(dir, e))?;
    Ok((plan, table))
}
