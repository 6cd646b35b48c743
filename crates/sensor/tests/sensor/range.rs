//! The range sensor: the forward ray, the fan, noise and dropout from a seeded
//! generator.

use geometry::{DVec2, Pose};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensor::{Obstacle, RangeSensor, SensorConfig, World};

fn wall_world() -> World {
    World::new(vec![Obstacle::rectangle(DVec2::new(20.0, 0.0), 2.0, 40.0, 0.0).unwrap()])
}

#[test]
fn forward_ray_sees_the_wall_within_range_only() {
    let world = wall_world();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let sensor = RangeSensor::new(SensorConfig::forward(30.0)).unwrap();
    let hit = sensor.forward(&world, Pose::new(0.0, 0.0, 0.0), &mut rng).unwrap();
    assert!((hit.distance - 19.0).abs() < 1e-12);
    let short = RangeSensor::new(SensorConfig::forward(10.0)).unwrap();
    assert!(short.forward(&world, Pose::new(0.0, 0.0, 0.0), &mut rng).is_none());
    assert!(sensor.forward(&world, Pose::new(0.0, 0.0, std::f64::consts::PI), &mut rng).is_none());
}

#[test]
fn fan_bearings_and_distances() {
    let world = wall_world();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let config = SensorConfig { rays: 5, field_of_view: std::f64::consts::FRAC_PI_2, ..SensorConfig::forward(40.0) };
    let sensor = RangeSensor::new(config).unwrap();
    let mut out = Vec::with_capacity(5);
    sensor.sense(&world, Pose::new(0.0, 0.0, 0.0), &mut rng, &mut out);
    assert_eq!(out.len(), 5);
    for r in &out {
        // Wall face at x = 19: distance 19 / cos(bearing).
        assert!((r.hit.distance - 19.0 / r.bearing.cos()).abs() < 1e-9, "{r:?}");
    }
    assert!((out[0].bearing + std::f64::consts::FRAC_PI_4).abs() < 1e-15);
}

#[test]
fn noise_and_dropout_are_seeded_and_plausible() {
    let world = wall_world();
    let config = SensorConfig { noise_std: 0.5, dropout: 0.25, ..SensorConfig::forward(30.0) };
    let sensor = RangeSensor::new(config).unwrap();
    let run = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..4000)
            .map(|_| sensor.forward(&world, Pose::new(0.0, 0.0, 0.0), &mut rng).map(|h| h.distance))
            .collect::<Vec<_>>()
    };
    let a = run(3);
    assert_eq!(a, run(3), "same seed, same readings");
    assert_ne!(a, run(4));
    let seen: Vec<f64> = a.iter().flatten().copied().collect();
    let dropped = 1.0 - seen.len() as f64 / a.len() as f64;
    assert!((dropped - 0.25).abs() < 0.03, "dropout rate {dropped}");
    let mean = seen.iter().sum::<f64>() / seen.len() as f64;
    let var = seen.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / seen.len() as f64;
    assert!((mean - 19.0).abs() < 0.05, "mean {mean}");
    assert!((var.sqrt() - 0.5).abs() < 0.03, "std {}", var.sqrt());
}

#[test]
fn bad_configs_are_rejected() {
    for bad in [
        SensorConfig::forward(0.0),
        SensorConfig::forward(f64::NAN),
        SensorConfig { rays: 0, ..SensorConfig::forward(1.0) },
        SensorConfig { noise_std: -1.0, ..SensorConfig::forward(1.0) },
        SensorConfig { dropout: 1.0, ..SensorConfig::forward(1.0) },
        SensorConfig { field_of_view: 7.0, ..SensorConfig::forward(1.0) },
    ] {
        assert!(RangeSensor::new(bad).is_err(), "{bad:?}");
    }
}
