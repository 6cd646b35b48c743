//! Errors of the planner crate.

use geometry::GeometryError;
use sensor::{SensorConfigError, SensorField};

/// Why no path was planned.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// No collision-free path of the planner's family exists.
    #[error("no collision-free path exists in the tangent-graph family")]
    NoPath,
    /// A pose, radius or circle is invalid.
    #[error("invalid planning input: {0}")]
    Invalid(#[from] GeometryError),
}

/// A field of a flight's configuration ([`crate::FlightConfig`] and what it holds),
/// so that an error can say which value is wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ConfigField {
    /// [`crate::Vehicle::speed`].
    Speed,
    /// [`crate::Vehicle::turn_radius`].
    TurnRadius,
    /// [`crate::Vehicle::body_radius`].
    BodyRadius,
    /// [`crate::FlightConfig::sensor_rate`].
    SensorRate,
    /// [`crate::FlightConfig::max_time`].
    MaxTime,
    /// [`crate::OnlineConfig::safe_distance`].
    SafeDistance,
    /// [`crate::EstimatorConfig::r1`].
    R1,
    /// [`crate::EstimatorConfig::growth`].
    Growth,
    /// [`crate::EstimatorConfig::r_max`].
    RMax,
    /// [`crate::OnlineConfig::track_timeout`].
    TrackTimeout,
    /// The clearance of the online or the known-map planner.
    Clearance,
    /// [`crate::OnlineConfig::track_gate`].
    TrackGate,
    /// A field of the sensor.
    Sensor(SensorField),
    /// The start or goal pose.
    Pose,
    /// A grid's cell size.
    Resolution,
    /// A search's node limit.
    NodeLimit,
    /// The boundary follower's standoff.
    Standoff,
    /// The sensor's fan (a planner that needs more than one ray).
    Rays,
    /// The velocity-obstacle planner's time horizon.
    Horizon,
    /// How long the velocity-obstacle planner remembers an obstacle.
    Remember,
    /// The velocity-obstacle planner's grouping gap.
    Gap,
    /// A planner kind's own parameters (a kind from outside the crate: [`crate::describe::Kind`]).
    Params,
}

impl ConfigField {
    /// The field's name in the configuration (`turn_radius`, `safe_distance`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ConfigField::Speed => "speed",
            ConfigField::TurnRadius => "turn_radius",
            ConfigField::BodyRadius => "body_radius",
            ConfigField::SensorRate => "sensor_rate",
            ConfigField::MaxTime => "max_time",
            ConfigField::SafeDistance => "safe_distance",
            ConfigField::R1 => "r1",
            ConfigField::Growth => "growth",
            ConfigField::RMax => "r_max",
            ConfigField::TrackTimeout => "track_timeout",
            ConfigField::Clearance => "clearance",
            ConfigField::TrackGate => "track_gate",
            ConfigField::Sensor(SensorField::Range) => "sensor_range",
            ConfigField::Sensor(SensorField::Rays) => "rays",
            ConfigField::Sensor(SensorField::FieldOfView) => "field_of_view",
            ConfigField::Sensor(SensorField::Noise) => "noise",
            ConfigField::Sensor(SensorField::Dropout) => "dropout",
            ConfigField::Sensor(SensorField::RangeRateNoise) => "range_rate_noise",
            ConfigField::Sensor(_) => "sensor",
            ConfigField::Pose => "pose",
            ConfigField::Resolution => "resolution",
            ConfigField::NodeLimit => "node_limit",
            ConfigField::Standoff => "standoff",
            ConfigField::Rays => "rays",
            ConfigField::Horizon => "horizon",
            ConfigField::Remember => "remember",
            ConfigField::Gap => "gap",
            ConfigField::Params => "params",
        }
    }
}

impl std::fmt::Display for ConfigField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a planner or flight configuration is invalid. [`ConfigError::field`] says
/// which value to fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A value outside its allowed range.
    #[error("{field} must be {expected}, got {value}")]
    OutOfRange {
        /// The field.
        field: ConfigField,
        /// What it must be, in words.
        expected: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// `safe_distance > sensor_range` (design §3.3: an error, not a clamp).
    #[error("safe_distance ({safe_distance}) must not exceed sensor_range ({sensor_range})")]
    SafeDistanceAboveRange {
        /// `D_safe`, metres.
        safe_distance: f64,
        /// `D_sens`, metres.
        sensor_range: f64,
    },
    /// `r_max < r1`.
    #[error("r_max ({r_max}) must be at least r1 ({r1})")]
    RMaxBelowR1 {
        /// `R_max`, metres.
        r_max: f64,
        /// `R1`, metres.
        r1: f64,
    },
    /// The sensor configuration is invalid.
    #[error("sensor: {0}")]
    Sensor(#[from] SensorConfigError),
    /// The start or goal pose is invalid.
    #[error("start or goal pose: {0}")]
    Pose(PlanError),
    /// A planner kind from outside the crate refused its parameters.
    #[error("{kind}: {message}")]
    Params {
        /// The kind.
        kind: &'static str,
        /// Why, in its words.
        message: String,
    },
    /// The planner could not go on ([`crate::Decision::Fail`], [`crate::Begin::Fail`]):
    /// the flight stopped there, and has no result.
    #[error("the planner failed: {0}")]
    PlannerFailed(String),
}

impl ConfigError {
    /// The field to fix (for a rule between two fields, the one the rule constrains).
    pub fn field(&self) -> ConfigField {
        match self {
            ConfigError::OutOfRange { field, .. } => *field,
            ConfigError::SafeDistanceAboveRange { .. } => ConfigField::SafeDistance,
            ConfigError::RMaxBelowR1 { .. } => ConfigField::RMax,
            ConfigError::Sensor(e) => ConfigField::Sensor(e.field),
            ConfigError::Pose(_) => ConfigField::Pose,
            ConfigError::Params { .. } | ConfigError::PlannerFailed(_) => ConfigField::Params,
        }
    }
}

/// The rule `safe_distance <= sensor_range` (design §3.3: an error, not a clamp).
pub(crate) fn check_safe_distance(safe_distance: f64, sensor_range: f64) -> Result<(), ConfigError> {
    if safe_distance > sensor_range {
        return Err(ConfigError::SafeDistanceAboveRange { safe_distance, sensor_range });
    }
    Ok(())
}

pub(crate) fn check_positive(field: ConfigField, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field, expected: "finite and positive", value })
    }
}

pub(crate) fn check_non_negative(field: ConfigField, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field, expected: "finite and non-negative", value })
    }
}
