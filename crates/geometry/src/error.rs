//! The one error type of the geometry crate.

use crate::DubinsWord;

/// Why a geometric construction has no answer.
///
/// Every constructor of this crate validates its inputs and answers with one of these
/// instead of a NaN, a negative length or a panic.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A turning or circle radius that is zero, negative, NaN or infinite.
    #[error("radius must be finite and positive, got {radius}")]
    InvalidRadius {
        /// The rejected radius, in metres.
        radius: f64,
    },
    /// A coordinate or heading that is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which input was not finite (`"x"`, `"heading"`, ...).
        what: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The requested Dubins word has no path between the two poses at this radius.
    #[error("no {word} path exists between these poses at this turning radius")]
    WordInfeasible {
        /// The requested word.
        word: DubinsWord,
    },
    /// Two or more of the points given to a circle fit coincide.
    #[error("points coincide: no unique circle through them")]
    DuplicatePoints,
    /// The points given to a circle fit lie on one line.
    #[error("points are collinear: no finite circle through them")]
    CollinearPoints,
    /// A circle fit was given fewer points than it needs.
    #[error("a circle fit needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// How many points the fit needs.
        needed: usize,
        /// How many it got.
        got: usize,
    },
    /// The inputs are finite but their magnitudes are so far apart (or so large)
    /// that the answer is beyond `f64`: it would overflow, or come out shorter than
    /// the straight-line distance.
    #[error("coordinates and radius too large or too far apart in magnitude: the path is not representable in f64")]
    NotRepresentable,
}

/// Checks that a radius is finite and positive.
pub(crate) fn check_radius(radius: f64) -> Result<(), GeometryError> {
    if radius.is_finite() && radius > 0.0 { Ok(()) } else { Err(GeometryError::InvalidRadius { radius }) }
}

/// Checks that a value is finite.
pub(crate) fn check_finite(what: &'static str, value: f64) -> Result<(), GeometryError> {
    if value.is_finite() { Ok(()) } else { Err(GeometryError::NonFinite { what, value }) }
}
