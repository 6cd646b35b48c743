//! The experiment file: TOML parsed once into validated types.
//!
//! An experiment is a base configuration (scene, vehicle, sensor, planners) and a list
//! of `[[sweep]]` tables; each key a sweep gives as a list is swept, the cartesian
//! product of a sweep's lists is its cells, and the experiment's cells are those of all
//! its sweeps in order. Every error names the file, the line where it can, and the key.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use geometry::{Circle, DVec2, Pose};
use planner::{EstimatorConfig, Fit, FlightConfig, Memory, OnlineConfig, PlannerChoice, Vehicle};
use sensor::{FieldSpec, Obstacle, SensorConfig, ShapeMix};
use serde::{Deserialize, Serialize};

/// The most episodes one experiment may ask for: refused up front, with the limit.
pub const MAX_EPISODES: u64 = 50_000_000;
/// The most cells one experiment may have.
pub const MAX_CELLS: usize = 100_000;

/// A bad experiment file: where and what.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// The file.
    pub file: PathBuf,
    /// The line (1-based), where known.
    pub line: Option<usize>,
    /// The key, dotted (`vehicle.turn_radius`), where there is one.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ConfigError {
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

impl std::error::Error for ConfigError {}

/// A number or a list of numbers (a swept key).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum OneOrMany<T> {
    /// One value.
    One(T),
    /// A list: swept.
    Many(Vec<T>),
}

impl<T: Clone> OneOrMany<T> {
    fn values(&self) -> Vec<T> {
        match self {
            OneOrMany::One(v) => vec![v.clone()],
            OneOrMany::Many(v) => v.clone(),
        }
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
    },
    /// A convex polygon.
    ConvexPolygon {
        /// Vertices `[[x, y], ...]`.
        vertices: Vec<[f64; 2]>,
    },
    /// A simple polygon.
    Polygon {
        /// Vertices.
        vertices: Vec<[f64; 2]>,
    },
    /// An L shape.
    LShape {
        /// Centre of its bounding box.
        center: [f64; 2],
        /// Width.
        width: f64,
        /// Height.
        height: f64,
        /// Arm thickness.
        thickness: f64,
        /// Rotation, radians.
        #[serde(default)]
        rotation: f64,
    },
    /// A U shape, open towards local +y.
    UShape {
        /// Centre of its bounding box.
        center: [f64; 2],
        /// Width.
        width: f64,
        /// Height.
        height: f64,
        /// Wall thickness.
        thickness: f64,
        /// Rotation, radians.
        #[serde(default)]
        rotation: f64,
    },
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
}

impl Default for SensorFile {
    fn default() -> Self {
        SensorFile { range: 30.0, rate: 20.0, rays: 1, field_of_view: 0.0, noise: 0.0, dropout: 0.0 }
    }
}

/// Which planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlannerKind {
    /// The paper's online planner.
    Online,
    /// Online with one fixed radius (`r1`) for every estimate.
    Fixed,
    /// The known-map planner on the true obstacles.
    Known,
}

/// One planner. A missing key takes its value from [`PlannerFile::default`] (SPEC
/// §3.3's defaults).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerFile {
    /// Label in the CSV and legends (default: the kind).
    pub name: Option<String>,
    /// Which planner.
    pub kind: PlannerKind,
    /// `D_safe`, metres.
    pub safe_distance: f64,
    /// `R1`, metres.
    pub r1: f64,
    /// `R2 / R1`.
    pub growth: f64,
    /// `R_max`, metres.
    pub r_max: f64,
    /// `none`, `circumcircle` or `least_squares`.
    pub fit: String,
    /// `current` or `all`.
    pub memory: String,
    /// `T`, seconds.
    pub track_timeout: f64,
    /// Inflation, metres.
    pub clearance: f64,
    /// Track gate, metres (off when absent).
    pub track_gate: Option<f64>,
}

impl Default for PlannerFile {
    /// The planner crate's defaults (SPEC §3.3), so they are written down once.
    fn default() -> Self {
        let online = OnlineConfig::default();
        let estimator = online.estimator;
        PlannerFile {
            name: None,
            kind: PlannerKind::Online,
            safe_distance: online.safe_distance,
            r1: estimator.r1,
            growth: estimator.growth,
            r_max: estimator.r_max,
            fit: estimator.fit.name().into(),
            memory: online.memory.name().into(),
            track_timeout: online.track_timeout,
            clearance: online.clearance,
            track_gate: online.track_gate,
        }
    }
}

/// One sweep: the keys it sets, a list for a swept key.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Name, for the `sweep` CSV column and plots.
    pub name: String,
    /// `v`.
    pub speed: Option<OneOrMany<f64>>,
    /// `r`.
    pub turn_radius: Option<OneOrMany<f64>>,
    /// Body radius.
    pub body_radius: Option<OneOrMany<f64>>,
    /// `D_sens`.
    pub sensor_range: Option<OneOrMany<f64>>,
    /// Sensor ticks per second.
    pub sensor_rate: Option<OneOrMany<f64>>,
    /// Range noise.
    pub noise: Option<OneOrMany<f64>>,
    /// Dropout.
    pub dropout: Option<OneOrMany<f64>>,
    /// `D_safe`.
    pub safe_distance: Option<OneOrMany<f64>>,
    /// `R1`.
    pub r1: Option<OneOrMany<f64>>,
    /// Growth.
    pub growth: Option<OneOrMany<f64>>,
    /// `R_max`.
    pub r_max: Option<OneOrMany<f64>>,
    /// Clearance.
    pub clearance: Option<OneOrMany<f64>>,
    /// `T`.
    pub track_timeout: Option<OneOrMany<f64>>,
    /// Time limit.
    pub max_time: Option<OneOrMany<f64>>,
    /// Fit.
    pub fit: Option<OneOrMany<String>>,
    /// Memory.
    pub memory: Option<OneOrMany<String>>,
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
    /// For `trend`: the swept key on the x axis.
    pub x: Option<String>,
    /// For `trend`: the CSV column on the y axis.
    pub y: Option<String>,
    /// For `trend`: a second swept key; one series per value of it (and planner).
    pub series: Option<String>,
    /// Only cells whose swept keys have these values, e.g. `{ growth = 1.5 }`.
    #[serde(default)]
    pub fix: BTreeMap<String, f64>,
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

/// The swept values of one cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// Its sweep's name.
    pub sweep: String,
    /// Each swept or set key and its value, as text for the CSV and legends.
    pub set: BTreeMap<String, String>,
    /// Vehicle.
    #[serde(skip)]
    pub vehicle: Vehicle,
    /// Sensor.
    #[serde(skip)]
    pub sensor: SensorConfig,
    /// Sensor rate.
    pub sensor_rate: f64,
    /// Time limit.
    pub max_time: Option<f64>,
    /// Each planner's resolved configuration.
    pub planners: Vec<ResolvedPlanner>,
}

/// A planner with every value known.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedPlanner {
    /// Label.
    pub name: String,
    /// Kind.
    pub kind: PlannerKind,
    /// For the online and fixed planners.
    #[serde(skip)]
    pub online: OnlineConfig,
    /// Clearance (all kinds).
    pub clearance: f64,
}

impl ResolvedPlanner {
    /// The flight configuration's planner.
    pub fn choice(&self) -> PlannerChoice {
        match self.kind {
            PlannerKind::Known => PlannerChoice::Known { clearance: self.clearance },
            PlannerKind::Online | PlannerKind::Fixed => PlannerChoice::Online(self.online),
        }
    }
}

impl Cell {
    /// The flight configuration of planner `p` in this cell.
    pub fn flight(&self, p: usize) -> FlightConfig {
        FlightConfig {
            vehicle: self.vehicle,
            sensor: self.sensor,
            sensor_rate: self.sensor_rate,
            planner: self.planners[p].choice(),
            max_time: self.max_time,
        }
    }

    /// The clearance the known-map reference path of this cell uses: the first
    /// planner's.
    pub fn reference_clearance(&self) -> f64 {
        self.planners.first().map_or(2.0, |p| p.clearance)
    }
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
    /// Start and goal.
    pub start: Pose,
    /// Goal.
    pub goal: Pose,
    /// The random field, if any.
    pub field: Option<FieldSpec>,
}

impl Experiment {
    /// Reads and validates `path`.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the file, line and field.
    pub fn load(path: &Path) -> Result<Experiment, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            file: path.to_path_buf(),
            line: None,
            field: None,
            message: format!("cannot read: {e}"),
        })?;
        Experiment::parse(path, &text)
    }

    /// Parses and validates `text`, read from `path`.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the file, line and field.
    pub fn parse(path: &Path, text: &str) -> Result<Experiment, ConfigError> {
        let file: ExperimentFile = toml::from_str(text).map_err(|e| {
            let start = e.span().map(|s| s.start.min(text.len()));
            let line = start.map(|s| text[..s].matches('\n').count() + 1);
            ConfigError {
                file: path.to_path_buf(),
                line,
                field: start.and_then(|s| key_before(text, s)),
                message: e.message().trim().to_string(),
            }
        })?;
        let fail = |field: &str, message: String| ConfigError {
            file: path.to_path_buf(),
            line: locate(text, field),
            field: Some(field.to_string()),
            message,
        };
        let mut experiment = resolve(path, file, &fail)?;
        experiment.source = text.to_string();
        Ok(experiment)
    }

    /// Episodes: cells x planners x seeds.
    pub fn episode_count(&self) -> u64 {
        let per_cell: u64 = self.cells.iter().map(|c| c.planners.len() as u64).sum();
        per_cell * self.file.seeds.count
    }
}

/// The key whose value starts at byte `at`: the last `name =` on its line before it,
/// prefixed by the table header above (a best effort for the error message).
fn key_before(text: &str, at: usize) -> Option<String> {
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let before = &text[line_start..at];
    let eq = before.rfind('=')?;
    let key = before[..eq].trim_end().rsplit(|c: char| !(c.is_alphanumeric() || c == '_')).next()?;
    if key.is_empty() {
        return None;
    }
    let table = text[..line_start]
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with('['))
        .map(|l| l.trim().trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let inline = before[..eq].rfind('{').and_then(|b| {
        let outer = before[..b].rfind('=')?;
        let name = before[..outer].trim_end().rsplit(|c: char| !(c.is_alphanumeric() || c == '_')).next()?;
        (!name.is_empty()).then(|| name.to_string())
    });
    let mut parts: Vec<String> = table.into_iter().collect();
    parts.extend(inline);
    parts.push(key.to_string());
    Some(parts.join("."))
}

/// The line of key `field` (dotted, last part the key) in `text`, by a scan: the first
/// line `key =` after the table header of its first part, else anywhere.
fn locate(text: &str, field: &str) -> Option<usize> {
    let mut parts = field.split('.').filter(|p| !p.chars().all(|c| c.is_ascii_digit() || c == '[' || c == ']'));
    let table = parts.next()?;
    let key = field.rsplit('.').next()?.split('[').next()?;
    let is_key = |line: &str| {
        let l = line.trim_start();
        l.starts_with(key) && l[key.len()..].trim_start().starts_with('=')
    };
    let mut in_table = false;
    let mut anywhere = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            let name = t.trim_matches(|c| c == '[' || c == ']').trim();
            in_table = name == table || name.starts_with(&format!("{table}."));
        }
        if is_key(line) || t.contains(&format!(" {key} =")) || t.contains(&format!("{{{key} =")) {
            if in_table || key == table {
                return Some(i + 1);
            }
            anywhere.get_or_insert(i + 1);
        }
    }
    anywhere
}

fn pose(v: [f64; 3]) -> Pose {
    Pose::new(v[0], v[1], v[2])
}

fn point(v: [f64; 2]) -> DVec2 {
    DVec2::new(v[0], v[1])
}

fn build_obstacle(o: &ObstacleFile) -> Result<Obstacle, sensor::SensorError> {
    match o {
        ObstacleFile::Circle { center, radius } => Obstacle::circle(point(*center), *radius),
        ObstacleFile::Rectangle { center, width, height, rotation } => {
            Obstacle::rectangle(point(*center), *width, *height, *rotation)
        }
        ObstacleFile::ConvexPolygon { vertices } => {
            Obstacle::convex_polygon(vertices.iter().map(|v| point(*v)).collect())
        }
        ObstacleFile::Polygon { vertices } => Obstacle::polygon(vertices.iter().map(|v| point(*v)).collect()),
        ObstacleFile::LShape { center, width, height, thickness, rotation } => {
            Obstacle::l_shape(point(*center), *width, *height, *thickness, *rotation)
        }
        ObstacleFile::UShape { center, width, height, thickness, rotation } => {
            Obstacle::u_shape(point(*center), *width, *height, *thickness, *rotation)
        }
    }
}

fn parse_fit(s: &str) -> Option<Fit> {
    match s {
        "none" => Some(Fit::None),
        "circumcircle" => Some(Fit::Circumcircle),
        "least_squares" => Some(Fit::LeastSquares),
        _ => None,
    }
}

fn parse_memory(s: &str) -> Option<Memory> {
    match s {
        "current" => Some(Memory::Current),
        "all" => Some(Memory::All),
        _ => None,
    }
}

fn resolve(
    path: &Path,
    file: ExperimentFile,
    fail: &dyn Fn(&str, String) -> ConfigError,
) -> Result<Experiment, ConfigError> {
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
    let mut names = std::collections::HashSet::new();
    for (i, p) in file.planners.iter().enumerate() {
        let name = p.name.clone().unwrap_or_else(|| kind_name(p.kind).into());
        if !names.insert(name.clone()) {
            return Err(fail(&format!("planners[{i}].name"), format!("planner name {name:?} is used twice")));
        }
        if parse_fit(&p.fit).is_none() {
            return Err(fail("fit", format!("unknown fit {:?}: expected none, circumcircle or least_squares", p.fit)));
        }
        if parse_memory(&p.memory).is_none() {
            return Err(fail("memory", format!("unknown memory {:?}: expected current or all", p.memory)));
        }
    }
    let scene = &file.scene;
    let (start, goal) = (pose(scene.start), pose(scene.goal));
    for (what, p) in [("scene.start", start), ("scene.goal", goal)] {
        p.validate().map_err(|e| fail(what, e.to_string()))?;
    }
    let mut obstacles = Vec::with_capacity(scene.obstacles.len());
    for (i, o) in scene.obstacles.iter().enumerate() {
        let built = build_obstacle(o).map_err(|e| fail(&format!("scene.obstacles[{i}]"), e.to_string()))?;
        for (what, p) in [("start", start), ("goal", goal)] {
            if built.contains(p.position) {
                return Err(fail(&format!("scene.obstacles[{i}]"), format!("the {what} pose is inside this obstacle")));
            }
        }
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
    let field = match &scene.field {
        None => None,
        Some(f) => {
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
            if !(f.keep_out.is_finite() && f.keep_out >= 0.0) {
                return Err(fail(
                    "scene.field.keep_out",
                    format!("must be finite and non-negative, got {}", f.keep_out),
                ));
            }
            Some(spec)
        }
    };
    let cells = cells(&file, fail)?;
    let experiment =
        Experiment { path: path.to_path_buf(), source: String::new(), file, cells, obstacles, start, goal, field };
    if experiment.episode_count() > MAX_EPISODES {
        return Err(fail(
            "seeds",
            format!("{} episodes requested, above the limit of {MAX_EPISODES}", experiment.episode_count()),
        ));
    }
    Ok(experiment)
}

fn kind_name(k: PlannerKind) -> &'static str {
    match k {
        PlannerKind::Online => "online",
        PlannerKind::Fixed => "fixed",
        PlannerKind::Known => "known",
    }
}

/// Expands the sweeps into cells and validates each.
fn cells(file: &ExperimentFile, fail: &dyn Fn(&str, String) -> ConfigError) -> Result<Vec<Cell>, ConfigError> {
    let sweeps = if file.sweep.is_empty() {
        vec![SweepFile { name: "base".into(), ..SweepFile::default() }]
    } else {
        file.sweep.clone()
    };
    let mut out = Vec::new();
    for (si, sweep) in sweeps.iter().enumerate() {
        let at = |key: &str| format!("sweep[{si}].{key}");
        // (key, values) of every key the sweep sets, in a fixed order.
        let mut axes: Vec<(&'static str, Vec<String>)> = Vec::new();
        let num = |v: &Option<OneOrMany<f64>>| v.as_ref().map(|x| x.values().iter().map(|f| f.to_string()).collect());
        let text = |v: &Option<OneOrMany<String>>| v.as_ref().map(OneOrMany::values);
        let keyed: [(&'static str, Option<Vec<String>>); 16] = [
            ("speed", num(&sweep.speed)),
            ("turn_radius", num(&sweep.turn_radius)),
            ("body_radius", num(&sweep.body_radius)),
            ("sensor_range", num(&sweep.sensor_range)),
            ("sensor_rate", num(&sweep.sensor_rate)),
            ("noise", num(&sweep.noise)),
            ("dropout", num(&sweep.dropout)),
            ("safe_distance", num(&sweep.safe_distance)),
            ("r1", num(&sweep.r1)),
            ("growth", num(&sweep.growth)),
            ("r_max", num(&sweep.r_max)),
            ("clearance", num(&sweep.clearance)),
            ("track_timeout", num(&sweep.track_timeout)),
            ("max_time", num(&sweep.max_time)),
            ("fit", text(&sweep.fit)),
            ("memory", text(&sweep.memory)),
        ];
        for (key, values) in keyed {
            if let Some(values) = values {
                if values.is_empty() {
                    return Err(fail(&at(key), "the sweep list is empty".into()));
                }
                axes.push((key, values));
            }
        }
        let total: usize =
            axes.iter().map(|(_, v)| v.len()).try_fold(1usize, |a, n| a.checked_mul(n)).unwrap_or(usize::MAX);
        if total.saturating_add(out.len()) > MAX_CELLS {
            return Err(fail(&at("name"), format!("{total} cells requested, above the limit of {MAX_CELLS}")));
        }
        for index in 0..total {
            let mut rest = index;
            let mut set = BTreeMap::new();
            // Last axis varies fastest.
            let mut chosen = vec![String::new(); axes.len()];
            for (a, (_, values)) in axes.iter().enumerate().rev() {
                chosen[a] = values[rest % values.len()].clone();
                rest /= values.len();
            }
            for ((key, _), v) in axes.iter().zip(&chosen) {
                set.insert(key.to_string(), v.clone());
            }
            out.push(cell(file, &sweep.name, set, &at, fail)?);
        }
    }
    Ok(out)
}

fn cell(
    file: &ExperimentFile,
    sweep: &str,
    set: BTreeMap<String, String>,
    at: &dyn Fn(&str) -> String,
    fail: &dyn Fn(&str, String) -> ConfigError,
) -> Result<Cell, ConfigError> {
    let get = |key: &str, base: f64| -> f64 { set.get(key).and_then(|v| v.parse().ok()).unwrap_or(base) };
    let field_of = |key: &str, base_field: &str| if set.contains_key(key) { at(key) } else { base_field.to_string() };
    let v = file.vehicle;
    let vehicle = Vehicle {
        speed: get("speed", v.speed),
        turn_radius: get("turn_radius", v.turn_radius),
        body_radius: get("body_radius", v.body_radius),
    };
    let s = file.sensor;
    let sensor = SensorConfig {
        range: get("sensor_range", s.range),
        rays: s.rays,
        field_of_view: s.field_of_view,
        noise_std: get("noise", s.noise),
        dropout: get("dropout", s.dropout),
    };
    let sensor_rate = get("sensor_rate", s.rate);
    let max_time = set.get("max_time").and_then(|v| v.parse().ok()).or(file.max_time);
    let mut planners = Vec::with_capacity(file.planners.len());
    for (i, p) in file.planners.iter().enumerate() {
        let fit = set.get("fit").map_or(p.fit.as_str(), String::as_str);
        let memory = set.get("memory").map_or(p.memory.as_str(), String::as_str);
        let fit = parse_fit(fit).ok_or_else(|| fail(&field_of("fit", "fit"), format!("unknown fit {fit:?}")))?;
        let memory = parse_memory(memory)
            .ok_or_else(|| fail(&field_of("memory", "memory"), format!("unknown memory {memory:?}")))?;
        let r1 = get("r1", p.r1);
        let estimator = match p.kind {
            PlannerKind::Fixed => EstimatorConfig { fit, ..EstimatorConfig::fixed(r1) },
            _ => EstimatorConfig { r1, growth: get("growth", p.growth), r_max: get("r_max", p.r_max), fit },
        };
        let online = OnlineConfig {
            estimator,
            safe_distance: get("safe_distance", p.safe_distance),
            track_timeout: get("track_timeout", p.track_timeout),
            clearance: get("clearance", p.clearance),
            memory,
            track_gate: p.track_gate,
        };
        let resolved = ResolvedPlanner {
            name: p.name.clone().unwrap_or_else(|| kind_name(p.kind).into()),
            kind: p.kind,
            online,
            clearance: online.clearance,
        };
        let flight = FlightConfig { vehicle, sensor, sensor_rate, planner: resolved.choice(), max_time };
        flight.validate().map_err(|e| {
            let key = config_key(&e);
            fail(&field_of(key, &base_field(key, i)), e.to_string())
        })?;
        planners.push(resolved);
    }
    Ok(Cell { sweep: sweep.to_string(), set, vehicle, sensor, sensor_rate, max_time, planners })
}

/// The key a planner config error is about.
fn config_key(e: &planner::ConfigError) -> &'static str {
    match e {
        planner::ConfigError::OutOfRange { field, .. } => field,
        planner::ConfigError::Inconsistent { rule } if rule.contains("safe_distance") => "safe_distance",
        planner::ConfigError::Inconsistent { rule } if rule.contains("r_max") => "r_max",
        planner::ConfigError::Sensor(_) => "sensor",
        _ => "planners",
    }
}

/// Where a key lives in the base tables.
fn base_field(key: &str, planner: usize) -> String {
    match key {
        "speed" | "turn_radius" | "body_radius" => format!("vehicle.{key}"),
        "sensor_range" => "sensor.range".into(),
        "sensor_rate" => "sensor.rate".into(),
        "sensor" => "sensor".into(),
        "max_time" => "max_time".into(),
        _ => format!("planners[{planner}].{key}"),
    }
}
