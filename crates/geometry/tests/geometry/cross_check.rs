//! Our Dubins paths against an independent implementation, the `dubins_paths` crate
//! (a port of Andrew Walker's C library), on 100,000 seeded random queries.
//!
//! Agreement within 1e-9 relative is expected everywhere except where the reference
//! makes a zero-length arc into a full circle (its `mod2pi(-ε) = 2π - ε`): there it is
//! longer than us by a whole multiple of 2π·radius, which the test checks exactly
//! and counts.

use std::f64::consts::TAU;

use dubins_paths::PathType;
use dubins_paths::f64::{DubinsPath as TheirPath, PosRot};
use geometry::{DubinsPath, DubinsWord, Pose};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn theirs(a: Pose, b: Pose, r: f64) -> Option<f64> {
    let q0 = PosRot::from_floats(a.position.x, a.position.y, a.heading);
    let q1 = PosRot::from_floats(b.position.x, b.position.y, b.heading);
    TheirPath::shortest_from(q0, q1, r).ok().map(|p| p.length())
}

fn their_word(a: Pose, b: Pose, r: f64, word: DubinsWord) -> Option<f64> {
    let q0 = PosRot::from_floats(a.position.x, a.position.y, a.heading);
    let q1 = PosRot::from_floats(b.position.x, b.position.y, b.heading);
    let t = match word {
        DubinsWord::LSL => PathType::LSL,
        DubinsWord::RSR => PathType::RSR,
        DubinsWord::LSR => PathType::LSR,
        DubinsWord::RSL => PathType::RSL,
        DubinsWord::RLR => PathType::RLR,
        DubinsWord::LRL => PathType::LRL,
    };
    TheirPath::new(q0, q1, r, t).ok().map(|p| p.length())
}

fn relative_gap(ours: f64, theirs: f64) -> f64 {
    (ours - theirs).abs() / ours.abs().max(theirs.abs()).max(1e-300)
}

/// Whether `theirs` is `ours` plus a whole, non-zero number of turns of radius `r`.
fn is_extra_loop(ours: f64, theirs: f64, r: f64) -> bool {
    let turns = (theirs - ours) / (TAU * r);
    turns.round() >= 1.0 && (turns - turns.round()).abs() * TAU * r <= 1e-9 * theirs.max(1.0)
}

#[derive(Default, Debug)]
struct Tally {
    agree: usize,
    their_extra_loop: usize,
}

fn compare(a: Pose, b: Pose, r: f64, tally: &mut Tally) {
    let ours = DubinsPath::shortest(a, b, r).expect("valid query").length();
    let reference = theirs(a, b, r).expect("reference finds a path");
    if relative_gap(ours, reference) <= 1e-9 {
        tally.agree += 1;
    } else if is_extra_loop(ours, reference, r) {
        tally.their_extra_loop += 1;
    } else {
        panic!("unexplained disagreement for {a:?} -> {b:?}, r = {r}: ours {ours}, theirs {reference}");
    }
}

#[test]
fn agrees_with_dubins_paths_on_100k_random_queries() {
    let mut rng = ChaCha8Rng::seed_from_u64(20_261_213);
    let mut tally = Tally::default();
    for _ in 0..100_000 {
        let mut pose =
            || Pose::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0), rng.random_range(-TAU..TAU));
        let (a, b) = (pose(), pose());
        let r = 10f64.powf(rng.random_range(-1.0..1.0));
        compare(a, b, r, &mut tally);
    }
    println!("100k random queries: {tally:?}");
    assert_eq!(tally.agree + tally.their_extra_loop, 100_000);
    // On generic random queries no arc has length zero, so all should agree.
    assert!(tally.agree >= 99_990, "{tally:?}");
}

#[test]
fn each_word_agrees_with_dubins_paths() {
    // Per word: CSC words agree (or theirs has an extra loop); for CCC words we try
    // both middle circles, so ours is never longer.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut compared = 0;
    for _ in 0..20_000 {
        let mut pose =
            || Pose::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0), rng.random_range(0.0..TAU));
        let (a, b) = (pose(), pose());
        let r = 10f64.powf(rng.random_range(-0.5..0.7));
        for word in DubinsWord::ALL {
            let ours = DubinsPath::with_word(a, b, r, word).ok().map(|p| p.length());
            let reference = their_word(a, b, r, word);
            match (ours, reference) {
                (Some(o), Some(t)) => {
                    compared += 1;
                    if word.is_ccc() {
                        assert!(o <= t * (1.0 + 1e-9) + 1e-12, "{word}: ours {o} > theirs {t}");
                    } else {
                        assert!(relative_gap(o, t) <= 1e-9 || is_extra_loop(o, t, r), "{word}: {o} vs {t}");
                    }
                }
                (None, None) => {}
                // Existence may differ only at exact tangency, which random draws miss.
                (o, t) => panic!("{word} existence differs for {a:?} {b:?} {r}: ours {o:?} theirs {t:?}"),
            }
        }
    }
    assert!(compared > 80_000);
}

/// Degenerate queries where the reference is known to add a loop: ours is exact.
#[test]
fn degenerate_queries_explained() {
    use std::f64::consts::{FRAC_PI_2, PI};
    let cases = [
        // (start, goal, radius, exact length)
        (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 1.0, FRAC_PI_2), 1.0, FRAC_PI_2),
        (Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.0, 0.0), 1.0, 0.0),
        (Pose::new(0.0, 0.0, 0.0), Pose::new(5.0, 0.0, 0.0), 1.0, 5.0),
        (Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, -4.0, PI), 2.0, 2.0 * PI),
        (Pose::new(2.0, 3.0, 1e8), Pose::new(2.0, 3.0, 1e8), 0.7, 0.0),
        // Straight then a quarter turn (zero first arc).
        (Pose::new(0.0, 0.0, 0.0), Pose::new(4.0, 1.0, FRAC_PI_2), 1.0, 3.0 + FRAC_PI_2),
        // Quarter turn then straight (zero last arc).
        (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 4.0, FRAC_PI_2), 1.0, FRAC_PI_2 + 3.0),
    ];
    let mut loops = 0;
    for (a, b, r, exact) in cases {
        let ours = DubinsPath::shortest(a, b, r).unwrap().length();
        assert!((ours - exact).abs() <= 1e-9 * exact.max(1.0), "{a:?} {b:?}: {ours} vs {exact}");
        let reference = theirs(a, b, r).unwrap();
        if relative_gap(ours, reference) > 1e-9 {
            assert!(is_extra_loop(ours, reference, r), "{a:?} {b:?}: theirs {reference}");
            loops += 1;
        }
    }
    println!("degenerate cases where the reference adds a loop: {loops}");
    assert!(loops >= 1, "the quarter-turn case is the documented reference bug");
}
