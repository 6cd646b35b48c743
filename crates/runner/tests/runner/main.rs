//! End-to-end tests of the `runner` binary.

mod arena;
mod bad_input;
mod cli;
mod docs;
mod figures;
mod interrupt;
mod library;
mod maps;
mod moving;
mod replay;
mod shard;
