//! The planners and the flight loop.
//!
//! - [`TangentGraph`]: the known-map planner (the paper's "basic Dubins"): the
//!   shortest tangent-graph path around known circles. It is also the engine every
//!   replan of the online planner calls.
//! - [`OnlinePlanner`]: the paper's dynamic algorithm with its obstacle track,
//!   association window, growing estimates, optional circle fits and memory.
//! - [`Planner`]: the one interface the flight loop drives every planner through
//!   (begin, then per tick an [`Observation`] in and a [`Decision`] out, and the
//!   [`PlanEvent`]s it reports); the built-in planners ([`OnlinePlanner`],
//!   [`KnownPlanner`], [`BugPlanner`], [`GridPlanner`], [`VoPlanner`],
//!   [`DirectPlanner`]) are chosen by [`PlannerChoice`], a kind from outside the crate
//!   by [`PlannerChoice::Custom`] ([`describe::Kind`]).
//! - [`describe`]: what each kind says of itself (name, keys, needs), so that a runner
//!   checks configurations without a special case per planner.
//! - [`Flight`] and [`fly`]: one episode, flown exactly along the planned path by
//!   arc length, with exact swept collision checks, to a [`FlightLog`]. The flight loop
//!   names no planner.
//!
//! This crate knows nothing of files or plots; the runner owns all I/O.
//!
//! The paper's planner past one unknown circle, with its one forward ray:
//!
//! ```
//! use geometry::{DVec2, Pose};
//! use planner::{FlightConfig, OnlineConfig, Outcome, PlannerChoice, Vehicle, fly};
//! use rand::SeedableRng;
//! use sensor::{Obstacle, SensorConfig, World};
//!
//! let world = World::new(vec![Obstacle::circle(DVec2::new(60.0, 1.0), 6.0)?]);
//! let config = FlightConfig {
//!     vehicle: Vehicle { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 },
//!     sensor: SensorConfig::forward(30.0),
//!     sensor_rate: 20.0,
//!     planner: PlannerChoice::Online(OnlineConfig::default()),
//!     max_time: None,
//!     stepping: Default::default(),
//! };
//! let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(120.0, 0.0, 0.0));
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
//! let log = fly(&world, start, goal, config, &mut rng)?;
//! assert_eq!(log.outcome, Outcome::Success);
//! assert!(log.metrics.replans >= 1 && log.metrics.flown_length > 120.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bug;
mod clear_run;
pub mod describe;
mod error;
mod estimator;
mod flight;
mod grid;
mod grid_planner;
mod hybrid_astar;
mod interface;
mod names;
mod occupancy;
mod online;
mod planners;
pub mod predict;
mod safe;
mod tangent_graph;
pub mod velocity;
mod vo;

pub use bug::{BugConfig, BugPlanner};
pub use error::{ConfigError, ConfigField, PlanError};
pub use estimator::{
    CoreKind, Estimate, EstimatorConfig, FIT_MIN_OFFSET, FIT_MIN_SPACING, Fit, Sighting, TrackPoints, estimate,
    with_radius,
};
pub use flight::{
    Flight, FlightLog, FlightSetup, Flown, Metrics, Outcome, PlannedPath, Stepping, Tick, TickDecision, Timing,
    Vehicle, turn_flown,
};
pub use grid_planner::{GridConfig, GridKeys, GridPlanner, KnownGridKeys};
pub use hybrid_astar::{HybridAStar, HybridConfig, MapQueries};
pub use interface::{Begin, Counters, Decision, EventNote, Observation, PlanEvent, Planner, TickNote};
pub use names::{Named, UnknownName};
pub use occupancy::OccupancyGrid;
pub use online::{
    FixedKeys, Memory, ON_HEADING_SIN, ObstacleTrack, OnlineConfig, OnlineKeys, OnlinePlanner, PREDICTION_WINDOW,
    Prediction, VELOCITY_REPLAN,
};
pub use planners::{
    BugKind, DirectKeys, DirectKind, DirectPlanner, FixedKind, FlightConfig, GridKind, KnownGridKind, KnownKeys,
    KnownKind, KnownPlanner, OnlineKind, PlannerChoice, VoKind, fly, fly_observed, fly_planner, reference_path,
};
pub use safe::{KnownFree, SafeKeys, SafeKind, SafePlanner};
pub use velocity::{
    CENTRE_MISFIT, CENTRE_WINDOW, CentreSums, CentreVelocity, FIT_ABSOLUTE, FIT_RELATIVE, MIN_FITS, RATE_MEMORY,
    RATE_MISFIT, RIDGE, RateModel, RateSums, RateWindow, SIGNIFICANCE, STILL, TICK_HITS, TickFit,
    significance_threshold, track_velocity,
};
pub use vo::{CANDIDATES, VoConfig, VoPlanner};

/// serde, for the `impl_named!` macro (the `serde` feature).
#[cfg(feature = "serde")]
#[doc(hidden)]
pub use serde;
pub use tangent_graph::{GUARD_MARGIN, TOUCH_EPS, TangentGraph, avoidance_circles, shrunk_avoidance};
