//! Builds the Simulation a scene calls for (chain or gas engine), fresh or from a keyframe.

use super::chain_run::ChainRun;
use super::gas_run::GasRun;
use super::simulation::Simulation;
use crate::scene::{Scene, System};

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("keyframe does not belong to this scene: {0}")]
    BadKeyframe(String),
    #[error("{0}")]
    Unsupported(String),
}

/// A fresh simulation at t = 0.
pub fn build(scene: &Scene) -> Result<Box<dyn Simulation>, BuildError> {
    match &scene.system {
        System::Gas(g) => Ok(Box::new(GasRun::new(scene, g))),
        System::Chain(c) => Ok(Box::new(ChainRun::new(scene, c))),
    }
}

/// A simulation restored bit-exactly from a keyframe written by `Simulation::keyframe`.
pub fn restore(scene: &Scene, state: &[u8]) -> Result<Box<dyn Simulation>, BuildError> {
    match &scene.system {
        System::Gas(g) => Ok(Box::new(
            GasRun::restore(scene, g, state).map_err(BuildError::BadKeyframe)?,
        )),
        System::Chain(c) => Ok(Box::new(
            ChainRun::restore(scene, c, state).map_err(BuildError::BadKeyframe)?,
        )),
    }
}

/// The binary collision approximation's pulse speed for a chain scene (None for a gas).
pub fn bca_speed(scene: &Scene) -> Option<f64> {
    scene.chain().and_then(super::chain_run::bca_speed)
}
