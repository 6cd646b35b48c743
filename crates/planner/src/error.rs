//! Errors of the planner crate.

use geometry::GeometryError;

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

/// Why a planner or flight configuration is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A value outside its allowed range.
    #[error("{field} must be {expected}, got {value}")]
    OutOfRange {
        /// The configuration key.
        field: &'static str,
        /// What it must be, in words.
        expected: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// Two values that break a rule between them.
    #[error("{rule}")]
    Inconsistent {
        /// The rule, in words, with the values.
        rule: String,
    },
    /// The sensor configuration is invalid.
    #[error("sensor: {0}")]
    Sensor(#[from] sensor::SensorError),
}

pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field, expected: "finite and positive", value })
    }
}

pub(crate) fn check_non_negative(field: &'static str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field, expected: "finite and non-negative", value })
    }
}
