//! Ensembles of independent runs, in parallel on a local rayon pool; members are combined in
//! seed order, so the result is bit-identical whatever the number of threads.

use super::params::{GasObserve, GasParams};
use super::{GasSim, GasSummary};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Mean and standard error of the mean over the members (stderr = sd/√n, 0 for n = 1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub mean: f64,
    pub stderr: f64,
}

impl Stat {
    pub fn of(xs: &[f64]) -> Stat {
        let n = xs.len();
        if n == 0 {
            return Stat::default();
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        Stat {
            mean,
            stderr: (var / n as f64).sqrt(),
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSummary {
    pub members: usize,
    pub seeds: Vec<u64>,
    /// Final digest of each member, in seed order.
    pub digests: Vec<u64>,
    pub e_inj_hot: Stat,
    pub e_abs_hot: Stat,
    pub e_inj_cold: Stat,
    pub e_abs_cold: Stat,
    pub e_dis: Stat,
    pub e_t: Stat,
    pub q_hot: Stat,
    pub q_cold: Stat,
    pub net_flux: Stat,
    pub dis_rate: Stat,
    pub rho2_mean: Stat,
    pub collision_rate: Stat,
    pub wall_hit_rate: Stat,
    pub collisions: Stat,
    pub collapses: Stat,
    pub time: Stat,
    pub warmup: Stat,
    pub window: Stat,
    /// Largest |balance error| of any member.
    pub max_balance_error: f64,
    pub temperature_profile: Vec<Stat>,
    pub density_profile: Vec<Stat>,
    /// ⟨ρ²⟩(t) per block index: (mean time, stat); only blocks every member has.
    pub rho2: Vec<(f64, Stat)>,
}

/// Run one member to the end and summarise it.
pub fn member(
    gas: &GasParams,
    observe: &GasObserve,
    seed: u64,
    t_end: Option<f64>,
    collisions: Option<u64>,
) -> (GasSummary, u64) {
    let mut sim = GasSim::new(gas, observe, seed, t_end);
    sim.run_until(t_end, collisions);
    (sim.summary(), sim.digest())
}

/// Run `seeds.len()` independent members on `jobs` threads; `progress(done)` is called after
/// each member finishes (from worker threads).
pub fn ensemble(
    gas: &GasParams,
    observe: &GasObserve,
    seeds: &[u64],
    t_end: Option<f64>,
    collisions: Option<u64>,
    jobs: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> EnsembleSummary {
    let done = AtomicUsize::new(0);
    let run = || {
        seeds
            .par_iter()
            .map(|&s| {
                let r = member(gas, observe, s, t_end, collisions);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                r
            })
            .collect::<Vec<_>>()
    };
    let results = match rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
    {
        Ok(pool) => pool.install(run),
        // A pool that cannot be built (no threads available) degrades to the calling thread.
        Err(_) => seeds
            .iter()
            .map(|&s| member(gas, observe, s, t_end, collisions))
            .collect(),
    };
    combine(seeds, &results)
}

fn combine(seeds: &[u64], rs: &[(GasSummary, u64)]) -> EnsembleSummary {
    let f = |g: &dyn Fn(&GasSummary) -> f64| {
        Stat::of(&rs.iter().map(|(s, _)| g(s)).collect::<Vec<_>>())
    };
    let bins = rs.first().map_or(0, |(s, _)| s.temperature_profile.len());
    let per_bin = |g: &dyn Fn(&GasSummary) -> &Vec<f64>| {
        (0..bins)
            .map(|b| Stat::of(&rs.iter().map(|(s, _)| g(s)[b]).collect::<Vec<_>>()))
            .collect()
    };
    let nblk = rs.iter().map(|(s, _)| s.rho2.len()).min().unwrap_or(0);
    let rho2 = (0..nblk)
        .map(|i| {
            let t = rs.iter().map(|(s, _)| s.rho2[i].0).sum::<f64>() / rs.len() as f64;
            (
                t,
                Stat::of(&rs.iter().map(|(s, _)| s.rho2[i].1).collect::<Vec<_>>()),
            )
        })
        .collect();
    EnsembleSummary {
        members: rs.len(),
        seeds: seeds.to_vec(),
        digests: rs.iter().map(|(_, d)| *d).collect(),
        e_inj_hot: f(&|s| s.e_inj_hot),
        e_abs_hot: f(&|s| s.e_abs_hot),
        e_inj_cold: f(&|s| s.e_inj_cold),
        e_abs_cold: f(&|s| s.e_abs_cold),
        e_dis: f(&|s| s.e_dis),
        e_t: f(&|s| s.e_t),
        q_hot: f(&|s| s.q_hot),
        q_cold: f(&|s| s.q_cold),
        net_flux: f(&|s| s.net_flux),
        dis_rate: f(&|s| s.rates.dis),
        rho2_mean: f(&|s| s.rho2_mean),
        collision_rate: f(&|s| s.collision_rate),
        wall_hit_rate: f(&|s| s.wall_hit_rate),
        collisions: f(&|s| s.collisions as f64),
        collapses: f(&|s| s.collapse.count as f64),
        time: f(&|s| s.time),
        warmup: f(&|s| s.warmup),
        window: f(&|s| s.window),
        max_balance_error: rs
            .iter()
            .map(|(s, _)| s.balance_error.abs())
            .fold(0.0, f64::max),
        temperature_profile: per_bin(&|s| &s.temperature_profile),
        density_profile: per_bin(&|s| &s.density_profile),
        rho2,
    }
}
