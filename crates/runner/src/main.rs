//! The `runner` command line. The runner issue fills it; until then it says so.

use std::process::ExitCode;

fn main() -> ExitCode {
    eprintln!(
        "runner: experiments are not implemented yet; try\n  cargo run --release -p geometry --example dubins < queries.csv"
    );
    ExitCode::from(2)
}
