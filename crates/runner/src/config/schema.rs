//! The experiment file as written: the serde schema of every table, kept whole for
//! the manifest ([`ExperimentFile`]).

use super::*;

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
    pub planners: Vec<PlannerTable>,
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

/// One planner of the default kind with the default keys.
pub(super) fn default_planners() -> Vec<PlannerTable> {
    vec![PlannerTable::new()]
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
    /// `[x, y, heading]`, metres and radians (required unless a map's scenario gives
    /// each seed its own).
    #[serde(default)]
    pub start: Option<[f64; 3]>,
    /// `[x, y, heading]`.
    #[serde(default)]
    pub goal: Option<[f64; 3]>,
    /// Fixed obstacles, as written ([`ObstacleFile::read`] reads them).
    #[serde(default)]
    pub obstacles: Vec<ObstacleTable>,
    /// Per-seed variants of the fixed obstacles (seed 0 of the picture is unjittered).
    pub jitter: Option<JitterFile>,
    /// A seeded random field instead of (or besides) the fixed obstacles.
    pub field: Option<FieldFile>,
    /// A seeded Poisson forest of round trees (besides the rest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forest: Option<ForestFile>,
    /// A map read from a file (besides the rest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<MapFile>,
}

/// One `[[scene.obstacles]]` table as written. Its `shape` decides which keys
/// describe it; the motion keys ([`MotionFile`]) are every shape's. Read into an
/// [`ObstacleFile`] when the file is resolved, where each key's line is known.
pub type ObstacleTable = toml::Table;

/// One fixed obstacle: its shape and how it moves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleFile {
    /// Its shape and size.
    #[serde(flatten)]
    pub shape: ShapeFile,
    /// How it moves (static without a velocity).
    #[serde(flatten)]
    pub motion: MotionFile,
}

/// An obstacle's shape, by its `shape` key.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum ShapeFile {
    /// A disc.
    Circle(CircleFile),
    /// A rotated rectangle.
    Rectangle(RectangleFile),
    /// A convex polygon.
    ConvexPolygon(PolygonFile),
    /// A simple polygon.
    Polygon(PolygonFile),
    /// An L shape.
    LShape(ArmsFile),
    /// A U shape, open towards local +y.
    UShape(ArmsFile),
}

/// A disc's keys.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CircleFile {
    /// Centre `[x, y]`, metres.
    pub center: [f64; 2],
    /// Radius, metres.
    pub radius: f64,
}

/// A rotated rectangle's keys.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RectangleFile {
    /// Centre.
    pub center: [f64; 2],
    /// Width along the rotated x axis, metres.
    pub width: f64,
    /// Height, metres.
    pub height: f64,
    /// Rotation, radians.
    #[serde(default)]
    pub rotation: f64,
}

/// A polygon's keys.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonFile {
    /// Vertices `[[x, y], ...]`, metres.
    pub vertices: Vec<[f64; 2]>,
}

/// The size of an L or U shape.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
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
}

impl ArmsFile {
    /// As the sensor's [`sensor::Arms`].
    pub fn arms(&self) -> sensor::Arms {
        let [x, y] = self.center;
        sensor::Arms {
            center: DVec2::new(x, y),
            width: self.width,
            height: self.height,
            thickness: self.thickness,
            rotation: self.rotation,
        }
    }
}

/// How a fixed obstacle moves: the keys every shape takes.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotionFile {
    /// Velocity `[vx, vy]`, m/s (default: static).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 2]>,
    /// `linear` (default) or `bounce` (off `region`); a name checked when the file is
    /// resolved, so that a bad one is reported on its own line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<String>,
    /// The region a bouncing obstacle stays in, `[[min_x, min_y], [max_x, max_y]]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<[[f64; 2]; 2]>,
    /// The time, seconds, at which the obstacle is where the file puts it (default
    /// 0): an encounter's meeting point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
}

impl MotionFile {
    /// Its keys, as written.
    pub const KEYS: [&'static str; 4] = ["velocity", "motion", "region", "at"];
}

/// Why a table was refused: which key (empty: the table) and why.
#[derive(Debug, Clone, PartialEq)]
pub struct TableError {
    /// The key's path inside the table.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

/// `T` read from `table` by serde, a bad key named by its path.
pub(crate) fn read_table<T: serde::de::DeserializeOwned>(table: toml::Table) -> Result<T, TableError> {
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let path = e.path().to_string();
        TableError {
            path: if path == "." { String::new() } else { path },
            message: e.into_inner().message().trim().to_string(),
        }
    })
}

impl ObstacleFile {
    /// The shapes' names, as `shape` gives them.
    pub const SHAPES: [&'static str; 6] = ["circle", "rectangle", "convex_polygon", "polygon", "l_shape", "u_shape"];

    /// Reads one `[[scene.obstacles]]` table: its motion keys, then the keys of its
    /// shape.
    ///
    /// # Errors
    /// [`TableError`]: no or an unknown shape, a key the shape does not take, a value
    /// of the wrong type.
    pub fn read(table: &ObstacleTable) -> Result<ObstacleFile, TableError> {
        let (mut motion, mut keys) = (toml::Table::new(), toml::Table::new());
        let mut shape = None;
        for (k, v) in table {
            if k == "shape" {
                shape = Some(v);
            } else if MotionFile::KEYS.contains(&k.as_str()) {
                motion.insert(k.clone(), v.clone());
            } else {
                keys.insert(k.clone(), v.clone());
            }
        }
        let shapes = Self::SHAPES.join(", ");
        let shape = shape
            .ok_or_else(|| TableError { path: String::new(), message: format!("needs a shape: one of {shapes}") })?;
        let name = shape
            .as_str()
            .ok_or_else(|| TableError { path: "shape".into(), message: format!("must be one of {shapes}") })?;
        let shape = match name {
            "circle" => read_table(keys).map(ShapeFile::Circle),
            "rectangle" => read_table(keys).map(ShapeFile::Rectangle),
            "convex_polygon" => read_table(keys).map(ShapeFile::ConvexPolygon),
            "polygon" => read_table(keys).map(ShapeFile::Polygon),
            "l_shape" => read_table(keys).map(ShapeFile::LShape),
            "u_shape" => read_table(keys).map(ShapeFile::UShape),
            other => {
                return Err(TableError {
                    path: "shape".into(),
                    message: format!("unknown shape {other:?}: expected one of {shapes}"),
                });
            }
        }
        .map_err(|e| {
            // A key the shape does not take: serde's list, and the motion keys.
            let unknown = e.message.starts_with("unknown field");
            let message = if unknown {
                format!("{}, or a motion key: `velocity`, `motion`, `region`, `at`", e.message)
            } else {
                e.message
            };
            TableError { message, ..e }
        })?;
        Ok(ObstacleFile { shape, motion: read_table(motion)? })
    }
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

/// A Poisson forest ([`sensor::ForestSpec`]).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ForestFile {
    /// Trees per square metre.
    pub density: f64,
    /// `[min, max]` tree radius, metres.
    pub radius: [f64; 2],
    /// `[[min_x, min_y], [max_x, max_y]]`: where the tree centres lie.
    pub region: [[f64; 2]; 2],
    /// Radius of the discs around start and goal no tree may touch, metres.
    #[serde(default)]
    pub keep_out: f64,
}

impl ForestFile {
    /// The forest at `density` with `keep_out` discs.
    pub(super) fn spec(&self, density: f64, keep_out: Vec<Circle>) -> sensor::ForestSpec {
        sensor::ForestSpec {
            density,
            radius: (self.radius[0], self.radius[1]),
            region: (
                DVec2::new(self.region[0][0], self.region[0][1]),
                DVec2::new(self.region[1][0], self.region[1][1]),
            ),
            keep_out,
        }
    }
}

/// `[scene.map]`: a map file and how it is placed (the keys each format takes:
/// [`crate::maps::MapFormat`]).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    /// The map, relative to the experiment file: `.map` (MovingAI), `.png` or `.pgm`
    /// (occupancy image), `.yaml` (ROS map_server), `.geojson`.
    pub file: String,
    /// Metres per cell or pixel (MovingAI maps and bare images).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell: Option<f64>,
    /// The world position of the map frame's (0, 0): a grid's lower-left corner, or
    /// the point added to every GeoJSON coordinate; metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<[f64; 2]>,
    /// Images: white is occupied.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub negate: Option<bool>,
    /// Images: a pixel is free when its occupancy is below this (0.196, as ROS).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_threshold: Option<f64>,
    /// MovingAI: the `.scen` file whose rows are the seeds' start and goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// MovingAI: only the rows of these buckets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub buckets: Option<Vec<u32>>,
    /// MovingAI: the start and goal heading, radians (default: from start toward goal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
}

impl MapFile {
    /// The optional keys the file gives, by name.
    pub fn given(&self) -> Vec<(&'static str, bool)> {
        [
            ("cell", self.cell.is_some()),
            ("origin", self.origin.is_some()),
            ("negate", self.negate.is_some()),
            ("free_threshold", self.free_threshold.is_some()),
            ("scenario", self.scenario.is_some()),
            ("buckets", self.buckets.is_some()),
            ("heading", self.heading.is_some()),
        ]
        .into_iter()
        .filter(|(_, given)| *given)
        .collect()
    }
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

pub(super) fn yes() -> bool {
    true
}

pub(super) fn default_attempts() -> usize {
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

pub(super) fn is_zero(x: &f64) -> bool {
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

/// One `[[planners]]` table as written. Its `kind` decides which keys it may have;
/// the keys are read into that kind's own configuration when the file is resolved
/// ([`crate::registry`]), where each key's line is known.
pub type PlannerTable = toml::Table;

/// The keys of a planner's table that the runner reads, not its kind's configuration:
/// `name` and `kind` (every kind's) and, for a kind that lists them, `rays`,
/// `field_of_view` and `range_rate` (the sensor it reads).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
pub struct PlannerCommon {
    /// Label in the CSV and legends (default: the kind).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Which planner (default `online`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// This planner's sensor rays, in place of `sensor.rays`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rays: Option<u32>,
    /// This planner's fan width, radians, in place of `sensor.field_of_view`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field_of_view: Option<f64>,
    /// Whether this planner's sensor reports range rates, in place of
    /// `sensor.range_rate`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_rate: Option<bool>,
}

impl PlannerCommon {
    /// The keys it reads, the rest of a planner's table going to its kind.
    pub const KEYS: [&'static str; 5] = ["name", "kind", "rays", "field_of_view", "range_rate"];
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
    /// `paths` (flown paths on the unjittered scene), `trend` (metric against a swept
    /// key, mean with 95% CI), `outcomes` (outcomes stacked against a swept key) or
    /// `heatmap` (success rates, planner by swept key, a panel per sweep).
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
    /// For `paths`: one panel per flight at the same scale (small multiples) instead
    /// of every flight in one.
    #[serde(default)]
    pub panels: bool,
    /// For `paths`: shade each obstacle's clearance band (the first shown planner's
    /// `clearance`).
    #[serde(default)]
    pub band: bool,
    /// For `paths`: draw each flight's detections (dots), the path planned at each
    /// replan (thin) and number its estimates in order.
    #[serde(default)]
    pub detections: bool,
    /// For `paths`: show this window, `[[x0, y0], [x1, y1]]` in metres, with the usual
    /// margin and widened along one axis for equal scale (default: everything drawn).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zoom: Option<[[f64; 2]; 2]>,
    /// For `trend`, `outcomes` and `heatmap`: the swept key on the x axis (default
    /// `turn_radius`).
    pub x: Option<SweepKey>,
    /// For `trend`: the metric on the y axis (default `flown_length`).
    pub y: Option<Metric>,
    /// For `trend`: a second swept key; one series per value of it (and planner).
    pub series: Option<SweepKey>,
    /// Only cells whose swept keys have these values, e.g. `{ growth = 1.5 }`.
    #[serde(default)]
    pub fix: BTreeMap<SweepKey, f64>,
    /// No effect: every legend is drawn in a band below the data, where it can cover
    /// none of it. Accepted so that older files still read.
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
    /// Each planner's outcomes (success, collision, timeout) stacked against a
    /// parameter, a panel per planner.
    Outcomes,
    /// Success rates as a heat map: a row per planner, a column per value of a
    /// parameter, a panel per sweep.
    Heatmap,
}
