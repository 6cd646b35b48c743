//! Obstacle worlds, the forward range sensor, seeded random obstacle fields and exact
//! collision and clearance queries.
//!
//! This crate is filled by the sensor issue; for now it holds nothing but its place in
//! the dependency chain `geometry <- sensor <- planner <- runner`.
