//! Circle fits on random circles: exact on exact points, within the noise on noisy
//! ones, and the enclosing circle against brute force.

use geometry::{Circle, CircleMoments, DVec2, circumcircle, direction, fit_circle, min_enclosing_circle};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::fixed_config;

proptest! {
    #![proptest_config(fixed_config(2000))]

    #[test]
    fn running_moments_fit_like_fit_circle(
        cx in -1e5..1e5f64, cy in -1e5..1e5f64, r in 0.5..50.0f64,
        a0 in 0.0..6.2f64, arc in 0.5..6.0f64, n in 3usize..200, noise in 0.0..0.3f64, seed in 0u64..1000,
    ) {
        // A sensor's view of an obstacle: points along an arc of it, with noise, far
        // from the origin. The running sums must give fit_circle's answer.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let c0 = DVec2::new(cx, cy);
        let points: Vec<DVec2> = (0..n)
            .map(|i| {
                let a = a0 + arc * i as f64 / n as f64;
                c0 + (r + noise * rng.random_range(-1.0..1.0)) * direction(a)
            })
            .collect();
        let mut moments = CircleMoments::new();
        points.iter().for_each(|p| moments.push(*p));
        match (fit_circle(&points), moments.fit()) {
            (Ok(a), Ok(b)) => {
                let tol = 1e-7 * (1.0 + a.radius);
                prop_assert!(a.center.distance(b.center) < tol, "{a:?} vs {b:?}");
                prop_assert!((a.radius - b.radius).abs() < tol, "{a:?} vs {b:?}");
            }
            (Err(_), Err(_)) => {}
            (a, b) => prop_assert!(a.is_err() && b.is_err(), "only one fit failed: {a:?} vs {b:?}"),
        }
    }

    #[test]
    fn three_points_of_a_circle_give_the_circle(
        cx in -1e4..1e4f64, cy in -1e4..1e4f64, r in 0.1..100.0f64,
        a0 in 0.0..6.2f64, gap1 in 0.3..2.5f64, gap2 in 0.3..2.5f64,
    ) {
        let c0 = DVec2::new(cx, cy);
        let p = [a0, a0 + gap1, a0 + gap1 + gap2].map(|a| c0 + r * direction(a));
        let c = circumcircle(p[0], p[1], p[2]).unwrap();
        let tol = 1e-9 * (r + c0.length());
        prop_assert!(c.center.distance(c0) < tol, "{:?} vs {c0}", c.center);
        prop_assert!((c.radius - r).abs() < tol);
        let f = fit_circle(&p).unwrap();
        prop_assert!(f.center.distance(c0) < tol);
        prop_assert!((f.radius - r).abs() < tol);
    }

    #[test]
    fn least_squares_is_within_the_noise(
        cx in -100.0..100.0f64, cy in -100.0..100.0f64, r in 1.0..50.0f64,
        span in 1.5..6.2f64, seed in 0u64..1000,
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sigma = 0.01 * r;
        let c0 = DVec2::new(cx, cy);
        let pts: Vec<DVec2> = (0..60)
            .map(|i| {
                let a = span * i as f64 / 59.0;
                let noise = sigma * (rng.random::<f64>() * 2.0 - 1.0);
                c0 + (r + noise) * direction(a)
            })
            .collect();
        let f = fit_circle(&pts).unwrap();
        // Uniform noise of half-width sigma over at least 1.5 rad of arc: a few sigma.
        prop_assert!(f.center.distance(c0) < 10.0 * sigma, "{:?} vs {c0} r {r}", f);
        prop_assert!((f.radius - r).abs() < 10.0 * sigma);
    }

    #[test]
    fn enclosing_circle_encloses_and_is_minimal(seed in 0u64..10_000, n in 1usize..25) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let pts: Vec<DVec2> = (0..n).map(|_| DVec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0))).collect();
        let c = min_enclosing_circle(&pts).unwrap();
        for p in &pts {
            prop_assert!(c.center.distance(*p) <= c.radius + 1e-9);
        }
        // Brute force: the smallest enclosing circle among all pair and triple circles.
        let mut best = f64::INFINITY;
        let encloses = |c: &Circle| pts.iter().all(|p| c.center.distance(*p) <= c.radius + 1e-9);
        for i in 0..n {
            for j in i..n {
                let d = Circle::new((pts[i] + pts[j]) / 2.0, pts[i].distance(pts[j]) / 2.0);
                if encloses(&d) { best = best.min(d.radius); }
                for k in j + 1..n {
                    if let Ok(t) = circumcircle(pts[i], pts[j], pts[k])
                        && encloses(&t) { best = best.min(t.radius); }
                }
            }
        }
        prop_assert!((c.radius - best).abs() < 1e-9, "{} vs brute {}", c.radius, best);
    }
}

#[test]
fn duplicated_points_do_not_break_the_fit() {
    let c0 = DVec2::new(3.0, -1.0);
    let mut pts: Vec<DVec2> = (0..5).map(|i| c0 + 2.0 * direction(i as f64)).collect();
    pts.extend_from_slice(&pts.clone());
    let f = fit_circle(&pts).unwrap();
    assert!(f.center.distance(c0) < 1e-9 && (f.radius - 2.0).abs() < 1e-9);
}
