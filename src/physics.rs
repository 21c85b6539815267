//! The physics core: models, integrators and the binary collision approximation.
//! No I/O, no UI, no logging: stepping cannot fail, results are plain data.

pub mod bca;
pub mod chain;
pub mod gas;
pub mod integrate;
pub mod wave;
