//! What a scene will cost before anything is allocated or run: memory, steps or events, and
//! recording bytes. Validation refuses a scene the machine cannot hold, and a run that could
//! never finish unless `run.allow_long` asks for it; `run --dry-run` prints the numbers.

use super::types::{Scene, System};
use crate::physics::chain::params::Method;
use crate::physics::gas::params::GasEngine;
use serde::Serialize;

/// Steps or events beyond which a run needs `run.allow_long` (years at ~10^7 a second).
pub const MAX_WORK: f64 = 1e12;

// Peak resident bytes, measured with `/usr/bin/time -f %M` on runs that record
// (N = 1e5 and 1e6, the slope between them, rounded up): chain 172 B a grain (gear6; verlet
// 155, rk4 138, dop853 148), event gas 298, soft gas 175. They cover the state, the
// integrator's arrays, the observers and the keyframe being written.
const BASE_BYTES: f64 = 32e6;
const CHAIN_GRAIN_BYTES: f64 = 200.0;
const GAS_EVENT_GRAIN_BYTES: f64 = 320.0;
const GAS_SOFT_GRAIN_BYTES: f64 = 200.0;
/// A profile bin: up to 257 blocks of (Σv², count), twice (the live blocks and the keyframe
/// that copies them), plus the output profiles.
const BIN_BYTES: f64 = 257.0 * 16.0 * 2.0 + 64.0;
/// Recorded bytes a frame, measured on the default scenes (43 and 66 with keyframes).
const CHAIN_FRAME_BYTES: f64 = 41.0;
const GAS_FRAME_BYTES: f64 = 60.0;

/// The estimate of one scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// Chain steps, soft-gas steps or event-gas events.
    pub work: f64,
    /// "steps" or "events".
    pub unit: &'static str,
    /// How `work` was found, e.g. "round(t_end/dt)".
    pub how: String,
    /// Exact (a chain at fixed dt, a gas stopped by run.collisions) or an estimate.
    pub exact: bool,
    /// Gas only: profile samples taken (each visits every grain).
    pub samples: Option<f64>,
    pub memory_bytes: f64,
    /// The dotted key that costs most memory (named in a refusal).
    pub memory_key: &'static str,
    pub recording_bytes: f64,
}

/// Bytes this process may use, and where that number comes from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MemoryLimit {
    pub bytes: f64,
    pub source: &'static str,
}

/// Collisions per unit time of N point grains on a length L at temperature T (unit mass):
/// each pair meets at rate ⟨|v_rel|⟩/L with ⟨|v_rel|⟩ = 2√(T/π), so N·ρ·√(T/π) in all, plus
/// ρ·√(T/2π) at each wall. Measured on elastic runs: N = 1000, ρ = 1, T = 1: 556 per unit
/// time (formula 564); ρ = 4, T = 4: 4450 (4514). With walls hotter than the interior, the
/// hottest temperature makes this an upper estimate (gas-m-3-6: 877 measured, 1382 here).
pub fn collision_rate(grains: f64, length: f64, t_max: f64) -> f64 {
    let rho = grains / length;
    let pair = grains * rho * (t_max / std::f64::consts::PI).sqrt();
    let walls = 2.0 * rho * (t_max / (2.0 * std::f64::consts::PI)).sqrt();
    pair + walls
}

pub fn estimate(scene: &Scene) -> Estimate {
    let t_end = scene.run.t_end;
    let every = scene.record.every.max(1) as f64;
    let keyframes = |work: f64| (work / scene.record.keyframe_every.max(1) as f64).floor() + 1.0;
    match &scene.system {
        System::Chain(c) => {
            let n = c.chain.grains as f64;
            let dt = c.integrator.dt;
            let t = t_end.unwrap_or(0.0);
            let (work, how) = match c.integrator.impact {
                Some(imp) => (
                    (imp.until.min(t) / imp.dt).round() + ((t - imp.until).max(0.0) / dt).round(),
                    "round(until/impact.dt) + round((t_end − until)/dt)".to_string(),
                ),
                None => ((t / dt).round(), "round(t_end/dt)".to_string()),
            };
            let adaptive = c.integrator.method == Method::Dop853;
            let how = if adaptive {
                format!("{how} at the initial step; dop853 adapts it")
            } else {
                how
            };
            let snaps = c.observe.snapshots.len() as f64 * n * 8.0 * 2.0;
            let grains = n * CHAIN_GRAIN_BYTES;
            Estimate {
                work,
                unit: "steps",
                how,
                exact: !adaptive,
                samples: None,
                memory_bytes: BASE_BYTES + grains + snaps,
                memory_key: if snaps > grains {
                    "observe.snapshots"
                } else {
                    "chain.grains"
                },
                recording_bytes: work / every * CHAIN_FRAME_BYTES + keyframes(work) * 56.0 * n,
            }
        }
        System::Gas(g) => {
            let p = &g.gas;
            let n = p.grains as f64;
            let t_max = p
                .walls
                .map_or(p.initial_temperature, |w| {
                    w.t_left.max(w.t_right).max(p.initial_temperature)
                })
                .max(1e-300);
            let rate = collision_rate(n, p.length, t_max);
            // The time a run reaches: t_end, or as long as its collisions take.
            let t_stop = match (t_end, scene.run.collisions) {
                (Some(t), Some(c)) => t.min(c as f64 / rate),
                (Some(t), None) => t,
                (None, Some(c)) => c as f64 / rate,
                (None, None) => 0.0,
            };
            let (work, unit, how, exact) = match (p.engine, scene.run.collisions, t_end) {
                (GasEngine::Soft, ..) => (
                    (t_stop / p.dt).round(),
                    "steps",
                    "t_end/dt".to_string(),
                    t_end.is_some() && scene.run.collisions.is_none(),
                ),
                (GasEngine::Event, Some(c), None) => {
                    (c as f64, "events", "run.collisions".to_string(), true)
                }
                (GasEngine::Event, c, _) => (
                    c.map_or(rate * t_stop, |c| (c as f64).min(rate * t_stop)),
                    "events",
                    format!(
                        "≈ N·ρ·√(T_max/π)·t_end = {rate:.3e} collisions per unit time × {t_stop:.3e} (T_max = {t_max})"
                    ),
                    false,
                ),
            };
            let sample_dt = g
                .observe
                .sample_dt
                .unwrap_or(10.0 * (p.length / n) / t_max.sqrt());
            let bins = g.observe.bins as f64;
            let per_grain = match p.engine {
                GasEngine::Event => GAS_EVENT_GRAIN_BYTES,
                GasEngine::Soft => GAS_SOFT_GRAIN_BYTES,
            };
            let keyframe = 48.0 * n + 64.0 * 16.0 * bins;
            Estimate {
                work,
                unit,
                how,
                exact,
                // A run that reaches no time takes no samples (0/0 is not a count).
                samples: Some(if t_stop > 0.0 {
                    t_stop / sample_dt
                } else {
                    0.0
                }),
                memory_bytes: BASE_BYTES + n * per_grain + bins * BIN_BYTES,
                memory_key: if bins * BIN_BYTES > n * per_grain {
                    "observe.bins"
                } else {
                    "gas.grains"
                },
                recording_bytes: work / every * GAS_FRAME_BYTES + keyframes(work) * keyframe,
            }
        }
    }
}

/// Why a scene cannot run on this machine (memory) or in any reasonable time (unless
/// `allow_long`): the keys that make the estimate (the caller names the one the user set)
/// and a message stating the estimate and the limit.
pub fn check(scene: &Scene, allow_long: bool) -> Result<(), (&'static [&'static str], String)> {
    let e = estimate(scene);
    if let Some(limit) = memory_limit()
        && e.memory_bytes > limit.bytes
    {
        let keys: &'static [&'static str] = match e.memory_key {
            "observe.bins" => &["observe.bins"],
            "observe.snapshots" => &["observe.snapshots", "chain.grains"],
            "chain.grains" => &["chain.grains"],
            _ => &["gas.grains"],
        };
        return Err((
            keys,
            format!(
                "the scene needs about {} of memory (estimate), more than the {} this process may use ({}): lower `{}`",
                bytes(e.memory_bytes),
                bytes(limit.bytes),
                limit.source,
                e.memory_key
            ),
        ));
    }
    if allow_long {
        return Ok(());
    }
    // NaN or infinity counts as endless too.
    let endless = |x: f64| x.is_nan() || x > MAX_WORK;
    let unit = e.unit;
    let keys: &'static [&'static str] = match &scene.system {
        System::Chain(_) => &["integrator.dt", "run.t_end", "integrator.impact.dt"],
        System::Gas(_) => &[
            "gas.length",
            "run.t_end",
            "run.collisions",
            "integrator.dt",
            "gas.grains",
            "initial.temperature",
            "effects.walls.t_left",
            "effects.walls.t_right",
        ],
    };
    if endless(e.work) {
        return Err((
            keys,
            format!(
                "the run would take {} {unit} ({}{}), more than {MAX_WORK:.0e}: it would not finish in any reasonable time; shorten it, or set run.allow_long = true (`--allow-long` on run and sweep) to run it anyway",
                count(e.work),
                if e.exact { "" } else { "estimate: " },
                e.how
            ),
        ));
    }
    if let Some(s) = e.samples
        && endless(s)
    {
        return Err((
            &["observe.sample_dt", "run.t_end"],
            format!(
                "the run would take {} profile samples (t_end / observe.sample_dt), more than {MAX_WORK:.0e}: raise observe.sample_dt, or set run.allow_long = true (`--allow-long` on run and sweep)",
                count(s)
            ),
        ));
    }
    Ok(())
}

/// The estimate as TOML comments (what `run --dry-run` prints after the scene).
pub fn describe(e: &Estimate, limit: Option<&MemoryLimit>) -> String {
    let mut out = String::from("\n# estimate (before running; `--json` gives the numbers)\n");
    out += &format!(
        "# {}: {} {} ({})\n",
        e.unit,
        count(e.work),
        if e.exact { "exactly" } else { "estimated" },
        e.how
    );
    if let Some(s) = e.samples {
        out += &format!("# profile samples: {}\n", count(s));
    }
    out += &format!(
        "# memory: about {} (limit {})\n",
        bytes(e.memory_bytes),
        limit.map_or("unknown".into(), |l| format!(
            "{}, {}",
            bytes(l.bytes),
            l.source
        ))
    );
    out += &format!(
        "# recording: about {} (frames ÷ record.every, plus keyframes)\n",
        bytes(e.recording_bytes)
    );
    out
}

/// What this process may allocate: the least of the machine's memory (MemTotal), the
/// address-space and data rlimits, and a cgroup v2 memory.max. None if none can be read.
pub fn memory_limit() -> Option<MemoryLimit> {
    let mut best: Option<MemoryLimit> = mem_total().map(|bytes| MemoryLimit {
        bytes,
        source: "MemTotal in /proc/meminfo",
    });
    let mut take = |bytes: Option<f64>, source: &'static str| {
        if let Some(b) = bytes
            && best.as_ref().is_none_or(|l| b < l.bytes)
        {
            best = Some(MemoryLimit { bytes: b, source });
        }
    };
    take(rlimit(libc::RLIMIT_AS), "RLIMIT_AS (ulimit -v)");
    take(rlimit(libc::RLIMIT_DATA), "RLIMIT_DATA (ulimit -d)");
    take(
        std::fs::read_to_string("/sys/fs/cgroup/memory.max")
            .ok()
            .and_then(|s| s.trim().parse::<f64>().ok()),
        "cgroup memory.max",
    );
    best
}

fn mem_total() -> Option<f64> {
    let from_proc = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
        let line = s.lines().find(|l| l.starts_with("MemTotal:"))?;
        let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb * 1024.0)
    });
    from_proc.or_else(|| {
        // SAFETY: sysconf only reads configuration values.
        let (pages, size) = unsafe {
            (
                libc::sysconf(libc::_SC_PHYS_PAGES),
                libc::sysconf(libc::_SC_PAGESIZE),
            )
        };
        (pages > 0 && size > 0).then_some(pages as f64 * size as f64)
    })
}

fn rlimit(which: libc::__rlimit_resource_t) -> Option<f64> {
    let mut r = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes into the struct we pass.
    let ok = unsafe { libc::getrlimit(which, &mut r) } == 0;
    (ok && r.rlim_cur != libc::RLIM_INFINITY).then_some(r.rlim_cur as f64)
}

/// Bytes for people: "37.2 MB", "1.9 TB".
pub fn bytes(b: f64) -> String {
    const UNITS: [&str; 6] = ["B", "kB", "MB", "GB", "TB", "PB"];
    if !b.is_finite() {
        return "more than 1e300 B".into();
    }
    let mut x = b;
    let mut u = 0;
    while x >= 1000.0 && u + 1 < UNITS.len() {
        x /= 1000.0;
        u += 1;
    }
    if u + 1 == UNITS.len() && x >= 1000.0 {
        return format!("{b:.1e} B");
    }
    format!("{x:.1} {}", UNITS[u])
}

/// A count for people: whole below 10^6, else 1.23e9; beyond f64, "more than 1e308".
pub fn count(x: f64) -> String {
    if !x.is_finite() {
        "more than 1e308".into()
    } else if x < 1e6 {
        format!("{x:.0}")
    } else {
        format!("{x:.3e}")
    }
}
