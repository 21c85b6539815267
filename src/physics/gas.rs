//! The viscous granular gas between two thermal walls.

pub mod params;
