//! Measurement front ends: `pipewright profile` (memory and time per pipeline file, steady-state checks) and
//! `pipewright bench` (sweeps of speed against error to a ray-traced reference: table, CSV, Pareto plot) and
//! `pipewright ao-figure` (AO beside the reference, with error maps) and `pipewright tune` (a search of a file's
//! declared ranges for the lowest error on a scene set's train split within a time budget).
//!
//! May use: everything below the front ends (`graph`, `gpu`, `scene`, `output`, `reference`).

mod error;
pub mod error_map;
pub mod figure;
pub mod metrics;
pub mod pareto;
pub mod point;
mod pool;
pub mod profile;
pub mod references;
pub mod report;
pub mod run;
pub mod summary;
pub mod sweep;
pub mod tune;

pub use error::BenchError;
