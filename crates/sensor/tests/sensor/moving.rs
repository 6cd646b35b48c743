//! Moving obstacles: the swept distance against dense sampling and against the
//! closed-form closest approach of a straight flight and a moving circle; rays and
//! clearances at a time against a world rebuilt where the obstacles then are.

use geometry::{Arc, DVec2, DirectedCircle, Line, Segment, Turn, direction};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensor::{CONTACT_EPS, MOVING_TOLERANCE, Motion, Obstacle, World, swept_distance};

use crate::random_world;

fn random_motion(rng: &mut ChaCha8Rng, obstacle: &Obstacle, top_speed: f64) -> Motion {
    let velocity = rng.random_range(0.0..top_speed) * direction(rng.random_range(0.0..std::f64::consts::TAU));
    if rng.random_bool(0.5) {
        Motion::linear(velocity).unwrap()
    } else {
        // A region a little larger than the box, so that it reflects often.
        let (lo, hi) = obstacle.aabb();
        let room = DVec2::new(rng.random_range(0.0..3.0), rng.random_range(0.0..3.0));
        let shift = DVec2::new(rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
        Motion::bounce(velocity, (lo, hi), (lo - room * shift, hi + room * (DVec2::ONE - shift))).unwrap()
    }
}

fn random_piece(rng: &mut ChaCha8Rng, start: DVec2, length: f64) -> Segment {
    let start_direction = direction(rng.random_range(0.0..std::f64::consts::TAU));
    if rng.random_bool(0.4) {
        Segment::Line(Line { start, direction: start_direction, length })
    } else {
        let radius = rng.random_range(0.3..20.0);
        let turn = if rng.random_bool(0.5) { Turn::Left } else { Turn::Right };
        let circle = DirectedCircle::through(start, start_direction, radius, turn);
        Segment::Arc(Arc::new(circle, start_direction, (length / radius).min(6.2)))
    }
}

#[test]
fn swept_distance_brackets_dense_sampling() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let world = random_world(3, 40);
    let (mut contacts, mut near) = (0, 0);
    for case in 0..4000 {
        let obstacle = &world.obstacles()[rng.random_range(0..world.len())];
        let speed = rng.random_range(0.5..30.0);
        let motion = random_motion(&mut rng, obstacle, 3.0 * speed);
        let c = obstacle.enclosing_circle();
        let start = c.center + (c.radius + rng.random_range(-1.0..4.0)) * direction(rng.random_range(0.0..6.3));
        let length = if rng.random_bool(0.5) { rng.random_range(0.01..0.2) } else { rng.random_range(0.2..20.0) };
        let seg = random_piece(&mut rng, start, length);
        let t0 = rng.random_range(0.0..50.0);
        let d = swept_distance(obstacle, &motion, &seg, t0, speed, f64::INFINITY);
        let n = 20_000;
        let duration = seg.length() / speed;
        let mut sampled = f64::INFINITY;
        let mut inside = false;
        for i in 0..=n {
            let s = seg.length() * f64::from(i) / f64::from(n);
            let p = seg.point_at(s) - motion.offset(t0 + s / speed);
            sampled = sampled.min(obstacle.distance_to_point(p));
            inside |= obstacle.contains(p);
        }
        let lipschitz = speed + motion.speed();
        let slack = lipschitz * duration / f64::from(n) / 2.0 + MOVING_TOLERANCE + 1e-12;
        assert!(d >= 0.0);
        assert!(d <= sampled + 1e-12, "case {case}: {d} above the sampled minimum {sampled}");
        assert!(sampled - d <= slack, "case {case}: {d} far below the sampled minimum {sampled} (slack {slack})");
        if inside {
            assert!(d < CONTACT_EPS, "case {case}: sampling found contact, the swept check {d}");
            contacts += 1;
        } else if d < 0.5 {
            near += 1;
        }
    }
    println!("4,000 moving ticks: {contacts} in contact, {near} within 0.5 m");
    assert!(contacts > 200 && near > 100, "the cases test contact and near misses");
}

#[test]
fn straight_flight_against_a_moving_circle_is_analytic() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for case in 0..5000 {
        let radius = rng.random_range(0.5..10.0);
        let center = DVec2::new(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0));
        let circle = Obstacle::circle(center, radius).unwrap();
        let u = rng.random_range(0.0..6.0) * direction(rng.random_range(0.0..6.3));
        let motion = Motion::linear(u).unwrap();
        let speed = rng.random_range(0.5..4.0);
        let line = Line { start: DVec2::ZERO, direction: direction(rng.random_range(0.0..6.3)), length: 60.0 };
        let t0 = rng.random_range(0.0..5.0);
        // Relative position at τ after t0: p0 + w τ.
        let p0 = line.start - (center + u * t0);
        let w = speed * line.direction - u;
        let duration = line.length / speed;
        let tau = if w.length_squared() > 0.0 { (-p0.dot(w) / w.length_squared()).clamp(0.0, duration) } else { 0.0 };
        let analytic = ((p0 + w * tau).length() - radius).max(0.0);
        let d = swept_distance(&circle, &motion, &Segment::Line(line), t0, speed, f64::INFINITY);
        assert!((d - analytic).abs() < 1e-9, "case {case}: {d} against {analytic}");
    }
}

/// Field `seed`'s 30 obstacles, each moving (at up to 4 m/s) with probability `moving`.
fn random_moving_world(rng: &mut ChaCha8Rng, seed: u64, moving: f64) -> World {
    let base = random_world(seed, 30);
    let motions: Vec<Motion> = base
        .obstacles()
        .iter()
        .map(|o| if rng.random_bool(moving) { random_motion(rng, o, 4.0) } else { Motion::Static })
        .collect();
    World::moving(base.obstacles().to_vec(), motions).unwrap()
}

#[test]
fn queries_at_a_time_equal_the_world_rebuilt_then() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for seed in 0..20 {
        let world = random_moving_world(&mut rng, seed, 0.5);
        for _ in 0..50 {
            let t = rng.random_range(0.0..30.0);
            let snapshot = World::new(
                (0..world.len()).map(|i| world.obstacle_at(sensor::ObstacleId(i as u32), t).unwrap()).collect(),
            );
            let origin = DVec2::new(rng.random_range(-10.0..110.0), rng.random_range(-10.0..110.0));
            let dir = direction(rng.random_range(0.0..6.3));
            let a = world.cast_ray_at(t, origin, dir, 60.0);
            let b = snapshot.cast_ray(origin, dir, 60.0);
            assert_eq!(a.is_some(), b.is_some(), "seed {seed} t {t}");
            if let (Some(a), Some(b)) = (a, b) {
                assert!((a.distance - b.distance).abs() < 1e-9);
                assert!((a.point - b.point).length() < 1e-9);
                let v = world.motion(a.obstacle).velocity(t);
                assert_eq!(a.velocity, v);
            }
            let (_, ca) = world.clearance_at(t, origin).unwrap();
            let (_, cb) = snapshot.clearance(origin).unwrap();
            assert!((ca - cb).abs() < 1e-9);
            assert_eq!(world.containing_at(t, origin).is_some(), snapshot.containing(origin).is_some());
            // A short tick: the swept clearance is the minimum over obstacles.
            let seg = random_piece(&mut rng, origin, 0.1);
            let (_, swept) = world.swept_clearance(&seg, t, 2.0, f64::INFINITY).unwrap();
            let brute = (0..world.len())
                .map(|i| {
                    let id = sensor::ObstacleId(i as u32);
                    swept_distance(world.obstacle(id), &world.motion(id), &seg, t, 2.0, f64::INFINITY)
                })
                .fold(f64::INFINITY, f64::min);
            assert!((swept - brute).abs() <= MOVING_TOLERANCE, "{swept} against {brute}");
        }
    }
}

#[test]
fn an_all_static_world_is_the_static_world() {
    let base = random_world(1, 30);
    let world = World::moving(base.obstacles().to_vec(), vec![Motion::Static; base.len()]).unwrap();
    assert!(world.is_static());
    let seg = Segment::Line(Line { start: DVec2::new(3.0, 4.0), direction: direction(0.7), length: 120.0 });
    assert_eq!(world.swept_clearance(&seg, 5.0, 2.0, 0.0), base.segment_clearance(&seg));
    assert!(World::moving(base.obstacles().to_vec(), vec![]).is_err());
}

/// A window's rays cast against only the movers that `mover_may_enter` keeps (their
/// motion over the window can reach the rays' corridor), after the static obstacles,
/// give what a full cast gives, bit for bit: the events stepping's shortcut.
#[test]
fn rays_among_the_movers_that_may_enter_are_the_full_cast() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let (mut hits, mut kept, mut movers) = (0, 0, 0);
    for seed in 0..20 {
        let world = random_moving_world(&mut rng, seed, 0.7);
        for _ in 0..20 {
            // A window: a line flown from `start` for `length` metres at 2 m/s from `t0`,
            // its rays 30 m long.
            let (t0, length, range) = (rng.random_range(0.0..30.0), rng.random_range(0.0..10.0), 30.0);
            let start = DVec2::new(rng.random_range(-10.0..110.0), rng.random_range(-10.0..110.0));
            let dir = direction(rng.random_range(0.0..6.3));
            let far = start + (length + range + 1e-6) * dir;
            let corridor = (start.min(far), start.max(far));
            let times = (t0, t0 + length / 2.0);
            let near: Vec<_> = world.movers().filter(|id| world.mover_may_enter(*id, corridor, times, 1e-6)).collect();
            kept += near.len();
            movers += world.movers().count();
            for k in 0..=10 {
                let s = length * f64::from(k) / 10.0;
                let (t, origin) = (t0 + s / 2.0, start + s * dir);
                let full = world.cast_ray_at(t, origin, dir, range);
                let first = world.cast_ray_static(origin, dir, range);
                let among = world.cast_ray_among(t, origin, dir, range, first, near.iter().copied());
                assert_eq!(format!("{full:?}"), format!("{among:?}"), "seed {seed}, t {t}");
                hits += usize::from(full.is_some());
            }
        }
    }
    println!("4,400 rays among 20 moving worlds: {hits} hits, the same bit for bit; {kept} of {movers} movers kept");
    assert!(hits > 500 && kept * 2 < movers, "{hits} hits, {kept} of {movers} kept");
}
