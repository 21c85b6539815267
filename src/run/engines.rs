//! Builds the Simulation a scene calls for (chain or gas engine), fresh or from a keyframe.

use super::simulation::Simulation;
use crate::scene::Scene;

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("keyframe does not belong to this scene: {0}")]
    BadKeyframe(String),
    #[error("{0}")]
    Unsupported(String),
}

/// A fresh simulation at t = 0.
pub fn build(scene: &Scene) -> Result<Box<dyn Simulation>, BuildError> {
    Err(BuildError::Unsupported(format!(
        "no engine for {} scenes in this build",
        scene.kind()
    )))
}

/// A simulation restored bit-exactly from a keyframe written by `Simulation::keyframe`.
pub fn restore(scene: &Scene, _state: &[u8]) -> Result<Box<dyn Simulation>, BuildError> {
    Err(BuildError::Unsupported(format!(
        "no engine for {} scenes in this build",
        scene.kind()
    )))
}

/// The binary collision approximation's pulse speed for a chain scene (None for a gas).
pub fn bca_speed(scene: &Scene) -> Option<f64> {
    let _ = scene;
    None
}
