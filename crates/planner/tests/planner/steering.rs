//! One tick of steering at any curvature in `[-1/r, 1/r]` lands where the closed form
//! says and measures its clearance right, against a 256-bit recomputation
//! (astro-float) that takes the f64 inputs as exact.
//!
//! Regression: `vo`'s straight candidate at r = 9 m was 1.4e-17 1/m, and the flight
//! flew it as an arc of radius 7e16 m through its centre: positions jumped by up to
//! 5.3 m in a tick and swept clearances were meaningless (false collisions). The
//! reference here is the centre form of the arc, in 256 bits, where its cancellation
//! costs nothing; for radii above 1e40 m it is the straight line, which is then the
//! arc to within `L² |k| / 2 < 1e-40` m.

use astro_float::{BigFloat, Consts, RoundingMode};
use geometry::{DVec2, Line, Path, Pose, Segment};
use planner::{Begin, Counters, Decision, Flight, FlightSetup, Observation, Planner, Stepping, Vehicle};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensor::{Obstacle, SensorConfig, World};

use crate::fixed_config;

const P: usize = 256;
const RM: RoundingMode = RoundingMode::ToEven;

fn big(x: f64) -> BigFloat {
    BigFloat::from_f64(x, P)
}

fn small(x: &BigFloat) -> f64 {
    // Through the decimal form: exact enough for a comparison at 1e-9.
    format!("{x}").parse().unwrap()
}

/// The test's vectors: two 256-bit coordinates.
#[derive(Clone)]
struct V(BigFloat, BigFloat);

impl V {
    fn of(p: DVec2) -> V {
        V(big(p.x), big(p.y))
    }
    fn sub(&self, o: &V) -> V {
        V(self.0.sub(&o.0, P, RM), self.1.sub(&o.1, P, RM))
    }
    fn add(&self, o: &V) -> V {
        V(self.0.add(&o.0, P, RM), self.1.add(&o.1, P, RM))
    }
    fn scale(&self, f: &BigFloat) -> V {
        V(self.0.mul(f, P, RM), self.1.mul(f, P, RM))
    }
    fn dot(&self, o: &V) -> BigFloat {
        self.0.mul(&o.0, P, RM).add(&self.1.mul(&o.1, P, RM), P, RM)
    }
    fn cross(&self, o: &V) -> BigFloat {
        self.0.mul(&o.1, P, RM).sub(&self.1.mul(&o.0, P, RM), P, RM)
    }
    fn length(&self) -> BigFloat {
        self.dot(self).sqrt(P, RM)
    }
    fn to_f64(&self) -> DVec2 {
        DVec2::new(small(&self.0), small(&self.1))
    }
}

/// The exact pose after `length` metres at curvature `k` from `(p, h)`, and the exact
/// clearance of that piece to the disc `(c, rho)`.
fn reference(p: DVec2, h: f64, k: f64, length: f64, c: DVec2, rho: f64) -> (DVec2, f64, f64) {
    let mut cc = Consts::new().unwrap();
    let (p0, hb, lb) = (V::of(p), big(h), big(length));
    let d0 = V(hb.cos(P, RM, &mut cc), hb.sin(P, RM, &mut cc));
    let disc = V::of(c);
    let rho = big(rho);
    if k == 0.0 || 1.0 / k.abs() > 1e40 {
        let p1 = p0.add(&d0.scale(&lb));
        // Distance from the centre to the segment p0 p1.
        let along = disc.sub(&p0).dot(&d0);
        let t = if along.is_negative() {
            big(0.0)
        } else if along.cmp(&lb).is_some_and(|o| o > 0) {
            lb
        } else {
            along
        };
        let nearest = p0.add(&d0.scale(&t));
        let clearance = disc.sub(&nearest).length().sub(&rho, P, RM);
        return (p1.to_f64(), h, small(&clearance));
    }
    let kb = big(k);
    let r = big(1.0).div(&kb, P, RM).abs();
    let s = if k > 0.0 { big(1.0) } else { big(-1.0) };
    // Centre: left normal times the signed radius.
    let normal = V(d0.1.neg(), d0.0.clone());
    let centre = p0.add(&normal.scale(&r.mul(&s, P, RM)));
    let h1 = hb.add(&kb.mul(&lb, P, RM), P, RM);
    let d1 = V(h1.cos(P, RM, &mut cc), h1.sin(P, RM, &mut cc));
    let normal1 = V(d1.1.neg(), d1.0.clone());
    let p1 = centre.sub(&normal1.scale(&r.mul(&s, P, RM)));
    // The disc's centre is nearest a point inside the arc when its radial direction
    // lies between the start's and the end's (the sweep is below π here).
    let (r0, r1, u) = (p0.sub(&centre), p1.sub(&centre), disc.sub(&centre));
    let inside = !r0.cross(&u).mul(&s, P, RM).is_negative() && !u.cross(&r1).mul(&s, P, RM).is_negative();
    let clearance = if inside {
        u.length().sub(&r, P, RM).abs().sub(&rho, P, RM)
    } else {
        let a = disc.sub(&p0).length();
        let b = disc.sub(&p1).length();
        let m = if a.cmp(&b).is_some_and(|o| o < 0) { a } else { b };
        m.sub(&rho, P, RM)
    };
    (p1.to_f64(), small(&h1), small(&clearance))
}

/// Begins with a long straight path and steers at `k` from the first tick on.
struct Steer {
    k: f64,
}

impl Planner for Steer {
    fn begin(&mut self, start: Pose, _goal: Pose) -> Begin {
        let line = Line { start: start.position, direction: start.direction(), length: 1e3 };
        Begin::Follow(Path::new(start.heading, [Segment::Line(line)]))
    }
    fn senses(&self) -> bool {
        false
    }
    fn tick(&mut self, _: &Observation<'_>) -> Decision {
        Decision::Steer(self.k)
    }
    fn counters(&self) -> Counters {
        Counters::default()
    }
}

/// The curvatures of the acceptance list, as multiples of `1/r` where they are.
fn curvature(r: f64) -> impl Strategy<Value = f64> {
    let sub = f64::from_bits(1); // the smallest subnormal
    let fixed = prop::sample::select(vec![
        0.0,
        -0.0,
        1e-300,
        -1e-300,
        sub,
        -sub,
        f64::MIN_POSITIVE / 3.0,
        -f64::MIN_POSITIVE / 3.0,
        1e-17 / r,
        -1e-17 / r,
        1.4e-17,
        -1.4e-17,
        1e-12 / r,
        -1e-12 / r,
        1e-6 / r,
        -1e-6 / r,
        1.0 / r,
        -1.0 / r,
    ]);
    // Dense near zero (log-uniform from 1e-30 / r to 1 / r), and anywhere.
    let near =
        (-30.0..0.0f64, any::<bool>()).prop_map(move |(e, neg)| if neg { -1.0 } else { 1.0 } * 10f64.powf(e) / r);
    let any_k = (-1.0..=1.0f64).prop_map(move |u| u / r);
    prop_oneof![2 => fixed, 2 => near, 1 => any_k]
}

/// One tick's inputs.
#[derive(Debug, Clone)]
struct Case {
    /// Turning radius, metres.
    r: f64,
    speed: f64,
    heading: f64,
    k: f64,
    position: DVec2,
    /// The disc beside the tick.
    disc: DVec2,
    rho: f64,
}

prop_compose! {
    fn case()(r in 1.0..15.0f64, speed in 0.5..25.0f64)(
        r in Just(r),
        speed in Just(speed),
        heading in 0.0..std::f64::consts::TAU,
        k in curvature(r),
        // |position| 0, or log-uniform from 1 m to 1e6 m.
        e in -1.0..6.0f64,
        angle in 0.0..std::f64::consts::TAU,
        // The disc: from two ticks behind to three ahead along the tangent, 1.5 to
        // 6 m to either side (a turn at r = 1 m may touch it).
        along in -2.0..3.0f64,
        side in 1.5..6.0f64,
        left in any::<bool>(),
        rho in 0.1..1.0f64,
    ) -> Case {
        let position = if e < 0.0 { DVec2::ZERO } else { 10f64.powf(e) * DVec2::from_angle(angle) };
        let d = geometry::direction(heading);
        let step = speed / RATE;
        let disc = position + along * step * d + if left { side } else { -side } * d.perp();
        Case { r, speed, heading, k, position, disc, rho }
    }
}

/// Sensor ticks per second.
const RATE: f64 = 20.0;

/// Flies one tick of `case` with `stepping`: the pose after it and the episode's
/// minimum clearance so far.
fn fly_one_tick(case: &Case, stepping: Stepping) -> (Pose, f64) {
    let world = World::new(vec![Obstacle::circle(case.disc, case.rho).unwrap()]);
    let start = Pose::from_position(case.position, case.heading);
    let goal = Pose::from_position(case.position + 1e3 * start.direction(), case.heading);
    let setup = FlightSetup {
        vehicle: Vehicle { speed: case.speed, turn_radius: case.r, body_radius: 0.0 },
        sensor: SensorConfig::forward(10.0),
        sensor_rate: RATE,
        max_time: Some(100.0),
        stepping,
    };
    let mut flight = Flight::with_planner(&world, start, goal, setup, Steer { k: case.k }).unwrap();
    flight.step(&mut ChaCha8Rng::seed_from_u64(0));
    let pose = flight.pose();
    (pose, flight.into_log().metrics.min_clearance)
}

/// The angle from `b` to `a`, wrapped to `(-π, π]`.
fn angle_gap(a: f64, b: f64) -> f64 {
    geometry::wrap_pi(a - b)
}

proptest! {
    #![proptest_config(fixed_config(3000))]

    #[test]
    fn one_tick_of_any_curvature_lands_on_the_closed_form(case in case()) {
        let step = case.speed / RATE;
        // The flight clamps to [-1/r, 1/r]; every case is inside it already.
        let (p, h, clearance) = reference(case.position, case.heading, case.k, step, case.disc, case.rho);
        // 1e-9 m, and a few ulps of the coordinates the tick is flown through.
        let tol = 1e-9 + 8.0 * f64::EPSILON * case.position.length();
        for stepping in [Stepping::Ticks, Stepping::Events] {
            let (pose, min_clearance) = fly_one_tick(&case, stepping);
            let off = pose.position.distance(p);
            prop_assert!(off <= tol, "{stepping:?}: landed {off:e} m from the closed form (tolerance {tol:e})");
            let turned = angle_gap(pose.heading, h).abs();
            prop_assert!(turned <= 1e-12, "{stepping:?}: heading off by {turned:e} rad");
            let gap = (min_clearance - clearance.max(0.0)).abs();
            prop_assert!(gap <= tol, "{stepping:?}: clearance {min_clearance} against {clearance} ({gap:e} m)");
        }
    }
}

/// The audit's case: `vo`'s straight candidate at r = 9 m, flown 100 ticks from far
/// out: every tick moves the vehicle its step, and the path stays on the line.
#[test]
fn a_curvature_of_1e_17_flies_the_line_tick_after_tick() {
    let k: f64 = -1.0 / 9.0 + 2.0 * (1.0 / 9.0) * 10.0 / 20.0;
    assert!(k != 0.0 && k.abs() < 1e-16, "the candidate is not the audit's ({k:e})");
    let start = Pose::from_position(DVec2::new(3.0e5, -7.0e5), 0.3);
    let world = World::new(vec![Obstacle::circle(DVec2::new(3.0e5 + 40.0, -7.0e5 + 13.0), 0.5).unwrap()]);
    let goal = Pose::from_position(start.position + 1e3 * start.direction(), 0.3);
    let setup = FlightSetup {
        vehicle: Vehicle { speed: 2.0, turn_radius: 9.0, body_radius: 0.0 },
        sensor: SensorConfig::forward(10.0),
        sensor_rate: RATE,
        max_time: Some(100.0),
        stepping: Stepping::Ticks,
    };
    let mut flight = Flight::with_planner(&world, start, goal, setup, Steer { k }).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut last = start.position;
    for tick in 0..100 {
        assert_eq!(flight.step(&mut rng), None, "tick {tick}");
        let p = flight.pose().position;
        let moved = p.distance(last);
        assert!((moved - 0.1).abs() <= 1e-9, "tick {tick} moved {moved} m");
        let off_line = (p - start.position).perp_dot(start.direction()).abs();
        assert!(off_line <= 1e-9, "tick {tick}: {off_line:e} m off the line");
        last = p;
    }
    let log = flight.into_log();
    // The disc is 13 m to the side, cos/sin of 0.3 mixing it: measure it exactly.
    let line = geometry::Line { start: start.position, direction: start.direction(), length: 10.0 };
    let expected = line.distance_to_point(DVec2::new(3.0e5 + 40.0, -7.0e5 + 13.0)) - 0.5;
    assert!((log.metrics.min_clearance - expected).abs() <= 1e-9, "{} against {expected}", log.metrics.min_clearance);
}
