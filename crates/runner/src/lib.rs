//! The batch-experiment runner: TOML experiments, seeded parallel sweeps, CSV, PNG
//! figures and the command line. This crate owns all I/O; the planners know nothing of
//! files.

pub mod check;
pub mod config;
pub mod output;
pub mod plot;
pub mod report;
pub mod resume;
pub mod scene;
pub mod stats;
pub mod sweep;
