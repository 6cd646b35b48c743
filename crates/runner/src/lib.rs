//! The batch-experiment runner: TOML experiments, seeded parallel sweeps, CSV, PNG
//! figures and the command line. This crate owns all I/O; the planners know nothing of
//! files.
//!
//! The one idea: an experiment is parsed once into typed values ([`config`], the sweep
//! keys and metrics in [`keys`], the planner kinds in [`registry`]); each episode has a stable id and its own generator, so the
//! deterministic outputs ([`record`]) are byte-identical whatever the thread count,
//! and any row can be flown again ([`replay`]).
//!
//! An experiment from its text, every episode flown, as `runner FILE` does (without
//! writing the files; [`run::run`] does the whole run into a folder):
//!
//! ```
//! use std::path::Path;
//! use runner::config::Experiment;
//!
//! let text = r#"
//! name = "doc"
//! seeds = { count = 3 }
//!
//! [scene]
//! start = [0.0, 0.0, 0.0]
//! goal = [80.0, 0.0, 0.0]
//!
//! [[scene.obstacles]]
//! shape = "circle"
//! center = [40.0, 1.0]
//! radius = 5.0
//!
//! [[planners]]
//! kind = "online"
//!
//! [[planners]]
//! kind = "bug"
//! rays = 15
//! field_of_view = 2.0
//! "#;
//! let experiment = Experiment::parse(Path::new("doc.toml"), text)?;
//! assert_eq!(experiment.episode_count(), 6);
//! for id in runner::sweep::episodes(&experiment) {
//!     let row = runner::sweep::run_episode(&experiment, id)?.record;
//!     assert_eq!(row.outcome, planner::Outcome::Success, "{} seed {}", row.planner, row.seed);
//! }
//! // A key of another kind is refused, naming its line.
//! let e = Experiment::parse(Path::new("doc.toml"), &text.replace("rays = 15", "growth = 2.0")).unwrap_err();
//! assert_eq!((e.line, e.field.as_deref()), (Some(19), Some("planners[1].growth")));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod arena;
pub mod check;
pub mod comparison;
pub mod config;
pub mod figures;
pub mod html;
pub mod keys;
pub mod maps;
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
