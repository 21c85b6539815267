//! The typed scene: what a validated scene file says, with every default filled in.

use crate::physics::chain::params::{ChainObserve, ChainParams, IntegratorParams};
use crate::physics::gas::params::{GasObserve, GasParams};
use serde::Serialize;

/// A fully resolved, validated scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scene {
    pub name: String,
    pub description: String,
    pub system: System,
    pub run: RunSettings,
    pub record: RecordSettings,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum System {
    Chain(ChainSetup),
    Gas(GasSetup),
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainSetup {
    pub chain: ChainParams,
    pub integrator: IntegratorParams,
    pub observe: ChainObserve,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GasSetup {
    pub gas: GasParams,
    pub observe: GasObserve,
}

/// When to stop and which random stream to use.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSettings {
    /// Simulated time to stop at.
    pub t_end: Option<f64>,
    /// Gas only: stop after this many collisions.
    pub collisions: Option<u64>,
    pub seed: u64,
    /// Run even when the estimate is beyond `budget::MAX_WORK` steps or events.
    pub allow_long: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordSettings {
    /// Record every k-th step or event.
    pub every: u64,
    /// Full-state keyframe every this many steps or events.
    pub keyframe_every: u64,
}

impl Scene {
    pub fn kind(&self) -> &'static str {
        match self.system {
            System::Chain(_) => "chain",
            System::Gas(_) => "gas",
        }
    }
    pub fn chain(&self) -> Option<&ChainSetup> {
        match &self.system {
            System::Chain(c) => Some(c),
            System::Gas(_) => None,
        }
    }
    pub fn gas(&self) -> Option<&GasSetup> {
        match &self.system {
            System::Gas(g) => Some(g),
            System::Chain(_) => None,
        }
    }
}
