//! Exact plane geometry for a vehicle of bounded turning radius.
//!
//! Everything here is `f64` on glam's [`DVec2`], in metres and radians,
//! headings counter-clockwise from +x. Paths are chains of exact [`Segment`]s (lines
//! and arcs), never polylines, and are sampled by arc length.
//!
//! - [`Pose`], [`Circle`], [`DirectedCircle`], [`Turn`]: the basic types.
//! - [`DirectedCircle::tangent_to`]: the directed tangent segment between two directed
//!   circles of any radii; the one routine behind every CSC path.
//! - [`DubinsPath`]: all six Dubins words and the shortest of them.
//! - [`Segment::distance_to_point`], [`Segment::crossings`]: exact distances and
//!   intersections between pieces of a path and circles, for collision checks.
//! - [`circumcircle`], [`fit_circle`], [`min_enclosing_circle`]: circles from points;
//!   [`convex_hull`].
//!
//! Invalid input (a non-positive radius, a NaN) is a [`GeometryError`], never a NaN in
//! the output or a panic.
//!
//! ```
//! use geometry::{DubinsPath, Pose};
//! let path = DubinsPath::shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(10.0, 5.0, 1.0), 2.0)?;
//! let end = path.pose_at(path.length());
//! assert!(end.position.distance(glam::DVec2::new(10.0, 5.0)) < 1e-9);
//! # Ok::<(), geometry::GeometryError>(())
//! ```

mod angle;
mod dd;
mod dubins;
mod dubins_dd;
mod error;
mod fit;
mod path;
mod pose;
mod segment;
mod tangent;

pub use angle::{ANGLE_SNAP, Turn, angle_of, direction, sweep_angle, sweep_between_angles, wrap_pi};
pub use dubins::{DubinsPath, DubinsWord};
pub use error::GeometryError;
pub use fit::{CircleMoments, circumcircle, convex_hull, fit_circle, min_enclosing_circle};
pub use glam::DVec2;
pub use path::Path;
pub use pose::{Circle, DirectedCircle, Pose};
pub use segment::{Arc, Crossings, LARGE_RADIUS, Line, Segment, flies_straight};
pub use tangent::Tangent;
