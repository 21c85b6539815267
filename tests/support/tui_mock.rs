//! A cheap stand-in engine for the TUI tests: step k is at t = k · 1e-3, a chain whose pulse
//! runs at 0.8 grains per unit time over 100 grains (or a gas event at the same times), and
//! the hooks that give the App that engine and an in-memory recording sink per run.
#![allow(dead_code)]

use grainline::run::{
    ChainFrame, Frame, GasEventKind, GasFrame, Live, MemorySink, Simulation, SinkRole, Snapshot,
    Steer, Unstable,
};
use grainline::tui::Hooks;
use std::sync::{Arc, Mutex};

pub struct Mock {
    pub gas: bool,
    pub i: u64,
    pub panic_at: Option<u64>,
}

impl Simulation for Mock {
    fn step(&mut self) -> Frame {
        self.i += 1;
        if self.panic_at == Some(self.i) {
            panic!("mock engine blew up at step {}", self.i);
        }
        let t = self.time();
        if self.gas {
            let e = t;
            Frame::Gas(GasFrame {
                event: self.i,
                t,
                kind: GasEventKind::Collision,
                grain: 0,
                e_inj_left: e,
                e_abs_left: e,
                e_inj_right: e,
                e_abs_right: e,
                e_dis: 0.0,
                digest: self.i,
            })
        } else {
            Frame::Chain(ChainFrame {
                step: self.i,
                t,
                energy: 0.5,
                pulse_grain: (t * 0.8) as u32 % 100,
                max_velocity: 0.6,
                digest: self.i,
            })
        }
    }
    fn index(&self) -> u64 {
        self.i
    }
    fn time(&self) -> f64 {
        self.i as f64 * 1e-3
    }
    fn finished(&self) -> bool {
        false
    }
    fn guard(&self) -> Result<(), Unstable> {
        Ok(())
    }
    fn keyframe(&self) -> Vec<u8> {
        self.i.to_le_bytes().to_vec()
    }
    fn snapshot(&self) -> Snapshot {
        let p = (self.time() * 0.8) as usize % 100;
        let velocities = (0..100).map(|k| if k == p { 0.6 } else { 0.0 }).collect();
        Snapshot {
            index: self.i,
            t: self.time(),
            velocities,
            ..Snapshot::default()
        }
    }
    fn live(&self) -> Live {
        vec![("pulse_speed", 0.81), ("energy", 0.5)]
    }
    fn summary(&self) -> serde_json::Value {
        serde_json::json!({ "steps": self.i })
    }
    fn steer(&mut self, _: &Steer) -> Result<(), String> {
        if self.gas {
            Ok(())
        } else {
            Err("a chain has nothing to steer".into())
        }
    }
    fn grains(&self) -> usize {
        100
    }
}

/// Every recording sink the runs made, in order.
pub type Sinks = Arc<Mutex<Vec<Arc<Mutex<MemorySink>>>>>;

pub fn hooks(gas: bool, panic_at: Option<u64>) -> (Hooks, Sinks) {
    let made: Sinks = Arc::default();
    let m = made.clone();
    let hooks = Hooks {
        build: Box::new(move |_| {
            Ok(Box::new(Mock {
                gas,
                i: 0,
                panic_at,
            }) as Box<dyn Simulation>)
        }),
        sinks: Box::new(move |_| {
            let s = Arc::new(Mutex::new(MemorySink::default()));
            m.lock().unwrap().push(s.clone());
            Ok(vec![(
                Box::new(s) as Box<dyn grainline::run::Sink>,
                SinkRole::Recording,
            )])
        }),
        open_recording: None,
        notices: Default::default(),
        recordings: Default::default(),
    };
    (hooks, made)
}
