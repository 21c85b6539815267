//! State shared by both engines: clock, counters, walls, RNG, energy accounts, observables.

use super::bits;
use super::ledger::Accounts;
use super::observe::Observer;
use super::params::{GasObserve, GasParams, Placement};
use super::walls::{self, WallSet};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Common {
    #[serde(with = "bits")]
    pub time: f64,
    #[serde(with = "bits")]
    pub length: f64,
    pub events: u64,
    pub collisions: u64,
    pub wall_hits: u64,
    pub walls: WallSet,
    pub rng: Pcg64,
    pub acc: Accounts,
    #[serde(with = "bits")]
    pub e_kin0: f64,
    pub obs: Observer,
}

impl Common {
    /// Fresh common state and the initial positions and velocities: positions first (sorted
    /// uniform, or the lattice (k + ½) L/N), then Maxwellian velocities at the initial
    /// temperature, all from `Pcg64::seed_from_u64(seed)`.
    pub fn new(
        gas: &GasParams,
        observe: &GasObserve,
        seed: u64,
        t_end: Option<f64>,
    ) -> (Self, Vec<f64>, Vec<f64>) {
        let mut rng = Pcg64::seed_from_u64(seed);
        let n = gas.grains;
        let l = gas.length;
        let mut x: Vec<f64> = match gas.placement {
            Placement::Random => (0..n).map(|_| walls::uniform(&mut rng) * l).collect(),
            Placement::Lattice => (0..n).map(|k| (k as f64 + 0.5) * l / n as f64).collect(),
        };
        x.sort_by(f64::total_cmp);
        let s = gas.initial_temperature.sqrt();
        let v: Vec<f64> = (0..n).map(|_| s * walls::normal(&mut rng)).collect();
        let c = Common {
            time: 0.0,
            length: l,
            events: 0,
            collisions: 0,
            wall_hits: 0,
            walls: WallSet::from_params(gas.walls),
            rng,
            acc: Accounts::default(),
            e_kin0: 0.0,
            obs: Observer::new(gas, observe, t_end),
        };
        (c, x, v)
    }

    pub fn digest(&self, d: &mut bits::Digest) {
        d.f(self.time);
        d.word(self.events);
        d.word(self.collisions);
        d.word(self.wall_hits);
        let (l, r) = self.walls.temperatures();
        d.f(l);
        d.f(r);
        // The RNG state enters through its next output (a pure function of the state).
        let mut rng = self.rng.clone();
        d.word(rand::RngCore::next_u64(&mut rng));
        for a in [
            &self.acc.inj_left,
            &self.acc.abs_left,
            &self.acc.inj_right,
            &self.acc.abs_right,
            &self.acc.dis,
        ] {
            d.f(a.sum);
            d.f(a.c);
        }
        d.f(self.e_kin0);
        d.word(self.obs.samples);
    }
}
