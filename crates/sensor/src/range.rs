//! The forward range sensor (the paper's Assumption 3) and its options.

use geometry::Pose;
use rand::Rng;

use crate::error::{SensorError, finite, positive};
use crate::world::{RayHit, World};

/// The most rays a fan may have: a per-tick cost bound, far above any real fan.
pub const MAX_RAYS: u32 = 4096;

/// What the sensor is. The default options reproduce the paper: one ray along the
/// heading, exact range, no dropout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Maximum range `D_sens`, metres.
    pub range: f64,
    /// Number of rays (1: the paper's single forward ray).
    pub rays: u32,
    /// Angle the fan spans, radians, centred on the heading (ignored for one ray).
    pub field_of_view: f64,
    /// Standard deviation of Gaussian range noise, metres (0: exact).
    pub noise_std: f64,
    /// Probability that a hit is not reported (0: never).
    pub dropout: f64,
    /// Whether each hit also reports the obstacle's velocity along the ray, as a
    /// Doppler radar would ([`Reading::range_rate`]).
    pub range_rate: bool,
    /// Standard deviation of Gaussian noise on the range rate, m/s (0: exact).
    pub range_rate_noise: f64,
}

impl SensorConfig {
    /// The paper's sensor: one exact forward ray of `range` metres.
    pub fn forward(range: f64) -> SensorConfig {
        SensorConfig {
            range,
            rays: 1,
            field_of_view: 0.0,
            noise_std: 0.0,
            dropout: 0.0,
            range_rate: false,
            range_rate_noise: 0.0,
        }
    }

    /// The bearing of ray `i` (0-based) relative to the heading, radians: the fan
    /// spread evenly over the field of view, left of the heading positive.
    pub fn bearing(&self, i: u32) -> f64 {
        if self.rays == 1 {
            0.0
        } else {
            -self.field_of_view / 2.0 + self.field_of_view * f64::from(i) / f64::from(self.rays - 1)
        }
    }

    /// Checks every field's range.
    ///
    /// # Errors
    /// [`SensorConfigError`] naming the first bad field.
    pub fn validate(&self) -> Result<(), SensorConfigError> {
        let at = |field: SensorField| move |error: SensorError| SensorConfigError { field, error };
        positive("sensor range", self.range).map_err(at(SensorField::Range))?;
        if self.rays == 0 || self.rays > MAX_RAYS {
            let error = SensorError::OutOfRange { what: "sensor rays", range: "1..=4096", value: self.rays.into() };
            return Err(at(SensorField::Rays)(error));
        }
        finite("sensor field of view", self.field_of_view).map_err(at(SensorField::FieldOfView))?;
        if !(0.0..std::f64::consts::TAU).contains(&self.field_of_view) {
            let error = SensorError::OutOfRange {
                what: "sensor field of view",
                range: "[0, 2π) radians",
                value: self.field_of_view,
            };
            return Err(at(SensorField::FieldOfView)(error));
        }
        finite("sensor noise", self.noise_std).map_err(at(SensorField::Noise))?;
        if self.noise_std < 0.0 {
            let error =
                SensorError::OutOfRange { what: "sensor noise", range: "[0, ∞) metres", value: self.noise_std };
            return Err(at(SensorField::Noise)(error));
        }
        finite("range-rate noise", self.range_rate_noise).map_err(at(SensorField::RangeRateNoise))?;
        if self.range_rate_noise < 0.0 {
            let error =
                SensorError::OutOfRange {
                    what: "range-rate noise", range: "[0, ∞) m/s", value: self.range_rate_noise
                };
            return Err(at(SensorField::RangeRateNoise)(error));
        }
        if !(0.0..1.0).contains(&self.dropout) {
            let error = SensorError::OutOfRange { what: "sensor dropout", range: "[0, 1)", value: self.dropout };
            return Err(at(SensorField::Dropout)(error));
        }
        Ok(())
    }
}

/// A field of [`SensorConfig`], for errors that say which one is wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SensorField {
    /// [`SensorConfig::range`].
    Range,
    /// [`SensorConfig::rays`].
    Rays,
    /// [`SensorConfig::field_of_view`].
    FieldOfView,
    /// [`SensorConfig::noise_std`].
    Noise,
    /// [`SensorConfig::dropout`].
    Dropout,
    /// [`SensorConfig::range_rate_noise`].
    RangeRateNoise,
}

/// An invalid [`SensorConfig`]: which field, and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{error}")]
pub struct SensorConfigError {
    /// The bad field.
    pub field: SensorField,
    /// What is wrong.
    #[source]
    pub error: SensorError,
}

/// One reported hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Angle of the ray relative to the heading, radians (0 for the forward ray).
    pub bearing: f64,
    /// The hit as reported: with noise, `distance` and `point` are the noisy ones;
    /// `obstacle` and `normal` are the truth, for evaluation only.
    pub hit: RayHit,
    /// With [`SensorConfig::range_rate`]: the obstacle's velocity along the ray,
    /// `velocity · direction`, m/s (positive: moving away from the sensor), with its
    /// noise; `None` without.
    pub range_rate: Option<f64>,
}

/// A validated sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeSensor {
    config: SensorConfig,
}

impl RangeSensor {
    /// A sensor with `config`.
    ///
    /// # Errors
    /// As [`SensorConfig::validate`].
    pub fn new(config: SensorConfig) -> Result<RangeSensor, SensorConfigError> {
        config.validate()?;
        Ok(RangeSensor { config })
    }

    /// Its configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Senses `world` from `pose`, replacing the contents of `out` with the hits, in
    /// ray order (no allocation once `out` has room for `rays` readings).
    ///
    /// Randomness comes only from `rng`, and only when noise or dropout is on; each
    /// ray draws the same numbers whether it hits or not, so the stream does not
    /// depend on the world.
    pub fn sense<R: Rng + ?Sized>(&self, world: &World, pose: Pose, rng: &mut R, out: &mut Vec<Reading>) {
        self.sense_at(world, 0.0, pose, rng, out);
    }

    /// [`RangeSensor::sense`] at time `t` seconds: every ray is cast against the
    /// obstacles where they are then. With `range_rate`, each ray also draws its
    /// range-rate noise (after its range noise and dropout), hit or not.
    pub fn sense_at<R: Rng + ?Sized>(&self, world: &World, t: f64, pose: Pose, rng: &mut R, out: &mut Vec<Reading>) {
        out.clear();
        let c = &self.config;
        for i in 0..c.rays {
            let bearing = c.bearing(i);
            if let Some(reading) = self.cast(world, t, pose, bearing, rng) {
                out.push(reading);
            }
        }
    }

    /// The forward ray's hit only, whatever the number of rays (noise and dropout as
    /// in [`RangeSensor::sense`]). Allocates nothing.
    pub fn forward<R: Rng + ?Sized>(&self, world: &World, pose: Pose, rng: &mut R) -> Option<RayHit> {
        self.cast(world, 0.0, pose, 0.0, rng).map(|r| r.hit)
    }

    fn cast<R: Rng + ?Sized>(&self, world: &World, t: f64, pose: Pose, bearing: f64, rng: &mut R) -> Option<Reading> {
        let c = &self.config;
        let noise = if c.noise_std > 0.0 { c.noise_std * standard_normal(rng) } else { 0.0 };
        let dropped = c.dropout > 0.0 && rng.random::<f64>() < c.dropout;
        let rate_noise =
            if c.range_rate && c.range_rate_noise > 0.0 { c.range_rate_noise * standard_normal(rng) } else { 0.0 };
        let direction = geometry::direction(pose.heading + bearing);
        let mut hit = world.cast_ray_at(t, pose.position, direction, c.range)?;
        if dropped {
            return None;
        }
        if noise != 0.0 {
            let distance = (hit.distance + noise).max(0.0);
            if distance > c.range {
                return None;
            }
            hit.distance = distance;
            hit.point = pose.position + distance * direction;
        }
        let range_rate = c.range_rate.then(|| hit.velocity.dot(direction) + rate_noise);
        Some(Reading { bearing, hit, range_rate })
    }
}

/// A standard normal draw by Box–Muller (portable: only the generator's uniform
/// numbers and libm's log, sqrt and cos).
fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(std::f64::consts::TAU * u2)
}
