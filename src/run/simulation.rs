//! The one interface the controller, recordings, TUI and replay drive: a steppable
//! simulation built from a scene. Chain and gas engines are adapted to it in `run/engines`.

use super::frame::{Frame, Live, Snapshot};

/// A parameter changed while running (from the TUI or a replayed recording).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Steer {
    /// Gas: new wall temperatures.
    WallTemperatures { t_left: f64, t_right: f64 },
    /// Gas: new damping γ.
    Gamma(f64),
}

impl Steer {
    pub fn describe(&self) -> String {
        match self {
            Steer::WallTemperatures { t_left, t_right } => {
                format!("walls T_left = {t_left}, T_right = {t_right}")
            }
            Steer::Gamma(g) => format!("γ = {g}"),
        }
    }
}

/// An integration that went wrong (non-finite values or an energy jump).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct Unstable(pub String);

pub trait Simulation: Send {
    /// Advance one step (chain) or one event (gas) and describe it.
    fn step(&mut self) -> Frame;
    fn index(&self) -> u64;
    fn time(&self) -> f64;
    /// Up to `max` steps when nobody looks at frames (no sink, no view): the same trajectory
    /// as `max` calls of `step`, stopping once `finished`. Returns the steps taken. Engines
    /// with a cheaper frameless loop override it.
    fn advance(&mut self, max: u64) -> u64 {
        let mut k = 0;
        while k < max && !self.finished() {
            self.step();
            k += 1;
        }
        k
    }
    /// Up to `max` steps, each frame pushed onto `out`, stopping once `finished`: the same
    /// frames as `max` calls of `step`, in one call into the engine (the recording path
    /// takes steps in runs of up to 64; this default is monomorphised per engine, so `step`
    /// inlines into its loop). Returns the steps taken.
    fn step_frames(&mut self, max: u64, out: &mut Vec<Frame>) -> u64 {
        let mut k = 0;
        while k < max {
            out.push(self.step());
            k += 1;
            if self.finished() {
                break;
            }
        }
        k
    }
    /// Has the scene's stop condition (t_end, collisions) been reached?
    fn finished(&self) -> bool;
    /// How far the run is towards its stop condition (0..1), and of what ("simulated
    /// time", "collisions"); None when it has none.
    fn progress(&self) -> Option<(f64, &'static str)> {
        None
    }
    /// Cheap stability check (finiteness, energy jump), called at a cadence.
    fn guard(&self) -> Result<(), Unstable>;
    /// The full state, serialised: enough to restart bit-exactly.
    fn keyframe(&self) -> Vec<u8>;
    fn snapshot(&self) -> Snapshot;
    /// The snapshot a live view draws: at most `points` grains (see [`Snapshot`]). Engines
    /// of big systems override it to build just that, never a copy of the whole state.
    fn view(&self, points: usize) -> Snapshot {
        self.snapshot().decimated(points)
    }
    fn live(&self) -> Live;
    /// Final (or running) results as the JSON object of `grainline run --json`.
    fn summary(&self) -> serde_json::Value;
    fn steer(&mut self, change: &Steer) -> Result<(), String>;
    /// Work per step in grain-steps (chain: grains; gas: 1), for throughput figures.
    fn grains(&self) -> usize;
}

/// A keyframe's bytes (postcard), written into a buffer sized like the last one so a big
/// state is not copied again and again as the buffer grows.
pub fn keyframe_bytes<T: serde::Serialize>(k: &T, last_len: &std::cell::Cell<usize>) -> Vec<u8> {
    let out = postcard::serialize_with_flavor(k, Bytes(Vec::with_capacity(last_len.get())))
        .expect("a state serialises into a growing buffer");
    last_len.set(out.len());
    out
}

/// postcard's output into a `Vec`, copying the short pieces (varints) byte by byte instead
/// of through a `memcpy` call each: the same bytes as `postcard::to_allocvec`.
struct Bytes(Vec<u8>);

impl postcard::ser_flavors::Flavor for Bytes {
    type Output = Vec<u8>;
    #[inline]
    fn try_extend(&mut self, data: &[u8]) -> postcard::Result<()> {
        if data.len() <= 16 {
            for &b in data {
                self.0.push(b);
            }
        } else {
            self.0.extend_from_slice(data);
        }
        Ok(())
    }
    #[inline]
    fn try_push(&mut self, data: u8) -> postcard::Result<()> {
        self.0.push(data);
        Ok(())
    }
    fn finalize(self) -> postcard::Result<Vec<u8>> {
        Ok(self.0)
    }
}
