//! The experiment file: TOML parsed once into typed, validated values.
//!
//! An experiment is a base configuration (scene, vehicle, sensor, planners) and a list
//! of `[[sweep]]` tables; each key a sweep gives as a list is swept, the cartesian
//! product of a sweep's lists is its cells, and the experiment's cells are those of all
//! its sweeps in order. Leaves are typed where they are parsed (`fit`, `memory`, a
//! planner's `kind`, a sweep key, a plot's metric are enums), and every error names
//! the file, the line of the offending value (from the spanned TOML tree, see
//! [`Locator`]) and its path (`planners[1].fit`). [`ExperimentFile`] is the file as
//! written, kept for the manifest; everything after loading reads [`Experiment`].

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use geometry::{Circle, DVec2, Pose};
use planner::{
    ConfigField, EstimatorConfig, Fit, FlightConfig, Memory, Named, OnlineConfig, PlannerChoice, Prediction, Vehicle,
};
use sensor::{FieldMotion, FieldSpec, Motion, Obstacle, SensorConfig, SensorField, ShapeMix};
use serde::{Deserialize, Serialize};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::keys::{Metric, SweepKey, SweepValue, ValueKind};
use crate::registry::Registry;
use planner::describe::CustomChoice;

/// The most episodes one experiment may ask for: refused up front, with the limit.
pub const MAX_EPISODES: u64 = 50_000_000;
/// The most cells one experiment may have.
pub const MAX_CELLS: usize = 100_000;

/// A bad experiment file: where and what.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentError {
    /// The file.
    pub file: PathBuf,
    /// The line (1-based), where known.
    pub line: Option<usize>,
    /// The value's path (`planners[1].fit`), where there is one.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ExperimentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": field `{field}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ExperimentError {}

/// A value or a list of values (a swept key).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum OneOrMany<T> {
    /// One value.
    One(T),
    /// A list: swept.
    Many(Vec<T>),
}

impl<T> OneOrMany<T> {
    fn into_values(self) -> Vec<T> {
        match self {
            OneOrMany::One(v) => vec![v],
            OneOrMany::Many(v) => v,
        }
    }
}

/// By hand rather than `untagged`, so that a bad element's own message (`unknown fit
/// "x": expected one of ...`) reaches the user.
impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::IntoDeserializer;
        struct Visitor<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for Visitor<T> {
            type Value = OneOrMany<T>;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a value or a list of values")
            }

            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element()? {
                    out.push(v);
                }
                Ok(OneOrMany::Many(out))
            }

            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }
        }
        d.deserialize_any(Visitor(std::marker::PhantomData))
    }
}

/// The file as written.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Name: the output folder is `results/<name>` and the `experiment` CSV column.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The experiment seed every episode's generators derive from.
    #[serde(default)]
    pub seed: u64,
    /// The scene seeds (variants) every cell and planner is flown on.
    pub seeds: SeedRange,
    /// The scene.
    pub scene: SceneFile,
    /// The vehicle.
    #[serde(default)]
    pub vehicle: VehicleFile,
    /// The sensor.
    #[serde(default)]
    pub sensor: SensorFile,
    /// The planners, each flown on every cell and seed.
    #[serde(default = "default_planners")]
    pub planners: Vec<PlannerFile>,
    /// Time limit per episode, seconds (default: ten times the straight-line time).
    pub max_time: Option<f64>,
    /// The sweeps; none means one cell with the base configuration.
    #[serde(default)]
    pub sweep: Vec<SweepFile>,
    /// The figures.
    #[serde(default)]
    pub plots: Vec<PlotFile>,
    /// Planners whose lengths are the references of a comparison table: each episode's
    /// length ratio to the shortest successful reference of its cell and seed goes into
    /// `comparison.csv`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub references: Vec<String>,
}

fn default_planners() -> Vec<PlannerFile> {
    vec![PlannerFile::default()]
}

/// `seeds = { start = 0, count = 50 }`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SeedRange {
    /// First seed.
    #[serde(default)]
    pub start: u64,
    /// How many.
    pub count: u64,
}

/// The scene: poses, fixed obstacles with an optional jitter, or a random field.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[x, y, heading]`, metres and radians.
    pub start: [f64; 3],
    /// `[x, y, heading]`.
    pub goal: [f64; 3],
    /// Fixed obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleFile>,
    /// Per-seed variants of the fixed obstacles (seed 0 of the picture is unjittered).
    pub jitter: Option<JitterFile>,
    /// A seeded random field instead of (or besides) the fixed obstacles.
    pub field: Option<FieldFile>,
}

/// One fixed obstacle.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleFile {
    /// A disc.
    Circle {
        /// Centre `[x, y]`.
        center: [f64; 2],
        /// Radius, metres.
        radius: f64,
        /// Velocity `[vx, vy]`, m/s (default: static).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<[f64; 2]>,
        /// `linear` (default) or `bounce` (off `region`); a name checked when the file
        /// is resolved, so that a bad one is reported on its own line.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<String>,
        /// The region a bouncing obstacle stays in, `[[min_x, min_y], [max_x, max_y]]`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        region: Option<[[f64; 2]; 2]>,
        /// The time, seconds, at which the obstacle is where the file puts it
        /// (default 0): an encounter's meeting point.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<f64>,
    },
    /// A rotated rectangle.
    Rectangle {
        /// Centre.
        center: [f64; 2],
        /// Width along the rotated x axis.
        width: f64,
        /// Height.
        height: f64,
        /// Rotation, radians.
        #[serde(default)]
        rotation: f64,
        /// Velocity `[vx, vy]`, m/s (default: static).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<[f64; 2]>,
        /// `linear` (default) or `bounce` (off `region`); a name checked when the file
        /// is resolved, so that a bad one is reported on its own line.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<String>,
        /// The region a bouncing obstacle stays in, `[[min_x, min_y], [max_x, max_y]]`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        region: Option<[[f64; 2]; 2]>,
        /// The time, seconds, at which the obstacle is where the file puts it
        /// (default 0): an encounter's meeting point.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<f64>,
    },
    /// A convex polygon.
    ConvexPolygon {
        /// Vertices `[[x, y], ...]`.
        vertices: Vec<[f64; 2]>,
        /// Velocity `[vx, vy]`, m/s (default: static).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<[f64; 2]>,
        /// `linear` (default) or `bounce` (off `region`); a name checked when the file
        /// is resolved, so that a bad one is reported on its own line.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<String>,
        /// The region a bouncing obstacle stays in, `[[min_x, min_y], [max_x, max_y]]`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        region: Option<[[f64; 2]; 2]>,
        /// The time, seconds, at which the obstacle is where the file puts it
        /// (default 0): an encounter's meeting point.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<f64>,
    },
    /// A simple polygon.
    Polygon {
        /// Vertices.
        vertices: Vec<[f64; 2]>,
        /// Velocity `[vx, vy]`, m/s (default: static).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<[f64; 2]>,
        /// `linear` (default) or `bounce` (off `region`); a name checked when the file
        /// is resolved, so that a bad one is reported on its own line.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<String>,
        /// The region a bouncing obstacle stays in, `[[min_x, min_y], [max_x, max_y]]`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        region: Option<[[f64; 2]; 2]>,
        /// The time, seconds, at which the obstacle is where the file puts it
        /// (default 0): an encounter's meeting point.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at: Option<f64>,
    },
    /// An L shape.
    LShape(ArmsFile),
    /// A U shape, open towards local +y.
    UShape(ArmsFile),
}

/// The size of an L or U shape.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ArmsFile {
    /// Centre of its bounding box.
    pub center: [f64; 2],
    /// Width.
    pub width: f64,
    /// Height.
    pub height: f64,
    /// Arm or wall thickness.
    pub thickness: f64,
    /// Rotation, radians.
    #[serde(default)]
    pub rotation: f64,
    /// Velocity `[vx, vy]`, m/s (default: static).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 2]>,
    /// `linear` (default) or `bounce` (off `region`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<String>,
    /// The region a bouncing obstacle stays in, `[[min_x, min_y], [max_x, max_y]]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<[[f64; 2]; 2]>,
    /// The time, seconds, at which the obstacle is where the file puts it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
}

/// How a moving obstacle moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// At a constant velocity for ever.
    Linear,
    /// Reflecting off a region's sides.
    Bounce,
}

/// An obstacle's motion keys as written: velocity, motion, region.
type MotionKeys<'a> = (Option<[f64; 2]>, Option<&'a str>, Option<[[f64; 2]; 2]>, Option<f64>);

impl ObstacleFile {
    /// Its motion keys.
    fn motion_keys(&self) -> MotionKeys<'_> {
        match self {
            ObstacleFile::Circle { velocity, motion, region, at, .. }
            | ObstacleFile::Rectangle { velocity, motion, region, at, .. }
            | ObstacleFile::ConvexPolygon { velocity, motion, region, at, .. }
            | ObstacleFile::Polygon { velocity, motion, region, at, .. } => {
                (*velocity, motion.as_deref(), *region, *at)
            }
            ObstacleFile::LShape(a) | ObstacleFile::UShape(a) => (a.velocity, a.motion.as_deref(), a.region, a.at),
        }
    }
}

/// Jitter of fixed obstacles per seed.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct JitterFile {
    /// Each coordinate of each obstacle moves uniformly in `[-position, position]` m.
    #[serde(default)]
    pub position: f64,
    /// Rotation uniform in `[-rotation, rotation]` radians about its centre.
    #[serde(default)]
    pub rotation: f64,
    /// Scale uniform in `[1 - scale, 1 + scale]`.
    #[serde(default)]
    pub scale: f64,
}

/// A random field.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FieldFile {
    /// Obstacle count.
    pub count: usize,
    /// `[[min_x, min_y], [max_x, max_y]]`.
    pub region: [[f64; 2]; 2],
    /// Shape weights.
    #[serde(default)]
    pub shapes: ShapesFile,
    /// `[min, max]` enclosing radius, metres.
    pub size: [f64; 2],
    /// Random rotations.
    #[serde(default = "yes")]
    pub rotate: bool,
    /// Radius of the discs around start and goal no obstacle may touch, metres.
    #[serde(default)]
    pub keep_out: f64,
    /// Smallest distance between obstacles, metres.
    #[serde(default)]
    pub min_gap: f64,
    /// Placement attempts per obstacle.
    #[serde(default = "default_attempts")]
    pub max_attempts: usize,
    /// `[min, max]` obstacle speed, m/s (default: static obstacles).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<[f64; 2]>,
    /// `[min, max]` obstacle heading, radians (default `[0, 2π]`; needs `speed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<[f64; 2]>,
    /// `linear` (default) or `bounce` off the region (needs `speed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionKind>,
}

fn yes() -> bool {
    true
}

fn default_attempts() -> usize {
    1000
}

/// Shape weights of a field.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShapesFile {
    /// Discs.
    #[serde(default)]
    pub circle: f64,
    /// Rectangles.
    #[serde(default)]
    pub rectangle: f64,
    /// Convex polygons.
    #[serde(default)]
    pub convex: f64,
    /// L shapes.
    #[serde(default)]
    pub l_shape: f64,
    /// U shapes.
    #[serde(default)]
    pub u_shape: f64,
}

impl Default for ShapesFile {
    fn default() -> Self {
        ShapesFile { circle: 1.0, rectangle: 1.0, convex: 1.0, l_shape: 1.0, u_shape: 1.0 }
    }
}

/// The vehicle. A missing key takes its value from [`VehicleFile::default`].
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleFile {
    /// `v`, m/s.
    pub speed: f64,
    /// `r`, metres.
    pub turn_radius: f64,
    /// Metres.
    pub body_radius: f64,
}

impl Default for VehicleFile {
    fn default() -> Self {
        VehicleFile { speed: 2.0, turn_radius: 5.0, body_radius: 0.0 }
    }
}

/// The sensor. A missing key takes its value from [`SensorFile::default`].
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorFile {
    /// `D_sens`, metres (`sensor_range` in sweeps and the CSV).
    pub range: f64,
    /// Ticks per second (`sensor_rate`).
    pub rate: f64,
    /// Rays of the fan.
    pub rays: u32,
    /// Fan width, radians.
    pub field_of_view: f64,
    /// Range noise standard deviation, metres.
    pub noise: f64,
    /// Dropout probability.
    pub dropout: f64,
    /// Each hit also reports the obstacle's velocity along the ray (Doppler).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub range_rate: bool,
    /// Range-rate noise standard deviation, m/s.
    #[serde(skip_serializing_if = "is_zero")]
    pub range_rate_noise: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for SensorFile {
    fn default() -> Self {
        SensorFile {
            range: 30.0,
            rate: 20.0,
            rays: 1,
            field_of_view: 0.0,
            noise: 0.0,
            dropout: 0.0,
            range_rate: false,
            range_rate_noise: 0.0,
        }
    }
}

/// Which planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// The paper's online planner.
    Online,
    /// Online with one fixed radius (`r1`) for every estimate.
    Fixed,
    /// The known-map planner on the true obstacles.
    Known,
    /// Boundary following (needs a fan).
    Bug,
    /// Occupancy grid and hybrid A*.
    Grid,
    /// Hybrid A* on the true map (a second reference).
    KnownGrid,
    /// The obstacle-free Dubins path, never replanned (the floor).
    Direct,
    /// Reactive velocity obstacles.
    Vo,
    /// A kind from outside the workspace ([`crate::registry::Registry`]; never parsed
    /// by this name, not in [`Named::ALL`]).
    Custom,
}

impl Named for PlannerKind {
    const WHAT: &'static str = "planner kind";
    const ALL: &'static [PlannerKind] = &[
        PlannerKind::Online,
        PlannerKind::Fixed,
        PlannerKind::Known,
        PlannerKind::Bug,
        PlannerKind::Grid,
        PlannerKind::KnownGrid,
        PlannerKind::Direct,
        PlannerKind::Vo,
    ];

    fn name(self) -> &'static str {
        match self {
            PlannerKind::Online => "online",
            PlannerKind::Fixed => "fixed",
            PlannerKind::Known => "known",
            PlannerKind::Bug => "bug",
            PlannerKind::Grid => "grid",
            PlannerKind::KnownGrid => "known_grid",
            PlannerKind::Direct => "direct",
            PlannerKind::Vo => "vo",
            PlannerKind::Custom => "custom",
        }
    }
}

planner::impl_named!(PlannerKind);

impl PlannerKind {
    /// What a built-in kind says of itself: its keys and needs (`None` for
    /// [`PlannerKind::Custom`], whose description is its registered kind's).
    pub fn description(self) -> Option<&'static planner::describe::Description> {
        planner::describe::description(self.name())
    }
}

/// A planner's `kind` as written: a built-in kind, or another name, which must be a
/// registered kind ([`crate::registry::Registry`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KindName {
    /// A built-in kind.
    Builtin(PlannerKind),
    /// Any other name.
    Other(String),
}

impl KindName {
    /// The name as written.
    pub fn name(&self) -> &str {
        match self {
            KindName::Builtin(k) => k.name(),
            KindName::Other(s) => s,
        }
    }

    /// The built-in kind, or [`PlannerKind::Custom`].
    pub fn builtin(&self) -> PlannerKind {
        match self {
            KindName::Builtin(k) => *k,
            KindName::Other(_) => PlannerKind::Custom,
        }
    }
}

impl PartialEq<PlannerKind> for KindName {
    fn eq(&self, other: &PlannerKind) -> bool {
        matches!(self, KindName::Builtin(k) if k == other)
    }
}

impl Serialize for KindName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for KindName {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<KindName, D::Error> {
        let name = String::deserialize(d)?;
        Ok(match name.parse::<PlannerKind>() {
            Ok(k) => KindName::Builtin(k),
            Err(_) => KindName::Other(name),
        })
    }
}

/// One planner. A missing key takes its value from [`PlannerFile::default`] (SPEC
/// §3.3's defaults).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerFile {
    /// Label in the CSV and legends (default: the kind).
    pub name: Option<String>,
    /// Which planner.
    pub kind: KindName,
    /// `D_safe`, metres.
    pub safe_distance: f64,
    /// `R1`, metres.
    pub r1: f64,
    /// `R2 / R1`.
    pub growth: f64,
    /// `R_max`, metres.
    pub r_max: f64,
    /// `none`, `circumcircle` or `least_squares`.
    pub fit: Fit,
    /// `current` or `all`.
    pub memory: Memory,
    /// `T`, seconds.
    pub track_timeout: f64,
    /// Inflation, metres.
    pub clearance: f64,
    /// Track gate, metres (off when absent).
    pub track_gate: Option<f64>,
    /// `bug`: the distance held to the boundary, metres (default 4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub standoff: Option<f64>,
    /// `grid`, `known_grid`: cell size, metres (default 0.5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resolution: Option<f64>,
    /// `grid`, `known_grid`: poses one hybrid A* search may expand (default 4000).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub node_limit: Option<usize>,
    /// This planner's sensor rays, in place of `sensor.rays`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rays: Option<u32>,
    /// This planner's fan width, radians, in place of `sensor.field_of_view`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field_of_view: Option<f64>,
    /// `online`: `none` (the paper) or `constant_velocity` (SPEC §3.5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prediction: Option<Prediction>,
    /// Whether this planner's sensor reports range rates, in place of
    /// `sensor.range_rate`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_rate: Option<bool>,
    /// `vo`: the collision cones' time horizon, seconds (default 8).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizon: Option<f64>,
    /// `vo`: how long an obstacle not seen again is remembered, seconds (default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub remember: Option<f64>,
    /// `vo`: neighbouring rays' hits closer than this are one obstacle, metres
    /// (default 3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap: Option<f64>,
    /// A registered kind's own configuration ([`crate::registry`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub params: Option<toml::Table>,
}

impl Default for PlannerFile {
    /// The planner crate's defaults (SPEC §3.3), so they are written down once.
    fn default() -> Self {
        let online = OnlineConfig::default();
        let estimator = online.estimator;
        PlannerFile {
            name: None,
            kind: KindName::Builtin(PlannerKind::Online),
            safe_distance: online.safe_distance,
            r1: estimator.r1,
            growth: estimator.growth,
            r_max: estimator.r_max,
            fit: estimator.fit,
            memory: online.memory,
            track_timeout: online.track_timeout,
            clearance: online.clearance,
            track_gate: online.track_gate,
            standoff: None,
            resolution: None,
            node_limit: None,
            rays: None,
            field_of_view: None,
            prediction: None,
            range_rate: None,
            horizon: None,
            remember: None,
            gap: None,
            params: None,
        }
    }
}

/// One sweep: its name and the keys it sets, a list for a swept key. The keys are
/// [`SweepKey`]s; each value is parsed to its key's type.
#[derive(Debug, Clone, Default)]
pub struct SweepFile {
    /// Name, for the `sweep` CSV column and plots.
    pub name: String,
    /// Each key the sweep sets and its values, in axis order.
    pub values: BTreeMap<SweepKey, Vec<SweepValue>>,
    /// Keys that are not sweep keys: refused when the file is resolved, where the
    /// key's own line is known.
    pub unknown: Vec<String>,
}

impl<'de> Deserialize<'de> for SweepFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = SweepFile;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a sweep table: `name` and sweep keys")
            }

            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<SweepFile, A::Error> {
                use serde::de::Error;
                let mut sweep = SweepFile::default();
                let mut named = false;
                while let Some(key) = map.next_key::<String>()? {
                    if key == "name" {
                        sweep.name = map.next_value()?;
                        named = true;
                        continue;
                    }
                    let Ok(key) = key.parse::<SweepKey>() else {
                        map.next_value::<serde::de::IgnoredAny>()?;
                        sweep.unknown.push(key);
                        continue;
                    };
                    let values: Vec<SweepValue> = match key.info().kind {
                        ValueKind::Number => map
                            .next_value::<OneOrMany<f64>>()?
                            .into_values()
                            .into_iter()
                            .map(SweepValue::Number)
                            .collect(),
                        ValueKind::Fit => {
                            map.next_value::<OneOrMany<Fit>>()?.into_values().into_iter().map(SweepValue::Fit).collect()
                        }
                        ValueKind::Memory => map
                            .next_value::<OneOrMany<Memory>>()?
                            .into_values()
                            .into_iter()
                            .map(SweepValue::Memory)
                            .collect(),
                    };
                    sweep.values.insert(key, values);
                }
                if !named {
                    return Err(A::Error::missing_field("name"));
                }
                Ok(sweep)
            }
        }
        d.deserialize_map(Visitor)
    }
}

impl Serialize for SweepFile {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(1 + self.values.len()))?;
        map.serialize_entry("name", &self.name)?;
        for (key, values) in &self.values {
            map.serialize_entry(key.name(), values)?;
        }
        map.end()
    }
}

/// One figure.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlotFile {
    /// `paths` (flown paths on the unjittered scene) or `trend` (metric against a
    /// swept key, mean with 95% CI).
    pub kind: PlotKind,
    /// File name inside the output folder.
    pub file: String,
    /// Title.
    #[serde(default)]
    pub title: String,
    /// The sweep whose cells it shows (default: all cells).
    pub sweep: Option<String>,
    /// Planners it shows (default: all).
    pub planners: Option<Vec<String>>,
    /// For `paths`: draw the known-map path too.
    #[serde(default)]
    pub known: bool,
    /// For `paths`: draw estimate circles (dashed).
    #[serde(default = "yes")]
    pub estimates: bool,
    /// For `trend`: the swept key on the x axis (default `turn_radius`).
    pub x: Option<SweepKey>,
    /// For `trend`: the metric on the y axis (default `flown_length`).
    pub y: Option<Metric>,
    /// For `trend`: a second swept key; one series per value of it (and planner).
    pub series: Option<SweepKey>,
    /// Only cells whose swept keys have these values, e.g. `{ growth = 1.5 }`.
    #[serde(default)]
    pub fix: BTreeMap<SweepKey, f64>,
    /// For `trend`: where the legend goes (default: the emptiest corner).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub legend: Option<LegendPlace>,
}

/// Where a trend plot's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LegendPlace {
    /// Top left.
    UpperLeft,
    /// Top right.
    UpperRight,
    /// Halfway up, left.
    MiddleLeft,
    /// Halfway up, right.
    MiddleRight,
    /// The centre.
    Middle,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
}

/// What a figure is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlotKind {
    /// Flown paths.
    Paths,
    /// Metric against a parameter.
    Trend,
}

/// The swept values of one cell and its resolved configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Its sweep's name.
    pub sweep: String,
    /// Each key its sweep sets and the value it has here, in axis order.
    pub set: Vec<(SweepKey, SweepValue)>,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The sensor.
    pub sensor: SensorConfig,
    /// Sensor ticks per second.
    pub sensor_rate: f64,
    /// Time limit, seconds (`None`: ten times the straight-line time).
    pub max_time: Option<f64>,
    /// The random field's obstacle count, if the cell sets it.
    pub field_count: Option<usize>,
    /// Every moving obstacle's speed, m/s, if the cell sets it.
    pub obstacle_speed: Option<f64>,
    /// Every moving scene obstacle's heading, radians, if the cell sets it.
    pub obstacle_heading: Option<f64>,
    /// Each planner's resolved configuration.
    pub planners: Vec<ResolvedPlanner>,
}

/// A planner with every value known.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedPlanner {
    /// Label.
    pub name: String,
    /// Kind.
    pub kind: PlannerKind,
    /// For the online and fixed planners (its safe distance also serves `bug` and
    /// `grid`).
    pub online: OnlineConfig,
    /// Clearance (all kinds).
    pub clearance: f64,
    /// `bug`'s standoff, metres.
    pub standoff: f64,
    /// `grid`'s and `known_grid`'s cell size, metres, and search node limit.
    pub grid: (f64, usize),
    /// The planner's own sensor rays and fan width, if it overrides the sensor's.
    pub fan: (Option<u32>, Option<f64>),
    /// Whether its sensor reports range rates, if it overrides the sensor's.
    pub range_rate: Option<bool>,
    /// `vo`'s horizon, memory and grouping gap (seconds, seconds, metres).
    pub vo: (f64, f64, f64),
    /// A registered kind's configured planner ([`PlannerKind::Custom`]).
    pub custom: Option<planner::describe::CustomChoice>,
}

impl ResolvedPlanner {
    /// The flight configuration's planner.
    pub fn choice(&self) -> PlannerChoice {
        let grid = planner::GridConfig {
            resolution: self.grid.0,
            clearance: self.clearance,
            safe_distance: self.online.safe_distance,
            search: planner::HybridConfig { node_limit: self.grid.1, ..planner::HybridConfig::default() },
        };
        match self.kind {
            PlannerKind::Custom => {
                PlannerChoice::Custom(self.custom.clone().expect("a custom kind is configured when it is loaded"))
            }
            PlannerKind::Known => PlannerChoice::Known { clearance: self.clearance },
            PlannerKind::Online | PlannerKind::Fixed => PlannerChoice::Online(self.online),
            PlannerKind::Bug => PlannerChoice::Bug(planner::BugConfig {
                safe_distance: self.online.safe_distance,
                standoff: self.standoff,
            }),
            PlannerKind::Grid => PlannerChoice::Grid(grid),
            PlannerKind::KnownGrid => PlannerChoice::KnownGrid(grid),
            PlannerKind::Direct => PlannerChoice::Direct,
            PlannerKind::Vo => PlannerChoice::Vo(planner::VoConfig {
                safe_distance: self.online.safe_distance,
                clearance: self.clearance,
                horizon: self.vo.0,
                remember: self.vo.1,
                gap: self.vo.2,
            }),
        }
    }

    /// Whether it is the paper's planner or its fixed-radius baseline (and so has R1 and
    /// a growth).
    pub fn is_online(&self) -> bool {
        matches!(self.kind, PlannerKind::Online | PlannerKind::Fixed)
    }

    /// Whether it senses with a safe distance (every kind but the map-knowing ones and
    /// `direct`; a registered kind when it takes the key).
    pub fn uses_safe_distance(&self) -> bool {
        self.description().key("safe_distance").is_some()
    }

    /// Its kind's description (a registered kind's own).
    pub fn description(&self) -> &'static planner::describe::Description {
        match &self.custom {
            Some(c) => c.description(),
            None => self.kind.description().expect("a built-in kind is described"),
        }
    }
}

impl Cell {
    /// The flight configuration of planner `p` in this cell (with its own fan, if it
    /// has one).
    pub fn flight(&self, p: usize) -> FlightConfig {
        let planner = &self.planners[p];
        let sensor = SensorConfig {
            rays: planner.fan.0.unwrap_or(self.sensor.rays),
            field_of_view: planner.fan.1.unwrap_or(self.sensor.field_of_view),
            range_rate: planner.range_rate.unwrap_or(self.sensor.range_rate),
            ..self.sensor
        };
        FlightConfig {
            vehicle: self.vehicle,
            sensor,
            sensor_rate: self.sensor_rate,
            planner: self.planners[p].choice(),
            max_time: self.max_time,
            stepping: Default::default(),
        }
    }

    /// The clearance the known-map reference path of this cell uses: the first
    /// planner's.
    pub fn reference_clearance(&self) -> f64 {
        self.planners.first().map_or(OnlineConfig::default().clearance, |p| p.clearance)
    }

    /// The value `key` has in this cell, if its sweep sets it.
    pub fn value(&self, key: SweepKey) -> Option<SweepValue> {
        self.set.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
    }
}

/// A figure, resolved: which cells and planners it shows, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// File name inside the output folder.
    pub file: String,
    /// Title (empty: a default).
    pub title: String,
    /// The cells it shows, by index.
    pub cells: Vec<usize>,
    /// The planners it shows, by index.
    pub planners: Vec<usize>,
    /// What it draws.
    pub kind: PlotSpecKind,
    /// Where a trend's legend goes (`None`: the emptiest corner).
    pub legend: Option<LegendPlace>,
}

/// What a figure draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotSpecKind {
    /// Flown paths on the scene as written.
    Paths {
        /// Draw the known-map path too.
        known: bool,
        /// Draw estimate circles.
        estimates: bool,
    },
    /// A metric against a swept key.
    Trend {
        /// The x axis.
        x: SweepKey,
        /// The y axis.
        y: Metric,
        /// One series per value of this key (and planner).
        series: Option<SweepKey>,
    },
}

/// A validated experiment.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its text, as read.
    pub source: String,
    /// The file as parsed (for the manifest).
    pub file: ExperimentFile,
    /// Every cell, in order.
    pub cells: Vec<Cell>,
    /// The fixed obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Start.
    pub start: Pose,
    /// Goal.
    pub goal: Pose,
    /// The random field, if any.
    pub field: Option<FieldSpec>,
    /// How each fixed obstacle moves (one per obstacle).
    pub motions: Vec<MotionSpec>,
    /// How the field's obstacles move, if they do.
    pub field_motion: Option<FieldMotion>,
    /// Whether any obstacle moves in some cell ([`Experiment::is_moving`]).
    pub moving: bool,
    /// The figures.
    pub plots: Vec<PlotSpec>,
    /// How flights check each tick (not from the file: `--stepping` on the command
    /// line; both give the same results).
    pub stepping: planner::Stepping,
}

/// How a fixed obstacle moves: its velocity, for a bounce the region it stays in, and
/// the time at which it is where the file puts it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionSpec {
    /// m/s (zero: static).
    pub velocity: DVec2,
    /// `(min, max)` corners of the region it bounces in; `None`: linear.
    pub bounce: Option<(DVec2, DVec2)>,
    /// Seconds: the obstacle is where the file puts it at this time.
    pub at: f64,
    /// Whether the file gives it a velocity (the `obstacle_speed` and
    /// `obstacle_heading` sweep keys set only those).
    pub moving: bool,
}

impl MotionSpec {
    /// Its velocity in `cell` (with the cell's `obstacle_speed` and `obstacle_heading`,
    /// if it sets them): the speed keeps the file's direction (+x if none), the
    /// heading keeps the file's speed.
    pub fn velocity_in(&self, cell: &Cell) -> DVec2 {
        if !self.moving || (cell.obstacle_speed.is_none() && cell.obstacle_heading.is_none()) {
            return self.velocity;
        }
        let speed = cell.obstacle_speed.unwrap_or(self.velocity.length());
        let heading = cell.obstacle_heading.unwrap_or(if self.velocity == DVec2::ZERO {
            0.0
        } else {
            libm::atan2(self.velocity.y, self.velocity.x)
        });
        speed * DVec2::new(libm::cos(heading), libm::sin(heading))
    }

    /// Obstacle `o` (as placed by the file, at time `at`) moved to where it is at time
    /// 0 in `cell`, and its motion (a bounce depends on that box).
    ///
    /// # Errors
    /// [`sensor::SensorError`] for non-finite numbers (checked when the file is read).
    pub fn place(&self, o: &Obstacle, cell: &Cell) -> Result<(Obstacle, Motion), sensor::SensorError> {
        let velocity = self.velocity_in(cell);
        let o = self.at_time_zero(o, velocity)?;
        let motion = match self.bounce {
            None => Motion::linear(velocity)?,
            Some(region) => Motion::bounce(velocity, o.aabb(), region)?,
        };
        Ok((o, motion))
    }

    /// Obstacle `o`, placed where it is at time `at`, moved back along `velocity` to
    /// where it is at time 0.
    ///
    /// # Errors
    /// [`sensor::SensorError`] for non-finite numbers.
    pub fn at_time_zero(&self, o: &Obstacle, velocity: DVec2) -> Result<Obstacle, sensor::SensorError> {
        let shift = -velocity * self.at;
        if shift == DVec2::ZERO { Ok(o.clone()) } else { o.transformed(shift, 0.0, 1.0) }
    }
}

impl Experiment {
    /// Whether any obstacle of the scene moves in some cell (decided once, when the
    /// file is resolved).
    pub fn is_moving(&self) -> bool {
        self.moving
    }

    /// Reads and validates `path`.
    ///
    /// # Errors
    /// An [`ExperimentError`] naming the file, line and field.
    pub fn load(path: &Path) -> Result<Experiment, ExperimentError> {
        Experiment::load_with(path, &Registry::new())
    }

    /// Reads and validates `path`, whose planners may also be of the kinds in
    /// `registry`.
    ///
    /// # Errors
    /// An [`ExperimentError`] naming the file, line and field.
    pub fn load_with(path: &Path, registry: &Registry) -> Result<Experiment, ExperimentError> {
        let text = std::fs::read_to_string(path).map_err(|e| ExperimentError {
            file: path.to_path_buf(),
            line: None,
            field: None,
            message: format!("cannot read: {e}"),
        })?;
        Experiment::parse_with(path, &text, registry)
    }

    /// Parses and validates `text`, read from `path`.
    ///
    /// # Errors
    /// An [`ExperimentError`] naming the file, line and field.
    pub fn parse(path: &Path, text: &str) -> Result<Experiment, ExperimentError> {
        Experiment::parse_with(path, text, &Registry::new())
    }

    /// [`Experiment::parse`] with the kinds of `registry` too.
    ///
    /// # Errors
    /// An [`ExperimentError`] naming the file, line and field.
    pub fn parse_with(path: &Path, text: &str, registry: &Registry) -> Result<Experiment, ExperimentError> {
        let locator = Locator::new(text);
        let file: ExperimentFile = toml::from_str(text).map_err(|e| {
            let at = e.span().map(|s| s.start.min(text.len()));
            ExperimentError {
                file: path.to_path_buf(),
                line: at.map(|s| locator.line_at(s)),
                field: at.and_then(|s| locator.path_at(s)),
                message: e.message().trim().to_string(),
            }
        })?;
        let fail = |field: &str, message: String| ExperimentError {
            file: path.to_path_buf(),
            line: locator.line(field),
            field: Some(field.to_string()),
            message,
        };
        let customs = check_planner_keys(&file, &locator, registry, &fail)?;
        let mut experiment = resolve(file, customs, &fail)?;
        experiment.path = path.to_path_buf();
        experiment.source = text.to_string();
        Ok(experiment)
    }

    /// Episodes: cells x planners x seeds.
    pub fn episode_count(&self) -> u64 {
        let per_cell: u64 = self.cells.iter().map(|c| c.planners.len() as u64).sum();
        per_cell * self.file.seeds.count
    }

    /// The index of the planner called `name`.
    pub fn planner_index(&self, name: &str) -> Option<usize> {
        self.file.planners.iter().enumerate().find(|(_, p)| planner_name(p) == name).map(|(i, _)| i)
    }

    /// Every planner's name, in order.
    pub fn planner_names(&self) -> Vec<String> {
        self.file.planners.iter().map(planner_name).collect()
    }
}

/// A planner entry's label: its name, or its kind.
fn planner_name(p: &PlannerFile) -> String {
    p.name.clone().unwrap_or_else(|| p.kind.name().to_string())
}

/// Where values are in the file: the spanned TOML tree (`toml::de::DeTable`, whose
/// every key and value is a [`toml::Spanned`]), asked by path or by byte offset.
pub struct Locator<'a> {
    text: &'a str,
    root: Option<Spanned<DeTable<'a>>>,
}

/// One step of a path: a key or an array index.
enum Step<'p> {
    Key(&'p str),
    Index(usize),
}

fn steps(path: &str) -> Vec<Step<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let mut pieces = part.split('[');
        if let Some(key) = pieces.next().filter(|k| !k.is_empty()) {
            out.push(Step::Key(key));
        }
        for index in pieces {
            if let Ok(i) = index.trim_end_matches(']').parse() {
                out.push(Step::Index(i));
            }
        }
    }
    out
}

impl<'a> Locator<'a> {
    /// The tree of `text` (none if it does not parse; then only offsets are known).
    pub fn new(text: &'a str) -> Locator<'a> {
        Locator { text, root: DeTable::parse(text).ok() }
    }

    /// The 1-based line of byte `offset`.
    pub fn line_at(&self, offset: usize) -> usize {
        self.text[..offset.min(self.text.len())].matches('\n').count() + 1
    }

    /// The line of the value at `path` (`planners[1].fit`), or of its nearest
    /// ancestor written in the file (a key left to its default has no line of its
    /// own: its table's is given).
    pub fn line(&self, path: &str) -> Option<usize> {
        let root = self.root.as_ref()?;
        let mut span = None;
        let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
        let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
        for step in steps(path) {
            let next = match (step, table, array) {
                (Step::Key(k), Some(t), _) => t.get(k),
                (Step::Index(i), _, Some(a)) => a.get(i),
                _ => None,
            };
            let Some(value) = next else { break };
            // An array-of-tables element's span can be empty; keep the last real one.
            if !value.span().is_empty() {
                span = Some(value.span());
            }
            table = value.get_ref().as_table();
            array = value.get_ref().as_array().map(|a| &a[..]);
        }
        span.map(|s| self.line_at(s.start))
    }

    /// The keys written in the table at `path` (`planners[1]`), in file order; none if
    /// there is no such table.
    pub fn keys(&self, path: &str) -> Vec<&str> {
        let Some(root) = self.root.as_ref() else { return Vec::new() };
        let mut value: Option<&DeValue<'_>> = None;
        let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
        for step in steps(path) {
            let next = match (step, table, value) {
                (Step::Key(k), Some(t), _) => t.get(k).map(Spanned::get_ref),
                (Step::Index(i), _, Some(DeValue::Array(a))) => a.get(i).map(Spanned::get_ref),
                _ => None,
            };
            let Some(v) = next else { return Vec::new() };
            value = Some(v);
            table = v.as_table();
        }
        let mut keys: Vec<_> =
            table.map(|t| t.iter().map(|(k, _)| (k.span().start, k.get_ref().as_ref())).collect()).unwrap_or_default();
        keys.sort_unstable();
        keys.into_iter().map(|(_, k)| k).collect()
    }

    /// The path of the value or key at byte `offset`.
    pub fn path_at(&self, offset: usize) -> Option<String> {
        let root = self.root.as_ref()?;
        let mut path = String::new();
        find_in_table(root.get_ref(), offset, &mut path).then_some(path)
    }
}

fn find_in_table(table: &DeTable<'_>, offset: usize, path: &mut String) -> bool {
    for (key, value) in table.iter() {
        let len = path.len();
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(key.get_ref());
        if key.span().contains(&offset) || find_in_value(value, offset, path) {
            return true;
        }
        path.truncate(len);
    }
    false
}

fn find_in_value(value: &Spanned<DeValue<'_>>, offset: usize, path: &mut String) -> bool {
    match value.get_ref() {
        DeValue::Table(t) => find_in_table(t, offset, path) || value.span().contains(&offset),
        DeValue::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                if find_in_value(v, offset, path) {
                    return true;
                }
                path.truncate(len);
            }
            value.span().contains(&offset)
        }
        _ => value.span().contains(&offset),
    }
}

/// Where the base value of `field` is written, for planner `planner`.
fn base_path(field: ConfigField, planner: usize) -> String {
    match field {
        ConfigField::Speed => "vehicle.speed".into(),
        ConfigField::TurnRadius => "vehicle.turn_radius".into(),
        ConfigField::BodyRadius => "vehicle.body_radius".into(),
        ConfigField::SensorRate => "sensor.rate".into(),
        ConfigField::MaxTime => "max_time".into(),
        ConfigField::Sensor(SensorField::Range) => "sensor.range".into(),
        ConfigField::Sensor(SensorField::Rays) => "sensor.rays".into(),
        ConfigField::Sensor(SensorField::FieldOfView) => "sensor.field_of_view".into(),
        ConfigField::Sensor(SensorField::Noise) => "sensor.noise".into(),
        ConfigField::Sensor(SensorField::Dropout) => "sensor.dropout".into(),
        ConfigField::Sensor(SensorField::RangeRateNoise) => "sensor.range_rate_noise".into(),
        ConfigField::Sensor(_) => "sensor".into(),
        ConfigField::Pose => "scene".into(),
        other => format!("planners[{planner}].{}", other.name()),
    }
}

type Fail<'a> = dyn Fn(&str, String) -> ExperimentError + 'a;

fn pose(v: [f64; 3]) -> Pose {
    Pose::new(v[0], v[1], v[2])
}

fn point(v: [f64; 2]) -> DVec2 {
    DVec2::new(v[0], v[1])
}

fn build_obstacle(o: &ObstacleFile) -> Result<Obstacle, sensor::SensorError> {
    match o {
        ObstacleFile::Circle { center, radius, .. } => Obstacle::circle(point(*center), *radius),
        ObstacleFile::Rectangle { center, width, height, rotation, .. } => {
            Obstacle::rectangle(point(*center), *width, *height, *rotation)
        }
        ObstacleFile::ConvexPolygon { vertices, .. } => {
            Obstacle::convex_polygon(vertices.iter().map(|v| point(*v)).collect())
        }
        ObstacleFile::Polygon { vertices, .. } => Obstacle::polygon(vertices.iter().map(|v| point(*v)).collect()),
        ObstacleFile::LShape(a) => Obstacle::l_shape(point(a.center), a.width, a.height, a.thickness, a.rotation),
        ObstacleFile::UShape(a) => Obstacle::u_shape(point(a.center), a.width, a.height, a.thickness, a.rotation),
    }
}

fn resolve(
    file: ExperimentFile,
    customs: Vec<Option<CustomChoice>>,
    fail: &Fail<'_>,
) -> Result<Experiment, ExperimentError> {
    check_top(&file, fail)?;
    let (start, goal) = (pose(file.scene.start), pose(file.scene.goal));
    for (what, p) in [("scene.start", start), ("scene.goal", goal)] {
        p.validate().map_err(|e| fail(what, e.to_string()))?;
    }
    let (obstacles, motions) = obstacles(&file.scene, fail)?;
    let (field, field_motion) = field(&file.scene, start, goal, fail)?;
    let cells = cells(&file, &customs, fail)?;
    let plots =
        file.plots.iter().enumerate().map(|(i, p)| plot(&file, &cells, i, p, fail)).collect::<Result<_, _>>()?;
    let moving = moves(&motions, field_motion, &cells);
    let experiment = Experiment {
        moving,
        path: PathBuf::new(),
        source: String::new(),
        file,
        cells,
        obstacles,
        start,
        goal,
        field,
        motions,
        field_motion,
        plots,
        stepping: planner::Stepping::default(),
    };
    if experiment.is_moving() {
        for (i, p) in experiment.file.planners.iter().enumerate() {
            if !experiment.cells[0].planners[i].description().needs.moving {
                return Err(fail(
                    &format!("planners[{i}].kind"),
                    format!(
                        "kind {:?} plans on a static map and the scene has moving obstacles (kinds that fly \
                         among them: {})",
                        p.kind.name(),
                        planner::describe::DESCRIPTIONS
                            .iter()
                            .filter(|d| d.needs.moving)
                            .map(|d| d.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        }
    }
    check_body_clearance(&experiment, fail)?;
    if experiment.episode_count() > MAX_EPISODES {
        return Err(fail(
            "seeds",
            format!("{} episodes requested, above the limit of {MAX_EPISODES}", experiment.episode_count()),
        ));
    }
    Ok(experiment)
}

/// The start and goal poses at least the vehicle's body radius (plus
/// [`sensor::CONTACT_EPS`]) from every fixed obstacle at time 0, in every cell (a cell
/// may sweep the body radius or the obstacles' velocity, which moves where an
/// encounter's obstacle is at time 0); and a random field kept at least that far from
/// them. Such a flight would start or end in contact.
///
/// A scene with jitter is checked as the file places it (with the file's velocities):
/// its variants are drawn again until they keep the poses clear ([`crate::scene`]), so
/// a cell whose obstacle, as written, would sit on the goal at time 0 may still fly
/// (`moving.toml`'s head-on cell at 2 m/s).
fn check_body_clearance(experiment: &Experiment, fail: &Fail<'_>) -> Result<(), ExperimentError> {
    let poses = [("start", experiment.start.position), ("goal", experiment.goal.position)];
    let jittered = experiment.file.scene.jitter.is_some();
    for (c, cell) in experiment.cells.iter().enumerate() {
        let body = cell.vehicle.body_radius;
        let contact = body + sensor::CONTACT_EPS;
        let in_cell = if experiment.cells.len() > 1 {
            {
                let set: Vec<String> = cell.set.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                format!(" in cell {c} (sweep {:?}: {})", cell.sweep, set.join(", "))
            }
        } else {
            String::new()
        };
        for (i, (o, spec)) in experiment.obstacles.iter().zip(&experiment.motions).enumerate() {
            let at = format!("scene.obstacles[{i}]");
            let placed = if jittered { spec.at_time_zero(o, spec.velocity) } else { spec.place(o, cell).map(|p| p.0) };
            let placed = placed.map_err(|e| fail(&at, e.to_string()))?;
            for (what, p) in poses {
                let d = placed.distance_to_point(p);
                if d < contact {
                    let message = if placed.contains(p) {
                        format!("the {what} pose is inside this obstacle at time 0{in_cell}")
                    } else {
                        // To the nanometre (the contact tolerance), not to the ulp.
                        let d = (d * 1e9).round() / 1e9;
                        format!(
                            "the {what} pose is {d} m from this obstacle at time 0{in_cell}, within the vehicle's \
                             body radius of {body} m: the flight would begin or end in contact"
                        )
                    };
                    return Err(fail(&at, message));
                }
            }
        }
        if let Some(field) = &experiment.file.scene.field
            && field.keep_out < body
        {
            return Err(fail(
                "scene.field.keep_out",
                format!(
                    "is {} m, below the vehicle's body radius of {body} m{in_cell}: a field obstacle could be \
                     placed within the body radius of the start or goal pose",
                    field.keep_out
                ),
            ));
        }
    }
    Ok(())
}

/// Every key written in a planner's table is one its kind takes
/// ([`planner::describe::Description`]): a key of another kind is refused, naming its
/// line, the kinds it belongs to and the keys this kind takes. (The file's schema has
/// already refused keys of no kind at all.)
///
/// Returns each planner's configured planner if it is of a registered kind (its
/// `params` table read into its configuration).
fn check_planner_keys(
    file: &ExperimentFile,
    locator: &Locator<'_>,
    registry: &Registry,
    fail: &Fail<'_>,
) -> Result<Vec<Option<CustomChoice>>, ExperimentError> {
    let mut customs = Vec::with_capacity(file.planners.len());
    for (i, p) in file.planners.iter().enumerate() {
        let at = format!("planners[{i}]");
        let registered = match &p.kind {
            KindName::Builtin(_) => None,
            KindName::Other(name) => Some(registry.get(name).ok_or_else(|| {
                let known: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).chain(registry.names()).collect();
                fail(
                    &format!("{at}.kind"),
                    format!("unknown planner kind {name:?}: expected one of {}", known.join(", ")),
                )
            })?),
        };
        let d = match registered {
            Some(r) => r.description,
            None => p.kind.builtin().description().expect("a built-in kind is described"),
        };
        for key in locator.keys(&at) {
            if d.key(key).is_some() || (key == "params" && registered.is_some()) {
                continue;
            }
            let owners: Vec<String> = planner::describe::kinds_taking(key).map(|k| format!("{k:?}")).collect();
            let takes: Vec<&str> = d.key_names().collect();
            let whose = if owners.is_empty() {
                "params is only for a registered kind's own configuration".to_string()
            } else {
                format!("{key} is a key of kind {}", owners.join(" and "))
            };
            return Err(fail(
                &format!("{at}.{key}"),
                format!("{whose}, not of kind {:?}, which takes: {}", d.name, takes.join(", ")),
            ));
        }
        let custom = registered.map(|r| r.configure(p.params.as_ref())).transpose().map_err(|e| {
            let path = if e.path.is_empty() { format!("{at}.params") } else { format!("{at}.params.{}", e.path) };
            fail(&path, e.message)
        })?;
        customs.push(custom);
    }
    Ok(customs)
}

/// Whether any obstacle moves in some cell: a fixed or field velocity, or a swept
/// obstacle speed above zero for obstacles that have one.
fn moves(motions: &[MotionSpec], field: Option<FieldMotion>, cells: &[Cell]) -> bool {
    let swept = cells.iter().any(|c| c.obstacle_speed.is_some_and(|s| s > 0.0));
    field.is_some_and(|m| m.speed.1 > 0.0)
        || motions.iter().any(|m| m.velocity != DVec2::ZERO || (m.moving && swept))
        || (field.is_some() && swept)
}

/// The name, the seeds and the planner names.
fn check_top(file: &ExperimentFile, fail: &Fail<'_>) -> Result<(), ExperimentError> {
    if file.name.trim().is_empty() || file.name.contains(['/', '\\']) || file.name.starts_with('.') {
        return Err(fail("name", "must be a plain, non-empty folder name".into()));
    }
    if file.seeds.count == 0 {
        return Err(fail("seeds", "the seed range is empty: count must be at least 1".into()));
    }
    file.seeds.start.checked_add(file.seeds.count).ok_or_else(|| fail("seeds", "start + count overflows".into()))?;
    if file.planners.is_empty() {
        return Err(fail("planners", "at least one planner is needed".into()));
    }
    for (i, p) in file.planners.iter().enumerate() {
        // (`prediction` on another kind is a foreign key: `check_planner_keys`.)
        // A registered kind reads range rates when it says it does.
        let predicts = p.prediction == Some(Prediction::ConstantVelocity)
            || p.kind == PlannerKind::Vo
            || (p.kind.builtin() == PlannerKind::Custom && p.range_rate.is_some());
        if p.range_rate.unwrap_or(file.sensor.range_rate) && !predicts {
            let at =
                if p.range_rate.is_some() { format!("planners[{i}].range_rate") } else { "sensor.range_rate".into() };
            return Err(fail(
                &at,
                format!(
                    "planner {:?} cannot use range rates: only kind \"vo\" and kind \"online\" with \
                     prediction = \"constant_velocity\" read them (set range_rate on those planners, or \
                     range_rate = false on this one)",
                    planner_name(p)
                ),
            ));
        }
    }
    let mut names = std::collections::HashSet::new();
    for (i, p) in file.planners.iter().enumerate() {
        let name = planner_name(p);
        if !names.insert(name.clone()) {
            return Err(fail(&format!("planners[{i}].name"), format!("planner name {name:?} is used twice")));
        }
    }
    for r in &file.references {
        if !names.contains(r) {
            let have: Vec<String> = file.planners.iter().map(planner_name).collect();
            return Err(fail("references", format!("no planner named {r:?} (have: {})", have.join(", "))));
        }
    }
    Ok(())
}

/// The motion keys of fixed obstacle `i`.
fn motion_spec(o: &ObstacleFile, i: usize, fail: &Fail<'_>) -> Result<MotionSpec, ExperimentError> {
    let at_key = |key: &str| format!("scene.obstacles[{i}].{key}");
    let (velocity, motion, region, when) = o.motion_keys();
    let Some(v) = velocity else {
        if when.is_some() {
            return Err(fail(&at_key("at"), "needs a velocity = [vx, vy] (m/s) on this obstacle".into()));
        }
        if motion.is_some() {
            return Err(fail(&at_key("motion"), "needs a velocity = [vx, vy] (m/s) on this obstacle".into()));
        }
        if region.is_some() {
            return Err(fail(&at_key("region"), "is only for motion = \"bounce\", which needs a velocity".into()));
        }
        return Ok(MotionSpec::default());
    };
    let velocity = point(v);
    Motion::linear(velocity).map_err(|e| fail(&at_key("velocity"), e.to_string()))?;
    let kind = match motion {
        None | Some("linear") => MotionKind::Linear,
        Some("bounce") => MotionKind::Bounce,
        Some(other) => {
            return Err(fail(
                &at_key("motion"),
                format!("unknown motion {other:?}: expected \"linear\" or \"bounce\""),
            ));
        }
    };
    let bounce = match (kind, region) {
        (MotionKind::Linear, None) => None,
        (MotionKind::Linear, Some(_)) => {
            return Err(fail(&at_key("region"), "is only for motion = \"bounce\"".into()));
        }
        (MotionKind::Bounce, None) => {
            return Err(fail(&at_key("motion"), "\"bounce\" needs region = [[min_x, min_y], [max_x, max_y]]".into()));
        }
        (MotionKind::Bounce, Some(r)) => {
            let region = (point(r[0]), point(r[1]));
            Motion::bounce(velocity, (region.0, region.0), region)
                .map_err(|e| fail(&at_key("region"), e.to_string()))?;
            Some(region)
        }
    };
    let at = match when {
        Some(t) if !t.is_finite() => return Err(fail(&at_key("at"), format!("must be finite, got {t}"))),
        Some(t) => t,
        None => 0.0,
    };
    Ok(MotionSpec { velocity, bounce, at, moving: true })
}

type Fixed = (Vec<Obstacle>, Vec<MotionSpec>);

fn obstacles(scene: &SceneFile, fail: &Fail<'_>) -> Result<Fixed, ExperimentError> {
    let mut obstacles = Vec::with_capacity(scene.obstacles.len());
    let mut motions = Vec::with_capacity(scene.obstacles.len());
    for (i, o) in scene.obstacles.iter().enumerate() {
        let at = format!("scene.obstacles[{i}]");
        let built = build_obstacle(o).map_err(|e| fail(&at, e.to_string()))?;
        // Clear of the start and goal poses in every cell: `check_body_clearance`.
        motions.push(motion_spec(o, i, fail)?);
        obstacles.push(built);
    }
    if let Some(j) = &scene.jitter {
        for (k, v) in [("position", j.position), ("rotation", j.rotation), ("scale", j.scale)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(fail(&format!("scene.jitter.{k}"), format!("must be finite and non-negative, got {v}")));
            }
        }
        if j.scale >= 1.0 {
            return Err(fail("scene.jitter.scale", format!("must be below 1, got {}", j.scale)));
        }
    }
    Ok((obstacles, motions))
}

/// The field's motion keys.
fn field_motion(f: &FieldFile, fail: &Fail<'_>) -> Result<Option<FieldMotion>, ExperimentError> {
    let Some(speed) = f.speed else {
        for (key, set) in [("heading", f.heading.is_some()), ("motion", f.motion.is_some())] {
            if set {
                return Err(fail(&format!("scene.field.{key}"), "needs speed = [min, max] (m/s)".into()));
            }
        }
        return Ok(None);
    };
    let motion = FieldMotion {
        speed: (speed[0], speed[1]),
        heading: f.heading.map_or((0.0, std::f64::consts::TAU), |h| (h[0], h[1])),
        bounce: f.motion == Some(MotionKind::Bounce),
    };
    for (key, (lo, hi)) in [("speed", motion.speed), ("heading", motion.heading)] {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(fail(&format!("scene.field.{key}"), format!("must be finite, got [{lo}, {hi}]")));
        }
        if lo > hi {
            return Err(fail(&format!("scene.field.{key}"), format!("min must not exceed max, got [{lo}, {hi}]")));
        }
    }
    if motion.speed.0 < 0.0 {
        return Err(fail("scene.field.speed", format!("must not be negative, got [{}, {}]", speed[0], speed[1])));
    }
    Ok(Some(motion))
}

type FieldParts = (Option<FieldSpec>, Option<FieldMotion>);

fn field(scene: &SceneFile, start: Pose, goal: Pose, fail: &Fail<'_>) -> Result<FieldParts, ExperimentError> {
    let Some(f) = &scene.field else { return Ok((None, None)) };
    if !(f.keep_out.is_finite() && f.keep_out >= 0.0) {
        return Err(fail("scene.field.keep_out", format!("must be finite and non-negative, got {}", f.keep_out)));
    }
    let s = f.shapes;
    let spec = FieldSpec {
        count: f.count,
        region: (point(f.region[0]), point(f.region[1])),
        shapes: ShapeMix {
            circle: s.circle,
            rectangle: s.rectangle,
            convex: s.convex,
            l_shape: s.l_shape,
            u_shape: s.u_shape,
        },
        size: (f.size[0], f.size[1]),
        rotate: f.rotate,
        keep_out: vec![Circle::new(start.position, f.keep_out), Circle::new(goal.position, f.keep_out)],
        min_gap: f.min_gap,
        max_attempts: f.max_attempts,
    };
    spec.validate().map_err(|e| fail("scene.field", e.to_string()))?;
    Ok((Some(spec), field_motion(f, fail)?))
}

/// The cell every sweep starts from: the file's base values.
fn base_cell(file: &ExperimentFile, customs: &[Option<CustomChoice>]) -> Cell {
    let (v, s) = (file.vehicle, file.sensor);
    let planners = file
        .planners
        .iter()
        .zip(customs)
        .map(|(p, custom)| {
            let estimator = match p.kind.builtin() {
                PlannerKind::Fixed => EstimatorConfig { fit: p.fit, ..EstimatorConfig::fixed(p.r1) },
                _ => EstimatorConfig { r1: p.r1, growth: p.growth, r_max: p.r_max, fit: p.fit },
            };
            let online = OnlineConfig {
                estimator,
                safe_distance: p.safe_distance,
                track_timeout: p.track_timeout,
                clearance: p.clearance,
                memory: p.memory,
                track_gate: p.track_gate,
                prediction: p.prediction.unwrap_or_default(),
            };
            ResolvedPlanner {
                name: planner_name(p),
                kind: p.kind.builtin(),
                online,
                clearance: p.clearance,
                standoff: p.standoff.unwrap_or(planner::BugConfig::default().standoff),
                grid: (
                    p.resolution.unwrap_or(planner::GridConfig::default().resolution),
                    p.node_limit.unwrap_or(planner::HybridConfig::default().node_limit),
                ),
                fan: (p.rays, p.field_of_view),
                range_rate: p.range_rate,
                vo: {
                    let d = planner::VoConfig::default();
                    (p.horizon.unwrap_or(d.horizon), p.remember.unwrap_or(d.remember), p.gap.unwrap_or(d.gap))
                },
                custom: custom.clone(),
            }
        })
        .collect();
    Cell {
        sweep: "base".into(),
        set: Vec::new(),
        vehicle: Vehicle { speed: v.speed, turn_radius: v.turn_radius, body_radius: v.body_radius },
        sensor: SensorConfig {
            range: s.range,
            rays: s.rays,
            field_of_view: s.field_of_view,
            noise_std: s.noise,
            dropout: s.dropout,
            range_rate: s.range_rate,
            range_rate_noise: s.range_rate_noise,
        },
        sensor_rate: s.rate,
        max_time: file.max_time,
        field_count: None,
        obstacle_speed: None,
        obstacle_heading: None,
        planners,
    }
}

/// Expands the sweeps into cells and validates each.
fn cells(
    file: &ExperimentFile,
    customs: &[Option<CustomChoice>],
    fail: &Fail<'_>,
) -> Result<Vec<Cell>, ExperimentError> {
    let base = base_cell(file, customs);
    let default_sweep = [SweepFile { name: "base".into(), ..SweepFile::default() }];
    let sweeps = if file.sweep.is_empty() { &default_sweep[..] } else { &file.sweep[..] };
    let mut out = Vec::new();
    for (si, sweep) in sweeps.iter().enumerate() {
        if let Some(key) = sweep.unknown.first() {
            let e = key.parse::<SweepKey>().expect_err("an unknown key");
            return Err(fail(&format!("sweep[{si}].{key}"), format!("{e} (or name)")));
        }
        let axes: Vec<(SweepKey, &[SweepValue])> = sweep.values.iter().map(|(k, v)| (*k, &v[..])).collect();
        if let Some((key, _)) = axes.iter().find(|(_, v)| v.is_empty()) {
            return Err(fail(&format!("sweep[{si}].{key}"), "the sweep list is empty".into()));
        }
        let total: usize =
            axes.iter().map(|(_, v)| v.len()).try_fold(1usize, |a, n| a.checked_mul(n)).unwrap_or(usize::MAX);
        if total.saturating_add(out.len()) > MAX_CELLS {
            return Err(fail(
                &format!("sweep[{si}].name"),
                format!("{total} cells requested, above the limit of {MAX_CELLS}"),
            ));
        }
        for index in 0..total {
            // Last axis varies fastest.
            let mut rest = index;
            let mut chosen = vec![0usize; axes.len()];
            for (a, (_, values)) in axes.iter().enumerate().rev() {
                chosen[a] = rest % values.len();
                rest /= values.len();
            }
            let mut cell = Cell { sweep: sweep.name.clone(), ..base.clone() };
            for ((key, values), &j) in axes.iter().zip(&chosen) {
                let at = format!("sweep[{si}].{key}[{j}]");
                match key {
                    SweepKey::FieldCount => check_field_count(file, values[j], &at, fail)?,
                    SweepKey::ObstacleSpeed | SweepKey::ObstacleHeading => {
                        check_obstacle_motion(file, *key, values[j], &at, fail)?;
                    }
                    _ => {}
                }
                key.apply(&values[j], &mut cell);
                cell.set.push((*key, values[j]));
            }
            validate_cell(
                &cell,
                |key| format!("sweep[{si}].{key}[{}]", chosen[axes.iter().position(|(k, _)| *k == key).unwrap_or(0)]),
                fail,
            )?;
            out.push(cell);
        }
    }
    Ok(out)
}

/// A field count must be a whole number within the sensor crate's limit, for a file
/// with a random field.
fn check_field_count(file: &ExperimentFile, v: SweepValue, at: &str, fail: &Fail<'_>) -> Result<(), ExperimentError> {
    let x = v.number().unwrap_or(f64::NAN);
    if file.scene.field.is_none() {
        return Err(fail(at, "field_count needs a [scene.field]".into()));
    }
    if !(x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x <= sensor::MAX_OBSTACLES as f64) {
        return Err(fail(at, format!("must be a whole number in 0..={}, got {x}", sensor::MAX_OBSTACLES)));
    }
    Ok(())
}

/// An obstacle speed must be finite and non-negative and a heading finite, for a file
/// with something to move.
fn check_obstacle_motion(
    file: &ExperimentFile,
    key: SweepKey,
    v: SweepValue,
    at: &str,
    fail: &Fail<'_>,
) -> Result<(), ExperimentError> {
    let x = v.number().unwrap_or(f64::NAN);
    let scene_movers = file.scene.obstacles.iter().any(|o| o.motion_keys().0.is_some());
    let field_movers = file.scene.field.as_ref().is_some_and(|f| f.speed.is_some());
    let movers = scene_movers || (key == SweepKey::ObstacleSpeed && field_movers);
    if !movers {
        return Err(fail(at, format!("{key} needs an obstacle with a velocity (or, for the speed, a field speed)")));
    }
    if !x.is_finite() || (key == SweepKey::ObstacleSpeed && x < 0.0) {
        return Err(fail(
            at,
            format!("must be finite{}, got {x}", if key == SweepKey::ObstacleSpeed { " and non-negative" } else { "" }),
        ));
    }
    Ok(())
}

/// Validates every planner's flight configuration of `cell`; an error points at the
/// swept value that set the bad field (`swept(key)`), else at its base value.
fn validate_cell(cell: &Cell, swept: impl Fn(SweepKey) -> String, fail: &Fail<'_>) -> Result<(), ExperimentError> {
    for p in 0..cell.planners.len() {
        cell.flight(p).validate().map_err(|e| {
            let field = e.field();
            let at = match SweepKey::for_field(field).filter(|k| cell.value(*k).is_some()) {
                Some(key) => swept(key),
                None => base_path(field, p),
            };
            fail(&at, e.to_string())
        })?;
    }
    Ok(())
}

/// Resolves figure `i`: its cells, planners and axes, all checked before any episode
/// runs.
fn plot(
    file: &ExperimentFile,
    cells: &[Cell],
    i: usize,
    p: &PlotFile,
    fail: &Fail<'_>,
) -> Result<PlotSpec, ExperimentError> {
    let at = |key: &str| format!("plots[{i}].{key}");
    if p.file.is_empty() || p.file.contains(['/', '\\']) || p.file.starts_with('.') || !p.file.ends_with(".png") {
        return Err(fail(&at("file"), format!("must be a plain file name ending in .png, got {:?}", p.file)));
    }
    let names: Vec<String> = file.planners.iter().map(planner_name).collect();
    let planners = match &p.planners {
        None => (0..names.len()).collect(),
        Some(wanted) => wanted
            .iter()
            .map(|w| {
                names.iter().position(|n| n == w).ok_or_else(|| {
                    fail(&at("planners"), format!("no planner named {w:?} (have: {})", names.join(", ")))
                })
            })
            .collect::<Result<Vec<_>, _>>()?,
    };
    if let Some(sweep) = &p.sweep
        && !cells.iter().any(|c| c.sweep == *sweep)
    {
        let sweeps: Vec<&str> = file.sweep.iter().map(|s| s.name.as_str()).collect();
        return Err(fail(&at("sweep"), format!("no sweep named {sweep:?} (have: {})", sweeps.join(", "))));
    }
    let in_sweep = |c: &Cell| p.sweep.as_ref().is_none_or(|s| *s == c.sweep);
    for key in p.fix.keys() {
        if key.info().kind != ValueKind::Number
            || !cells.iter().filter(|c| in_sweep(c)).any(|c| c.value(*key).is_some())
        {
            return Err(fail(&at("fix"), format!("{key} is not a swept number in the cells this figure shows")));
        }
    }
    let shown: Vec<usize> = (0..cells.len())
        .filter(|&c| {
            in_sweep(&cells[c])
                && p.fix.iter().all(|(k, v)| {
                    cells[c].value(*k).and_then(|x| x.number()).is_some_and(|x| x.to_bits() == v.to_bits())
                })
        })
        .collect();
    if shown.is_empty() {
        return Err(fail(&at("fix"), "no cell has these values".into()));
    }
    let kind = match p.kind {
        PlotKind::Paths => PlotSpecKind::Paths { known: p.known, estimates: p.estimates },
        PlotKind::Trend => {
            let x = p.x.unwrap_or(SweepKey::TurnRadius);
            let swept = |key: SweepKey| shown.iter().any(|&c| cells[c].value(key).is_some());
            if x.info().kind != ValueKind::Number || !swept(x) {
                return Err(fail(&at("x"), format!("{x} is not a swept number in the cells this figure shows")));
            }
            if let Some(s) = p.series.filter(|s| !swept(*s)) {
                return Err(fail(&at("series"), format!("{s} is not swept in the cells this figure shows")));
            }
            PlotSpecKind::Trend { x, y: p.y.unwrap_or(Metric::FlownLength), series: p.series }
        }
    };
    Ok(PlotSpec { file: p.file.clone(), title: p.title.clone(), cells: shown, planners, kind, legend: p.legend })
}
