//! The experiment file: TOML parsed once into typed, validated values.
//!
//! An experiment is a base configuration (scene, vehicle, sensor, planners) and a list
//! of `[[sweep]]` tables; each key a sweep gives as a list is swept, the cartesian
//! product of a sweep's lists is its cells, and the experiment's cells are those of all
//! its sweeps in order. Leaves are typed where they are parsed (a sweep key and a
//! plot's metric are enums; a planner's `kind` names a kind of the
//! [`Registry`], and its own keys are read into that kind's typed configuration),
//! and every error names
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
use crate::maps::{MapError, MapScene};
use crate::registry::{Configured, Registered, Registry};

mod locate;
mod resolve;
mod schema;

pub use locate::Locator;
use resolve::*;
pub use schema::*;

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
    /// The forest's density, trees per m², if the cell sets it.
    pub forest_density: Option<f64>,
    /// Every moving obstacle's speed, m/s, if the cell sets it.
    pub obstacle_speed: Option<f64>,
    /// Every moving scene obstacle's heading, radians, if the cell sets it.
    pub obstacle_heading: Option<f64>,
    /// Each planner's resolved configuration.
    pub planners: Vec<ResolvedPlanner>,
}

/// A planner of the experiment as the file gives it: its name, its kind, the
/// runner's keys (label and sensor) and its own keys as written, before any sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSpec {
    /// Label.
    pub name: String,
    /// Its kind.
    pub kind: Registered,
    /// The runner's keys as written.
    pub common: PlannerCommon,
    /// Its own keys as written.
    pub keys: toml::Table,
    /// Its own keys read into its configuration (every key written out).
    pub base: Configured,
}

impl PlannerSpec {
    /// Its whole table as the manifest records it: the runner's keys as written, the
    /// name and kind, and every key of its configuration (defaults included).
    pub fn resolved_table(&self) -> toml::Table {
        let mut table = toml::Table::try_from(&self.common).unwrap_or_default();
        table.insert("name".into(), self.name.clone().into());
        table.insert("kind".into(), self.kind.name().into());
        table.extend(self.base.keys.clone());
        table
    }
}

/// A planner of one cell, every value known.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedPlanner {
    /// Label.
    pub name: String,
    /// Its kind.
    pub kind: Registered,
    /// The planner's own sensor rays and fan width, if it overrides the sensor's.
    pub fan: (Option<u32>, Option<f64>),
    /// Whether its sensor reports range rates, if it overrides the sensor's.
    pub range_rate: Option<bool>,
    /// Its configuration in this cell (with the cell's swept keys).
    pub configured: Configured,
}

impl ResolvedPlanner {
    /// The flight configuration's planner.
    pub fn choice(&self) -> &PlannerChoice {
        &self.configured.choice
    }

    /// The estimator of the paper's planner or its fixed-radius baseline (`R1`, the
    /// growth); `None` for other kinds.
    pub fn estimator(&self) -> Option<EstimatorConfig> {
        match self.choice() {
            PlannerChoice::Online(c) => Some(c.estimator),
            _ => None,
        }
    }

    /// Its number-valued key `key` in this cell, if its kind takes it.
    pub fn number(&self, key: &str) -> Option<f64> {
        match self.configured.keys.get(key)? {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }

    /// Its safe distance, if its kind senses with one.
    pub fn safe_distance(&self) -> Option<f64> {
        self.number("safe_distance")
    }

    /// Its kind's description.
    pub fn description(&self) -> &'static planner::describe::Description {
        self.kind.description
    }

    /// Whether it reads range rates with this configuration: `vo` always, the online
    /// planner when it predicts, another kind when its description says it can.
    pub fn reads_range_rates(&self) -> bool {
        match self.choice() {
            PlannerChoice::Online(c) => c.prediction == Prediction::ConstantVelocity,
            _ => self.description().needs.range_rates,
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
            planner: self.planners[p].choice().clone(),
            max_time: self.max_time,
            stepping: Default::default(),
        }
    }

    /// The clearance the known-map reference path of this cell uses: the first
    /// planner's that has one (the online planner's default if none has).
    pub fn reference_clearance(&self) -> f64 {
        self.planners.iter().find_map(|p| p.number("clearance")).unwrap_or(OnlineConfig::default().clearance)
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
}

/// What a paths figure draws besides the flights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathLayers {
    /// Draw the known-map path too.
    pub known: bool,
    /// Draw estimate circles.
    pub estimates: bool,
    /// A panel per flight.
    pub panels: bool,
    /// Shade the clearance band.
    pub band: bool,
    /// Detections, replans' plans and numbered estimates.
    pub detections: bool,
    /// The window shown (lower left, upper right), metres.
    pub zoom: Option<[[f64; 2]; 2]>,
}

/// What a figure draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlotSpecKind {
    /// Flown paths on the scene as written.
    Paths(PathLayers),
    /// Outcomes stacked against a swept key, a panel per planner.
    Outcomes {
        /// The x axis.
        x: SweepKey,
    },
    /// Success rates, planner by swept key, a panel per sweep.
    Heatmap {
        /// The columns' key.
        x: SweepKey,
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
    /// The planners, in the file's order.
    pub planners: Vec<PlannerSpec>,
    /// The fixed obstacles as the file gives them, read.
    pub obstacle_files: Vec<ObstacleFile>,
    /// Every cell, in order.
    pub cells: Vec<Cell>,
    /// The fixed obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Start.
    pub start: Pose,
    /// Goal.
    pub goal: Pose,
    /// The map, if any.
    pub map: Option<MapScene>,
    /// The random field, if any.
    pub field: Option<FieldSpec>,
    /// The Poisson forest, if any.
    pub forest: Option<sensor::ForestSpec>,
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
        let planners = planner_specs(&file, &locator, registry, &fail)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let mut experiment = resolve(file, planners, dir, &fail)?;
        experiment.path = path.to_path_buf();
        experiment.source = text.to_string();
        Ok(experiment)
    }

    /// The start and goal of scene seed `seed`: a map scenario's row `seed`, or the
    /// scene's.
    ///
    /// # Errors
    /// [`crate::scene::SceneError::Scenario`] for a seed past the scenario's rows.
    pub fn poses(&self, seed: u64) -> Result<(Pose, Pose), crate::scene::SceneError> {
        match self.map.as_ref().and_then(|m| m.problems.as_ref()) {
            None => Ok((self.start, self.goal)),
            Some(p) => usize::try_from(seed)
                .ok()
                .and_then(|k| p.get(k))
                .map(|p| (p.start, p.goal))
                .ok_or(crate::scene::SceneError::Scenario { seed, rows: p.len() }),
        }
    }

    /// Episodes: cells x planners x seeds.
    pub fn episode_count(&self) -> u64 {
        let per_cell: u64 = self.cells.iter().map(|c| c.planners.len() as u64).sum();
        per_cell * self.file.seeds.count
    }

    /// The index of the planner called `name`.
    pub fn planner_index(&self, name: &str) -> Option<usize> {
        self.planners.iter().position(|p| p.name == name)
    }

    /// Every planner's name, in order.
    pub fn planner_names(&self) -> Vec<String> {
        self.planners.iter().map(|p| p.name.clone()).collect()
    }
}
