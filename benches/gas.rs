//! Event-engine throughput on the peers' problem (model M, γ = 1e-4, walls 3 | 6, T0 = 1, L = N):
//! `cargo bench --bench gas -- N COLLISIONS REPEATS` prints one JSON line per repeat.
//! Observables are on at their defaults (20 bins, default sampling), as in a real run.

use grainline::physics::gas::GasSim;
use grainline::physics::gas::params::*;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let n: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let coll: u64 = args
        .get(1)
        .and_then(|s| s.parse::<f64>().ok())
        .map_or(2_000_000, |c| c as u64);
    let repeats: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let gas = GasParams {
        grains: n,
        length: n as f64,
        dissipation: Some(Dissipation {
            model: DissipationModel::MomentumConserving,
            gamma: 1e-4,
        }),
        walls: Some(Walls {
            kind: WallKind::FluxWeighted,
            t_left: 3.0,
            t_right: 6.0,
        }),
        initial_temperature: 1.0,
        placement: Placement::Random,
        engine: GasEngine::Event,
        dt: 1e-2,
        t0: None,
    };
    let observe = GasObserve {
        bins: 20,
        warmup_fraction: 0.25,
        sample_dt: None,
    };
    for r in 0..repeats {
        let mut sim = GasSim::new(&gas, &observe, 1 + r as u64, None);
        let t = Instant::now();
        sim.run_until(None, Some(coll));
        let wall = t.elapsed().as_secs_f64();
        let s = sim.summary();
        println!(
            "{{\"code\":\"grainline\",\"grains\":{n},\"collisions\":{},\"wall_events\":{},\"wall_s\":{wall:.6},\"collisions_per_s\":{:.6e},\"ns_per_collision\":{:.3},\"balance_error\":{:.3e},\"t_end\":{}}}",
            s.collisions,
            s.wall_hits,
            s.collisions as f64 / wall,
            1e9 * wall / s.collisions as f64,
            s.balance_error,
            s.time
        );
    }
}
