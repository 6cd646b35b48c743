//! Everything written after the episodes: `summary.csv`, `manifest.json`, figures.

use std::path::Path;

use anyhow::Context;
use planner::Outcome;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::config::{Cell, Experiment, PlotFile, PlotKind};
use crate::plot::{self, Flight, Trend};
use crate::scene::{mix, world};
use crate::stats::Running;
use crate::sweep::{Totals, known_path, num};

/// The metrics `summary.csv` reports, each as mean, std and 95% CI.
pub const SUMMARY_METRICS: [&str; 6] =
    ["flown_length", "length_ratio", "path_deviation", "replans", "min_clearance", "fitted_estimates"];

/// The swept keys' names: (key, legend name, axis title, unit).
const KEYS: [(&str, &str, &str, &str); 9] = [
    ("turn_radius", "r", "turning radius r", "m"),
    ("safe_distance", "D_safe", "safe distance D_safe", "m"),
    ("sensor_range", "D_sens", "sensor range D_sens", "m"),
    ("r1", "R1", "first estimate radius R1", "m"),
    ("growth", "growth", "growth R2/R1", ""),
    ("r_max", "R_max", "R_max", "m"),
    ("clearance", "clearance", "clearance", "m"),
    ("speed", "v", "speed v", "m/s"),
    ("track_timeout", "T", "association window T", "s"),
];

fn names(key: &str) -> (&str, &str, &str) {
    KEYS.iter().find(|k| k.0 == key).map_or((key, key, ""), |k| (k.1, k.2, k.3))
}

/// A short legend name for a key and its value with units.
pub fn label(key: &str, value: &str) -> String {
    let (name, _, unit) = names(key);
    if unit.is_empty() { format!("{name} = {value}") } else { format!("{name} = {value} {unit}") }
}

/// The axis title of a key: its name in the paper's notation and its unit.
pub fn axis_label(key: &str) -> String {
    let (_, title, unit) = names(key);
    if unit.is_empty() { title.to_string() } else { format!("{title} ({unit})") }
}

/// The legend of a cell among `cells`: the keys whose values differ between them.
pub fn cell_label(cell: &Cell, cells: &[&Cell]) -> String {
    let varying: Vec<String> = cell
        .set
        .iter()
        .filter(|(k, v)| cells.iter().any(|c| c.set.get(*k) != Some(*v)))
        .map(|(k, v)| label(k, v))
        .collect();
    if varying.is_empty() { cell.sweep.clone() } else { varying.join(", ") }
}

/// Writes `summary.csv`: one row per cell and planner.
///
/// # Errors
/// An I/O error.
pub fn summary(experiment: &Experiment, totals: &Totals, file: &Path) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "experiment",
        "cell",
        "sweep",
        "parameters",
        "planner",
        "turn_radius",
        "safe_distance",
        "count",
        "successes",
        "success_rate",
        "collisions",
    ]
    .map(String::from)
    .to_vec();
    for m in SUMMARY_METRICS {
        for s in ["mean", "std", "ci95"] {
            header.push(format!("{m}_{s}"));
        }
    }
    w.write_record(&header)?;
    for (c, cell) in experiment.cells.iter().enumerate() {
        for (p, planner) in cell.planners.iter().enumerate() {
            let g = &totals.groups[c][p];
            let online = planner.kind != crate::config::PlannerKind::Known;
            let mut row = vec![
                experiment.file.name.clone(),
                c.to_string(),
                cell.sweep.clone(),
                cell.set.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(";"),
                planner.name.clone(),
                num(cell.vehicle.turn_radius),
                if online { num(planner.online.safe_distance) } else { String::new() },
                g.count.to_string(),
                g.successes.to_string(),
                num(g.success_rate()),
                g.collisions.to_string(),
            ];
            for m in SUMMARY_METRICS {
                let r = g.metric(m).copied().unwrap_or_default();
                row.extend([num(r.mean()), num(r.std()), num(r.ci95())]);
            }
            w.write_record(&row)?;
        }
    }
    crate::output::write(file, &w.into_inner().context("summary buffer")?)
}

/// The git revision of the checkout holding `dir`, if git knows it.
fn git_revision(dir: &Path) -> Option<String> {
    let out = std::process::Command::new("git").arg("-C").arg(dir).args(["rev-parse", "HEAD"]).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Writes `manifest.json`: the resolved configuration, version, revision, timing.
///
/// # Errors
/// An I/O error.
pub fn manifest(
    experiment: &Experiment,
    totals: &Totals,
    threads: usize,
    wall: f64,
    file: &Path,
) -> anyhow::Result<()> {
    let dir = experiment.path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let value = serde_json::json!({
        "experiment": experiment.file.name,
        "source": experiment.path.display().to_string(),
        "version": env!("CARGO_PKG_VERSION"),
        "git_revision": git_revision(dir),
        "seed": experiment.file.seed,
        "seeds": { "start": experiment.file.seeds.start, "count": experiment.file.seeds.count },
        "threads": threads,
        "episodes": totals.episodes,
        "successes": totals.successes,
        "collisions": totals.collisions,
        "timeouts": totals.timeouts,
        "wall_time_s": wall,
        "episodes_per_s": if wall > 0.0 { totals.episodes as f64 / wall } else { 0.0 },
        "config": experiment.file,
        "cells": experiment.cells,
    });
    crate::output::write(file, serde_json::to_string_pretty(&value)?.as_bytes())
}

/// The cells a plot shows.
fn plot_cells<'a>(experiment: &'a Experiment, spec: &'a PlotFile) -> impl Iterator<Item = (usize, &'a Cell)> + 'a {
    experiment.cells.iter().enumerate().filter(move |(_, c)| {
        spec.sweep.as_ref().is_none_or(|s| *s == c.sweep)
            && spec.fix.iter().all(|(k, v)| c.set.get(k).and_then(|x| x.parse::<f64>().ok()) == Some(*v))
    })
}

fn planner_shown(spec: &PlotFile, name: &str) -> bool {
    spec.planners.as_ref().is_none_or(|ps| ps.iter().any(|p| p == name))
}

/// A success rate and its 95% Wilson score interval (sensible at 0 and 1, where the
/// normal approximation collapses to a point).
pub fn wilson(successes: u64, count: u64) -> (f64, f64, f64) {
    if count == 0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let (n, z) = (count as f64, 1.96f64);
    let p = successes as f64 / n;
    let denominator = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denominator;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denominator;
    (p, (centre - half).max(0.0), (centre + half).min(1.0))
}

/// Draws every figure of the experiment into `dir`.
///
/// # Errors
/// A scene that cannot be built, a drawing or a file error.
pub fn figures(experiment: &Experiment, totals: &Totals, dir: &Path) -> anyhow::Result<Vec<String>> {
    let mut written = Vec::new();
    for spec in &experiment.file.plots {
        let file = dir.join(&spec.file);
        match spec.kind {
            PlotKind::Paths => paths_figure(experiment, spec, &file)?,
            PlotKind::Trend => trend_figure(experiment, totals, spec, &file)?,
        }
        written.push(spec.file.clone());
    }
    Ok(written)
}

fn paths_figure(experiment: &Experiment, spec: &PlotFile, file: &Path) -> anyhow::Result<()> {
    let seed = experiment.file.seeds.start;
    let scene = world(experiment, seed, false).map_err(|e| anyhow::anyhow!("{e}"))?;
    let (start, goal) = (experiment.start, experiment.goal);
    let mut flights = Vec::new();
    let mut known = None;
    let cells: Vec<(usize, &Cell)> = plot_cells(experiment, spec).collect();
    let shown: Vec<&Cell> = cells.iter().map(|(_, c)| *c).collect();
    let planners_shown: usize =
        cells.first().map_or(0, |(_, c)| c.planners.iter().filter(|p| planner_shown(spec, &p.name)).count());
    for (colour, (c, cell)) in cells.iter().enumerate() {
        if spec.known && known.is_none() {
            known = known_path(&scene, start, goal, cell);
        }
        for (p, planner) in cell.planners.iter().enumerate().filter(|(_, p)| planner_shown(spec, &p.name)) {
            let mut rng = ChaCha8Rng::seed_from_u64(mix(&[experiment.file.seed, *c as u64, p as u64, seed]));
            let log =
                planner::fly(&scene, start, goal, cell.flight(p), &mut rng).map_err(|e| anyhow::anyhow!("{e}"))?;
            let mut label = if cells.len() > 1 { cell_label(cell, &shown) } else { String::new() };
            if planners_shown > 1 || label.is_empty() {
                label = if label.is_empty() { planner.name.clone() } else { format!("{}, {label}", planner.name) };
            }
            let note = match log.outcome {
                Outcome::Success => "",
                Outcome::Collision => ", collision",
                Outcome::Timeout => ", timeout",
            };
            let index = if cells.len() > 1 { colour } else { p };
            flights.push(Flight {
                label,
                path: log.flown_path(start.heading),
                estimates: if spec.estimates { log.estimates().collect() } else { Vec::new() },
                colour: index,
                note,
            });
        }
    }
    let title = if spec.title.is_empty() { experiment.file.name.clone() } else { spec.title.clone() };
    plot::paths(file, &title, &scene, start, goal, &flights, known.as_ref())
}

fn trend_figure(experiment: &Experiment, totals: &Totals, spec: &PlotFile, file: &Path) -> anyhow::Result<()> {
    let x = spec.x.as_deref().unwrap_or("turn_radius");
    let y = spec.y.as_deref().unwrap_or("flown_length");
    let planners: Vec<String> =
        experiment.cells.first().map(|c| c.planners.iter().map(|p| p.name.clone()).collect()).unwrap_or_default();
    // One series per planner and value of the `series` key.
    let mut groups: Vec<(usize, Option<String>)> = Vec::new();
    for (p, _) in planners.iter().enumerate().filter(|(_, n)| planner_shown(spec, n)) {
        match &spec.series {
            None => groups.push((p, None)),
            Some(key) => {
                let mut values: Vec<String> =
                    plot_cells(experiment, spec).filter_map(|(_, c)| c.set.get(key).cloned()).collect();
                values.sort_by(|a, b| {
                    a.parse::<f64>().unwrap_or(0.0).total_cmp(&b.parse::<f64>().unwrap_or(0.0)).then(a.cmp(b))
                });
                values.dedup();
                groups.extend(values.into_iter().map(|v| (p, Some(v))));
            }
        }
    }
    let mut series = Vec::new();
    for (p, value) in groups {
        // Cells with the same x (and series value) are pooled: other swept keys are
        // averaged over.
        let mut pooled: Vec<(f64, u64, u64, Running)> = Vec::new();
        for (c, cell) in plot_cells(experiment, spec) {
            if let (Some(key), Some(v)) = (&spec.series, &value)
                && cell.set.get(key) != Some(v)
            {
                continue;
            }
            let Some(xv) = cell.set.get(x).and_then(|v| v.parse::<f64>().ok()) else { continue };
            let g = &totals.groups[c][p];
            let metric = if y == "success_rate" {
                Running::default()
            } else {
                g.metric(y).copied().with_context(|| format!("unknown trend metric {y:?}"))?
            };
            // Values parsed from the same text are bit-identical.
            match pooled.iter_mut().find(|e| e.0.to_bits() == xv.to_bits()) {
                Some(e) => {
                    e.1 += g.count;
                    e.2 += g.successes;
                    e.3 = e.3.merge(&metric);
                }
                None => pooled.push((xv, g.count, g.successes, metric)),
            }
        }
        let mut points: Vec<(f64, f64, f64, f64)> = pooled
            .into_iter()
            .map(|(xv, count, successes, metric)| {
                if y == "success_rate" {
                    let (rate, lo, hi) = wilson(successes, count);
                    (xv, rate, lo, hi)
                } else {
                    let (m, ci) = (metric.mean(), metric.ci95());
                    (xv, m, m - ci, m + ci)
                }
            })
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut label = planners[p].clone();
        if let (Some(key), Some(v)) = (&spec.series, &value) {
            label = format!("{label}, {}", crate::report::label(key, v));
        }
        series.push(Trend { label, points });
    }
    let title = if spec.title.is_empty() { format!("{y} against {x}") } else { spec.title.clone() };
    let y_label = match y {
        "flown_length" => "flown length (m), successful episodes".to_string(),
        "length_ratio" => "flown / known-map length".to_string(),
        "replans" => "replans per episode".to_string(),
        "min_clearance" => "minimum clearance (m)".to_string(),
        "path_deviation" => "mean distance to known-map path (m)".to_string(),
        "success_rate" => "success rate".to_string(),
        other => other.to_string(),
    };
    let interval = if y == "success_rate" { "95% Wilson interval" } else { "mean ± 95% CI" };
    plot::trend(file, &title, &axis_label(x), &format!("{y_label}, {interval}"), &series)
}
