//! The chain engine as a `Simulation`: one frame per integrator step, the pulse-speed fit set
//! against the binary collision approximation in the summary.

use super::frame::{ChainFrame, Frame, Live, Snapshot};
use super::simulation::{Simulation, Steer, Unstable, keyframe_bytes};
use crate::physics::bca;
use crate::physics::chain::observe::speed_fit;
use crate::physics::chain::{ChainSim, ChainState};
use crate::scene::{ChainSetup, Scene};
use std::cell::Cell;

pub struct ChainRun {
    pub sim: ChainSim,
    setup: ChainSetup,
    t_end: f64,
    digest: u64,
    bca: Bca,
    /// The BCA speed over the fit window, computed once (live views ask for it 30×/s).
    bca_window: Option<f64>,
    keyframe_len: Cell<usize>,
    /// Damped sonic-vacuum chains: the dissipative BCA, computed on first use.
    damped_bca: std::sync::OnceLock<Option<super::chain_damped::DampedBca>>,
}

/// The BCA's prediction for this chain, computed once.
#[derive(Clone, Debug)]
enum Bca {
    /// Constant speed (sonic vacuum, constant precompression).
    Uniform(f64),
    /// Arrival time at each grain (0-based) of a column under gravity.
    Column(Vec<f64>),
}

impl Bca {
    fn of(setup: &ChainSetup) -> Bca {
        let c = &setup.chain;
        match (c.precompression, c.gravity) {
            (_, Some(g)) => Bca::Column(
                bca::gravity(c.b, g, c.grains)
                    .grains
                    .iter()
                    .map(|r| r.arrival)
                    .collect(),
            ),
            (Some(d), None) => Bca::Uniform(bca::precompressed(c.b, d).speed),
            (None, None) => Bca::Uniform(bca::sonic(c.b).speed),
        }
    }

    /// Speed over grains [lo, hi): the same least-squares fit as the simulation's.
    fn speed(&self, lo: usize, hi: usize) -> Option<f64> {
        match self {
            Bca::Uniform(c) => Some(*c),
            Bca::Column(a) => {
                let pts: Vec<(f64, f64)> =
                    (lo..hi.min(a.len())).map(|k| (a[k], k as f64)).collect();
                speed_fit(&pts)
            }
        }
    }
}

use super::frame::chain_digest as mix;

#[derive(serde::Serialize, serde::Deserialize)]
struct Keyframe {
    state: ChainState,
    digest: u64,
}

impl ChainRun {
    pub fn new(scene: &Scene, setup: &ChainSetup) -> Self {
        let sim = ChainSim::new(&setup.chain, &setup.integrator, &setup.observe);
        let digest = sim.digest();
        ChainRun::with(scene, setup, sim, digest)
    }

    fn with(scene: &Scene, setup: &ChainSetup, sim: ChainSim, digest: u64) -> Self {
        let bca = Bca::of(setup);
        let (lo, hi) = setup.observe.fit_window(setup.chain.grains);
        ChainRun {
            sim,
            setup: setup.clone(),
            t_end: scene.run.t_end.unwrap_or(f64::INFINITY),
            digest,
            bca_window: bca.speed(lo, hi),
            bca,
            keyframe_len: Cell::new(0),
            damped_bca: std::sync::OnceLock::new(),
        }
    }

    pub fn restore(scene: &Scene, setup: &ChainSetup, bytes: &[u8]) -> Result<Self, String> {
        let k: Keyframe =
            postcard::from_bytes(bytes).map_err(|e| format!("not a chain keyframe: {e}"))?;
        k.state
            .check(&setup.chain, &setup.integrator, &setup.observe)
            .map_err(|e| format!("chain keyframe does not fit the scene: {e}"))?;
        let sim = ChainSim::from_state(&setup.chain, &setup.integrator, &setup.observe, &k.state);
        Ok(ChainRun::with(scene, setup, sim, k.digest))
    }

    /// BCA speed over the simulation's fit window (damped chains: the dissipative BCA's
    /// arrivals fitted over the same window).
    pub fn bca_speed(&self) -> Option<f64> {
        match self.damped_bca() {
            Some(d) => d.speed,
            None => self.bca_window,
        }
    }

    /// The damped chain's BCA companion (None: conservative chain).
    fn damped_any(&self) -> Option<&super::chain_damped::DampedBca> {
        self.damped_bca
            .get_or_init(|| super::chain_damped::DampedBca::of(&self.setup, self.t_end))
            .as_ref()
    }

    /// Only where the dissipative BCA applies (sonic vacuum).
    fn damped_bca(&self) -> Option<&super::chain_damped::DampedBca> {
        self.damped_any().filter(|d| d.bca.is_some())
    }
}

/// The BCA speed a chain scene predicts over its fit window (for studies).
pub fn bca_speed(setup: &ChainSetup) -> Option<f64> {
    let (lo, hi) = setup.observe.fit_window(setup.chain.grains);
    Bca::of(setup).speed(lo, hi)
}

impl Simulation for ChainRun {
    /// The frame digest chains the previous one with this step's time, energy and pulse: the
    /// energy sums over every moving grain, so any difference in the state shows at once.
    /// Keyframes carry the full state (and `ChainSim::digest` of all of it).
    fn step(&mut self) -> Frame {
        // The energy from the step's own sweep where it can be (the same bits as `energy()`).
        let energy = self.sim.step_energy();
        let (step, t) = (self.sim.steps(), self.sim.time());
        let (pulse, vmax) = (self.sim.pulse_grain() as u32, self.sim.max_velocity());
        self.digest = mix(
            self.digest,
            &[
                step,
                t.to_bits(),
                energy.to_bits(),
                u64::from(pulse),
                vmax.to_bits(),
            ],
        );
        Frame::Chain(ChainFrame {
            step,
            t,
            energy,
            pulse_grain: pulse,
            max_velocity: vmax,
            digest: self.digest,
        })
    }
    /// The engine's own loop, no frames (so no energy pass per step): the frame digest
    /// chain is not extended (nothing records or shows frames on this path); the state is
    /// the one `step` would reach, pulse tracking included.
    fn advance(&mut self, max: u64) -> u64 {
        let mut k = 0;
        while k < max && !self.finished() {
            match self.sim.steps_left(self.t_end) {
                Some(left) if !self.sim.in_impact() => {
                    let taken = self.sim.advance_steps(left.min(max - k));
                    k += taken;
                    if taken == 0 {
                        break; // time stopped advancing: the guard reports it
                    }
                }
                _ => {
                    self.sim.step();
                    k += 1;
                }
            }
        }
        k
    }
    fn index(&self) -> u64 {
        self.sim.steps()
    }
    fn time(&self) -> f64 {
        self.sim.time()
    }
    /// Fixed-step methods: after exactly round(t_end/dt) steps (at t = n·dt); DOP853 (and
    /// recordings of schema 1, see `IntegratorParams::schema1_frames`) at t ≥ t_end.
    fn finished(&self) -> bool {
        match self.sim.steps_left(self.t_end) {
            Some(left) => left == 0,
            None => self.sim.time() >= self.t_end * (1.0 - 1e-12),
        }
    }
    fn progress(&self) -> Option<(f64, &'static str)> {
        self.t_end
            .is_finite()
            .then(|| (self.sim.time() / self.t_end, "simulated time"))
    }
    fn guard(&self) -> Result<(), Unstable> {
        self.sim.guard().map_err(|e| Unstable(e.to_string()))
    }
    fn keyframe(&self) -> Vec<u8> {
        let k = Keyframe {
            state: self.sim.state(),
            digest: self.digest,
        };
        keyframe_bytes(&k, &self.keyframe_len)
    }
    fn snapshot(&self) -> Snapshot {
        Snapshot {
            index: self.sim.steps(),
            t: self.sim.time(),
            positions: self.sim.positions(),
            velocities: self.sim.velocities(),
            profile: Vec::new(),
            extent: self.setup.chain.grains as f64,
        }
    }
    /// Runs of grains by their fastest one (`ChainSim::decimated`): O(front + points).
    fn view(&self, points: usize) -> Snapshot {
        let (positions, velocities) = self.sim.decimated(points);
        Snapshot {
            index: self.sim.steps(),
            t: self.sim.time(),
            positions,
            velocities,
            profile: Vec::new(),
            extent: self.setup.chain.grains as f64,
        }
    }
    fn live(&self) -> Live {
        // O(active grains) for the energy, O(1) for the rest: nothing walks the history.
        let e = self.sim.energy();
        let e0 = self.sim.initial_energy();
        let bca = self.bca_speed().unwrap_or(f64::NAN);
        let c = self.sim.pulse_speed().unwrap_or(f64::NAN);
        let mut live = vec![
            ("pulse_grain", self.sim.pulse_grain() as f64),
            ("max_velocity", self.sim.max_velocity()),
            ("pulse_speed", c),
            ("bca_speed", bca),
            ("rel_error", ((bca - c) / bca).abs()),
            ("energy", e),
            ("energy_drift", (e - e0) / e0),
            ("dt", self.sim.dt()),
        ];
        if let Some(d) = self.damped_any() {
            live.extend(d.live(&self.sim, e));
        }
        live
    }
    fn summary(&self) -> serde_json::Value {
        let s = self.sim.summary();
        let mut v = serde_json::to_value(&s).expect("summary serialises");
        let bca = self.bca_speed();
        if let Some(o) = v.as_object_mut() {
            o.insert("bca_speed".into(), bca.into());
            let rel = match (bca, s.pulse_speed) {
                (Some(b), Some(c)) => Some(((b - c) / b).abs()),
                _ => None,
            };
            o.insert("rel_error".into(), rel.into());
            o.insert("method".into(), self.setup.integrator.method.name().into());
            o.insert("dt".into(), self.setup.integrator.dt.into());
            // The sampled contact census (`sim::census`; diagnostic, not part of the state, so
            // counted since this simulation was made or restored): Σ over steps of the
            // integrated contacts carrying force, and of those the kernels evaluate (sonic
            // vacuum: in lanes of 8 holding a closed one; else all), estimated.
            if let Some(a) = o.get_mut("active").and_then(|a| a.as_object_mut()) {
                let cs = self.sim.contact_steps();
                a.insert("closed_contact_steps".into(), cs.map(|c| c.0).into());
                a.insert("evaluated_contact_steps".into(), cs.map(|c| c.1).into());
                a.insert("census_every".into(), self.sim.census_every().into());
            }
            if let Some(d) = self.damped_any() {
                o.insert("bca_dissipative".into(), d.summary(&s));
            }
            if let Bca::Column(_) = self.bca {
                let w = self.setup.observe.local_window.max(2);
                let table: Vec<serde_json::Value> = s
                    .local_speeds
                    .iter()
                    .map(|&(center, c)| {
                        let lo = (center - 0.5 * (w - 1) as f64).round() as usize;
                        let b = self.bca.speed(lo, lo + w);
                        serde_json::json!({"grain": center, "speed": c, "bca_speed": b,
                            "rel_error": b.map(|b| ((b - c) / b).abs())})
                    })
                    .collect();
                o.insert("local_speed_table".into(), table.into());
            }
            super::chain_wave::add(&self.setup, &self.sim, o);
        }
        v
    }
    fn steer(&mut self, change: &Steer) -> Result<(), String> {
        Err(format!("{} does not apply to a chain", change.describe()))
    }
    fn grains(&self) -> usize {
        self.setup.chain.grains
    }
}
