//! Ray hits against analytic answers, one shape at a time.

use std::f64::consts::{FRAC_PI_4, SQRT_2};

use geometry::DVec2;
use sensor::{Arms, Obstacle, ObstacleId, World};

fn hit(obstacle: Obstacle, origin: DVec2, direction: DVec2) -> Option<(f64, DVec2, DVec2)> {
    let world = World::new(vec![obstacle]);
    world.cast_ray(origin, direction.normalize(), 100.0).map(|h| {
        assert_eq!(h.obstacle, ObstacleId(0));
        (h.distance, h.point, h.normal)
    })
}

fn close(a: DVec2, b: DVec2) -> bool {
    a.distance(b) < 1e-9
}

#[test]
fn circle_hit_distance_point_and_normal() {
    let (d, p, n) = hit(Obstacle::circle(DVec2::ZERO, 2.0).unwrap(), DVec2::new(-10.0, 0.0), DVec2::X).unwrap();
    assert!((d - 8.0).abs() < 1e-12);
    assert!(close(p, DVec2::new(-2.0, 0.0)) && close(n, -DVec2::X));
    // Off-centre: the chord at height 1 enters at x = -sqrt(3).
    let (d, _, n) = hit(Obstacle::circle(DVec2::ZERO, 2.0).unwrap(), DVec2::new(-10.0, 1.0), DVec2::X).unwrap();
    assert!((d - (10.0 - 3f64.sqrt())).abs() < 1e-12);
    assert!(close(n, DVec2::new(-(3f64.sqrt()) / 2.0, 0.5)));
    // A miss and a hit beyond range.
    assert!(hit(Obstacle::circle(DVec2::ZERO, 2.0).unwrap(), DVec2::new(-10.0, 2.5), DVec2::X).is_none());
    let world = World::new(vec![Obstacle::circle(DVec2::ZERO, 2.0).unwrap()]);
    assert!(world.cast_ray(DVec2::new(-10.0, 0.0), DVec2::X, 7.9).is_none());
}

#[test]
fn rotated_rectangle_hits_its_corner_side() {
    // A 2 x 2 square rotated 45°: a diamond with corners at distance sqrt(2).
    let square = Obstacle::rectangle(DVec2::ZERO, 2.0, 2.0, FRAC_PI_4).unwrap();
    let (d, p, _) = hit(square.clone(), DVec2::new(-10.0, 0.0), DVec2::X).unwrap();
    assert!((d - (10.0 - SQRT_2)).abs() < 1e-12 && close(p, DVec2::new(-SQRT_2, 0.0)));
    // Straight down onto the upper-right face at x = 0.5: y = sqrt(2) - 0.5.
    let (d, _, n) = hit(square, DVec2::new(0.5, 10.0), -DVec2::Y).unwrap();
    assert!((d - (10.0 - (SQRT_2 - 0.5))).abs() < 1e-12);
    assert!(close(n, DVec2::new(1.0, 1.0) / SQRT_2));
}

#[test]
fn convex_polygon_triangle() {
    let tri = Obstacle::convex_polygon(vec![DVec2::new(0.0, 0.0), DVec2::new(4.0, 0.0), DVec2::new(0.0, 4.0)]).unwrap();
    // Along the diagonal towards the hypotenuse x + y = 4 from (5, 5).
    let (d, p, n) = hit(tri, DVec2::new(5.0, 5.0), DVec2::new(-1.0, -1.0)).unwrap();
    assert!((d - 3.0 * SQRT_2).abs() < 1e-12 && close(p, DVec2::new(2.0, 2.0)));
    assert!(close(n, DVec2::new(1.0, 1.0) / SQRT_2));
}

#[test]
fn l_shape_ray_passes_the_notch() {
    // L in [-2,2]² with the upper-right removed (arms 1 thick).
    let l = Obstacle::l_shape(Arms { center: DVec2::ZERO, width: 4.0, height: 4.0, thickness: 1.0, rotation: 0.0 })
        .unwrap();
    // From the right at y = 1: through the notch to the vertical arm's face x = -1.
    let (d, p, n) = hit(l.clone(), DVec2::new(10.0, 1.0), -DVec2::X).unwrap();
    assert!((d - 11.0).abs() < 1e-12 && close(p, DVec2::new(-1.0, 1.0)) && close(n, DVec2::X));
    // At y = -1.5: the bottom arm's end at x = 2.
    let (d, _, _) = hit(l, DVec2::new(10.0, -1.5), -DVec2::X).unwrap();
    assert!((d - 8.0).abs() < 1e-12);
}

#[test]
fn u_shape_pocket_floor() {
    // 6 x 4 U open towards +y, walls 1 thick: the pocket floor is at y = -1.
    let u = Obstacle::u_shape(Arms { center: DVec2::ZERO, width: 6.0, height: 4.0, thickness: 1.0, rotation: 0.0 })
        .unwrap();
    let (d, p, n) = hit(u.clone(), DVec2::new(0.0, 10.0), -DVec2::Y).unwrap();
    assert!((d - 11.0).abs() < 1e-12 && close(p, DVec2::new(0.0, -1.0)) && close(n, DVec2::Y));
    // From below: the outer bottom at y = -2.
    let (d, _, n) = hit(u, DVec2::new(0.0, -10.0), DVec2::Y).unwrap();
    assert!((d - 8.0).abs() < 1e-12 && close(n, -DVec2::Y));
}

#[test]
fn ray_from_inside_hits_at_zero() {
    let world = World::new(vec![Obstacle::circle(DVec2::ZERO, 2.0).unwrap()]);
    let h = world.cast_ray(DVec2::new(0.5, 0.0), DVec2::X, 10.0).unwrap();
    assert_eq!(h.distance, 0.0);
}

#[test]
fn nearest_of_two_is_reported() {
    let world = World::new(vec![
        Obstacle::circle(DVec2::new(20.0, 0.0), 1.0).unwrap(),
        Obstacle::circle(DVec2::new(10.0, 0.0), 1.0).unwrap(),
    ]);
    let h = world.cast_ray(DVec2::ZERO, DVec2::X, 100.0).unwrap();
    assert_eq!(h.obstacle, ObstacleId(1));
    assert!((h.distance - 9.0).abs() < 1e-12);
}
