//! An experiment's figures, drawn from its `episodes.csv` (so a results folder can be
//! drawn again without flying anything, `runner report --redraw`): each planner in
//! its own look from the style table, each point with the count it stands on.

use std::path::Path;

use anyhow::Context;
use planner::Outcome;

use crate::config::{Cell, Experiment, PathLayers, PlotSpec, PlotSpecKind};
use crate::keys::{Metric, SweepKey, SweepValue};
use crate::plot::{self, FlightDrawing, Geometry, Outcomes, Point, SceneDrawing, Series, TrendDrawing, style};
use crate::record::EpisodeRecord;
use crate::report::{cell_label, wilson};
use crate::scene::world;
use crate::stats::Running;
use crate::sweep::{EpisodeId, episode_rng, known_path};

/// A figure written, with where it put its parts.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name inside the results folder.
    pub file: String,
    /// Its layout, legend and colours.
    pub geometry: Geometry,
}

/// The rows of `dir/episodes.csv`.
///
/// # Errors
/// A file that cannot be read or a row that does not parse.
pub fn read_episodes(dir: &Path) -> anyhow::Result<Vec<EpisodeRecord>> {
    let file = dir.join("episodes.csv");
    let bytes = std::fs::read(&file).with_context(|| format!("cannot read {}", file.display()))?;
    parse_episodes(&bytes, &file)
}

/// The rows of an `episodes.csv` held in `bytes` (read from `file`).
///
/// # Errors
/// A row that does not parse.
pub fn parse_episodes(bytes: &[u8], file: &Path) -> anyhow::Result<Vec<EpisodeRecord>> {
    csv::Reader::from_reader(bytes)
        .deserialize()
        .collect::<Result<_, _>>()
        .with_context(|| format!("{} does not parse", file.display()))
}

/// Each successful episode's flown length over the shortest successful reference
/// flight of the same cell and seed (NaN for the others, and where no reference
/// succeeded), in row order.
pub fn reference_ratios(experiment: &Experiment, records: &[EpisodeRecord]) -> Vec<f64> {
    let best = crate::comparison::shortest_references(experiment, records);
    records
        .iter()
        .map(|r| match (r.outcome, best.get(&(r.cell, r.seed))) {
            (Outcome::Success, Some(b)) => r.flown_length.0 / b,
            _ => f64::NAN,
        })
        .collect()
}

/// Draws every figure of the experiment into `dir` from the rows of its
/// `episodes.csv` ([`read_episodes`]).
///
/// # Errors
/// A scene that cannot be built, a drawing or file error.
pub fn draw(experiment: &Experiment, dir: &Path, records: &[EpisodeRecord]) -> anyhow::Result<Vec<Figure>> {
    let ratios = reference_ratios(experiment, records);
    let mut written = Vec::new();
    for spec in &experiment.plots {
        let file = dir.join(&spec.file);
        let geometry = match spec.kind {
            PlotSpecKind::Paths(layers) => paths_figure(experiment, spec, layers, &file)?,
            PlotSpecKind::Trend { x, y, series } => {
                trend_figure(experiment, records, &ratios, spec, (x, y, series), &file)?
            }
            PlotSpecKind::Outcomes { x } => outcomes_figure(experiment, records, spec, x, &file)?,
            PlotSpecKind::Heatmap { x } => heatmap_figure(experiment, records, spec, x, &file)?,
        };
        written.push(Figure { file: spec.file.clone(), geometry });
    }
    Ok(written)
}

fn outcome_note(outcome: Outcome) -> &'static str {
    match outcome {
        Outcome::Success => "",
        Outcome::Collision => ", collision",
        Outcome::Timeout => ", timeout",
    }
}

/// The label of a flight on a figure of several cells and planners.
fn flight_label(planner: &str, cell_text: String, several_planners: bool) -> String {
    match (cell_text.is_empty(), several_planners) {
        (true, _) => planner.to_string(),
        (false, true) => format!("{planner}, {cell_text}"),
        (false, false) => cell_text,
    }
}

fn paths_figure(experiment: &Experiment, spec: &PlotSpec, layers: PathLayers, file: &Path) -> anyhow::Result<Geometry> {
    let seed = experiment.file.seeds.start;
    let shown: Vec<&Cell> = spec.cells.iter().map(|&c| &experiment.cells[c]).collect();
    // The scene of the figure's first cell (cells may differ in field density).
    let scene = world(experiment, shown[0], seed, false).map_err(|e| anyhow::anyhow!("{e}"))?;
    let (start, goal) = experiment.poses(seed)?;
    let mut flights = Vec::new();
    // Several cells of one planner: an ordered setting, on the sequential scale, by
    // the values of the keys that vary among them (not by the cells' order).
    let by_setting = shown.len() > 1 && spec.planners.len() == 1;
    let rank: Vec<usize> = {
        let varying: Vec<SweepKey> = shown[0]
            .set
            .iter()
            .map(|(k, _)| *k)
            .filter(|k| shown.iter().any(|c| !c.value(*k).zip(shown[0].value(*k)).is_some_and(|(a, b)| a.same(&b))))
            .collect();
        let key = |c: &Cell| -> Vec<SweepValue> { varying.iter().filter_map(|k| c.value(*k)).collect() };
        let mut order: Vec<usize> = (0..shown.len()).collect();
        order.sort_by(|&a, &b| {
            key(shown[a])
                .iter()
                .zip(key(shown[b]).iter())
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut rank = vec![0; shown.len()];
        for (r, &i) in order.iter().enumerate() {
            rank[i] = r;
        }
        rank
    };
    for (k, &c) in spec.cells.iter().enumerate() {
        let cell = &experiment.cells[c];
        for &p in &spec.planners {
            let episode = EpisodeId { id: 0, cell: c, planner: p, seed };
            // With detections: the flight watched tick by tick, on the figure's scene.
            let (log, detections) = if layers.detections {
                let r = crate::replay::replay_on(experiment, episode, scene.clone(), false, None)?;
                (r.episode.log, r.detections.iter().map(|(_, p)| *p).collect())
            } else {
                let log = planner::fly(&scene, start, goal, cell.flight(p), &mut episode_rng(experiment, episode))
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                (log, Vec::new())
            };
            let name = &cell.planners[p].name;
            let cell_text = if shown.len() > 1 { cell_label(cell, &shown) } else { String::new() };
            let look = if by_setting {
                style::ordered(rank[k], shown.len())
            } else if shown.len() > 1 {
                plot::style::Look { dash: style::dash(k), ..style::planner(name) }
            } else {
                style::planner(name)
            };
            let mut drawing = FlightDrawing::new(
                flight_label(name, cell_text, spec.planners.len() > 1),
                log.flown_path(start.heading),
                look,
            );
            drawing.note = outcome_note(log.outcome).to_string();
            if log.outcome == Outcome::Collision {
                // The flight stops on the tick it touched: its end is the contact,
                // within one tick's motion.
                drawing.collision = Some(log.end.position);
            }
            if layers.estimates {
                drawing.estimates = log.estimates().collect();
            }
            if layers.detections {
                drawing.detections = detections;
                drawing.plans = log.plans.iter().skip(1).map(|p| p.path.clone()).collect();
                drawing.numbered = true;
            }
            flights.push(drawing);
        }
    }
    let reference = if layers.known { shown.first().and_then(|c| known_path(&scene, start, goal, c)) } else { None };
    let band = if layers.band {
        spec.planners.first().and_then(|&p| shown[0].planners[p].number("clearance")).filter(|c| *c > 0.0)
    } else {
        None
    };
    let title = if spec.title.is_empty() { experiment.file.name.clone() } else { spec.title.clone() };
    let drawing = SceneDrawing {
        title,
        world: &scene,
        start,
        goal,
        known: reference.as_ref(),
        speed: shown[0].vehicle.speed,
        band,
        zoom: layers.zoom.map(|[a, b]| (geometry::DVec2::new(a[0], a[1]), geometry::DVec2::new(b[0], b[1]))),
    };
    plot::paths(file, &drawing, &flights, layers.panels)
}

/// The series values a figure splits by, sorted and distinct.
fn series_values(experiment: &Experiment, spec: &PlotSpec, key: Option<SweepKey>) -> Vec<Option<SweepValue>> {
    let mut values: Vec<Option<SweepValue>> = match key {
        None => vec![None],
        Some(key) => spec.cells.iter().filter_map(|&c| experiment.cells[c].value(key)).map(Some).collect(),
    };
    values.sort_by(|a, b| match (a, b) {
        (Some(a), Some(b)) => a.total_cmp(b),
        _ => std::cmp::Ordering::Equal,
    });
    values.dedup_by(|a, b| matches!((a, b), (Some(a), Some(b)) if a.same(b)));
    values
}

/// The figure's cells grouped by their x value (and the series value): the other swept
/// keys are pooled. `(x, cells)` sorted by x.
fn by_x(
    experiment: &Experiment,
    cells: &[usize],
    x: SweepKey,
    series: Option<(SweepKey, SweepValue)>,
) -> Vec<(f64, Vec<usize>)> {
    let mut out: Vec<(f64, Vec<usize>)> = Vec::new();
    for &c in cells {
        let cell = &experiment.cells[c];
        if let Some((key, v)) = series
            && !cell.value(key).is_some_and(|x| x.same(&v))
        {
            continue;
        }
        let Some(xv) = cell.value(x).and_then(|v| v.number()) else { continue };
        match out.iter_mut().find(|e| e.0.to_bits() == xv.to_bits()) {
            Some(e) => e.1.push(c),
            None => out.push((xv, vec![c])),
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

fn trend_figure(
    experiment: &Experiment,
    records: &[EpisodeRecord],
    ratios: &[f64],
    spec: &PlotSpec,
    (x, y, series_key): (SweepKey, Metric, Option<SweepKey>),
    file: &Path,
) -> anyhow::Result<Geometry> {
    let names = experiment.planner_names();
    let values = series_values(experiment, spec, series_key);
    let one_planner = spec.planners.len() == 1;
    let mut series = Vec::new();
    for &p in &spec.planners {
        for (k, value) in values.iter().enumerate() {
            let chosen = series_key.zip(*value);
            let points = by_x(experiment, &spec.cells, x, chosen)
                .into_iter()
                .map(|(xv, cells)| {
                    let rows =
                        || records.iter().zip(ratios).filter(|(r, _)| cells.contains(&r.cell) && r.planner == names[p]);
                    let count = rows().count() as u64;
                    if y == Metric::SuccessRate {
                        let successes = rows().filter(|(r, _)| r.outcome == Outcome::Success).count() as u64;
                        let (rate, lo, hi) = wilson(successes, count);
                        return Point { x: xv, value: rate, lo, hi, n: count };
                    }
                    let mut stat = Running::default();
                    for (r, ratio) in rows() {
                        if y.info().over == crate::keys::Over::Successes && r.outcome != Outcome::Success {
                            continue;
                        }
                        stat.push(if y == Metric::ReferenceRatio { *ratio } else { r.metric(y) });
                    }
                    let (m, ci) = (stat.mean(), stat.ci95());
                    Point { x: xv, value: m, lo: m - ci, hi: m + ci, n: stat.count() }
                })
                .collect();
            let mut label = names[p].clone();
            let look = match (chosen, one_planner) {
                (None, _) => style::planner(&names[p]),
                (Some(_), true) => style::ordered(k, values.len()),
                (Some(_), false) => style::Look { dash: style::dash(k), ..style::planner(&names[p]) },
            };
            if let Some((key, v)) = chosen {
                label = format!("{label}, {}", key.legend(&v));
            }
            series.push(Series { label, look, points });
        }
    }
    let title = if spec.title.is_empty() {
        format!("{} against {}", y.info().label, x.info().title)
    } else {
        spec.title.clone()
    };
    let over = if y.info().over == crate::keys::Over::Successes { "successful episodes" } else { "every episode" };
    let note = if y == Metric::SuccessRate {
        "bars: 95% Wilson interval".to_string()
    } else {
        format!("mean over {over}, bars: 95% CI (clipped at {})", y.bounds().0.unwrap_or(f64::NEG_INFINITY))
    };
    let drawing = TrendDrawing {
        title,
        x_label: x.axis_label(),
        y_label: y.axis_label().replace(", successful episodes", ""),
        note,
        y_bounds: y.bounds(),
        y_log: false,
        point_counts: true,
    };
    plot::trend(file, &drawing, &series)
}

fn outcomes_figure(
    experiment: &Experiment,
    records: &[EpisodeRecord],
    spec: &PlotSpec,
    x: SweepKey,
    file: &Path,
) -> anyhow::Result<Geometry> {
    let names = experiment.planner_names();
    let groups = by_x(experiment, &spec.cells, x, None);
    let mut panels = Vec::new();
    for &p in &spec.planners {
        let bars = groups
            .iter()
            .map(|(xv, cells)| {
                let mut counts = [0u64; 3];
                for r in records.iter().filter(|r| cells.contains(&r.cell) && r.planner == names[p]) {
                    counts[crate::comparison::outcome_index(r.outcome)] += 1;
                }
                Outcomes { x: *xv, counts }
            })
            .collect();
        panels.push((names[p].clone(), bars));
    }
    let title = if spec.title.is_empty() { format!("Outcomes against {}", x.info().title) } else { spec.title.clone() };
    let drawing = TrendDrawing {
        title,
        x_label: x.axis_label(),
        y_label: "fraction of episodes".into(),
        note: String::new(),
        y_bounds: (Some(0.0), Some(1.0)),
        y_log: false,
        point_counts: true,
    };
    plot::outcomes(file, &drawing, &panels)
}

fn heatmap_figure(
    experiment: &Experiment,
    records: &[EpisodeRecord],
    spec: &PlotSpec,
    x: SweepKey,
    file: &Path,
) -> anyhow::Result<Geometry> {
    let names = experiment.planner_names();
    // The shown cells' sweeps, in the file's order: a panel each.
    let mut sweeps: Vec<&str> = Vec::new();
    for &c in &spec.cells {
        let s = experiment.cells[c].sweep.as_str();
        if !sweeps.contains(&s) {
            sweeps.push(s);
        }
    }
    let mut panels = Vec::new();
    for sweep in sweeps {
        let only: Vec<usize> = spec.cells.iter().copied().filter(|&c| experiment.cells[c].sweep == sweep).collect();
        let groups = by_x(experiment, &only, x, None);
        let rows = spec
            .planners
            .iter()
            .map(|&p| {
                let cells = groups
                    .iter()
                    .map(|(_, cells)| {
                        let rows = records.iter().filter(|r| cells.contains(&r.cell) && r.planner == names[p]);
                        let (mut successes, mut count) = (0, 0);
                        for r in rows {
                            count += 1;
                            successes += u64::from(r.outcome == Outcome::Success);
                        }
                        (count > 0).then_some((successes, count))
                    })
                    .collect();
                (names[p].clone(), cells)
            })
            .collect();
        panels.push(plot::Heat { title: sweep.to_string(), columns: groups.iter().map(|g| g.0).collect(), rows });
    }
    let title =
        if spec.title.is_empty() { format!("Success rate against {}", x.info().title) } else { spec.title.clone() };
    let drawing = TrendDrawing {
        title,
        x_label: x.axis_label(),
        y_label: String::new(),
        note: "shade and number: success rate".into(),
        y_bounds: (Some(0.0), Some(1.0)),
        y_log: false,
        point_counts: true,
    };
    plot::heatmap(file, &drawing, &panels)
}
