//! Studies built on runs: parameter sweeps and ensembles (local or on a cluster), and the
//! accuracy-versus-cost comparison of methods.

pub mod accuracy;
pub mod accuracy_dilute;
pub mod accuracy_gas;
pub mod accuracy_wave;
pub mod dilute_report;
pub mod dilute_speed;
pub mod plan;
pub mod slurm;
pub mod svg;
pub mod sweep;
pub mod table;
pub mod thesis;
