//! The Dubins bench's loop (`benches/dubins.rs`), run a fixed number of times for
//! instruction counts that do not drift with the machine's noise:
//!
//! ```text
//! cargo build --release -p geometry --example dubins_instructions
//! valgrind --tool=callgrind --toggle-collect='*answer_all*' \
//!     target/release/examples/dubins_instructions ours 3
//! ```
//!
//! The first argument names the solver (`ours`, `all-six`, `double-double`, `theirs`),
//! the second how many passes over the 10,000 queries (default 1); instructions a
//! query are callgrind's total over passes × 10,000.

use std::process::ExitCode;

#[path = "../benches/queries/mod.rs"]
mod queries;
use queries::{QUERIES, Queries, Solver};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(solver) = Solver::ALL.into_iter().find(|s| args.first().is_some_and(|a| a == s.short_name())) else {
        let names: Vec<&str> = Solver::ALL.iter().map(|s| s.short_name()).collect();
        eprintln!("dubins_instructions: expected a solver ({}), got {:?}", names.join(", "), args.first());
        return ExitCode::from(2);
    };
    let passes: usize = match args.get(1).map(|s| s.parse()) {
        None => 1,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("dubins_instructions: the number of passes must be a positive integer, got {:?}", args[1]);
            return ExitCode::from(2);
        }
    };
    let queries = Queries::new();
    let mut total = 0.0;
    for _ in 0..passes {
        total += queries.answer_all(solver);
    }
    println!("{}: {passes} x {QUERIES} queries, total length {total}", solver.name());
    ExitCode::SUCCESS
}
