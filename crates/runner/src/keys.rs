//! The one home of the sweep keys' and metrics' names: each sweepable key
//! ([`SweepKey`]: its TOML name, unit, legend text and how it sets a cell) and each
//! episode metric ([`Metric`]: its CSV column, unit and axis label).

use planner::{ConfigField, Fit, Memory, Named};

use crate::config::Cell;
use sensor::SensorField;

/// A key a `[[sweep]]` table may set (a list sweeps it). The declaration order is the
/// order of a sweep's axes (the last varies fastest).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SweepKey {
    /// `v`, m/s.
    Speed,
    /// `r`, metres.
    TurnRadius,
    /// Metres.
    BodyRadius,
    /// `D_sens`, metres.
    SensorRange,
    /// Hz.
    SensorRate,
    /// Range noise standard deviation, metres.
    Noise,
    /// Dropout probability.
    Dropout,
    /// `D_safe`, metres.
    SafeDistance,
    /// `R1`, metres.
    R1,
    /// `R2 / R1`.
    Growth,
    /// `R_max`, metres.
    RMax,
    /// Inflation, metres.
    Clearance,
    /// `T`, seconds.
    TrackTimeout,
    /// Time limit, seconds.
    MaxTime,
    /// The random field's obstacle count.
    FieldCount,
    /// The Poisson forest's density, trees per m².
    ForestDensity,
    /// The speed of every moving obstacle, m/s (scene obstacles keep their
    /// direction; a field's speed range becomes this one speed).
    ObstacleSpeed,
    /// The heading of every moving scene obstacle, radians.
    ObstacleHeading,
    /// The core circle rule.
    Fit,
    /// Which estimates a replan avoids.
    Memory,
}

/// What values a key takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueKind {
    /// A number.
    Number,
    /// A [`Fit`] name.
    Fit,
    /// A [`Memory`] name.
    Memory,
}

/// A key's texts.
#[derive(Debug, Clone, Copy)]
pub struct KeyInfo {
    /// The TOML key and CSV column.
    pub name: &'static str,
    /// The short legend symbol (`r`, `D_safe`).
    pub symbol: &'static str,
    /// The axis title.
    pub title: &'static str,
    /// The unit ("" for none).
    pub unit: &'static str,
    /// What values it takes.
    pub kind: ValueKind,
    /// The flight configuration field it sets (`None`: a choice, never out of range).
    pub field: Option<ConfigField>,
}

impl SweepKey {
    /// The key's texts, unit, value kind and field.
    pub const fn info(self) -> KeyInfo {
        use ValueKind::Number;
        let (name, symbol, title, unit, kind, field) = match self {
            SweepKey::Fit => {
                return KeyInfo {
                    name: "fit",
                    symbol: "fit",
                    title: "circle fit",
                    unit: "",
                    kind: ValueKind::Fit,
                    field: None,
                };
            }
            SweepKey::Memory => {
                return KeyInfo {
                    name: "memory",
                    symbol: "memory",
                    title: "memory",
                    unit: "",
                    kind: ValueKind::Memory,
                    field: None,
                };
            }
            SweepKey::Speed => ("speed", "v", "speed v", "m/s", Number, ConfigField::Speed),
            SweepKey::TurnRadius => ("turn_radius", "r", "turning radius r", "m", Number, ConfigField::TurnRadius),
            SweepKey::BodyRadius => ("body_radius", "body", "body radius", "m", Number, ConfigField::BodyRadius),
            SweepKey::SensorRange => {
                ("sensor_range", "D_sens", "sensor range D_sens", "m", Number, ConfigField::Sensor(SensorField::Range))
            }
            SweepKey::SensorRate => ("sensor_rate", "rate", "sensor rate", "Hz", Number, ConfigField::SensorRate),
            SweepKey::Noise => {
                ("noise", "noise", "range noise (std)", "m", Number, ConfigField::Sensor(SensorField::Noise))
            }
            SweepKey::Dropout => {
                ("dropout", "dropout", "dropout probability", "", Number, ConfigField::Sensor(SensorField::Dropout))
            }
            SweepKey::SafeDistance => {
                ("safe_distance", "D_safe", "safe distance D_safe", "m", Number, ConfigField::SafeDistance)
            }
            SweepKey::R1 => ("r1", "R1", "first estimate radius R1", "m", Number, ConfigField::R1),
            SweepKey::Growth => ("growth", "growth", "growth R2/R1", "", Number, ConfigField::Growth),
            SweepKey::RMax => ("r_max", "R_max", "largest scheduled radius R_max", "m", Number, ConfigField::RMax),
            SweepKey::Clearance => ("clearance", "clearance", "clearance", "m", Number, ConfigField::Clearance),
            SweepKey::TrackTimeout => {
                ("track_timeout", "T", "association window T", "s", Number, ConfigField::TrackTimeout)
            }
            SweepKey::MaxTime => ("max_time", "max_time", "time limit", "s", Number, ConfigField::MaxTime),
            SweepKey::FieldCount => {
                return KeyInfo {
                    name: "field_count",
                    symbol: "obstacles",
                    title: "obstacles in the field",
                    unit: "",
                    kind: ValueKind::Number,
                    field: None,
                };
            }
            SweepKey::ForestDensity => {
                return KeyInfo {
                    name: "forest_density",
                    symbol: "density",
                    title: "trees per square metre",
                    unit: "1/m²",
                    kind: ValueKind::Number,
                    field: None,
                };
            }
            SweepKey::ObstacleSpeed => {
                return KeyInfo {
                    name: "obstacle_speed",
                    symbol: "u",
                    title: "obstacle speed",
                    unit: "m/s",
                    kind: ValueKind::Number,
                    field: None,
                };
            }
            SweepKey::ObstacleHeading => {
                return KeyInfo {
                    name: "obstacle_heading",
                    symbol: "heading",
                    title: "obstacle heading",
                    unit: "rad",
                    kind: ValueKind::Number,
                    field: None,
                };
            }
        };
        KeyInfo { name, symbol, title, unit, kind, field: Some(field) }
    }

    /// The key that sets `field`, if one does.
    pub fn for_field(field: ConfigField) -> Option<SweepKey> {
        SweepKey::ALL.iter().copied().find(|k| k.info().field == Some(field))
    }

    /// A legend entry: `r = 5 m`.
    pub fn legend(self, value: &SweepValue) -> String {
        let KeyInfo { symbol, unit, .. } = self.info();
        if unit.is_empty() || !matches!(value, SweepValue::Number(_)) {
            format!("{symbol} = {value}")
        } else {
            format!("{symbol} = {value} {unit}")
        }
    }

    /// The axis title with its unit: `turning radius r (m)`.
    pub fn axis_label(self) -> String {
        let KeyInfo { title, unit, .. } = self.info();
        if unit.is_empty() { title.to_string() } else { format!("{title} ({unit})") }
    }

    /// Whether it is a planner's key: set in each planner whose kind takes it
    /// ([`crate::config`] reads the planner's configuration again with it), not in
    /// the cell.
    pub fn is_planner_key(self) -> bool {
        matches!(
            self,
            SweepKey::SafeDistance
                | SweepKey::R1
                | SweepKey::Growth
                | SweepKey::RMax
                | SweepKey::Clearance
                | SweepKey::TrackTimeout
                | SweepKey::Fit
                | SweepKey::Memory
        )
    }

    /// Sets this key to `value` in a cell's configuration, if it is the cell's (a
    /// planner's key is set in the planners' configurations: [`SweepKey::is_planner_key`]).
    /// The value has this key's kind (the parser makes sure).
    pub fn apply(self, value: &SweepValue, cell: &mut Cell) {
        let SweepValue::Number(x) = *value else { return };
        match self {
            SweepKey::Speed => cell.vehicle.speed = x,
            SweepKey::TurnRadius => cell.vehicle.turn_radius = x,
            SweepKey::BodyRadius => cell.vehicle.body_radius = x,
            SweepKey::SensorRange => cell.sensor.range = x,
            SweepKey::SensorRate => cell.sensor_rate = x,
            SweepKey::Noise => cell.sensor.noise_std = x,
            SweepKey::Dropout => cell.sensor.dropout = x,
            SweepKey::MaxTime => cell.max_time = Some(x),
            SweepKey::FieldCount => cell.field_count = Some(x as usize),
            SweepKey::ForestDensity => cell.forest_density = Some(x),
            SweepKey::ObstacleSpeed => cell.obstacle_speed = Some(x),
            SweepKey::ObstacleHeading => cell.obstacle_heading = Some(x),
            _ => debug_assert!(self.is_planner_key()),
        }
    }
}

impl Named for SweepKey {
    const WHAT: &'static str = "sweep key";
    const ALL: &'static [SweepKey] = &[
        SweepKey::Speed,
        SweepKey::TurnRadius,
        SweepKey::BodyRadius,
        SweepKey::SensorRange,
        SweepKey::SensorRate,
        SweepKey::Noise,
        SweepKey::Dropout,
        SweepKey::SafeDistance,
        SweepKey::R1,
        SweepKey::Growth,
        SweepKey::RMax,
        SweepKey::Clearance,
        SweepKey::TrackTimeout,
        SweepKey::MaxTime,
        SweepKey::FieldCount,
        SweepKey::ForestDensity,
        SweepKey::ObstacleSpeed,
        SweepKey::ObstacleHeading,
        SweepKey::Fit,
        SweepKey::Memory,
    ];

    fn name(self) -> &'static str {
        self.info().name
    }
}

planner::impl_named!(SweepKey);

/// One swept value, typed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweepValue {
    /// A number.
    Number(f64),
    /// A fit.
    Fit(Fit),
    /// A memory rule.
    Memory(Memory),
}

impl SweepValue {
    /// The number, for numeric keys.
    pub fn number(&self) -> Option<f64> {
        match self {
            SweepValue::Number(x) => Some(*x),
            _ => None,
        }
    }

    /// As a TOML value: a float, or the name.
    pub fn to_toml(&self) -> toml::Value {
        match self {
            SweepValue::Number(x) => toml::Value::Float(*x),
            SweepValue::Fit(v) => toml::Value::String(v.name().into()),
            SweepValue::Memory(v) => toml::Value::String(v.name().into()),
        }
    }

    /// An order for sorting values of one key: numbers by value, names by name.
    pub fn total_cmp(&self, other: &SweepValue) -> std::cmp::Ordering {
        match (self, other) {
            (SweepValue::Number(a), SweepValue::Number(b)) => a.total_cmp(b),
            _ => self.to_string().cmp(&other.to_string()),
        }
    }

    /// Same value (numbers bit for bit: they are parsed from the same text).
    pub fn same(&self, other: &SweepValue) -> bool {
        match (self, other) {
            (SweepValue::Number(a), SweepValue::Number(b)) => a.to_bits() == b.to_bits(),
            _ => self == other,
        }
    }
}

impl std::fmt::Display for SweepValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SweepValue::Number(x) => write!(f, "{x}"),
            SweepValue::Fit(v) => write!(f, "{v}"),
            SweepValue::Memory(v) => write!(f, "{v}"),
        }
    }
}

impl serde::Serialize for SweepValue {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SweepValue::Number(x) => s.serialize_f64(*x),
            SweepValue::Fit(v) => v.serialize(s),
            SweepValue::Memory(v) => v.serialize(s),
        }
    }
}

/// Over which episodes a metric's mean is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Over {
    /// Successful episodes only (lengths: a failed flight's length means little).
    Successes,
    /// Every episode.
    All,
}

/// A per-episode number: a column of `episodes.csv` and a plot axis; plus the success
/// rate, a plot axis only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Metric {
    /// Metres.
    FlownLength,
    /// Metres.
    KnownLength,
    /// Flown over known-map length.
    LengthRatio,
    /// Count.
    Replans,
    /// Count.
    InfeasibleReplans,
    /// Count.
    Detections,
    /// Metres.
    MinClearance,
    /// Seconds.
    FlightTime,
    /// Metres.
    PathDeviation,
    /// Count.
    FittedEstimates,
    /// Fraction of episodes that reached the goal (no column: a plot axis).
    SuccessRate,
    /// Flown length over the shortest successful reference flight of the same cell
    /// and seed, successful episodes (no column: a plot axis of an experiment with
    /// `references`, the ratio its comparison table reports).
    ReferenceRatio,
}

/// A metric's texts.
#[derive(Debug, Clone, Copy)]
pub struct MetricInfo {
    /// The CSV column and plot name.
    pub name: &'static str,
    /// The axis label, without the unit.
    pub label: &'static str,
    /// The unit ("" for none).
    pub unit: &'static str,
    /// Over which episodes its mean is taken.
    pub over: Over,
}

/// How many metrics there are.
pub const METRICS: usize = 12;

impl Metric {
    /// The metric's texts.
    pub const fn info(self) -> MetricInfo {
        let (name, label, unit, over) = match self {
            Metric::FlownLength => ("flown_length", "flown length, successful episodes", "m", Over::Successes),
            Metric::KnownLength => ("known_length", "known-map length", "m", Over::All),
            Metric::LengthRatio => {
                ("length_ratio", "flown / known-map length, successful episodes", "", Over::Successes)
            }
            Metric::Replans => ("replans", "replans per episode", "", Over::All),
            Metric::InfeasibleReplans => ("infeasible_replans", "infeasible replans per episode", "", Over::All),
            Metric::Detections => ("detections", "detections per episode", "", Over::All),
            Metric::MinClearance => ("min_clearance", "minimum clearance", "m", Over::All),
            Metric::FlightTime => ("flight_time", "flight time", "s", Over::All),
            Metric::PathDeviation => {
                ("path_deviation", "mean distance to known-map path, successful episodes", "m", Over::Successes)
            }
            Metric::FittedEstimates => ("fitted_estimates", "estimates from a circle fit", "", Over::All),
            Metric::SuccessRate => ("success_rate", "success rate", "", Over::All),
            Metric::ReferenceRatio => {
                ("reference_ratio", "flown / shorter reference length, successful episodes", "", Over::Successes)
            }
        };
        MetricInfo { name, label, unit, over }
    }

    /// The smallest and largest values it can take (`None`: unbounded): a figure
    /// clips intervals to them.
    pub const fn bounds(self) -> (Option<f64>, Option<f64>) {
        match self {
            Metric::SuccessRate => (Some(0.0), Some(1.0)),
            _ => (Some(0.0), None),
        }
    }

    /// Whether `episodes.csv` has a column of it.
    pub const fn is_column(self) -> bool {
        !matches!(self, Metric::SuccessRate | Metric::ReferenceRatio)
    }

    /// The axis label with its unit.
    pub fn axis_label(self) -> String {
        let MetricInfo { label, unit, .. } = self.info();
        if unit.is_empty() { label.to_string() } else { format!("{label} ({unit})") }
    }

    /// The metrics `summary.csv` reports, each as mean, std and 95% CI, in its order.
    pub const SUMMARY: [Metric; 6] = [
        Metric::FlownLength,
        Metric::LengthRatio,
        Metric::PathDeviation,
        Metric::Replans,
        Metric::MinClearance,
        Metric::FittedEstimates,
    ];
}

impl Named for Metric {
    const WHAT: &'static str = "metric";
    const ALL: &'static [Metric] = &[
        Metric::FlownLength,
        Metric::KnownLength,
        Metric::LengthRatio,
        Metric::Replans,
        Metric::InfeasibleReplans,
        Metric::Detections,
        Metric::MinClearance,
        Metric::FlightTime,
        Metric::PathDeviation,
        Metric::FittedEstimates,
        Metric::SuccessRate,
        Metric::ReferenceRatio,
    ];

    fn name(self) -> &'static str {
        self.info().name
    }
}

planner::impl_named!(Metric);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_are_unique() {
        for k in SweepKey::ALL {
            assert_eq!(k.name().parse::<SweepKey>(), Ok(*k));
        }
        for m in Metric::ALL {
            assert_eq!(m.name().parse::<Metric>(), Ok(*m));
        }
        assert_eq!(Metric::ALL.len(), METRICS);
        let err = "turn_radiu".parse::<SweepKey>().unwrap_err().to_string();
        assert!(err.contains("turn_radius") && err.contains("memory"), "{err}");
    }

    #[test]
    fn every_numeric_field_has_one_key() {
        for k in SweepKey::ALL.iter().filter(|k| k.info().field.is_some()) {
            assert_eq!(SweepKey::for_field(k.info().field.unwrap()), Some(*k));
        }
    }
}
