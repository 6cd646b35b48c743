//! The known-map planner against brute-force enumeration of circle sequences, the
//! Dubins answer with no obstacles, and a hand-computed case.

use geometry::{Arc, Circle, DVec2, DirectedCircle, DubinsPath, Line, Path, Pose, Segment, Turn};
use planner::{PlanError, TangentGraph};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;

use crate::fixed_config;

/// Whether every segment keeps out of every circle (touching allowed).
fn clear(segments: &[Segment], circles: &[Circle]) -> bool {
    segments
        .iter()
        .all(|s| s.length() <= 0.0 || circles.iter().all(|c| s.distance_to_point(c.center) >= c.radius - 1e-9))
}

fn path_clear(path: &Path, circles: &[Circle]) -> bool {
    clear(path.segments(), circles)
}

/// The shortest collision-free path of the family by enumeration: every Dubins word,
/// and every sequence of up to `depth` distinct circles in every direction with every
/// start and goal turn.
fn brute_force(start: Pose, goal: Pose, r: f64, circles: &[Circle], depth: usize) -> Option<f64> {
    let mut best: Option<f64> = None;
    let mut consider = |len: f64| best = Some(best.map_or(len, |b: f64| b.min(len)));
    for p in DubinsPath::each_word(start, goal, r).unwrap().into_iter().flatten() {
        if clear(p.segments(), circles) {
            consider(p.length());
        }
    }
    let followable: Vec<usize> = (0..circles.len()).filter(|&i| circles[i].radius >= r).collect();
    // Every sequence of up to `depth` distinct circles, each in either direction.
    let mut sequences: Vec<Vec<(usize, Turn)>> = Vec::new();
    let mut frontier: Vec<Vec<(usize, Turn)>> = vec![vec![]];
    for _ in 0..depth {
        let mut next = Vec::new();
        for s in &frontier {
            for &i in followable.iter().filter(|i| s.iter().all(|(j, _)| j != *i)) {
                for t in [Turn::Left, Turn::Right] {
                    let mut longer = s.clone();
                    longer.push((i, t));
                    next.push(longer);
                }
            }
        }
        sequences.extend(next.iter().cloned());
        frontier = next;
    }
    for seq in &sequences {
        for ts in [Turn::Left, Turn::Right] {
            for tg in [Turn::Left, Turn::Right] {
                let mut chain = vec![start.turning_circle(r, ts)];
                chain.extend(seq.iter().map(|(i, t)| circles[*i].directed(*t)));
                chain.push(goal.turning_circle(r, tg));
                if let Some(segments) = build(&chain, start, goal)
                    && clear(&segments, circles)
                {
                    consider(segments.iter().map(Segment::length).sum());
                }
            }
        }
    }
    best
}

/// The path along a chain of directed circles: arc, tangent, arc, ..., arc.
fn build(chain: &[DirectedCircle], start: Pose, goal: Pose) -> Option<Vec<Segment>> {
    let mut segments = Vec::new();
    let mut dir = start.direction();
    for pair in chain.windows(2) {
        let t = pair[0].tangent_to(&pair[1])?;
        segments.push(Segment::Arc(Arc::between_directions(pair[0], dir, t.direction)));
        segments.push(Segment::Line(Line { start: t.start, direction: t.direction, length: t.length }));
        dir = t.direction;
    }
    segments.push(Segment::Arc(Arc::between_directions(*chain.last()?, dir, goal.direction())));
    Some(segments)
}

fn scene() -> impl Strategy<Value = (Pose, Pose, f64, Vec<Circle>)> {
    let circle = (8.0..32.0f64, -8.0..8.0f64, 1.0..3.0f64);
    (-PI..PI, -8.0..8.0f64, -PI..PI, 0.5..3.0f64, proptest::collection::vec(circle, 1..=3))
        .prop_map(|(h0, gy, h1, r, cs)| {
            let circles: Vec<Circle> = cs.into_iter().map(|(x, y, k)| Circle::new(DVec2::new(x, y), k * r)).collect();
            (Pose::new(0.0, 0.0, h0), Pose::new(40.0, gy, h1), r, circles)
        })
        .prop_filter("start and goal outside the circles", |(s, g, _, cs)| {
            cs.iter().all(|c| {
                c.center.distance(s.position) > c.radius + 0.1 && c.center.distance(g.position) > c.radius + 0.1
            })
        })
}

static TALLY: [AtomicUsize; 3] = [AtomicUsize::new(0), AtomicUsize::new(0), AtomicUsize::new(0)];

proptest! {
    #![proptest_config(fixed_config(400))]

    // Run once, by the test below, which then checks the tally.
    fn never_longer_than_brute_force_and_always_clear((start, goal, r, circles) in scene()) {
        let mut planner = TangentGraph::new();
        let brute = brute_force(start, goal, r, &circles, circles.len());
        match planner.plan(start, goal, r, &circles) {
            Ok(path) => {
                prop_assert!(path_clear(&path, &circles), "planned path enters a circle");
                let end = path.end_pose().unwrap();
                prop_assert!(end.position.distance(goal.position) < 1e-9);
                prop_assert!(end.heading_error(&goal) < 1e-9);
                let b = brute.expect("brute force finds what the planner finds in this family");
                prop_assert!(path.length() <= b + 1e-9, "planner {} longer than brute force {b}", path.length());
                prop_assert!(path.length() >= b - 1e-9, "planner {} shorter than brute force {b}", path.length());
                let dubins = DubinsPath::shortest(start, goal, r).unwrap().length();
                TALLY[usize::from(path.length() > dubins + 1e-9)].fetch_add(1, Ordering::Relaxed);
            }
            Err(PlanError::NoPath) => {
                prop_assert!(brute.is_none(), "brute force found {brute:?}");
                TALLY[2].fetch_add(1, Ordering::Relaxed);
            }
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        }
    }
}

#[test]
fn brute_force_comparison_exercises_detours() {
    never_longer_than_brute_force_and_always_clear();
    let [direct, detour, none] = TALLY.each_ref().map(|t| t.load(Ordering::Relaxed));
    println!("known-map vs brute force: {direct} direct Dubins, {detour} around circles, {none} without path");
    assert!(detour >= 100, "too few scenes need the circles: {detour}");
}

#[test]
fn no_obstacles_gives_the_dubins_path() {
    let mut planner = TangentGraph::new();
    for (a, b, r) in [
        (Pose::new(0.0, 0.0, 0.0), Pose::new(10.0, 5.0, 1.0), 2.0),
        (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 0.0, 3.1), 3.0),
        (Pose::new(3.0, 3.0, 1.0), Pose::new(3.0, 3.0, 1.0), 1.0),
    ] {
        let path = planner.plan(a, b, r, &[]).unwrap();
        let dubins = DubinsPath::shortest(a, b, r).unwrap();
        assert!((path.length() - dubins.length()).abs() < 1e-12, "{} vs {}", path.length(), dubins.length());
    }
}

// One circle of radius 3 centred between start and goal, r = 1: the path turns left
// onto an inner tangent, follows the circle clockwise over the top and comes down
// symmetrically. Length 8α + 2√85, with α the tangent's angle (see below).
#[test]
fn hand_computed_single_circle() {
    let s85 = 85f64.sqrt();
    // Inner tangent from the start's left circle (centre (0,1), r 1) to the clockwise
    // circle (centre (10,0), radius 3): D = (10,-1), k = -4, l = sqrt(101 - 16) = √85,
    // u = (l D - k perp D) / |D|², perp D = (1, 10).
    let u = DVec2::new(10.0 * s85 + 4.0, 40.0 - s85) / 101.0;
    assert!((u.length() - 1.0).abs() < 1e-15);
    let alpha = u.y.atan2(u.x);
    let expected = 8.0 * alpha + 2.0 * s85;
    let circles = [Circle::new(DVec2::new(10.0, 0.0), 3.0)];
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(20.0, 0.0, 0.0));
    let path = TangentGraph::new().plan(start, goal, 1.0, &circles).unwrap();
    assert!((path.length() - expected).abs() < 1e-9, "{} vs {expected}", path.length());
    let brute = brute_force(start, goal, 1.0, &circles, 1).unwrap();
    assert!((brute - expected).abs() < 1e-9);
}

#[test]
fn walled_in_goal_has_no_path() {
    // The goal inside a circle.
    let circles = [Circle::new(DVec2::new(20.0, 0.0), 3.0)];
    let r = TangentGraph::new().plan(Pose::new(0.0, 0.0, 0.0), Pose::new(20.0, 0.0, 0.0), 1.0, &circles);
    assert_eq!(r, Err(PlanError::NoPath));
    // Bad input is typed.
    let r = TangentGraph::new().plan(Pose::new(0.0, 0.0, 0.0), Pose::new(20.0, 0.0, 0.0), -1.0, &[]);
    assert!(matches!(r, Err(PlanError::Invalid(_))));
}

#[test]
fn small_circles_block_but_are_not_followed() {
    // A circle smaller than r on the straight line: the path goes around it on other
    // circles (here a big one beside it) without riding the small one.
    let circles = [Circle::new(DVec2::new(10.0, 0.0), 0.5), Circle::new(DVec2::new(10.0, 4.0), 2.5)];
    let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(20.0, 0.0, 0.0));
    let path = TangentGraph::new().plan(start, goal, 2.0, &circles).unwrap();
    assert!(path_clear(&path, &circles));
    assert!(path.length() > 20.0);
    for s in path.segments() {
        if let Segment::Arc(a) = s {
            assert!(a.circle.center.distance(circles[0].center) > 1e-9, "the small circle is not followed");
        }
    }
}
