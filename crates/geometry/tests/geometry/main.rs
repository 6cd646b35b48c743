//! Integration tests of the geometry crate, one module per topic (one test binary:
#![allow(clippy::float_cmp)] // exact cases: zero lengths, identical answers
//! fewer links on a 2-core machine).

mod classification;
mod cross_check;
mod degenerate;
mod distance;
mod fit;
mod large_arc;
mod properties;

use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

/// Property tests run from a fixed seed so that a failure reproduces everywhere.
pub fn fixed_config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x00D0_B125),
        failure_persistence: None,
        ..Config::default()
    }
}
