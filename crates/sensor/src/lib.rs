//! Obstacle worlds, the forward range sensor, seeded random obstacle fields and exact
//! collision and clearance queries.
//!
//! - [`Obstacle`]: a circle, rotated rectangle, convex polygon or simple non-convex
//!   polygon (L and U shapes), held both as an exact [`Footprint`] and as a parry2d
//!   shape, with its minimum enclosing circle.
//! - [`World`]: the obstacles under a parry2d BVH. Point containment and clearance,
//!   the first hit of a ray, and swept checks along lines and arcs, all exact: the
//!   swept checks compute segment-to-edge and arc-to-edge distances in closed form,
//!   they never sample.
//! - [`Motion`]: an obstacle static, moving at a constant velocity or bouncing in a
//!   region; a [`World`] of moving obstacles answers queries at a time, and
//!   [`swept_distance`] measures a vehicle's line or arc against a moving obstacle.
//! - [`RangeSensor`]: the paper's single forward ray, or a fan with Gaussian noise,
//!   dropout and range rates, randomness only from a generator passed in.
//! - [`FieldSpec`]: seeded random fields, the same [`World`] for the same seed on every
//!   platform; [`ForestSpec`]: Poisson forests of round trees at a density.
//!
//! ```
//! use geometry::{DVec2, Pose};
//! use sensor::{Obstacle, RangeSensor, SensorConfig, World};
//! let world = World::new(vec![Obstacle::circle(DVec2::new(20.0, 0.0), 5.0)?]);
//! let sensor = RangeSensor::new(SensorConfig::forward(30.0))?;
//! let mut rng = rand::rngs::mock::StepRng::new(0, 1);
//! let hit = sensor.forward(&world, Pose::new(0.0, 0.0, 0.0), &mut rng).unwrap();
//! assert!((hit.distance - 15.0).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
mod field;
mod forest;
mod motion;
mod moving;
mod obstacle;
mod polygon;
mod range;
mod visibility;
mod world;

pub use error::SensorError;
pub use field::{FieldMotion, FieldSpec, MAX_ATTEMPTS, MAX_OBSTACLES, ShapeMix};
pub use forest::ForestSpec;
pub use motion::Motion;
pub use moving::{MOVING_TOLERANCE, swept_distance};
pub use obstacle::{Arms, Footprint, Obstacle, ObstacleKind};
pub use polygon::Polygon;
pub use range::{MAX_RAYS, RangeSensor, Reading, SensorConfig, SensorConfigError, SensorField};
pub use visibility::VisibleRegion;
pub use world::{CONTACT_EPS, ObstacleId, RayHit, World};
