//! The gas engine as a `Simulation`: one frame per event with the cumulative energy ledger
//! and a chained digest (see `GasRun::step`).

use super::frame::{Frame, GasEventKind, GasFrame, Live, Snapshot};
use super::simulation::{Simulation, Steer, Unstable, keyframe_bytes};
use crate::physics::gas::{EventKind, GasSim, GasState};
use crate::scene::{GasSetup, Scene};
use std::cell::Cell;

pub struct GasRun {
    pub sim: GasSim,
    setup: GasSetup,
    t_end: Option<f64>,
    collisions: Option<u64>,
    digest: u64,
    idle: bool,
    keyframe_len: Cell<usize>,
}

use super::frame::chain_digest as mix;

/// What a keyframe holds: the engine state and the running frame digest.
#[derive(serde::Serialize, serde::Deserialize)]
struct Keyframe {
    state: GasState,
    digest: u64,
}

impl GasRun {
    pub fn new(scene: &Scene, setup: &GasSetup) -> Self {
        let sim = GasSim::new(&setup.gas, &setup.observe, scene.run.seed, scene.run.t_end);
        let digest = sim.digest();
        GasRun {
            sim,
            setup: setup.clone(),
            t_end: scene.run.t_end,
            collisions: scene.run.collisions,
            digest,
            idle: false,
            keyframe_len: Cell::new(0),
        }
    }

    pub fn restore(scene: &Scene, setup: &GasSetup, bytes: &[u8]) -> Result<Self, String> {
        let k: Keyframe =
            postcard::from_bytes(bytes).map_err(|e| format!("not a gas keyframe: {e}"))?;
        k.state
            .check(&setup.gas, &setup.observe)
            .map_err(|e| format!("gas keyframe does not fit the scene: {e}"))?;
        let sim = GasSim::from_state(&setup.gas, &setup.observe, &k.state);
        Ok(GasRun {
            sim,
            setup: setup.clone(),
            t_end: scene.run.t_end,
            collisions: scene.run.collisions,
            digest: k.digest,
            idle: false,
            keyframe_len: Cell::new(0),
        })
    }
}

impl Simulation for GasRun {
    /// Each frame's digest chains the previous one with this event's kind, grain, time and
    /// cumulative energies: the event times depend on every position and velocity, so any
    /// difference in the trajectory changes every later digest. Keyframes carry the full state.
    fn step(&mut self) -> Frame {
        let ev = self.sim.step_before(self.t_end.unwrap_or(f64::INFINITY));
        let (kind, grain) = match ev.kind {
            EventKind::Collision { left } => (GasEventKind::Collision, left as u32),
            EventKind::WallLeft => (GasEventKind::WallLeft, 0),
            EventKind::WallRight => (GasEventKind::WallRight, self.setup.gas.grains as u32 - 1),
            EventKind::Step => (GasEventKind::Step, 0),
            EventKind::Idle => {
                self.idle = true;
                (GasEventKind::Step, 0)
            }
        };
        let a = self.sim.accounts();
        let event = self.sim.events();
        self.digest = mix(
            self.digest,
            &[
                event,
                kind as u64,
                u64::from(grain),
                ev.time.to_bits(),
                a[0].to_bits(),
                a[1].to_bits(),
                a[2].to_bits(),
                a[3].to_bits(),
                a[4].to_bits(),
            ],
        );
        Frame::Gas(GasFrame {
            event,
            t: ev.time,
            kind,
            grain,
            e_inj_left: a[0],
            e_abs_left: a[1],
            e_inj_right: a[2],
            e_abs_right: a[3],
            e_dis: a[4],
            digest: self.digest,
        })
    }
    /// The engine's own loop, no frames: the frame digest chain is not extended (nothing
    /// records or shows frames on this path), the state is the one `step` would reach.
    fn advance(&mut self, max: u64) -> u64 {
        let (k, idle) = self.sim.advance(
            max,
            self.t_end.unwrap_or(f64::INFINITY),
            self.collisions.unwrap_or(u64::MAX),
        );
        self.idle |= idle;
        k
    }
    fn index(&self) -> u64 {
        self.sim.events()
    }
    fn time(&self) -> f64 {
        self.sim.time()
    }
    fn finished(&self) -> bool {
        self.idle
            || self.t_end.is_some_and(|t| self.sim.reached(t))
            || self.collisions.is_some_and(|c| self.sim.collisions() >= c)
    }
    /// With both stop conditions set, the one nearer to stopping the run (it stops at
    /// whichever comes first: a collision count that t_end cuts short is not at 50 % when
    /// the run ends).
    fn progress(&self) -> Option<(f64, &'static str)> {
        let by_count = self
            .collisions
            .map(|c| (self.sim.collisions() as f64 / c as f64, "collisions"));
        let by_time = self.t_end.map(|t| (self.sim.time() / t, "simulated time"));
        match (by_count, by_time) {
            (Some(c), Some(t)) => Some(if t.0 > c.0 { t } else { c }),
            (c, t) => c.or(t),
        }
    }
    fn guard(&self) -> Result<(), Unstable> {
        let a = self.sim.accounts();
        if a.iter().all(|x| x.is_finite()) && self.sim.time().is_finite() {
            Ok(())
        } else {
            Err(Unstable(format!(
                "non-finite energy ledger at event {} (t = {})",
                self.sim.events(),
                self.sim.time()
            )))
        }
    }
    fn keyframe(&self) -> Vec<u8> {
        let k = Keyframe {
            state: self.sim.state(),
            digest: self.digest,
        };
        keyframe_bytes(&k, &self.keyframe_len)
    }
    fn snapshot(&self) -> Snapshot {
        let s = self.sim.summary();
        Snapshot {
            index: self.sim.events(),
            t: self.sim.time(),
            positions: self.sim.positions(),
            velocities: self.sim.velocities(),
            profile: s.temperature_profile,
            extent: self.setup.gas.length,
        }
    }
    /// Every (N/points)-th grain and the profile: O(points + bins), no copy of the state.
    fn view(&self, points: usize) -> Snapshot {
        let (positions, velocities) = self.sim.sampled(points);
        let profile = self.sim.summary().temperature_profile;
        Snapshot {
            index: self.sim.events(),
            t: self.sim.time(),
            positions,
            velocities,
            profile,
            extent: self.setup.gas.length,
        }
        .decimated(points)
    }
    fn live(&self) -> Live {
        let s = self.sim.summary();
        let rate = |x: f64| if s.time > 0.0 { x / s.time } else { 0.0 };
        let mut live = vec![
            ("q_hot", s.q_hot),
            ("q_cold", s.q_cold),
            ("dissipation_rate", s.rates.dis),
            ("e_inj_hot", s.e_inj_hot),
            ("e_abs_hot", s.e_abs_hot),
            ("e_inj_cold", s.e_inj_cold),
            ("e_abs_cold", s.e_abs_cold),
            ("e_dis", s.e_dis),
            ("e_kin", s.e_kin),
            ("rho2", s.rho2.last().map_or(0.0, |r| r.1)),
            ("collisions", s.collisions as f64),
            ("collision_rate", rate(s.collisions as f64)),
            ("balance_error", s.balance_error),
            ("t_hot", s.t_hot),
            ("t_cold", s.t_cold),
        ];
        if let Some(r) = s.diluteness {
            live.push(("diluteness", r));
        }
        live
    }
    fn summary(&self) -> serde_json::Value {
        let s = self.sim.summary();
        let warn = super::dilute_check::warning(&self.setup.gas, s.diluteness);
        let mut v = serde_json::to_value(s).expect("summary serialises");
        if let Some(o) = v.as_object_mut() {
            o.insert("grains".into(), self.setup.gas.grains.into());
            o.insert("events".into(), self.sim.events().into());
            if let Some(w) = warn {
                o.insert("diluteness_warning".into(), w.into());
            }
        }
        v
    }
    fn steer(&mut self, change: &Steer) -> Result<(), String> {
        match *change {
            Steer::WallTemperatures { t_left, t_right } => {
                if self.setup.gas.walls.is_none() {
                    return Err("this scene has hard walls (no effects.walls table)".into());
                }
                if !(t_left > 0.0 && t_right > 0.0 && t_left.is_finite() && t_right.is_finite()) {
                    return Err("wall temperatures must be > 0".into());
                }
                self.sim.set_wall_temperatures(t_left, t_right);
                Ok(())
            }
            Steer::Gamma(g) => {
                let Some(d) = self.setup.gas.dissipation else {
                    return Err("this scene is elastic (no effects.dissipation table)".into());
                };
                if !(g > 0.0 && g < d.model.gamma_limit()) {
                    return Err(format!(
                        "γ must be in (0, {:.5}) for {}",
                        d.model.gamma_limit(),
                        d.model.name()
                    ));
                }
                self.sim.set_gamma(g);
                Ok(())
            }
        }
    }
    fn grains(&self) -> usize {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{self, System};

    #[test]
    fn keyframes_are_the_bytes_postcard_writes_and_restore_the_run() {
        let sets = ["gas.grains=200".to_string(), "run.t_end=50".to_string()];
        let scene = scene::load("gas-m-3-6", &sets).expect("preset loads").scene;
        let System::Gas(setup) = &scene.system else {
            panic!("a gas preset")
        };
        let mut run = GasRun::new(&scene, setup);
        for n in [0, 1, 5000] {
            for _ in 0..n {
                run.step();
            }
            // Twice: the second reuses the first one's buffer size.
            for _ in 0..2 {
                let plain = postcard::to_allocvec(&Keyframe {
                    state: run.sim.state(),
                    digest: run.digest,
                })
                .unwrap();
                assert_eq!(run.keyframe(), plain, "after {} events", run.index());
            }
        }
        let mut back = GasRun::restore(&scene, setup, &run.keyframe()).unwrap();
        for _ in 0..100 {
            assert_eq!(back.step(), run.step());
        }
    }
}
