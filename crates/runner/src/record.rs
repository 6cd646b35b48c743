//! The CSV schema, written once: [`EpisodeRecord`] is one row of `episodes.csv` (the
//! sweep writes it, `--resume` and `runner check` read it, `runner fly` prints it) and
//! [`TimingRecord`] one row of `timing.csv`. Column names are the field names; enum
//! fields are written by their names ([`planner::Named`]); numbers by [`Num`].

use std::fmt;

use planner::Outcome;
use serde::{Deserialize, Serialize};

use crate::keys::Metric;

/// A number in a CSV field: shortest round-trip digits (Rust's `Display`, never an
/// exponent), empty for NaN (a value that does not apply), `inf` for infinity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x.is_nan() {
            Ok(())
        } else if x.is_infinite() {
            f.write_str(if x > 0.0 { "inf" } else { "-inf" })
        } else {
            write!(f, "{x}")
        }
    }
}

impl Serialize for Num {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        if text.is_empty() {
            return Ok(Num(f64::NAN));
        }
        text.parse().map(Num).map_err(|_| serde::de::Error::custom(format!("{text:?} is not a number")))
    }
}

/// One row of `episodes.csv`: its columns in order (the guide's episodes.csv table).
/// Every field is deterministic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// The experiment's name.
    pub experiment: String,
    /// Cell index.
    pub cell: usize,
    /// Scene seed.
    pub seed: u64,
    /// Planner label.
    pub planner: String,
    /// `r`, metres.
    pub turn_radius: Num,
    /// `D_safe`, metres (empty for a kind without one: `known`, `known_grid`,
    /// `direct`).
    pub safe_distance: Num,
    /// `D_sens`, metres.
    pub sensor_range: Num,
    /// `R1`, metres (empty for every kind but `online` and `fixed`).
    pub r1: Num,
    /// `R2 / R1` (empty for every kind but `online` and `fixed`; 1 for `fixed`).
    pub growth: Num,
    /// How it ended.
    pub outcome: Outcome,
    /// Metres.
    pub flown_length: Num,
    /// Metres (empty when the known-map planner finds no path).
    pub known_length: Num,
    /// Flown over known-map length.
    pub length_ratio: Num,
    /// Replans.
    pub replans: u32,
    /// Replans that found no path.
    pub infeasible_replans: u32,
    /// Hits within the safe distance.
    pub detections: u32,
    /// Metres.
    pub min_clearance: Num,
    /// Seconds.
    pub flight_time: Num,
    /// Mean distance from the flown path to the known-map path, metres.
    pub path_deviation: Num,
    /// The cell's sweep.
    pub sweep: String,
    /// Estimates whose core was a circle fit rather than the enclosing circle.
    pub fitted_estimates: u32,
    /// The fastest obstacle's speed in the scene, m/s: a column only in experiments
    /// with moving obstacles (so that static experiments' files are as they were).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_speed: Option<Num>,
}

impl EpisodeRecord {
    /// The value of a metric (NaN for the success rate, which is not per episode, and
    /// the reference ratio, which needs the other planners' rows).
    pub fn metric(&self, m: Metric) -> f64 {
        match m {
            Metric::FlownLength => self.flown_length.0,
            Metric::KnownLength => self.known_length.0,
            Metric::LengthRatio => self.length_ratio.0,
            Metric::Replans => f64::from(self.replans),
            Metric::InfeasibleReplans => f64::from(self.infeasible_replans),
            Metric::Detections => f64::from(self.detections),
            Metric::MinClearance => self.min_clearance.0,
            Metric::FlightTime => self.flight_time.0,
            Metric::PathDeviation => self.path_deviation.0,
            Metric::FittedEstimates => f64::from(self.fitted_estimates),
            Metric::SuccessRate | Metric::ReferenceRatio => f64::NAN,
        }
    }

    /// The column names, in order, of a static experiment.
    pub fn columns() -> Vec<String> {
        EpisodeRecord::columns_of(false)
    }

    /// The column names, in order, of an experiment with moving obstacles or without.
    pub fn columns_of(moving: bool) -> Vec<String> {
        header_of(&EpisodeRecord { obstacle_speed: moving.then_some(Num(0.0)), ..EpisodeRecord::example() })
    }

    /// The fields as `(column, text)`, exactly as the CSV row holds them.
    pub fn fields(&self) -> Vec<(String, String)> {
        let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
        w.serialize(self).expect("a record serializes");
        let bytes = w.into_inner().expect("an in-memory writer");
        let mut r = csv::ReaderBuilder::new().has_headers(false).from_reader(&bytes[..]);
        let row = r.records().next().and_then(Result::ok).unwrap_or_default();
        header_of(self).into_iter().zip(row.iter().map(String::from)).collect()
    }

    fn example() -> EpisodeRecord {
        EpisodeRecord {
            experiment: String::new(),
            cell: 0,
            seed: 0,
            planner: String::new(),
            turn_radius: Num(0.0),
            safe_distance: Num(0.0),
            sensor_range: Num(0.0),
            r1: Num(0.0),
            growth: Num(0.0),
            outcome: Outcome::Success,
            flown_length: Num(0.0),
            known_length: Num(0.0),
            length_ratio: Num(0.0),
            replans: 0,
            infeasible_replans: 0,
            detections: 0,
            min_clearance: Num(0.0),
            flight_time: Num(0.0),
            path_deviation: Num(0.0),
            sweep: String::new(),
            fitted_estimates: 0,
            obstacle_speed: None,
        }
    }
}

/// One row of `timing.csv`: what differs from run to run, kept out of the committed
/// results.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingRecord {
    /// Cell index.
    pub cell: usize,
    /// Planner label.
    pub planner: String,
    /// Scene seed.
    pub seed: u64,
    /// Total planner time, microseconds.
    pub compute_us: u64,
    /// The slowest single planner call that changed course or made the first plan,
    /// microseconds (see `planner::Timing`).
    pub max_replan_us: u64,
}

impl TimingRecord {
    /// The column names, in order.
    pub fn columns() -> Vec<String> {
        header_of(&TimingRecord { cell: 0, planner: String::new(), seed: 0, compute_us: 0, max_replan_us: 0 })
    }
}

/// The header csv's serde writer gives a record type.
fn header_of(example: &impl Serialize) -> Vec<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(example).expect("a record serializes");
    let bytes = w.into_inner().expect("an in-memory writer");
    let text = String::from_utf8(bytes).expect("CSV is UTF-8");
    text.lines().next().unwrap_or_default().split(',').map(String::from).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use planner::Named;

    #[test]
    fn spec_columns_come_first_and_every_metric_is_a_column() {
        let spec = "experiment,cell,seed,planner,turn_radius,safe_distance,sensor_range,r1,growth,outcome,flown_length,known_length,length_ratio,replans,infeasible_replans,detections,min_clearance,flight_time";
        let columns = EpisodeRecord::columns().join(",");
        assert!(columns.starts_with(spec), "{columns}");
        for m in Metric::ALL.iter().filter(|m| m.is_column()) {
            assert!(EpisodeRecord::columns().iter().any(|c| c == m.name()), "{m} is not a column");
        }
        assert_eq!(TimingRecord::columns().join(","), "cell,planner,seed,compute_us,max_replan_us");
    }

    #[test]
    fn numbers_round_trip_as_text() {
        for (x, text) in [(5.0, "5"), (0.1, "0.1"), (1e-7, "0.0000001"), (f64::INFINITY, "inf"), (f64::NAN, "")] {
            assert_eq!(Num(x).to_string(), text);
        }
        let mut r = EpisodeRecord::example();
        r.planner = "dynamic, shape known".into();
        r.known_length = Num(f64::NAN);
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(&r).unwrap();
        let bytes = w.into_inner().unwrap();
        let back: EpisodeRecord = csv::Reader::from_reader(&bytes[..]).deserialize().next().unwrap().unwrap();
        assert_eq!(back.planner, r.planner);
        assert!(back.known_length.0.is_nan());
        assert_eq!(r.fields().iter().find(|(c, _)| c == "planner").unwrap().1, "dynamic, shape known");
    }
}
