//! Chain-engine benchmark runner (harness = false), driven by `scripts/bench-chain.sh`
//! against the C peer. One case per invocation, one JSON line on stdout:
//!
//!   chain METHOD N (--steps S | --tend T) [--dt DT] [--b B] [--active 0|1]
//!         [--impact-until TW --impact-dt DTW] [--cross] [--guard K]
//!
//! `--cross`: sonic vacuum, run until the pulse reaches the last grain (N − 1).
//! Without arguments (plain `cargo bench`) it runs a quick default case.

use grainline::physics::chain::ChainSim;
use grainline::physics::chain::params::{
    ChainObserve, ChainParams, ImpactSteps, IntegratorParams, Method,
};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let get = |k: &str| {
        args.iter()
            .position(|a| a == k)
            .and_then(|i| args.get(i + 1))
            .map(String::as_str)
    };
    let num = |k: &str, d: f64| get(k).map_or(d, |v| v.parse().expect(k));
    let method = match args.first().map(String::as_str).unwrap_or("gear6") {
        "gear6" => Method::Gear6,
        "verlet" => Method::Verlet,
        "rk4" => Method::Rk4,
        "dop853" => Method::Dop853,
        m => panic!("unknown method {m}"),
    };
    let n: usize = args.get(1).map_or(1000, |v| v.parse().expect("N"));
    let dt = num("--dt", 1e-3);
    let mut integ = IntegratorParams::new(method, dt);
    integ.alpha0 = grainline::physics::chain::params::Alpha0::ThreeTwentieths;
    integ.active_region = num("--active", 0.0) != 0.0;
    integ.tolerance = num("--tol", 1e-9);
    if let Some(tw) = get("--impact-until") {
        integ.impact = Some(ImpactSteps {
            until: tw.parse().unwrap(),
            dt: num("--impact-dt", dt / 10.0),
        });
    }
    let chain = ChainParams::sonic_vacuum(n, num("--b", 1e-5));
    let mut obs = ChainObserve::for_grains(n);
    obs.fit_skip = 20.min(n / 5);
    let mut sim = ChainSim::new(&chain, &integ, &obs);
    let cross = args.iter().any(|a| a == "--cross");
    // Energy/finiteness guard cadence in steps (0: only at the end).
    let guard = num("--guard", 1000.0) as u64;
    let steps = get("--steps").map(|s| s.parse::<u64>().unwrap());
    let tend = get("--tend").map(|s| s.parse::<f64>().unwrap());
    let t0 = Instant::now();
    let c0 = cpu_s();
    let mut guard_ok = true;
    if cross {
        while sim.pulse_grain() + 1 < n {
            for _ in 0..1000 {
                sim.step();
            }
            if sim.guard().is_err() {
                guard_ok = false;
                break;
            }
        }
    } else if let Some(s) = steps {
        guard_ok = sim.run_steps(s, guard).is_ok();
    } else {
        guard_ok = sim.run_until(tend.unwrap_or(50.0), guard).is_ok();
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_s() - c0;
    let s = sim.summary();
    let full = n as f64 * sim.steps() as f64;
    println!(
        "{{\"code\":\"grainline\",\"method\":\"{}\",\"grains\":{n},\"steps\":{},\"dt\":{dt},\"t_end\":{},\"active\":{},\"wall_s\":{wall:.6},\"cpu_s\":{cpu:.6},\"grain_steps_per_s\":{:.6e},\"ns_per_grain_step\":{:.4},\"integrated_grain_steps\":{},\"final_energy\":{:.17},\"energy_rel_drift\":{:.3e},\"pulse_grain\":{},\"pulse_speed\":{},\"guard_ok\":{guard_ok},\"max_width\":{},\"fused_pairs\":{},\"islands\":{},\"frozen\":{}}}",
        method.name(),
        sim.steps(),
        sim.time(),
        integ.active_region,
        full / wall,
        wall * 1e9 / full,
        s.active.grain_steps,
        sim.energy(),
        s.energy_drift,
        sim.pulse_grain(),
        s.pulse_speed.map_or("null".into(), |v| format!("{v:.9}")),
        s.active.max_width,
        sim.fused_pairs(),
        s.active.islands,
        s.active.frozen,
    );
}

/// CPU time of this process (s): on a shared machine it counts only the time this run was
/// on a core, like the C peer's `cpu_s`.
fn cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into the valid pointer given.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}
