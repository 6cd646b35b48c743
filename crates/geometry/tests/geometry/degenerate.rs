//! Dubins lengths on the degenerate queries, against an independent recomputation in
//! 256-bit floating point (astro-float) that takes the f64 inputs as exact.
//!
//! The reference is the classic closed form of the six words in the normalised
//! frame (distance `d = |p1 - p0| / r`, angles `α`, `β` of the headings against the
//! line from start to goal; Shkel and Lumelsky 2001), a formulation independent of
//! the library's directed-circle tangents. It snaps to zero only what is below
//! 1e-60 (its own rounding is ~1e-75), so it decides every branch these families
//! reach. Families approach each degeneracy at distances 1e-3 .. 1e-15 from both
//! sides: zero distance in every direction, coincident turning circles, tangent
//! circles (CSC with a zero-length straight), the CCC limit `|c1 - c0| = 4r`,
//! headings one or a few ulps apart; each also moved and turned as a whole.

use astro_float::{BigFloat, Consts, RoundingMode};
use geometry::{DubinsPath, Pose};

const P: usize = 256;
const RM: RoundingMode = RoundingMode::ToEven;

struct Hp {
    cc: Consts,
    pi: BigFloat,
    tau: BigFloat,
    tiny: BigFloat,
}

impl Hp {
    fn new() -> Hp {
        let mut cc = Consts::new().unwrap();
        let pi = cc.pi(P, RM);
        let tau = pi.mul(&f(2.0), P, RM);
        Hp { cc, pi, tau, tiny: BigFloat::from_f64(1e-60, P) }
    }

    fn sin(&mut self, x: &BigFloat) -> BigFloat {
        x.sin(P, RM, &mut self.cc)
    }

    fn cos(&mut self, x: &BigFloat) -> BigFloat {
        x.cos(P, RM, &mut self.cc)
    }

    fn atan2(&mut self, y: &BigFloat, x: &BigFloat) -> BigFloat {
        if x.is_zero() {
            if y.is_zero() {
                return f(0.0);
            }
            let half = self.pi.div(&f(2.0), P, RM);
            return if y.is_negative() { half.neg() } else { half };
        }
        let a = y.div(x, P, RM).atan(P, RM, &mut self.cc);
        if x.is_negative() { if y.is_negative() { a.sub(&self.pi, P, RM) } else { a.add(&self.pi, P, RM) } } else { a }
    }

    /// `x` in `[0, 2π)`, values within 1e-60 of a full turn taken as zero.
    fn wrap(&self, x: &BigFloat) -> BigFloat {
        let turns = x.div(&self.tau, P, RM).floor();
        let mut m = x.sub(&turns.mul(&self.tau, P, RM), P, RM);
        if m.is_negative() {
            m = m.add(&self.tau, P, RM);
        }
        if self.tau.sub(&m, P, RM).cmp(&self.tiny).is_some_and(|c| c <= 0) || m.cmp(&self.tiny).is_some_and(|c| c <= 0)
        {
            return f(0.0);
        }
        m
    }

    /// `sqrt(x)`, with `|x| <= 1e-60` as zero and `None` below.
    fn root(&self, x: &BigFloat) -> Option<BigFloat> {
        if x.abs().cmp(&self.tiny).is_some_and(|c| c <= 0) {
            return Some(f(0.0));
        }
        if x.is_negative() { None } else { Some(x.sqrt(P, RM)) }
    }

    /// The shortest length of the six words, in units of the radius.
    fn shortest(&mut self, q: [f64; 7]) -> BigFloat {
        let [x0, y0, t0, x1, y1, t1, r] = q.map(|v| BigFloat::from_f64(v, P));
        let dx = x1.sub(&x0, P, RM).div(&r, P, RM);
        let dy = y1.sub(&y0, P, RM).div(&r, P, RM);
        let d = dx.mul(&dx, P, RM).add(&dy.mul(&dy, P, RM), P, RM).sqrt(P, RM);
        let theta = self.atan2(&dy, &dx);
        let a = self.wrap(&t0.sub(&theta, P, RM));
        let b = self.wrap(&t1.sub(&theta, P, RM));
        let (sa, ca, sb, cb) = (self.sin(&a), self.cos(&a), self.sin(&b), self.cos(&b));
        let cab = self.cos(&a.sub(&b, P, RM));
        let d2 = d.mul(&d, P, RM);
        let fr = Frame { a, b, d, d2, sa, ca, sb, cb, cab };
        let mut lengths = self.csc(&fr);
        lengths.extend(self.ccc(&fr));
        let mut best = lengths.pop().expect("a word always exists");
        for l in lengths {
            if l.cmp(&best).is_some_and(|c| c < 0) {
                best = l;
            }
        }
        mul(&best, &r)
    }

    /// The lengths of the four CSC words that exist, in units of the radius.
    fn csc(&mut self, fr: &Frame) -> Vec<BigFloat> {
        let Frame { a, b, d, d2, sa, ca, sb, cb, cab } = fr.clone();
        let (two, mut lengths) = (f(2.0), Vec::new());
        // LSL
        {
            let p2 = add(&sub(&add(&two, &d2), &mul(&two, &cab)), &mul(&mul(&two, &d), &sub(&sa, &sb)));
            if let Some(p) = self.root(&p2) {
                let tmp = self.atan2(&sub(&cb, &ca), &add(&d, &sub(&sa, &sb)));
                let t = self.wrap(&sub(&tmp, &a));
                let qq = self.wrap(&sub(&b, &tmp));
                lengths.push(add(&add(&t, &p), &qq));
            }
        }
        // RSR
        {
            let p2 = add(&sub(&add(&two, &d2), &mul(&two, &cab)), &mul(&mul(&two, &d), &sub(&sb, &sa)));
            if let Some(p) = self.root(&p2) {
                let tmp = self.atan2(&sub(&ca, &cb), &sub(&d, &sub(&sa, &sb)));
                let t = self.wrap(&sub(&a, &tmp));
                let qq = self.wrap(&sub(&tmp, &b));
                lengths.push(add(&add(&t, &p), &qq));
            }
        }
        // LSR
        {
            let p2 = add(&add(&sub(&d2, &two), &mul(&two, &cab)), &mul(&mul(&two, &d), &add(&sa, &sb)));
            if let Some(p) = self.root(&p2) {
                let tmp = sub(&self.atan2(&sub(&ca.neg(), &cb), &add(&d, &add(&sa, &sb))), &self.atan2(&two.neg(), &p));
                let t = self.wrap(&sub(&tmp, &a));
                let qq = self.wrap(&sub(&tmp, &b));
                lengths.push(add(&add(&t, &p), &qq));
            }
        }
        // RSL
        {
            let p2 = sub(&add(&sub(&d2, &two), &mul(&two, &cab)), &mul(&mul(&two, &d), &add(&sa, &sb)));
            if let Some(p) = self.root(&p2) {
                let tmp = sub(&self.atan2(&add(&ca, &cb), &sub(&d, &add(&sa, &sb))), &self.atan2(&two, &p));
                let t = self.wrap(&sub(&a, &tmp));
                let qq = self.wrap(&sub(&b, &tmp));
                lengths.push(add(&add(&t, &p), &qq));
            }
        }
        lengths
    }

    /// The lengths of the CCC words that exist (RLR, LRL), in units of the radius.
    fn ccc(&mut self, fr: &Frame) -> Vec<BigFloat> {
        let Frame { a, b, d, d2, sa, ca, sb, cb, cab } = fr.clone();
        let (two, mut lengths) = (f(2.0), Vec::new());
        // RLR and LRL: the middle arc the long way (2π - acos), the optimal branch.
        for (sign, left) in [(1.0, false), (-1.0, true)] {
            let s = f(sign);
            let six = f(6.0);
            let num = add(&sub(&six, &d2), &add(&mul(&two, &cab), &mul(&mul(&two, &d), &mul(&s, &sub(&sa, &sb)))));
            let c = num.div(&f(8.0), P, RM);
            let one = f(1.0);
            if c.abs().cmp(&one).is_some_and(|o| o > 0) {
                continue;
            }
            let acos = c.acos(P, RM, &mut self.cc);
            let p = self.wrap(&sub(&self.tau, &acos));
            let half = p.div(&two, P, RM);
            let (t, qq) = if left {
                let at = self.atan2(&sub(&ca, &cb), &add(&d, &sub(&sa, &sb)));
                let t = self.wrap(&add(&sub(&a.neg(), &at), &half));
                (t.clone(), self.wrap(&add(&sub(&sub(&b, &a), &t), &p)))
            } else {
                let at = self.atan2(&sub(&ca, &cb), &sub(&d, &sub(&sa, &sb)));
                let t = self.wrap(&add(&sub(&a, &at), &half));
                (t.clone(), self.wrap(&add(&sub(&sub(&a, &b), &t), &p)))
            };
            lengths.push(add(&add(&t, &p), &qq));
        }
        lengths
    }
}

fn add(x: &BigFloat, y: &BigFloat) -> BigFloat {
    x.add(y, P, RM)
}

fn sub(x: &BigFloat, y: &BigFloat) -> BigFloat {
    x.sub(y, P, RM)
}

fn mul(x: &BigFloat, y: &BigFloat) -> BigFloat {
    x.mul(y, P, RM)
}

/// A query in the frame of the start-goal line, in units of the radius: the headings,
/// the distance, and the sines and cosines every word's formula reads.
#[derive(Clone)]
struct Frame {
    a: BigFloat,
    b: BigFloat,
    d: BigFloat,
    d2: BigFloat,
    sa: BigFloat,
    ca: BigFloat,
    sb: BigFloat,
    cb: BigFloat,
    cab: BigFloat,
}

fn f(x: f64) -> BigFloat {
    BigFloat::from_f64(x, P)
}

/// `|ours - exact| <= 1e-9 max(1, r)`, with the gap for the message.
fn check(hp: &mut Hp, q: [f64; 7], ours: f64) -> Result<(), String> {
    let exact = hp.shortest(q);
    let gap = BigFloat::from_f64(ours, P).sub(&exact, P, RM).abs();
    let tol = BigFloat::from_f64(1e-9 * q[6].max(1.0), P);
    if gap.cmp(&tol).is_some_and(|c| c <= 0) { Ok(()) } else { Err(format!("{q:?}: ours {ours:.17}, exact {exact}")) }
}

fn pose(q: &[f64; 7], i: usize) -> Pose {
    Pose::new(q[3 * i], q[3 * i + 1], q[3 * i + 2])
}

fn ours(q: &[f64; 7]) -> Result<f64, String> {
    DubinsPath::shortest(pose(q, 0), pose(q, 1), q[6]).map(|p| p.length()).map_err(|e| format!("{q:?}: refused: {e}"))
}

/// The same configuration moved by `(tx, ty)` and turned by `w` about the origin.
fn moved(q: [f64; 7], w: f64, tx: f64, ty: f64) -> [f64; 7] {
    let (s, c) = w.sin_cos();
    let at = |x: f64, y: f64| (c * x - s * y + tx, s * x + c * y + ty);
    let (a, b) = at(q[0], q[1]);
    let (e, g) = at(q[3], q[4]);
    [a, b, q[2] + w, e, g, q[5] + w, q[6]]
}

const OFFSETS: [f64; 13] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15];

/// Every family's queries.
fn families() -> Vec<(&'static str, [f64; 7])> {
    let mut out = offset_families();
    out.extend(ulp_headings());
    out.extend(on_turning_circles());
    // Each base family moved and turned as a whole (the rounding then moves the
    // distance to the degeneracy by ~1e-16, which the reference sees exactly).
    let base = out.clone();
    for (name, q) in base.into_iter().step_by(3) {
        out.push((name, moved(q, 0.7, 12.5, -3.25)));
        out.push((name, moved(q, -2.0, -1e3, 4e2)));
    }
    out
}

/// Each degeneracy approached by every offset of [`OFFSETS`], from both sides.
fn offset_families() -> Vec<(&'static str, [f64; 7])> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let mut out = Vec::new();
    for &e in &OFFSETS {
        for sign in [1.0, -1.0] {
            let e = sign * e;
            // Zero distance: the goal e away in 16 directions, same heading and the
            // heading turned by e.
            for k in (0..16).filter(|_| sign > 0.0) {
                let psi = f64::from(k) * PI / 8.0;
                let (s, c) = psi.sin_cos();
                out.push(("zero distance", [0.0, 0.0, 0.0, e * c, e * s, 0.0, 1.0]));
                out.push(("zero distance, turned", [0.0, 0.0, 1.0, e * c, e * s, 1.0 + e, 1.0]));
                out.push(("zero distance, turned", [0.0, 0.0, 1.0, e * c, e * s, 1.0 - e, 1.0]));
            }
            // Coincident circles: RSR's circles e apart (the 1.999999999999).
            out.push(("coincident circles", [0.0, 0.0, FRAC_PI_2, 2.0 + e, 0.0, -FRAC_PI_2, 1.0]));
            out.push(("coincident circles", [0.0, 0.0, 0.0, 0.0, 2.0 + e, PI, 1.0]));
            // The goal on the start's left circle, a third of a turn on, moved e off.
            let (s, c) = (2.0 * PI / 3.0).sin_cos();
            out.push(("on the circle", [0.0, 0.0, 0.0, s * (1.0 + e), 1.0 - c * (1.0 + e), 2.0 * PI / 3.0, 1.0]));
            // Tangent circles: RSL's circles 2r + e apart (the 3.999999999999)
            // and LSR's.
            out.push(("tangent circles", [0.0, 0.0, FRAC_PI_2, 4.0 + e, 0.0, FRAC_PI_2, 1.0]));
            out.push(("tangent circles", [0.0, 0.0, 0.0, 0.0, -4.0 - e, 0.0, 1.0]));
            out.push(("tangent circles, r = 2.5", [0.0, 0.0, 0.0, 0.0, 10.0 + e, 0.0, 2.5]));
            // The CCC limit: the left circles 4r + e apart, goal heading back.
            out.push(("CCC limit", [0.0, 0.0, 0.0, 4.0 + e, 2.0, PI, 1.0]));
            out.push(("CCC limit", [0.0, 0.0, 0.0, 4.0 + e, -2.0, PI, 1.0]));
            out.push(("CCC limit, r = 3", [0.0, 0.0, 0.0, 12.0 + e, 6.0, PI, 3.0]));
        }
    }
    out
}

/// Headings a few ulps apart, at zero distance and at a short one.
fn ulp_headings() -> Vec<(&'static str, [f64; 7])> {
    use std::f64::consts::FRAC_PI_2;
    let mut out = Vec::new();
    for theta in [0.0, 1.0, FRAC_PI_2, 3.0, -2.5] {
        for k in [1u32, 2, 10, 1000] {
            for dir in [1.0, -1.0] {
                let h = theta;
                let mut t = theta;
                for _ in 0..k {
                    t = if dir > 0.0 { t.next_up() } else { t.next_down() };
                }
                out.push(("headings ulps apart", [0.0, 0.0, h, 0.0, 0.0, t, 1.0]));
                let (s, c) = theta.sin_cos();
                out.push(("headings ulps apart", [0.0, 0.0, h, 1e-9 * c, 1e-9 * s, t, 1.0]));
            }
        }
    }
    out
}

/// The goal on a start turning circle with the heading along it, whole turns added
/// (the heading's rounding then nudges it off the tangent by ~1e-14 either way, which
/// can call for a loop), and nudged by a hair in position.
fn on_turning_circles() -> Vec<(&'static str, [f64; 7])> {
    let mut out = Vec::new();
    {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for i in 0..240 {
            let start =
                Pose::new(rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0), rng.random_range(-7.0..7.0));
            let r = rng.random_range(0.05..20.0);
            let turn = if i % 2 == 0 { geometry::Turn::Left } else { geometry::Turn::Right };
            let circle = start.turning_circle(r, turn);
            let on = circle.center + r * geometry::direction(rng.random_range(0.0..std::f64::consts::TAU));
            let dir = circle.direction_at(on);
            let wraps = [0.0, 0.0, 3.0, -56.0, 1e6][i % 5];
            let heading = dir.y.atan2(dir.x) + wraps * std::f64::consts::TAU;
            let nudge = [0.0, 1e-15, 1e-12, 1e-9][i / 5 % 4];
            let g = on + glam::DVec2::splat(nudge);
            let q = [start.position.x, start.position.y, start.heading, g.x, g.y, heading, r];
            out.push(("on a turning circle", q));
        }
        // Found by the property test when the f64 solver still snapped: the heading
        // is 8.3e-15 rad past the tangent, so the exact answer loops (5π/2, not π/2).
        out.push((
            "on a turning circle",
            [16.62685056343457, 0.0, 0.0, 17.62685056343457, 1.0, -350.28758087526194, 1.0],
        ));
    }
    out
}

#[test]
fn degenerate_families_match_a_256_bit_reference() {
    let mut hp = Hp::new();
    let queries = families();
    let mut failures = Vec::new();
    let mut per_family: std::collections::BTreeMap<&str, usize> = Default::default();
    for (name, q) in &queries {
        *per_family.entry(name).or_default() += 1;
        match ours(q).and_then(|l| check(&mut hp, *q, l)) {
            Ok(()) => {}
            Err(e) => failures.push(format!("{name}: {e}")),
        }
    }
    println!("{} degenerate queries against the 256-bit reference: {per_family:?}", queries.len());
    assert!(failures.is_empty(), "{} of {} wrong:\n{}", failures.len(), queries.len(), failures.join("\n"));
}

/// The rows the issue named: the seven refused and the two snapped answers.
#[test]
#[allow(clippy::excessive_precision)] // the exact answers' digits, as the issue gives them
fn the_named_edge_rows_are_answered_exactly() {
    let mut hp = Hp::new();
    let rows: [[f64; 7]; 9] = [
        [0.0, 0.0, 0.0, 1e-15, 0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0, 1e-12, 0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0, 1e-9, 0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0, 0.0, 1e-12, 0.0, 1.0],
        [0.0, 0.0, 0.0, 0.0, 1e-9, 0.0, 1.0],
        [0.0, 0.0, 1.0, 5.403023058681398e-10, 8.414709848078965e-10, 1.0, 1.0],
        [0.0, 0.0, 1.0, 5.403023058681398e-13, 8.414709848078965e-13, 1.0, 1.0],
        [0.0, 0.0, std::f64::consts::FRAC_PI_2, 1.999999999999, 0.0, -std::f64::consts::FRAC_PI_2, 1.0],
        [0.0, 0.0, std::f64::consts::FRAC_PI_2, 3.999999999999, 0.0, std::f64::consts::FRAC_PI_2, 1.0],
    ];
    for q in rows {
        let l = ours(&q).unwrap();
        check(&mut hp, q, l).unwrap();
        println!("{q:?}: {l:.17}");
    }
    let snapped = ours(&rows[7]).unwrap();
    assert!((snapped - 3.1415954821426397).abs() < 1e-12, "{snapped}");
    assert!((ours(&rows[8]).unwrap() - 6.2831881357324324).abs() < 1e-12);
}

/// The reference itself against the library on ordinary random queries (where both
/// are plainly right), so that a wrong reference formula cannot pass silently.
#[test]
fn the_reference_agrees_on_random_queries() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
    let mut hp = Hp::new();
    let mut words = std::collections::BTreeSet::new();
    for _ in 0..400 {
        let mut c = || rng.random_range(-6.0f64..6.0);
        let q = [c(), c(), c(), c(), c(), c(), 0.5 + c().abs() / 3.0];
        let path = DubinsPath::shortest(pose(&q, 0), pose(&q, 1), q[6]).unwrap();
        words.insert(path.word().to_string());
        check(&mut hp, q, path.length()).unwrap();
    }
    assert_eq!(words.len(), 6, "every word wins somewhere: {words:?}");
}

/// The double-double solver alone equals the fast one on random queries, and on the
/// families equals the reference (it decides every fragile query).
#[test]
fn the_double_double_solver_alone_is_right_everywhere() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(41);
    for _ in 0..20_000 {
        let mut c = || rng.random_range(-20.0f64..20.0);
        let (a, b) = (Pose::new(c(), c(), c()), Pose::new(c(), c(), c()));
        let r = 0.1 + c().abs() / 4.0;
        let fast = DubinsPath::shortest(a, b, r).unwrap().length();
        let dd = DubinsPath::shortest_double_double(a, b, r).unwrap().length();
        assert!((fast - dd).abs() <= 1e-9 * fast.max(1.0), "{a:?} {b:?} {r}: {fast} vs {dd}");
    }
    let mut hp = Hp::new();
    for (name, q) in families().into_iter().step_by(5) {
        let l = DubinsPath::shortest_double_double(pose(&q, 0), pose(&q, 1), q[6]).unwrap().length();
        check(&mut hp, q, l).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// Ordinary queries never pay for the fallback: none of 10,000 seeded random queries
/// (as in the benchmark: positions in [-10, 10]², radii log-uniform in [0.1, 10]) is
/// handed to the double-double solver.
#[test]
fn ordinary_queries_are_decided_in_f64() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut fallbacks = 0;
    for _ in 0..10_000 {
        let mut c = || rng.random_range(-10.0f64..10.0);
        let (a, b) = (Pose::new(c(), c(), c()), Pose::new(c(), c(), c()));
        let r = 10f64.powf(rng.random_range(-1.0..1.0));
        fallbacks += usize::from(!DubinsPath::decided_in_f64(a, b, r).unwrap());
    }
    println!("{fallbacks} of 10,000 random queries fell back to double-double");
    assert_eq!(fallbacks, 0);
}
