//! Everything written after the episodes: `summary.csv`, `manifest.json` (both
//! deterministic), `run.json` (what differs from run to run) and the figures.

use std::path::Path;

use anyhow::Context;
use planner::{Named, Outcome};

use crate::config::{Cell, Experiment, PlotSpec, PlotSpecKind};
use crate::keys::{Metric, SweepKey, SweepValue};
use crate::plot::{self, FlightDrawing, SceneDrawing, Series, TrendDrawing};
use crate::record::Num;
use crate::scene::world;
use crate::stats::Running;
use crate::sweep::{EpisodeId, Totals, episode_rng, known_path};

/// The legend of a cell among `cells`: the keys whose values differ between them.
pub fn cell_label(cell: &Cell, cells: &[&Cell]) -> String {
    let varying: Vec<String> = cell
        .set
        .iter()
        .filter(|(k, v)| cells.iter().any(|c| !c.value(*k).is_some_and(|x| x.same(v))))
        .map(|(k, v)| k.legend(v))
        .collect();
    if varying.is_empty() { cell.sweep.clone() } else { varying.join(", ") }
}

/// The `summary.csv` bytes: one row per cell and planner.
///
/// # Errors
/// A CSV error.
pub fn summary_csv(experiment: &Experiment, totals: &Totals) -> anyhow::Result<Vec<u8>> {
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
    for m in Metric::SUMMARY {
        for s in ["mean", "std", "ci95"] {
            header.push(format!("{m}_{s}"));
        }
    }
    w.write_record(&header)?;
    for (c, cell) in experiment.cells.iter().enumerate() {
        // The parameters by key name, so that the column reads the same whatever
        // order the sweep gives its keys in.
        let mut set: Vec<(&str, String)> = cell.set.iter().map(|(k, v)| (k.name(), v.to_string())).collect();
        set.sort();
        let parameters = set.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(";");
        for (p, planner) in cell.planners.iter().enumerate() {
            let g = &totals.groups[c][p];
            let mut row = vec![
                experiment.file.name.clone(),
                c.to_string(),
                cell.sweep.clone(),
                parameters.clone(),
                planner.name.clone(),
                Num(cell.vehicle.turn_radius).to_string(),
                Num(planner.safe_distance().unwrap_or(f64::NAN)).to_string(),
                g.count.to_string(),
                g.successes.to_string(),
                Num(g.success_rate()).to_string(),
                g.collisions.to_string(),
            ];
            for m in Metric::SUMMARY {
                let r = g.metric(m).copied().unwrap_or_default();
                row.extend([r.mean(), r.std(), r.ci95()].map(|x| Num(x).to_string()));
            }
            w.write_record(&row)?;
        }
    }
    w.into_inner().context("summary buffer")
}

/// Writes `summary.csv`.
///
/// # Errors
/// An I/O error.
pub fn summary(experiment: &Experiment, totals: &Totals, file: &Path) -> anyhow::Result<()> {
    crate::output::write(file, &summary_csv(experiment, totals)?)
}

fn cell_json(cell: &Cell) -> serde_json::Value {
    let set: serde_json::Map<String, serde_json::Value> =
        cell.set.iter().map(|(k, v)| (k.name().to_string(), serde_json::json!(v))).collect();
    let planners: Vec<serde_json::Value> = cell
        .planners
        .iter()
        .map(
            |p| serde_json::json!({ "name": p.name, "kind": p.description().name, "clearance": p.number("clearance") }),
        )
        .collect();
    serde_json::json!({
        "sweep": cell.sweep,
        "set": set,
        "sensor_rate": cell.sensor_rate,
        "max_time": cell.max_time,
        "planners": planners,
    })
}

/// Writes `manifest.json`: the resolved configuration, the cells, the seeds, the
/// outcome counts and the runner version. Deterministic: a rerun writes the same
/// bytes (timing, threads, host and revision are in `run.json`).
///
/// # Errors
/// An I/O error.
pub fn manifest(experiment: &Experiment, totals: &Totals, file: &Path) -> anyhow::Result<()> {
    // The planners as resolved: each one's name, kind and every key of its kind
    // (defaults written out), not only the keys the file gives.
    let mut config = serde_json::to_value(&experiment.file)?;
    config["scene"]["obstacles"] = serde_json::to_value(&experiment.obstacle_files)?;
    config["planners"] =
        serde_json::to_value(experiment.planners.iter().map(|p| p.resolved_table()).collect::<Vec<_>>())?;
    let source = experiment.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let value = serde_json::json!({
        "experiment": experiment.file.name,
        "source": source,
        "version": env!("CARGO_PKG_VERSION"),
        "seed": experiment.file.seed,
        "seeds": { "start": experiment.file.seeds.start, "count": experiment.file.seeds.count },
        "episodes": totals.episodes,
        "successes": totals.successes,
        "collisions": totals.collisions,
        "timeouts": totals.timeouts,
        "config": config,
        "cells": experiment.cells.iter().map(cell_json).collect::<Vec<_>>(),
    });
    let mut text = serde_json::to_string_pretty(&value)?;
    text.push('\n');
    crate::output::write(file, text.as_bytes())
}

/// What one run did, for `run.json`.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// Wall time of the episodes, seconds.
    pub wall_time_s: f64,
    /// Episodes this run flew (less than the total after `--resume`).
    pub episodes_flown: u64,
    /// Episodes kept from an interrupted run.
    pub resumed: u64,
    /// Worker threads.
    pub threads: usize,
    /// The shard this run was (`{"k", "n"}`), the shards a merge joined (one entry per
    /// shard: its folder, K and `run.json`), or null for a whole run.
    pub shards: serde_json::Value,
}

/// The git revision of the checkout holding `dir`, if git knows it.
fn git_revision(dir: &Path) -> Option<String> {
    let out = std::process::Command::new("git").arg("-C").arg(dir).args(["rev-parse", "HEAD"]).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn host() -> Option<String> {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname").ok().or_else(|| std::env::var("HOSTNAME").ok())?;
    Some(name.trim().to_string()).filter(|n| !n.is_empty())
}

/// Writes `run.json`: wall time, episodes per second, threads, host, git revision,
/// shards.
///
/// # Errors
/// An I/O error.
pub fn run_json(experiment: &Experiment, run: &RunInfo, file: &Path) -> anyhow::Result<()> {
    let dir = experiment.path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let value = serde_json::json!({
        "experiment": experiment.file.name,
        "wall_time_s": run.wall_time_s,
        "episodes_flown": run.episodes_flown,
        "episodes_resumed": run.resumed,
        "episodes_per_s": if run.wall_time_s > 0.0 { run.episodes_flown as f64 / run.wall_time_s } else { 0.0 },
        "threads": run.threads,
        "host": host(),
        "git_revision": git_revision(dir),
        "shards": run.shards,
    });
    crate::output::write(file, serde_json::to_string_pretty(&value)?.as_bytes())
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
    for spec in &experiment.plots {
        let file = dir.join(&spec.file);
        match spec.kind {
            PlotSpecKind::Paths { known, estimates } => paths_figure(experiment, spec, known, estimates, &file)?,
            PlotSpecKind::Trend { x, y, series } => trend_figure(experiment, totals, spec, (x, y, series), &file)?,
        }
        written.push(spec.file.clone());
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

fn paths_figure(
    experiment: &Experiment,
    spec: &PlotSpec,
    known: bool,
    estimates: bool,
    file: &Path,
) -> anyhow::Result<()> {
    let seed = experiment.file.seeds.start;
    let shown: Vec<&Cell> = spec.cells.iter().map(|&c| &experiment.cells[c]).collect();
    // The scene of the figure's first cell (cells may differ in field density).
    let scene = world(experiment, shown[0], seed, false).map_err(|e| anyhow::anyhow!("{e}"))?;
    let (start, goal) = experiment.poses(seed)?;
    let mut flights = Vec::new();
    for (colour, &c) in spec.cells.iter().enumerate() {
        let cell = &experiment.cells[c];
        for &p in &spec.planners {
            let episode = EpisodeId { id: 0, cell: c, planner: p, seed };
            let log = planner::fly(&scene, start, goal, cell.flight(p), &mut episode_rng(experiment, episode))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let cell_text = if shown.len() > 1 { cell_label(cell, &shown) } else { String::new() };
            let mut drawing = FlightDrawing::new(
                flight_label(&cell.planners[p].name, cell_text, spec.planners.len() > 1),
                log.flown_path(start.heading),
                if shown.len() > 1 { colour } else { p },
            );
            drawing.note = outcome_note(log.outcome).to_string();
            if estimates {
                drawing.estimates = log.estimates().collect();
            }
            flights.push(drawing);
        }
    }
    let reference = if known { shown.first().and_then(|c| known_path(&scene, start, goal, c)) } else { None };
    let title = if spec.title.is_empty() { experiment.file.name.clone() } else { spec.title.clone() };
    let drawing =
        SceneDrawing { title, world: &scene, start, goal, known: reference.as_ref(), speed: shown[0].vehicle.speed };
    plot::paths(file, &drawing, &flights)
}

/// Cells with the same x (and series value) pooled: the other swept keys are averaged
/// over. Returns `(x, count, successes, statistic)` sorted by x.
fn pooled(
    experiment: &Experiment,
    totals: &Totals,
    spec: &PlotSpec,
    planner: usize,
    (x, y): (SweepKey, Metric),
    series: Option<(SweepKey, SweepValue)>,
) -> Vec<(f64, u64, u64, Running)> {
    let mut out: Vec<(f64, u64, u64, Running)> = Vec::new();
    for &c in &spec.cells {
        let cell = &experiment.cells[c];
        if let Some((key, v)) = series
            && !cell.value(key).is_some_and(|x| x.same(&v))
        {
            continue;
        }
        let Some(xv) = cell.value(x).and_then(|v| v.number()) else { continue };
        let g = &totals.groups[c][planner];
        let metric = g.metric(y).copied().unwrap_or_default();
        match out.iter_mut().find(|e| e.0.to_bits() == xv.to_bits()) {
            Some(e) => {
                e.1 += g.count;
                e.2 += g.successes;
                e.3 = e.3.merge(&metric);
            }
            None => out.push((xv, g.count, g.successes, metric)),
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

fn trend_figure(
    experiment: &Experiment,
    totals: &Totals,
    spec: &PlotSpec,
    (x, y, series_key): (SweepKey, Metric, Option<SweepKey>),
    file: &Path,
) -> anyhow::Result<()> {
    let names = experiment.planner_names();
    // One series per planner and value of the `series` key.
    let mut values: Vec<Option<SweepValue>> = match series_key {
        None => vec![None],
        Some(key) => spec.cells.iter().filter_map(|&c| experiment.cells[c].value(key)).map(Some).collect(),
    };
    values.sort_by(|a, b| match (a, b) {
        (Some(a), Some(b)) => a.total_cmp(b),
        _ => std::cmp::Ordering::Equal,
    });
    values.dedup_by(|a, b| matches!((a, b), (Some(a), Some(b)) if a.same(b)));
    let mut series = Vec::new();
    for &p in &spec.planners {
        for value in &values {
            let chosen = series_key.zip(*value);
            let points = pooled(experiment, totals, spec, p, (x, y), chosen)
                .into_iter()
                .map(|(xv, count, successes, metric)| {
                    if y == Metric::SuccessRate {
                        let (rate, lo, hi) = wilson(successes, count);
                        (xv, rate, lo, hi)
                    } else {
                        let (m, ci) = (metric.mean(), metric.ci95());
                        (xv, m, m - ci, m + ci)
                    }
                })
                .collect();
            let mut label = names[p].clone();
            if let Some((key, v)) = chosen {
                label = format!("{label}, {}", key.legend(&v));
            }
            series.push(Series { label, points });
        }
    }
    let title = if spec.title.is_empty() {
        format!("{} against {}", y.info().label, x.info().title)
    } else {
        spec.title.clone()
    };
    let interval = if y == Metric::SuccessRate { "95% Wilson interval" } else { "mean ± 95% CI" };
    let drawing = TrendDrawing {
        title,
        x_label: x.axis_label(),
        y_label: format!("{}, {interval}", y.axis_label()),
        y_max: (y == Metric::SuccessRate).then_some(1.0),
        legend: spec.legend,
    };
    plot::trend(file, &drawing, &series)
}
