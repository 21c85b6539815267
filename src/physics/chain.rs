//! The O-ring chain: a mechanical pulse through grains with the double-power contact law.

pub mod params;
