//! Poisson forests (Karaman and Frazzoli, 2012): round trees whose centres are a
//! homogeneous Poisson process of a given density over a region, radii uniform in a
//! range, no minimum gap (trees may touch or overlap). The standard random scene for
//! flight through clutter; seeded and portable like [`crate::FieldSpec`] (ChaCha8, libm).
//!
//! A seed's tree count is Poisson with mean `density × area`, drawn exactly as the
//! number of arrivals of a unit-rate process before `density × area` (a sum of
//! exponential gaps). Trees whose disc would touch a keep-out disc (round the start
//! and the goal) are removed, which leaves a Poisson process outside the keep-outs.
//! For one seed, a denser forest holds every tree of a sparser one.

use geometry::{Circle, DVec2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{SensorError, finite, positive};
use crate::field::{MAX_OBSTACLES, check_region};
use crate::obstacle::Obstacle;
use crate::world::World;

/// What a Poisson forest looks like.
#[derive(Debug, Clone, PartialEq)]
pub struct ForestSpec {
    /// Trees per square metre (the process's intensity).
    pub density: f64,
    /// Range of each tree's radius, metres: `(min, max)`.
    pub radius: (f64, f64),
    /// The region the tree centres lie in: `(min, max)` corners, metres.
    pub region: (DVec2, DVec2),
    /// Discs no tree may touch (around start and goal), metres.
    pub keep_out: Vec<Circle>,
}

impl ForestSpec {
    /// The mean tree count of a seed: `density × area`.
    pub fn mean_count(&self) -> f64 {
        let (lo, hi) = self.region;
        self.density * (hi.x - lo.x) * (hi.y - lo.y)
    }

    /// Checks every field; the mean count must leave room below [`MAX_OBSTACLES`]
    /// (it may be at most half of it, so that a seed's count, within a few standard
    /// deviations of the mean, is never refused).
    ///
    /// # Errors
    /// [`SensorError`] naming the first bad field.
    pub fn validate(&self) -> Result<(), SensorError> {
        check_region(self.region)?;
        finite("density", self.density)?;
        if self.density < 0.0 {
            return Err(SensorError::OutOfRange {
                what: "density", range: "[0, ∞) trees per m²", value: self.density
            });
        }
        let mean = self.mean_count();
        if mean > (MAX_OBSTACLES / 2) as f64 {
            return Err(SensorError::TooLarge {
                what: "mean tree count",
                value: mean as usize,
                limit: MAX_OBSTACLES / 2,
            });
        }
        positive("minimum radius", self.radius.0)?;
        positive("maximum radius", self.radius.1)?;
        if self.radius.0 > self.radius.1 {
            return Err(SensorError::OutOfRange {
                what: "minimum radius",
                range: "<= maximum radius",
                value: self.radius.0,
            });
        }
        for k in &self.keep_out {
            finite("keep-out centre x", k.center.x)?;
            finite("keep-out centre y", k.center.y)?;
            finite("keep-out radius", k.radius)?;
        }
        Ok(())
    }

    /// A Poisson count of mean `mean`: the arrivals of a unit-rate process in
    /// `[0, mean]`.
    fn poisson(rng: &mut ChaCha8Rng, mean: f64) -> usize {
        let (mut t, mut n) = (0.0, 0usize);
        loop {
            // An exponential gap; `1 - u` is in (0, 1], so the logarithm is finite.
            t -= libm::log(1.0 - rng.random::<f64>());
            if t > mean || n >= MAX_OBSTACLES {
                return n;
            }
            n += 1;
        }
    }

    /// The forest of `seed`.
    ///
    /// # Errors
    /// As [`ForestSpec::validate`].
    pub fn generate(&self, seed: u64) -> Result<World, SensorError> {
        Ok(World::new(self.trees(seed)?))
    }

    /// The trees of `seed`, in the order they were drawn (those that touch a keep-out
    /// removed).
    ///
    /// # Errors
    /// As [`ForestSpec::validate`].
    pub fn trees(&self, seed: u64) -> Result<Vec<Obstacle>, SensorError> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let count = Self::poisson(&mut rng, self.mean_count());
        // The trees from a stream of their own, from its start, so that tree i is the
        // same whatever the count: with the same arrivals, a denser forest of a seed
        // holds the sparser one.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        let (lo, hi) = self.region;
        let (r0, r1) = self.radius;
        let mut trees = Vec::with_capacity(count);
        for _ in 0..count {
            let c = DVec2::new(rng.random_range(lo.x..=hi.x), rng.random_range(lo.y..=hi.y));
            let r = if r0 < r1 { rng.random_range(r0..=r1) } else { r0 };
            if self.keep_out.iter().all(|k| c.distance(k.center) > r + k.radius) {
                trees.push(Obstacle::circle(c, r)?);
            }
        }
        Ok(trees)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(density: f64) -> ForestSpec {
        ForestSpec {
            density,
            radius: (0.3, 1.0),
            region: (DVec2::new(0.0, -50.0), DVec2::new(360.0, 50.0)),
            keep_out: vec![Circle::new(DVec2::new(0.0, 0.0), 5.0)],
        }
    }

    /// The counts over many seeds have the Poisson mean and variance (both
    /// `density × area`), within four standard errors.
    #[test]
    fn counts_are_poisson() {
        let s = ForestSpec { keep_out: Vec::new(), ..spec(0.01) };
        let mean = s.mean_count();
        let counts: Vec<f64> = (0..400).map(|seed| s.trees(seed).unwrap().len() as f64).collect();
        let m = counts.iter().sum::<f64>() / counts.len() as f64;
        let v = counts.iter().map(|c| (c - m).powi(2)).sum::<f64>() / (counts.len() - 1) as f64;
        let se = (mean / counts.len() as f64).sqrt();
        assert!((m - mean).abs() < 4.0 * se, "mean {m} against {mean}");
        assert!((v / mean - 1.0).abs() < 0.25, "variance {v} against {mean}");
    }

    /// Every tree is a disc of a radius in range, centred in the region and clear of
    /// the keep-outs; the same seed gives the same trees, another seed others.
    #[test]
    fn trees_keep_their_rules_and_their_seed() {
        let s = spec(0.02);
        let trees = s.trees(7).unwrap();
        assert!(trees.len() > 500);
        for t in &trees {
            let c = t.enclosing_circle();
            assert!((0.3..=1.0).contains(&c.radius));
            assert!(c.center.x >= 0.0 && c.center.x <= 360.0 && c.center.y.abs() <= 50.0);
            assert!(c.center.distance(DVec2::ZERO) > c.radius + 5.0);
        }
        let discs = |t: Vec<Obstacle>| t.iter().map(Obstacle::enclosing_circle).collect::<Vec<Circle>>();
        assert_eq!(discs(s.trees(7).unwrap()), discs(trees.clone()));
        assert_ne!(discs(s.trees(8).unwrap()), discs(trees));
        assert!(spec(0.0).trees(1).unwrap().is_empty());
        // Nested: the sparser forest of a seed is the first trees of the denser one.
        let (sparse, dense) = (discs(spec(0.005).trees(3).unwrap()), discs(spec(0.02).trees(3).unwrap()));
        assert!(sparse.len() < dense.len() && dense.starts_with(&sparse));
    }

    #[test]
    fn bad_specs_are_errors() {
        assert!(spec(-1.0).validate().is_err());
        assert!(spec(f64::NAN).validate().is_err());
        assert!(spec(1.0).validate().is_err(), "36,000 trees on average is above the limit");
        assert!(ForestSpec { radius: (1.0, 0.5), ..spec(0.01) }.validate().is_err());
        assert!(ForestSpec { radius: (0.0, 0.5), ..spec(0.01) }.validate().is_err());
        let flat = ForestSpec { region: (DVec2::ZERO, DVec2::new(10.0, 0.0)), ..spec(0.01) };
        assert!(flat.validate().is_err());
    }
}
