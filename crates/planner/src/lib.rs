//! The known-map Dubins tangent-graph planner, the paper's online planner and the
//! flight loop.
//!
//! This crate is filled by the planner issue; for now it holds nothing but its place in
//! the dependency chain `geometry <- sensor <- planner <- runner`.
