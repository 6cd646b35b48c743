//! End-to-end tests of the `runner` binary.

mod cli;
mod interrupt;
