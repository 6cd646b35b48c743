//! Scene variants: the fixed obstacles jittered per seed, and/or a seeded random
//! field, the same for every cell and planner of a seed (common random numbers, so
//! that cells are compared on the same scenes).

use geometry::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::{Obstacle, SensorError, World};

use crate::config::{Cell, Experiment};

/// Attempts to draw a jitter that keeps start and goal outside every obstacle.
pub const JITTER_ATTEMPTS: usize = 100;

/// Why a scene variant could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// No jitter of the fixed obstacles kept start and goal outside them (by the body
    /// radius).
    #[error(
        "no jitter of the fixed obstacles in {attempts} attempts keeps the start and goal poses outside them \
         (reduce scene.jitter or move the obstacles away from the poses)"
    )]
    Jitter {
        /// Attempts made.
        attempts: usize,
    },
    /// The scene as written puts the start or goal pose inside an obstacle at time 0
    /// (an encounter's obstacle, moved back from its meeting time).
    #[error(
        "the start or goal pose is inside an obstacle, or within the vehicle's body radius of one, at time 0 \
         (an obstacle placed with `at` is moved back along its velocity)"
    )]
    PoseInside,
    /// A seed past the rows of the map's scenario.
    #[error("seed {seed} has no scenario row: the scenario has {rows} (seed k flies row k)")]
    Scenario {
        /// The seed.
        seed: u64,
        /// The scenario's selected rows.
        rows: usize,
    },
    /// An obstacle or the random field could not be built.
    #[error(transparent)]
    Sensor(#[from] SensorError),
}

/// Whether a vehicle of `body_radius` metres at `p` is clear of `o`: outside it, and,
/// with a body, at least the contact distance (`body_radius + CONTACT_EPS`) away, so
/// that no flight begins or ends in contact. The rule the loader checks the scene as
/// written by and the jitter redraws its variants by.
pub(crate) fn clear_of(o: &Obstacle, p: DVec2, body_radius: f64) -> bool {
    !o.contains(p) && (body_radius == 0.0 || o.distance_to_point(p) >= body_radius + sensor::CONTACT_EPS)
}

/// SplitMix64 of a sequence of words: independent-looking seeds from structured ones.
pub fn mix(words: &[u64]) -> u64 {
    let mut h: u64 = 0x9E37_79B9_7F4A_7C15;
    for w in words {
        let mut z = h ^ w.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        h = z ^ (z >> 31);
    }
    h
}

/// The world of scene seed `seed` for `cell`; `jittered = false` gives the scene as
/// written (the pictures), with the field of `seed` if there is one.
///
/// # Errors
/// A field that cannot be placed, a jitter that cannot keep start and goal free, or
/// (the scene as written) an obstacle over the start or goal at time 0.
pub fn world(experiment: &Experiment, cell: &Cell, seed: u64, jittered: bool) -> Result<World, SceneError> {
    // Each fixed obstacle as the file places it (jittered), then moved to where it is
    // at time 0 in this cell (an encounter's obstacle is placed at its meeting time),
    // with its motion.
    let mut obstacles: Vec<Obstacle> = Vec::new();
    let mut motions: Vec<sensor::Motion> = Vec::new();
    let (s, g) = experiment.poses(seed)?;
    let (s, g) = (s.position, g.position);
    let clear = |o: &Obstacle, p: DVec2| clear_of(o, p, cell.vehicle.body_radius);
    let place = |placed: &[Obstacle], obstacles: &mut Vec<Obstacle>, motions: &mut Vec<sensor::Motion>| {
        obstacles.clear();
        motions.clear();
        for (o, m) in placed.iter().zip(&experiment.motions) {
            let (o, motion) = m.place(o, cell)?;
            obstacles.push(o);
            motions.push(motion);
        }
        Ok::<bool, SensorError>(obstacles.iter().all(|o| [s, g].iter().all(|p| clear(o, *p))))
    };
    let jitter = experiment.file.scene.jitter.filter(|_| jittered);
    match jitter {
        None => {
            if !place(&experiment.obstacles, &mut obstacles, &mut motions)? {
                return Err(SceneError::PoseInside);
            }
        }
        Some(j) => {
            let mut rng = ChaCha8Rng::seed_from_u64(mix(&[experiment.file.seed, seed, 1]));
            let mut placed = false;
            let mut variant = Vec::with_capacity(experiment.obstacles.len());
            for _ in 0..JITTER_ATTEMPTS {
                variant.clear();
                for o in &experiment.obstacles {
                    let uniform = |rng: &mut ChaCha8Rng, a: f64| if a > 0.0 { rng.random_range(-a..=a) } else { 0.0 };
                    let shift = DVec2::new(uniform(&mut rng, j.position), uniform(&mut rng, j.position));
                    let rotation = uniform(&mut rng, j.rotation);
                    let scale = 1.0 + uniform(&mut rng, j.scale);
                    variant.push(o.transformed(shift, rotation, scale)?);
                }
                if place(&variant, &mut obstacles, &mut motions)? {
                    placed = true;
                    break;
                }
            }
            if !placed {
                return Err(SceneError::Jitter { attempts: JITTER_ATTEMPTS });
            }
        }
    }
    if let Some(map) = &experiment.map {
        motions.extend(std::iter::repeat_n(sensor::Motion::Static, map.obstacles.len()));
        obstacles.extend(map.obstacles.iter().cloned());
    }
    if let Some(field) = &experiment.field {
        // A cell may set the obstacle count: the same seed places the same first
        // obstacles, so a denser field holds the sparser one.
        let seed = mix(&[experiment.file.seed, seed, 2]);
        let random = match cell.field_count {
            Some(count) if count != field.count => sensor::FieldSpec { count, ..field.clone() }.generate(seed)?,
            _ => field.generate(seed)?,
        };
        if let Some(motion) = &experiment.field_motion {
            let motion = match cell.obstacle_speed {
                Some(speed) => sensor::FieldMotion { speed: (speed, speed), ..*motion },
                None => *motion,
            };
            motions.extend(motion.motions(field, random.obstacles(), seed)?);
        } else {
            motions.extend(std::iter::repeat_n(sensor::Motion::Static, random.len()));
        }
        obstacles.extend(random.obstacles().iter().cloned());
    }
    if let Some(forest) = &experiment.forest {
        // A cell may set the density; the forest of a seed is drawn on its own stream.
        let seed = mix(&[experiment.file.seed, seed, 3]);
        let density = cell.forest_density.unwrap_or(forest.density);
        let trees = sensor::ForestSpec { density, ..forest.clone() }.trees(seed)?;
        motions.extend(std::iter::repeat_n(sensor::Motion::Static, trees.len()));
        obstacles.extend(trees);
    }
    if motions.iter().all(sensor::Motion::is_static) {
        return Ok(World::new(obstacles));
    }
    Ok(World::moving(obstacles, motions)?)
}
