//! grainline: a terminal workbench for one-dimensional granular transport.
//! Layers, top to bottom: cli → tui → run → record/replay → study → scene → physics.

pub mod physics;
pub mod scene;
pub mod cli;
pub mod run;
pub mod tui;
