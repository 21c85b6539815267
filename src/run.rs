//! Running a scene: the Simulation interface, the controller that steps it on its own
//! thread, frames and the sinks they go to.

pub mod chain_damped;
pub mod chain_run;
pub mod chain_wave;
pub mod controller;
pub mod dilute_check;
pub mod engines;
pub mod frame;
pub mod gas_run;
pub mod pace;
pub mod phases;
pub mod simulation;
pub mod sink;

pub use controller::{Command, Controller, SinkRole, Status};
pub use frame::{ChainFrame, Frame, GasEventKind, GasFrame, Live, Snapshot, VIEW_POINTS};
pub use simulation::{Simulation, Steer, Unstable};
pub use sink::{EndReason, MemorySink, RunEnd, RunMeta, Sink, SinkError};

/// Process-wide "stop now" (set by the command line's SIGINT / SIGTERM handlers): every
/// controller and study loop polls it, next to its own stop flag.
static INTERRUPT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

pub fn interrupt_flag() -> &'static std::sync::atomic::AtomicBool {
    &INTERRUPT
}

/// Has the process been asked to stop?
#[inline]
pub fn interrupted() -> bool {
    INTERRUPT.load(std::sync::atomic::Ordering::Relaxed)
}
