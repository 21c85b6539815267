//! A small deterministic stand-in engine (damped oscillators with a seeded xorshift kick)
//! implementing the whole `Simulation` trait, keyframe/restore included, so recording,
//! verify and seek can be tested without the physics engines.
#![allow(dead_code)]

use grainline::record::{McapSink, Recording};
use grainline::replay::Engine;
use grainline::run::{
    ChainFrame, Frame, GasEventKind, GasFrame, Live, RunMeta, Simulation, Snapshot, Steer, Unstable,
};
use grainline::scene::{self, Scene};
use std::path::Path;

#[derive(Clone, Debug, PartialEq)]
pub struct Mock {
    gas: bool,
    x: Vec<f64>,
    v: Vec<f64>,
    rng: u64,
    i: u64,
    t: f64,
    gamma: f64,
    e_dis: f64,
    end: u64,
}

const DT: f64 = 1e-2;

impl Mock {
    pub fn new(gas: bool, seed: u64, end: u64) -> Self {
        let mut m = Mock {
            gas,
            x: vec![0.0; 8],
            v: vec![0.0; 8],
            rng: seed | 1,
            i: 0,
            t: 0.0,
            gamma: 0.01,
            e_dis: 0.0,
            end,
        };
        for j in 0..8 {
            m.x[j] = m.next_f64() - 0.5;
        }
        m
    }
    fn next_f64(&mut self) -> f64 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        (self.rng >> 11) as f64 / (1u64 << 53) as f64
    }
    fn energy(&self) -> f64 {
        self.x
            .iter()
            .zip(&self.v)
            .map(|(x, v)| 0.5 * (x * x + v * v))
            .sum()
    }
    fn digest(&self) -> u64 {
        let mut h: u64 = 0xcbf29ce484222325;
        for w in self
            .x
            .iter()
            .chain(&self.v)
            .map(|f| f.to_bits())
            .chain([self.rng, self.i])
        {
            h = (h ^ w).wrapping_mul(0x100000001b3);
        }
        h
    }
    pub fn restore(state: &[u8]) -> Result<Self, String> {
        let words: Vec<u64> = state
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        if words.len() != 23 || state.len() != 23 * 8 {
            return Err(format!("mock keyframe has {} bytes", state.len()));
        }
        let f = |k: usize| f64::from_bits(words[k]);
        Ok(Mock {
            gas: words[0] == 1,
            x: (0..8).map(|j| f(1 + j)).collect(),
            v: (0..8).map(|j| f(9 + j)).collect(),
            rng: words[17],
            i: words[18],
            t: f(19),
            gamma: f(20),
            e_dis: f(21),
            end: words[22],
        })
    }
}

impl Simulation for Mock {
    fn step(&mut self) -> Frame {
        let kick = self.next_f64() - 0.5;
        for j in 0..8 {
            let a = -self.x[j] - self.gamma * self.v[j] + if j == 0 { kick } else { 0.0 };
            self.e_dis += self.gamma * self.v[j] * self.v[j] * DT;
            self.v[j] += a * DT;
            self.x[j] += self.v[j] * DT;
        }
        self.i += 1;
        self.t += DT;
        let (grain, vmax) = self.v.iter().enumerate().fold((0, 0.0f64), |b, (j, v)| {
            if v.abs() > b.1 { (j, v.abs()) } else { b }
        });
        if self.gas {
            Frame::Gas(GasFrame {
                event: self.i,
                t: self.t,
                kind: [
                    GasEventKind::Collision,
                    GasEventKind::WallLeft,
                    GasEventKind::WallRight,
                ][self.i as usize % 3],
                grain: grain as u32,
                e_inj_left: self.x[1],
                e_abs_left: self.x[2],
                e_inj_right: self.v[1],
                e_abs_right: self.v[2],
                e_dis: self.e_dis,
                digest: self.digest(),
            })
        } else {
            Frame::Chain(ChainFrame {
                step: self.i,
                t: self.t,
                energy: self.energy(),
                pulse_grain: grain as u32,
                max_velocity: vmax,
                digest: self.digest(),
            })
        }
    }
    fn index(&self) -> u64 {
        self.i
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn finished(&self) -> bool {
        self.i >= self.end
    }
    fn guard(&self) -> Result<(), Unstable> {
        Ok(())
    }
    fn keyframe(&self) -> Vec<u8> {
        let mut w = vec![self.gas as u64];
        w.extend(self.x.iter().chain(&self.v).map(|f| f.to_bits()));
        w.extend([
            self.rng,
            self.i,
            self.t.to_bits(),
            self.gamma.to_bits(),
            self.e_dis.to_bits(),
            self.end,
        ]);
        w.iter().flat_map(|w| w.to_le_bytes()).collect()
    }
    fn snapshot(&self) -> Snapshot {
        Snapshot {
            index: self.i,
            t: self.t,
            positions: self.x.clone(),
            velocities: self.v.clone(),
            profile: vec![],
            extent: 8.0,
        }
    }
    fn live(&self) -> Live {
        vec![("energy", self.energy())]
    }
    fn summary(&self) -> serde_json::Value {
        serde_json::json!({"steps": self.i, "energy": self.energy()})
    }
    fn steer(&mut self, change: &Steer) -> Result<(), String> {
        match change {
            Steer::Gamma(g) => self.gamma = *g,
            Steer::WallTemperatures { t_left, .. } => self.gamma = *t_left * 1e-3,
        }
        Ok(())
    }
    fn grains(&self) -> usize {
        8
    }
}

/// Mock engines keyed by the scene's kind and seed; `steps` = where the run finishes.
pub struct MockEngine {
    pub steps: u64,
}

impl Engine for MockEngine {
    fn build(&self, scene: &Scene) -> Result<Box<dyn Simulation>, String> {
        Ok(Box::new(Mock::new(
            scene.kind() == "gas",
            scene.run.seed,
            self.steps,
        )))
    }
    fn restore(&self, _scene: &Scene, state: &[u8]) -> Result<Box<dyn Simulation>, String> {
        Ok(Box::new(Mock::restore(state)?))
    }
}

/// A run's meta for the built-in `chain` or `gas` preset with record settings.
pub fn meta(kind: &str, every: u64, keyframe_every: u64) -> (Scene, RunMeta) {
    let sets = [
        format!("record.every={every}"),
        format!("record.keyframe_every={keyframe_every}"),
    ];
    let scene = scene::load(kind, &sets).expect("preset loads").scene;
    let meta = RunMeta {
        scene_toml: scene::emit::to_toml(&scene),
        scene_name: scene.name.clone(),
        kind: scene.kind().to_string(),
        seed: scene.run.seed,
        version: env!("CARGO_PKG_VERSION").to_string(),
        every,
        keyframe_every,
    };
    (scene, meta)
}

/// Record a mock run through the real controller into `path`; returns the opened file.
pub fn record(path: &Path, kind: &str, steps: u64, every: u64, keyframe_every: u64) -> Recording {
    use grainline::run::{Controller, SinkRole};
    let (scene, meta) = meta(kind, every, keyframe_every);
    let sim = MockEngine { steps }.build(&scene).unwrap();
    let mut c = Controller::new(sim, meta.clone());
    c.add_sink(
        Box::new(McapSink::create(path, &meta).unwrap()),
        SinkRole::Recording,
    );
    c.run(None, None);
    let rec = Recording::open(path).expect("recording opens");
    independent_read(&rec);
    rec
}

/// Read the file of `rec` with the `mcap` crate (an independent reader: its own parser, its
/// own CRC checks) and insist it finds the same messages on every channel, and the same
/// frames, as ours.
pub fn independent_read(rec: &Recording) {
    use grainline::record::schema;
    let data = std::fs::read(&rec.path).unwrap();
    let mut counts = std::collections::BTreeMap::<String, u64>::new();
    let mut frames = Vec::new();
    for m in mcap::MessageStream::new(&data).expect("the mcap crate reads the file") {
        let m = m.expect("the mcap crate reads every message");
        let topic = m.channel.topic.clone();
        if topic == "/chain/step" || topic == "/gas/event" {
            frames.push(schema::decode_frame(&rec.meta.kind, &m.data).unwrap());
        }
        *counts.entry(topic).or_default() += 1;
    }
    let ours: std::collections::BTreeMap<String, u64> = rec
        .channels
        .iter()
        .filter(|c| c.messages > 0)
        .map(|c| (c.topic.clone(), c.messages))
        .collect();
    assert_eq!(counts, ours, "messages per channel: the mcap crate vs ours");
    let read: Vec<Frame> = rec.frames().map(Result::unwrap).collect();
    assert!(
        read == frames,
        "the frames the mcap crate reads differ from ours"
    );
}

/// Copy a finished recording message by message (read with the `mcap` crate, not ours),
/// letting `edit` change frames; the copy has valid CRCs, so only verify can catch it.
pub fn rewrite(src: &Path, dst: &Path, mut edit: impl FnMut(&mut Frame)) {
    use grainline::record::schema;
    let data = std::fs::read(src).unwrap();
    let mut w =
        mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(dst).unwrap())).unwrap();
    for m in mcap::MessageStream::new(&data).unwrap() {
        let mut m = m.unwrap();
        let topic = m.channel.topic.as_str();
        if topic == "/chain/step" || topic == "/gas/event" {
            let mut f = schema::decode_frame(
                if topic == "/gas/event" {
                    "gas"
                } else {
                    "chain"
                },
                &m.data,
            )
            .unwrap();
            edit(&mut f);
            let mut out = Vec::new();
            match &f {
                Frame::Chain(c) => schema::encode_chain(c, &mut out),
                Frame::Gas(g) => schema::encode_gas(g, &mut out),
            }
            m.data = out.into();
        }
        w.write(&m).unwrap();
    }
    w.finish().unwrap();
}

/// Run the grainline binary with `args` and insist on exit 0 (its stderr in the message).
pub fn grainline_ok<S: AsRef<std::ffi::OsStr>>(
    args: impl IntoIterator<Item = S>,
) -> std::process::Output {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A real gas recording of several chunks of frames, made by the binary.
pub fn gas_recording(path: &Path) {
    let p = path.to_str().unwrap();
    grainline_ok([
        "run",
        "gas-m-3-6",
        "--headless",
        "--json",
        "--set",
        "gas.grains=50",
        "--set",
        "gas.length=50",
        "--set",
        "run.collisions=40000",
        "--set",
        "record.keyframe_every=15000",
        "--record",
        p,
    ]);
}
