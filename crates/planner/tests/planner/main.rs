//! Integration tests of the planner crate, one module per topic.
#![allow(clippy::float_cmp)] // exact cases

mod alloc;
mod baselines;
mod flights;
mod known_map;
mod moving;
mod robustness;
mod safe;
mod steering;

use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

/// Property tests run from a fixed seed so that a failure reproduces everywhere.
pub fn fixed_config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x91A_77E5),
        failure_persistence: None,
        ..Config::default()
    }
}
