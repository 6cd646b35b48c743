//! The benchmark's fixed-seed Dubins queries and the loop that answers them, shared by
//! the criterion bench (`benches/dubins.rs`) and the instruction counter
//! (`examples/dubins_instructions.rs`): positions uniform in [-10, 10]², headings
//! uniform, radii log-uniform in [0.1, 10].

use std::f64::consts::TAU;
use std::hint::black_box;

use dubins_paths::f64::{DubinsPath as TheirPath, PosRot};
use geometry::{DubinsPath, Pose};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How many queries the set has.
pub(crate) const QUERIES: usize = 10_000;

/// A solver the bench compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Solver {
    /// `DubinsPath::shortest`: long queries by classification, the rest over all six.
    Ours,
    /// `DubinsPath::shortest_of_all_six`: every query over all six words.
    AllSix,
    /// The double-double fallback alone, on every query (what a fragile query costs).
    DoubleDouble,
    /// `dubins_paths`' `DubinsPath::shortest_from`.
    Theirs,
}

impl Solver {
    pub(crate) const ALL: [Solver; 4] = [Solver::Ours, Solver::AllSix, Solver::DoubleDouble, Solver::Theirs];

    /// The name on the command line of `examples/dubins_instructions.rs`.
    #[allow(dead_code)] // the bench names solvers by `name`
    pub(crate) fn short_name(self) -> &'static str {
        match self {
            Solver::Ours => "ours",
            Solver::AllSix => "all-six",
            Solver::DoubleDouble => "double-double",
            Solver::Theirs => "theirs",
        }
    }

    /// The function it calls, as the bench names it.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Solver::Ours => "geometry::DubinsPath::shortest",
            Solver::AllSix => "geometry::DubinsPath::shortest_of_all_six",
            Solver::DoubleDouble => "geometry::DubinsPath::shortest_double_double",
            Solver::Theirs => "dubins_paths::DubinsPath::shortest_from",
        }
    }
}

/// The queries in both crates' types, the same on every machine.
pub(crate) struct Queries {
    ours: Vec<(Pose, Pose, f64)>,
    theirs: Vec<(PosRot, PosRot, f64)>,
}

impl Queries {
    pub(crate) fn new() -> Queries {
        let mut rng = ChaCha8Rng::seed_from_u64(0xD0B1_2026);
        let ours: Vec<(Pose, Pose, f64)> = (0..QUERIES)
            .map(|_| {
                let pose = |rng: &mut ChaCha8Rng| {
                    Pose::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0), rng.random_range(0.0..TAU))
                };
                let a = pose(&mut rng);
                let b = pose(&mut rng);
                let r = 10f64.powf(rng.random_range(-1.0..1.0));
                (a, b, r)
            })
            .collect();
        let pos_rot = |p: &Pose| PosRot::from_floats(p.position.x, p.position.y, p.heading);
        let theirs = ours.iter().map(|(a, b, r)| (pos_rot(a), pos_rot(b), *r)).collect();
        Queries { ours, theirs }
    }

    /// Answers every query with `solver`; returns the sum of the lengths.
    #[inline(never)]
    pub(crate) fn answer_all(&self, solver: Solver) -> f64 {
        let ours = |f: fn(Pose, Pose, f64) -> Result<DubinsPath, geometry::GeometryError>| {
            let mut total = 0.0;
            for (a, b, r) in &self.ours {
                total += f(black_box(*a), black_box(*b), black_box(*r)).map_or(0.0, |p| p.length());
            }
            total
        };
        match solver {
            Solver::Ours => ours(DubinsPath::shortest),
            Solver::AllSix => ours(DubinsPath::shortest_of_all_six),
            Solver::DoubleDouble => ours(DubinsPath::shortest_double_double),
            Solver::Theirs => {
                let mut total = 0.0;
                for (a, b, r) in &self.theirs {
                    total += TheirPath::shortest_from(black_box(*a), black_box(*b), black_box(*r))
                        .map_or(0.0, |p| p.length());
                }
                total
            }
        }
    }
}
