//! What watching a chain run costs, and where it stops: the running pulse-speed fit equals a
//! from-scratch least-squares fit; the lane-summed frame energy is the plain grain-by-grain
//! sum within its rounding bound (bit for bit for schema-1 replays); one status publish (`live()`) does the same work however long the run has gone; and
//! a run asked for t_end takes exactly round(t_end/dt) steps and ends at n·dt.

#[path = "support/cli.rs"]
mod cli;

use grainline::physics::chain::observe::{LineFit, speed_fit};
use grainline::physics::chain::params::{ChainObserve, ChainParams, IntegratorParams, Method};
use grainline::physics::chain::{ChainSim, ChainSummary};
use grainline::run::Simulation;
use grainline::run::chain_run::ChainRun;
use grainline::scene::{self, Scene, System};
use std::alloc::{GlobalAlloc, Layout, System as Sys};
use std::cell::Cell;

/// Counts this thread's allocations (tests run on parallel threads: a global count would mix
/// them up).
struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.with(|a| a.set(a.get() + 1));
        unsafe { Sys.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { Sys.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.with(|a| a.set(a.get() + 1));
        unsafe { Sys.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn allocs() -> u64 {
    ALLOCS.with(|a| a.get())
}

fn chain_scene(sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scene::load("chain", &sets)
        .expect("the chain preset loads")
        .scene
}

fn chain_run(scene: &Scene) -> ChainRun {
    let System::Chain(setup) = &scene.system else {
        panic!("a chain scene")
    };
    ChainRun::new(scene, setup)
}

/// The from-scratch fit of a summary's points inside its window.
fn scratch_fit(s: &ChainSummary) -> (Option<f64>, usize) {
    let (a, b) = s.fit_window;
    let pts: Vec<(f64, f64)> = (a..b)
        .filter_map(|k| s.arrival_times[k].map(|t| (t, k as f64)))
        .collect();
    (speed_fit(&pts), pts.len())
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn running_fit_equals_a_from_scratch_fit_along_a_run() {
    let scene = chain_scene(&["chain.grains=3000", "integrator.dt=0.01", "run.t_end=4000"]);
    let mut run = chain_run(&scene);
    let mut compared = 0;
    while !run.finished() {
        run.advance(20_000);
        let s = run.sim.summary();
        let (fit, points) = scratch_fit(&s);
        assert_eq!(s.fit_points, points, "at step {}", s.steps);
        match (run.sim.pulse_speed(), fit) {
            (Some(a), Some(b)) => {
                assert!(close(a, b, 1e-12), "step {}: {a} vs {b}", s.steps);
                assert_eq!(s.pulse_speed, Some(a));
                compared += 1;
            }
            (a, b) => assert_eq!(a, b, "at step {}", s.steps),
        }
    }
    assert!(compared > 10, "only {compared} comparisons");
    assert!(run.sim.summary().fit_points > 2900);
}

#[test]
fn running_fit_survives_a_restore_bit_for_bit() {
    let scene = chain_scene(&["chain.grains=500", "run.t_end=300"]);
    let System::Chain(setup) = &scene.system else {
        unreachable!()
    };
    let mut run = chain_run(&scene);
    run.advance(150_000);
    let back = ChainRun::restore(&scene, setup, &run.keyframe()).expect("restores");
    assert_eq!(back.sim.pulse_speed(), run.sim.pulse_speed());
    assert!(run.sim.pulse_speed().is_some());
}

/// A long synthetic history, late in a long run (large t, a million points): Welford's
/// running fit against the two-pass fit.
#[test]
fn running_fit_equals_two_pass_on_a_million_late_points() {
    let mut fit = LineFit::default();
    let mut pts = Vec::with_capacity(1_000_000);
    let mut x: u64 = 0x9e3779b97f4a7c15;
    for k in 0..1_000_000u64 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let noise = (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let t = 1.0e5 + k as f64 / 0.8405 + 0.3 * noise;
        fit.add(t, k as f64);
        pts.push((t, k as f64));
    }
    let (a, b) = (fit.slope().unwrap(), speed_fit(&pts).unwrap());
    assert!(close(a, b, 1e-12), "{a} vs {b}");
    assert!(close(a, 0.8405, 1e-6), "{a}");
}

/// The frame energy (summed in lanes) is within `chain::energy`'s stated bound of the plain
/// grain-by-grain sum, |E_lanes − E_seq| ≤ 2m·ε·E (m terms, ε = 2^−53), and with
/// `schema1_frames` (how old recordings are replayed) equal to it bit for bit: every method,
/// every loading, active region on and off, frozen grains included.
#[test]
fn frame_energy_is_the_plain_sum_within_its_bound_and_bit_for_bit_for_schema_1() {
    let n = 300;
    let chains = [
        ChainParams::sonic_vacuum(n, 1e-5),
        ChainParams::sonic_vacuum(n, 0.0),
        ChainParams::precompressed(n, 20.0, 0.05),
        ChainParams {
            gravity: Some(0.01),
            bottom_wall: true,
            dissipation: None,
            ..ChainParams::sonic_vacuum(n, 4.0)
        },
    ];
    let mut frozen_seen = false;
    let mut differ = 0;
    for chain in &chains {
        for (method, dt) in [
            (Method::Gear6, 0.01),
            (Method::Verlet, 0.005),
            (Method::Rk4, 0.01),
            (Method::Dop853, 0.05),
        ] {
            for (active, schema1) in [(true, false), (false, false), (true, true), (false, true)] {
                let integ = IntegratorParams {
                    active_region: active,
                    schema1_frames: schema1,
                    ..IntegratorParams::new(method, dt)
                };
                let mut sim = ChainSim::new(chain, &integ, &ChainObserve::for_grains(n));
                for i in 0..4000 {
                    sim.step();
                    if i % 7 != 0 {
                        continue;
                    }
                    let (a, b) = (sim.energy(), sim.energy_reference());
                    if schema1 {
                        assert_eq!(a.to_bits(), b.to_bits(), "{method:?} step {i}: {a} {b}");
                    } else {
                        // m ≤ 2n terms (kinetic and potential), Σ|term| ≤ 1.01 E.
                        let bound = 2.0 * (2 * n) as f64 * (f64::EPSILON / 2.0) * 1.01 * b.abs();
                        assert!((a - b).abs() <= bound, "{method:?} step {i}: {a} {b}");
                        differ += usize::from(a != b);
                    }
                }
                frozen_seen |= sim.summary().active.frozen > 0;
            }
        }
    }
    assert!(
        frozen_seen,
        "no run froze grains: the frozen kinetic term went untested"
    );
    assert!(
        differ > 0,
        "lanes never changed a bit: the bound went untested"
    );
}

/// One `live()` (what the controller calls at every status publish) allocates the same and
/// visits the same few fit points early and late in a run, while the history grows sevenfold
/// (5 000 to 35 000 arrivals).
#[test]
fn one_status_publish_costs_the_same_however_long_the_run() {
    let scene = chain_scene(&[
        "chain.grains=40000",
        "integrator.dt=0.02",
        "run.t_end=60000",
    ]);
    let mut run = chain_run(&scene);
    let mut costs = vec![];
    let mut points = vec![];
    // Seven publishes while the pulse is inside the chain (at its end fewer peaks are open).
    for _ in 0..7 {
        run.advance(300_000);
        let (w0, a0) = (run.sim.fit_work(), allocs());
        let live = run.live();
        let (w1, a1) = (run.sim.fit_work(), allocs());
        assert!(
            live.iter()
                .any(|(k, v)| *k == "pulse_speed" && v.is_finite())
        );
        costs.push((w1 - w0, a1 - a0));
        points.push(run.sim.summary().fit_points);
    }
    assert!(
        points[0] < 6000 && points[6] > 6 * points[0],
        "history did not grow: {points:?}"
    );
    assert!(
        costs.iter().all(|&c| c == costs[0]),
        "{costs:?} for {points:?}"
    );
    assert!(costs[0].0 <= 8 && costs[0].1 <= 2, "{costs:?}");
}

fn exact(n: u64, dt: f64) -> f64 {
    n as f64 * dt
}

/// t_end = 1000, dt = 1e-3: 1 000 000 steps (not 1 000 001), ending at 1e6·1e-3, on the
/// frameless loop, on the frame path, and through `ChainSim::run_until`.
#[test]
fn a_chain_run_stops_at_round_t_end_over_dt_steps_at_n_dt() {
    let scene = chain_scene(&["chain.grains=20", "integrator.dt=0.001", "run.t_end=1000"]);
    let mut run = chain_run(&scene);
    while !run.finished() {
        run.advance(1 << 20);
    }
    assert_eq!(run.index(), 1_000_000);
    assert_eq!(run.time().to_bits(), exact(1_000_000, 1e-3).to_bits());

    // Frame path: every frame's time is n·dt; dt = 0.003 does not divide t_end = 10.
    let scene = chain_scene(&["chain.grains=20", "integrator.dt=0.003", "run.t_end=10"]);
    let mut run = chain_run(&scene);
    let mut n = 0;
    while !run.finished() {
        let f = run.step();
        n += 1;
        assert_eq!(f.time().to_bits(), exact(n, 0.003).to_bits(), "frame {n}");
    }
    assert_eq!(n, (10.0f64 / 0.003).round() as u64);

    let chain = ChainParams::sonic_vacuum(20, 1e-5);
    for m in [Method::Gear6, Method::Verlet, Method::Rk4] {
        let integ = IntegratorParams::new(m, 0.007);
        let mut sim = ChainSim::new(&chain, &integ, &ChainObserve::for_grains(20));
        sim.run_until(50.0, 100).expect("stable");
        let steps = (50.0f64 / 0.007).round() as u64;
        assert_eq!(sim.steps(), steps, "{m:?}");
        assert_eq!(sim.time().to_bits(), exact(steps, 0.007).to_bits(), "{m:?}");
    }
}

/// With impact steps: n_i small steps to their `until`, then round((t_end − n_i·dt_i)/dt).
#[test]
fn impact_steps_then_exact_steps_to_t_end() {
    let scene = chain_scene(&[
        "chain.grains=20",
        "integrator.dt=0.01",
        "integrator.impact.until=2",
        "integrator.impact.dt=0.001",
        "run.t_end=30",
    ]);
    let mut run = chain_run(&scene);
    while !run.finished() {
        run.advance(1000);
    }
    let ni = (1..).find(|&n| exact(n, 0.001) >= 2.0).unwrap();
    let t_i = exact(ni, 0.001);
    let main = ((30.0 - t_i) / 0.01f64).round() as u64;
    assert_eq!(run.index(), ni + main);
    assert_eq!(
        run.time().to_bits(),
        (t_i + exact(main, 0.01)).to_bits(),
        "{}",
        run.time()
    );
}

/// The command a user types stops there too.
#[test]
fn grainline_run_reports_the_exact_stop() {
    let args = "run chain --headless --no-record --json --set chain.grains=20 \
                --set integrator.dt=0.001 --set run.t_end=1000";
    let v = cli::json(&args.split_whitespace().collect::<Vec<_>>());
    assert_eq!(v["steps"], 1_000_000);
    assert_eq!(v["time"].as_f64(), Some(exact(1_000_000, 1e-3)));
    assert_eq!(v["end"], "finished");
}
