//! The planners and the flight loop.
//!
//! - [`TangentGraph`]: the known-map planner (the paper's "basic Dubins"): the
//!   shortest tangent-graph path around known circles. It is also the engine every
//!   replan of the online planner calls.
//! - [`OnlinePlanner`]: the paper's dynamic algorithm with its obstacle track,
//!   association window, growing estimates, optional circle fits and memory.
//! - [`Flight`] and [`fly`]: one episode, flown exactly along the planned path by
//!   arc length, with exact swept collision checks, to a [`FlightLog`].
//!
//! This crate knows nothing of files or plots; the runner owns all I/O.

mod error;
mod estimator;
mod flight;
mod grid;
mod online;
mod tangent_graph;

pub use error::{ConfigError, PlanError};
pub use estimator::{CoreKind, Estimate, EstimatorConfig, FIT_MIN_OFFSET, FIT_MIN_SPACING, Fit, estimate, with_radius};
pub use flight::{Flight, FlightConfig, FlightLog, Flown, Metrics, Outcome, PlannerChoice, Vehicle, fly};
pub use online::{Decision, GUARD_MARGIN, Memory, ObstacleTrack, OnlineConfig, OnlinePlanner, ReplanEvent};
pub use tangent_graph::{TOUCH_EPS, TangentGraph, avoidance_circles};
