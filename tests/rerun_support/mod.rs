//! Stand-in simulations for the Rerun tests: cheap, deterministic chain and gas "engines" that
//! emit frames and snapshots of the right shape, so the sink is tested without the real ones.
#![allow(dead_code)]

use grainline::run::{
    ChainFrame, Frame, GasEventKind, GasFrame, Live, RunMeta, Simulation, Snapshot, Steer, Unstable,
};

pub struct Fake {
    pub gas: bool,
    pub grains: usize,
    pub steps: u64,
    pub i: u64,
    pub dt: f64,
}

impl Fake {
    pub fn chain(grains: usize, steps: u64) -> Self {
        Fake {
            gas: false,
            grains,
            steps,
            i: 0,
            dt: 1e-3,
        }
    }
    pub fn gas(grains: usize, steps: u64) -> Self {
        Fake {
            gas: true,
            grains,
            steps,
            i: 0,
            dt: 1e-4,
        }
    }
    fn t(&self) -> f64 {
        self.i as f64 * self.dt
    }
    fn pulse(&self) -> f64 {
        (self.t() * 50.0) % self.grains as f64
    }
}

pub fn meta(kind: &str) -> RunMeta {
    RunMeta {
        scene_toml: format!("kind = \"{kind}\"\n"),
        scene_name: format!("fake-{kind}"),
        kind: kind.to_string(),
        seed: 7,
        version: "test".into(),
        every: 1,
        keyframe_every: 1_000_000,
    }
}

impl Simulation for Fake {
    fn step(&mut self) -> Frame {
        self.i += 1;
        let t = self.t();
        if self.gas {
            let e = t * 10.0;
            Frame::Gas(GasFrame {
                event: self.i,
                t,
                kind: GasEventKind::Collision,
                grain: (self.i % self.grains as u64) as u32,
                e_inj_left: 2.0 * e,
                e_abs_left: 0.5 * e,
                e_inj_right: 0.4 * e,
                e_abs_right: 1.2 * e,
                e_dis: 0.7 * e,
                digest: self.i,
            })
        } else {
            Frame::Chain(ChainFrame {
                step: self.i,
                t,
                energy: 0.5 + 1e-9 * (self.i as f64).sin(),
                pulse_grain: self.pulse() as u32,
                max_velocity: 0.8,
                digest: self.i,
            })
        }
    }
    fn index(&self) -> u64 {
        self.i
    }
    fn time(&self) -> f64 {
        self.t()
    }
    fn finished(&self) -> bool {
        self.i >= self.steps
    }
    fn guard(&self) -> Result<(), Unstable> {
        Ok(())
    }
    fn keyframe(&self) -> Vec<u8> {
        self.i.to_le_bytes().to_vec()
    }
    fn snapshot(&self) -> Snapshot {
        let n = self.grains;
        let p = self.pulse();
        let (positions, velocities, profile, extent) = if self.gas {
            let x = (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect();
            let v = (0..n)
                .map(|k| ((k as f64) * 0.7 + self.t()).sin())
                .collect();
            (x, v, vec![3.0, 2.5, 2.0, 1.5], 1.0)
        } else {
            let v: Vec<f64> = (0..n)
                .map(|k| (-(k as f64 - p).powi(2) / 4.0).exp())
                .collect();
            let x = v
                .iter()
                .scan(0.0, |s, v| {
                    *s += v * 1e-3;
                    Some(*s)
                })
                .collect();
            (x, v, Vec::new(), n as f64)
        };
        Snapshot {
            index: self.i,
            t: self.t(),
            positions,
            velocities,
            profile,
            extent,
        }
    }
    fn live(&self) -> Live {
        if self.gas {
            vec![("q_hot", 1.5), ("q_cold", -0.8), ("rho2", 1.1)]
        } else {
            vec![
                ("pulse_grain", self.pulse()),
                ("pulse_speed", 50.0),
                ("energy_drift", 1e-9),
            ]
        }
    }
    fn summary(&self) -> serde_json::Value {
        serde_json::json!({ "steps": self.i, "grains": self.grains })
    }
    fn steer(&mut self, _change: &Steer) -> Result<(), String> {
        Ok(())
    }
    fn grains(&self) -> usize {
        self.grains
    }
}
