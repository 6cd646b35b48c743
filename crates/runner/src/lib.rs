//! The batch-experiment runner: TOML experiments, seeded parallel sweeps, CSV, PNG
//! figures and the command line. This crate owns all I/O; the planners know nothing of
//! files.
//!
//! The one idea: an experiment is parsed once into typed values ([`config`], with every
//! name in [`keys`]); each episode has a stable id and its own generator, so the
//! deterministic outputs ([`record`]) are byte-identical whatever the thread count,
//! and any row can be flown again ([`replay`]).

pub mod check;
pub mod comparison;
pub mod config;
pub mod keys;
pub mod output;
pub mod plot;
pub mod record;
pub mod registry;
pub mod replay;
pub mod report;
pub mod resume;
pub mod run;
pub mod scene;
pub mod shard;
pub mod stats;
pub mod sweep;
