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
mod names;
mod online;
mod tangent_graph;

pub use error::{ConfigError, ConfigField, PlanError};
pub use estimator::{
    CoreKind, Estimate, EstimatorConfig, FIT_MIN_OFFSET, FIT_MIN_SPACING, Fit, Sighting, TrackPoints, estimate,
    with_radius,
};
pub use flight::{
    Flight, FlightConfig, FlightLog, Flown, Metrics, Outcome, PlannedPath, PlannerChoice, Tick, TickDecision, Timing,
    Vehicle, fly, fly_observed, turn_flown,
};
pub use names::{Named, UnknownName};
pub use online::{
    Decision, GUARD_MARGIN, Memory, ON_HEADING_SIN, ObstacleTrack, OnlineConfig, OnlinePlanner, ReplanEvent,
};

/// serde, for the `impl_named!` macro (the `serde` feature).
#[cfg(feature = "serde")]
#[doc(hidden)]
pub use serde;
pub use tangent_graph::{TOUCH_EPS, TangentGraph, avoidance_circles};
