//! Seeded random obstacle fields: the same seed gives the same [`World`] on every
//! platform (ChaCha8 for the numbers, libm for the trigonometry).

use geometry::{Circle, DVec2, convex_hull};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{SensorError, finite, positive};
use crate::motion::Motion;
use crate::obstacle::{Arms, Obstacle};
use crate::world::World;

/// The most obstacles a field may ask for: placement is quadratic in the count, and
/// this bounds a run's memory and time before any work starts.
pub const MAX_OBSTACLES: usize = 20_000;

/// The most placement attempts an obstacle may be given.
pub const MAX_ATTEMPTS: usize = 1_000_000;

/// Relative weights of the shapes a field draws (need not sum to one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeMix {
    /// Discs.
    pub circle: f64,
    /// Rotated rectangles, aspect ratio between 0.3 and 1.
    pub rectangle: f64,
    /// Convex polygons of 5 to 8 vertices.
    pub convex: f64,
    /// L shapes.
    pub l_shape: f64,
    /// U shapes.
    pub u_shape: f64,
}

impl ShapeMix {
    /// Only discs.
    pub const CIRCLES: ShapeMix = ShapeMix { circle: 1.0, rectangle: 0.0, convex: 0.0, l_shape: 0.0, u_shape: 0.0 };
    /// Every shape equally likely.
    pub const EVEN: ShapeMix = ShapeMix { circle: 1.0, rectangle: 1.0, convex: 1.0, l_shape: 1.0, u_shape: 1.0 };

    fn weights(&self) -> [f64; 5] {
        [self.circle, self.rectangle, self.convex, self.l_shape, self.u_shape]
    }
}

/// What a random field looks like.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSpec {
    /// How many obstacles.
    pub count: usize,
    /// The region every obstacle lies inside: `(min, max)` corners, metres.
    pub region: (DVec2, DVec2),
    /// Shape weights.
    pub shapes: ShapeMix,
    /// Range of each obstacle's enclosing radius, metres: `(min, max)`.
    pub size: (f64, f64),
    /// Whether obstacles get a uniform random rotation (else none).
    pub rotate: bool,
    /// Discs no obstacle may touch (around start and goal), metres.
    pub keep_out: Vec<Circle>,
    /// The smallest distance between two obstacles, metres.
    pub min_gap: f64,
    /// Placement attempts per obstacle before giving up with an error.
    pub max_attempts: usize,
}

/// A region's corners finite, and its width and height positive.
pub(crate) fn check_region((lo, hi): (DVec2, DVec2)) -> Result<(), SensorError> {
    for (what, v) in [("region min x", lo.x), ("region min y", lo.y), ("region max x", hi.x), ("region max y", hi.y)] {
        finite(what, v)?;
    }
    positive("region width", hi.x - lo.x)?;
    positive("region height", hi.y - lo.y)?;
    Ok(())
}

impl FieldSpec {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SensorError`] naming the first bad field.
    pub fn validate(&self) -> Result<(), SensorError> {
        if self.count > MAX_OBSTACLES {
            return Err(SensorError::TooLarge { what: "obstacle count", value: self.count, limit: MAX_OBSTACLES });
        }
        if self.max_attempts == 0 || self.max_attempts > MAX_ATTEMPTS {
            return Err(SensorError::OutOfRange {
                what: "max_attempts",
                range: "1..=1000000",
                value: self.max_attempts as f64,
            });
        }
        check_region(self.region)?;
        let w = self.shapes.weights();
        if w.iter().any(|x| !x.is_finite() || *x < 0.0) || w.iter().sum::<f64>() <= 0.0 {
            return Err(SensorError::OutOfRange {
                what: "shape weights",
                range: "non-negative, not all zero",
                value: w.iter().sum(),
            });
        }
        positive("minimum size", self.size.0)?;
        positive("maximum size", self.size.1)?;
        if self.size.0 > self.size.1 {
            return Err(SensorError::OutOfRange { what: "minimum size", range: "<= maximum size", value: self.size.0 });
        }
        finite("min_gap", self.min_gap)?;
        if self.min_gap < 0.0 {
            return Err(SensorError::OutOfRange { what: "min_gap", range: "[0, ∞) metres", value: self.min_gap });
        }
        for k in &self.keep_out {
            finite("keep-out centre x", k.center.x)?;
            finite("keep-out centre y", k.center.y)?;
            finite("keep-out radius", k.radius)?;
        }
        Ok(())
    }

    /// The field of `seed`.
    ///
    /// # Errors
    /// As [`FieldSpec::validate`], and [`SensorError::CannotPlace`] when an obstacle
    /// finds no place within `max_attempts`.
    pub fn generate(&self, seed: u64) -> Result<World, SensorError> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut placed: Vec<Obstacle> = Vec::with_capacity(self.count);
        for index in 0..self.count {
            let mut found = None;
            for _ in 0..self.max_attempts {
                let candidate = self.draw(&mut rng)?;
                if self.fits(&candidate, &placed) {
                    found = Some(candidate);
                    break;
                }
            }
            match found {
                Some(o) => placed.push(o),
                None => {
                    return Err(SensorError::CannotPlace { index, requested: self.count, attempts: self.max_attempts });
                }
            }
        }
        Ok(World::new(placed))
    }

    /// One random obstacle (not yet checked against the others).
    fn draw(&self, rng: &mut ChaCha8Rng) -> Result<Obstacle, SensorError> {
        let weights = self.shapes.weights();
        let total: f64 = weights.iter().sum();
        let mut pick = rng.random::<f64>() * total;
        let mut kind = weights.len() - 1;
        for (i, w) in weights.iter().enumerate() {
            if pick < *w {
                kind = i;
                break;
            }
            pick -= w;
        }
        let size = if self.size.0 < self.size.1 { rng.random_range(self.size.0..=self.size.1) } else { self.size.0 };
        let rotation = if self.rotate { rng.random_range(0.0..std::f64::consts::TAU) } else { 0.0 };
        let (lo, hi) = self.region;
        // Keep the enclosing circle inside the region where the region allows it.
        let margin = DVec2::splat(size).min((hi - lo) / 2.0);
        // A fraction of the free span, not a range that round-off could leave empty.
        let span = (hi - lo - 2.0 * margin).max(DVec2::ZERO);
        let center = lo + margin + DVec2::new(rng.random::<f64>(), rng.random::<f64>()) * span;
        match kind {
            0 => Obstacle::circle(center, size),
            1 => {
                let aspect: f64 = rng.random_range(0.3..=1.0);
                let angle = libm::atan(aspect);
                Obstacle::rectangle(center, 2.0 * size * libm::cos(angle), 2.0 * size * libm::sin(angle), rotation)
            }
            2 => {
                let n = rng.random_range(5..=8);
                let mut points = Vec::with_capacity(n);
                for _ in 0..n {
                    let a = rng.random_range(0.0..std::f64::consts::TAU);
                    let r = size * rng.random_range(0.75..=1.0);
                    points.push(center + r * DVec2::new(libm::cos(a + rotation), libm::sin(a + rotation)));
                }
                // Random points can fall nearly collinear; a triangle hull is still a
                // valid convex obstacle, a degenerate one gets a regular pentagon.
                let hull = convex_hull(&points);
                Obstacle::convex_polygon(hull).or_else(|_| {
                    let pentagon = (0..5)
                        .map(|i| {
                            let a = rotation + std::f64::consts::TAU * f64::from(i) / 5.0;
                            center + size * DVec2::new(libm::cos(a), libm::sin(a))
                        })
                        .collect();
                    Obstacle::convex_polygon(pentagon)
                })
            }
            3 => {
                // Square bounding box of half-diagonal `size`.
                let side = size * std::f64::consts::SQRT_2;
                let thickness = side * rng.random_range(0.3..=0.5);
                Obstacle::l_shape(Arms { center, width: side, height: side, thickness, rotation })
            }
            _ => {
                let aspect: f64 = rng.random_range(0.5..=1.0);
                let angle = libm::atan(aspect);
                let (w, h) = (2.0 * size * libm::cos(angle), 2.0 * size * libm::sin(angle));
                let thickness = w.min(h) * rng.random_range(0.2..=0.3);
                Obstacle::u_shape(Arms { center, width: w, height: h, thickness, rotation })
            }
        }
    }

    /// Whether `candidate` is inside the region, clear of the keep-outs and at least
    /// `min_gap` from every placed obstacle (exact distances).
    fn fits(&self, candidate: &Obstacle, placed: &[Obstacle]) -> bool {
        let (lo, hi) = candidate.aabb();
        if lo.cmplt(self.region.0).any() || hi.cmpgt(self.region.1).any() {
            return false;
        }
        if self.keep_out.iter().any(|k| candidate.distance_to_point(k.center) < k.radius) {
            return false;
        }
        let e = candidate.enclosing_circle();
        placed.iter().all(|other| {
            let f = other.enclosing_circle();
            // Enclosing circles far enough apart settle it without the exact test.
            e.center.distance(f.center) - e.radius - f.radius >= self.min_gap
                || candidate.distance_to_obstacle(other) >= self.min_gap
        })
    }
}

/// How a field's obstacles move (design §2.3): each gets a speed uniform in `speed` and a
/// heading uniform in `heading`, drawn in obstacle order from a generator of their
/// own (the field's seed on a second stream), so that placement draws exactly what a
/// static field draws, and a denser field of the same seed moves its first obstacles
/// as the sparser one does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldMotion {
    /// `(min, max)` speed, m/s.
    pub speed: (f64, f64),
    /// `(min, max)` heading, radians.
    pub heading: (f64, f64),
    /// Reflect off the field's region (else fly on for ever).
    pub bounce: bool,
}

impl FieldMotion {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`SensorError`] naming the bad range.
    pub fn validate(&self) -> Result<(), SensorError> {
        for (what, (lo, hi)) in [("speed", self.speed), ("heading", self.heading)] {
            finite(what, lo)?;
            finite(what, hi)?;
            if lo > hi {
                return Err(SensorError::OutOfRange { what, range: "[min, max] with min <= max", value: lo });
            }
        }
        if self.speed.0 < 0.0 {
            return Err(SensorError::OutOfRange { what: "speed", range: "[0, ∞) m/s", value: self.speed.0 });
        }
        Ok(())
    }

    /// The motions of the obstacles of `world`, generated as the field of `spec` and
    /// `seed`.
    ///
    /// # Errors
    /// As [`FieldMotion::validate`].
    pub fn motions(&self, spec: &FieldSpec, obstacles: &[Obstacle], seed: u64) -> Result<Vec<Motion>, SensorError> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        let uniform = |rng: &mut ChaCha8Rng, (lo, hi): (f64, f64)| if lo < hi { rng.random_range(lo..=hi) } else { lo };
        obstacles
            .iter()
            .map(|o| {
                let speed = uniform(&mut rng, self.speed);
                let heading = uniform(&mut rng, self.heading);
                let velocity = speed * DVec2::new(libm::cos(heading), libm::sin(heading));
                if self.bounce { Motion::bounce(velocity, o.aabb(), spec.region) } else { Motion::linear(velocity) }
            })
            .collect()
    }
}
