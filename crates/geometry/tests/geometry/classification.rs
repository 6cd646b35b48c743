//! The word chosen by classification (long queries, design §4.5) against the search
//! over all six words (and `shortest_length` against the path's length), which the
//! cross-check and the 256-bit tests pin: the same path, bit for bit, on random
//! queries of every scale and on queries placed on the classification's own
//! boundaries (quadrant edges, the long case's limit, switching functions at zero,
//! where two words tie).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use geometry::{DubinsPath, Pose};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Checks one query; returns whether it was decided by its class.
fn same_as_all_six(a: Pose, b: Pose, r: f64) -> bool {
    let classified = DubinsPath::shortest(a, b, r).expect("valid query");
    let reference = DubinsPath::shortest_of_all_six(a, b, r).expect("valid query");
    assert_eq!(
        classified,
        reference,
        "{a:?} -> {b:?}, r = {r}: classified {} {}, all six {} {}",
        classified.word(),
        classified.length(),
        reference.word(),
        reference.length()
    );
    // The length-only query answers the path's length, bit for bit.
    let length = DubinsPath::shortest_length(a, b, r).expect("valid query");
    assert_eq!(length.to_bits(), classified.length().to_bits(), "{a:?} -> {b:?}, r = {r}: shortest_length");
    DubinsPath::is_classified(a, b, r).expect("valid query")
}

#[test]
fn classified_paths_equal_the_all_six_search_on_random_queries() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5EED_C1A5);
    // (half-width of the square of positions, radius range as powers of ten)
    for (half, lo, hi, n) in [(10.0, -1.0, 1.0, 100_000), (1_000.0, 0.0, 1.5, 100_000), (1e6, -3.0, 4.0, 50_000)] {
        let mut long = 0;
        for _ in 0..n {
            let mut pose =
                || Pose::new(rng.random_range(-half..half), rng.random_range(-half..half), rng.random_range(-TAU..TAU));
            let (a, b) = (pose(), pose());
            let r = 10f64.powf(rng.random_range(lo..hi));
            long += usize::from(same_as_all_six(a, b, r));
        }
        println!("positions in ±{half}, r in 10^[{lo}, {hi}]: {long} of {n} classified");
        // The long case is most of these sets; a classification that never applied
        // would pass the equality trivially.
        assert!(long > n / 2, "{long} of {n}");
    }
}

/// A query in the normalised frame: start at the origin with heading `a` relative
/// to the start-goal line, goal `d` radii away with heading `b`, then rotated by
/// `turn` and moved by `(x, y)`.
fn normalised(a: f64, b: f64, d: f64, r: f64, turn: f64, x: f64, y: f64) -> (Pose, Pose) {
    let (s, c) = turn.sin_cos();
    (Pose::new(x, y, a + turn), Pose::new(x + d * r * c, y + d * r * s, b + turn))
}

#[test]
fn classified_paths_equal_the_all_six_search_on_its_boundaries() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xB0DA_2026);
    let offsets = [0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3];
    let edges = [0.0, FRAC_PI_2, PI, 1.5 * PI];
    let mut checked = 0;
    let mut long = 0;
    // Headings on and beside the quadrant edges.
    for &ea in &edges {
        for &eb in &edges {
            for &oa in &offsets {
                for &ob in &offsets {
                    let d = rng.random_range(4.0..12.0);
                    let r = 10f64.powf(rng.random_range(-1.0..1.0));
                    let (p, q) = normalised(ea + oa, eb + ob, d, r, rng.random_range(0.0..TAU), 3.0, -2.0);
                    long += usize::from(same_as_all_six(p, q, r));
                    checked += 1;
                }
            }
        }
    }
    // Distances on and beside the long case's limit d = |sa| + |sb| + sqrt(4 - (ca + cb)²).
    for _ in 0..20_000 {
        let (a, b) = (rng.random_range(0.0..TAU), rng.random_range(0.0..TAU));
        let limit = a.sin().abs() + b.sin().abs() + (4.0 - (a.cos() + b.cos()).powi(2)).max(0.0).sqrt();
        let d = limit * (1.0 + offsets[rng.random_range(0..offsets.len())]);
        let r = 10f64.powf(rng.random_range(-1.0..1.0));
        let (p, q) = normalised(a, b, d, r, rng.random_range(0.0..TAU), 0.0, 0.0);
        long += usize::from(same_as_all_six(p, q, r));
        checked += 1;
    }
    // Mirror-symmetric queries, where LSR and RSL (or LSL and RSR) tie exactly: the
    // goal heading the start heading reflected in the start-goal line (b = -a), or
    // the start-goal direction reversed (b = π - a).
    for _ in 0..20_000 {
        let a = rng.random_range(0.0..TAU);
        let d = rng.random_range(2.0..12.0);
        let r = 10f64.powf(rng.random_range(-1.0..1.0));
        for b in [-a, PI - a, a, a + PI] {
            let (p, q) = normalised(a, b, d, r, rng.random_range(0.0..TAU), 0.0, 0.0);
            long += usize::from(same_as_all_six(p, q, r));
            checked += 1;
        }
    }
    println!("{checked} boundary queries, {long} classified");
    assert!(long > checked / 4, "{long} of {checked}");
}
