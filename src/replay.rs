//! Replaying a recording: frames in order (from `record::Recording`), seeking to any step
//! (nearest keyframe + deterministic re-simulation forward) and `verify` (re-simulate and
//! compare every recorded frame bit for bit).

pub mod seek;
pub mod track;
pub mod verify;

pub use crate::record::{Recording, SteerEntry};
pub use seek::{seek, seek_with, steers_after};
pub use track::{TrackPoint, track};
pub use verify::{Mismatch, VerifyOptions, VerifyReport, verify, verify_with};

use crate::run::Simulation;
use crate::scene::Scene;

/// How replay builds simulations: the real engines, or a stand-in in tests.
pub trait Engine: Sync {
    fn build(&self, scene: &Scene) -> Result<Box<dyn Simulation>, String>;
    fn restore(&self, scene: &Scene, state: &[u8]) -> Result<Box<dyn Simulation>, String>;
}

/// The chain and gas engines of `run::engines`.
pub struct Engines;

impl Engine for Engines {
    fn build(&self, scene: &Scene) -> Result<Box<dyn Simulation>, String> {
        crate::run::engines::build(scene).map_err(|e| e.to_string())
    }
    fn restore(&self, scene: &Scene, state: &[u8]) -> Result<Box<dyn Simulation>, String> {
        crate::run::engines::restore(scene, state).map_err(|e| e.to_string())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    #[error("cannot rebuild the recorded run: {0}")]
    Engine(String),
    #[error("step {step} is outside the recording (it holds steps 0..={last})")]
    OutOfRange { step: u64, last: u64 },
    #[error("the re-simulation disagrees with the recording: {0}")]
    Diverged(String),
}
