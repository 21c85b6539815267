//! The O-ring chain: a mechanical pulse through grains with the double-power contact law.

pub mod bits;
pub mod damped;
pub mod decay;
mod energy;
mod engine;
mod gear_start;
pub mod law;
pub mod load;
pub mod observe;
pub mod params;
mod sim;

pub use sim::{
    ActiveStats, ChainSim, ChainState, ChainSummary, DissipationReport, GUARD_TOLERANCE,
    Instability,
};
