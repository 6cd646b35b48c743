//! Errors of the sensor crate.

/// Why an obstacle, a sensor or a random field could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SensorError {
    /// A size, radius, range or similar that must be finite and positive is not.
    #[error("{what} must be finite and positive, got {value}")]
    NotPositive {
        /// Which quantity.
        what: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value that must be finite is not.
    #[error("{what} must be finite, got {value}")]
    NotFinite {
        /// Which quantity.
        what: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value outside its allowed range.
    #[error("{what} must be in {range}, got {value}")]
    OutOfRange {
        /// Which quantity.
        what: &'static str,
        /// The allowed range, written out.
        range: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A polygon that is not a simple polygon with non-zero area.
    #[error("invalid polygon: {reason}")]
    InvalidPolygon {
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A random field whose obstacles could not all be placed.
    #[error(
        "could not place obstacle {index} of {requested} after {attempts} attempts \
         (region too small, keep-outs or gap too large for this many obstacles)"
    )]
    CannotPlace {
        /// Index of the obstacle that found no place (0-based).
        index: usize,
        /// How many obstacles the field asked for.
        requested: usize,
        /// Attempts spent on it.
        attempts: usize,
    },
    /// A region whose max corner is below its min corner.
    #[error("a region's max corner must not be below its min corner")]
    InvalidRegion,
    /// Motions given for a different number of obstacles.
    #[error("{motions} motions for {obstacles} obstacles")]
    MotionCount {
        /// Obstacles.
        obstacles: usize,
        /// Motions.
        motions: usize,
    },
    /// A request larger than this crate accepts, refused before any work.
    #[error("{what} is {value}, above the limit of {limit}")]
    TooLarge {
        /// Which quantity.
        what: &'static str,
        /// The requested value.
        value: usize,
        /// The largest accepted value.
        limit: usize,
    },
}

pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, SensorError> {
    if value.is_finite() && value > 0.0 { Ok(value) } else { Err(SensorError::NotPositive { what, value }) }
}

pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64, SensorError> {
    if value.is_finite() { Ok(value) } else { Err(SensorError::NotFinite { what, value }) }
}
