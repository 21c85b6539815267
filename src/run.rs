//! Running a scene: the Simulation interface, the controller that steps it on its own
//! thread, frames and the sinks they go to.

pub mod chain_run;
pub mod controller;
pub mod engines;
pub mod frame;
pub mod gas_run;
pub mod simulation;
pub mod sink;

pub use controller::{Command, Controller, SinkRole, Status};
pub use frame::{ChainFrame, Frame, GasEventKind, GasFrame, Live, Snapshot};
pub use simulation::{Simulation, Steer, Unstable};
pub use sink::{EndReason, MemorySink, RunEnd, RunMeta, Sink, SinkError};
