//! What a run emits: one frame per integrator step (chain) or per event (gas), plus the
//! snapshots and live numbers the views draw. Plain data shared by sinks, TUI and replay.

use serde::{Deserialize, Serialize};

/// One chain integrator step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainFrame {
    pub step: u64,
    pub t: f64,
    /// Total energy (kinetic + contact + external potentials).
    pub energy: f64,
    /// The max-velocity grain (0-based).
    pub pulse_grain: u32,
    pub max_velocity: f64,
    /// 64-bit digest of the full state after this step.
    pub digest: u64,
}

/// What happened in one gas event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum GasEventKind {
    Collision = 0,
    WallLeft = 1,
    WallRight = 2,
    /// One time step of the soft engine.
    Step = 3,
}

/// One gas event with the cumulative energy ledger after it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GasFrame {
    pub event: u64,
    pub t: f64,
    pub kind: GasEventKind,
    /// Left grain of a collision, or the grain at a wall (0-based); 0 for soft steps.
    pub grain: u32,
    pub e_inj_left: f64,
    pub e_abs_left: f64,
    pub e_inj_right: f64,
    pub e_abs_right: f64,
    pub e_dis: f64,
    pub digest: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Frame {
    Chain(ChainFrame),
    Gas(GasFrame),
}

impl Frame {
    /// Step or event index (1-based: the count after this frame).
    pub fn index(&self) -> u64 {
        match self {
            Frame::Chain(f) => f.step,
            Frame::Gas(f) => f.event,
        }
    }
    pub fn time(&self) -> f64 {
        match self {
            Frame::Chain(f) => f.t,
            Frame::Gas(f) => f.t,
        }
    }
    pub fn digest(&self) -> u64 {
        match self {
            Frame::Chain(f) => f.digest,
            Frame::Gas(f) => f.digest,
        }
    }
}

/// A picture of the whole system for displays (chain strip, gas segment, profile bars).
/// Views get it decimated to at most [`VIEW_POINTS`] grains (`Simulation::view`): a chain's
/// entry k then stands for its run of grains [k·N/m, (k+1)·N/m) (N = `extent`, m entries)
/// by the fastest of them; a gas's entries are every (N/m)-th grain.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub index: u64,
    pub t: f64,
    /// Chain: displacement of each grain; gas: position on [0, L].
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    /// Gas: temperature profile T = ⟨v²⟩ per bin (time-averaged); chain: empty.
    pub profile: Vec<f64>,
    /// Gas: segment length; chain: number of grains.
    pub extent: f64,
}

/// Most grains (and profile bins) a view's snapshot holds: more than a terminal has
/// columns, few enough to copy 30 times a second whatever the size of the system.
pub const VIEW_POINTS: usize = 512;

impl Snapshot {
    /// At most `points` entries: grains in runs, each given by its fastest grain (position
    /// and velocity of that grain), a profile in bins merged by their mean. Whole snapshots
    /// of a smaller system come back unchanged.
    pub fn decimated(mut self, points: usize) -> Snapshot {
        let points = points.max(1);
        let n = self.velocities.len().min(self.positions.len());
        if n > points {
            let (mut pos, mut vel) = (Vec::with_capacity(points), Vec::with_capacity(points));
            for k in 0..points {
                let (a, b) = (k * n / points, (k + 1) * n / points);
                let best = (a..b)
                    .max_by(|&i, &j| {
                        self.velocities[i]
                            .abs()
                            .total_cmp(&self.velocities[j].abs())
                    })
                    .unwrap_or(a);
                pos.push(self.positions[best]);
                vel.push(self.velocities[best]);
            }
            (self.positions, self.velocities) = (pos, vel);
        }
        let bins = self.profile.len();
        if bins > points {
            self.profile = (0..points)
                .map(|k| {
                    let (a, b) = (k * bins / points, (k + 1) * bins / points);
                    self.profile[a..b].iter().sum::<f64>() / (b - a) as f64
                })
                .collect();
        }
        self
    }
}

/// Live numbers a view shows next to its plots, by name (ordered).
pub type Live = Vec<(&'static str, f64)>;

/// Chains a frame digest: a word-at-a-time multiply–xorshift hash of the previous digest and
/// this frame's words (a few cycles a word: it runs on every step or event).
pub fn chain_digest(mut h: u64, words: &[u64]) -> u64 {
    for &w in words {
        h = (h ^ w).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        h ^= h >> 29;
    }
    h
}
