//! grainline: a terminal workbench for one-dimensional granular transport.
//! Layers, top to bottom: cli → tui → run → record/replay → study → scene → physics.

pub mod cli;
pub mod physics;
pub mod record;
pub mod replay;
pub mod rerun_sink;
pub mod run;
pub mod scene;
pub mod study;
pub mod tui;
