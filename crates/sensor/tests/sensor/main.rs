//! Integration tests of the sensor crate, one module per topic.
#![allow(clippy::float_cmp)] // exact cases: zero distances, identical worlds

mod brute_force;
mod field;
mod moving;
mod range;
mod rays;
mod swept;
mod visibility;

use geometry::{Circle, DVec2};
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use sensor::{FieldSpec, ShapeMix, World};

/// Property tests run from a fixed seed so that a failure reproduces everywhere.
pub fn fixed_config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x5E_4503),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A random field of every shape in a 100 m square.
pub fn random_world(seed: u64, count: usize) -> World {
    FieldSpec {
        count,
        region: (DVec2::ZERO, DVec2::splat(100.0)),
        shapes: ShapeMix::EVEN,
        size: (1.0, 6.0),
        rotate: true,
        keep_out: Vec::<Circle>::new(),
        min_gap: 0.5,
        max_attempts: 2000,
    }
    .generate(seed)
    .expect("a sparse field places")
}
