//! `DubinsPath::shortest` beside `dubins_paths`' `DubinsPath::shortest_from` (and our
//! own all-six search and double-double fallback), on the same 10,000 fixed-seed
//! queries: positions uniform in [-10, 10]², headings uniform, radii log-uniform in
//! [0.1, 10].
//!
//! Run: `cargo bench -p geometry --bench dubins`. Each iteration answers all 10,000
//! queries; criterion's throughput line gives queries per second. Instruction counts
//! of the same loop: `examples/dubins_instructions.rs`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

mod queries;
use queries::{QUERIES, Queries, Solver};

fn bench(c: &mut Criterion) {
    let queries = Queries::new();
    let mut group = c.benchmark_group("dubins");
    group.throughput(Throughput::Elements(QUERIES as u64));
    for solver in Solver::ALL {
        group.bench_function(solver.name(), |bench| bench.iter(|| queries.answer_all(solver)));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
