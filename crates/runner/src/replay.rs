//! `runner fly`: one episode of an experiment replayed exactly (its scene variant, its
//! cell's parameters, its sensor generator), with everything it did kept for a trace
//! (`--trace`), a figure (`--plot`) and an animation (`--gif`).

use std::path::Path as FsPath;

use anyhow::Context;
use geometry::DVec2;
use planner::{Outcome, Tick, TickDecision};
use sensor::World;
use serde::Serialize;

use crate::config::Experiment;
use crate::plot::{self, Animation, FlightDrawing, Frame, SceneDrawing};
use crate::record::Num;
use crate::scene::world;
use crate::sweep::{Episode, EpisodeId, fly_episode};

/// Points a collision tick's motion is searched at for the contact to mark.
const CONTACT_SAMPLES: usize = 400;

/// An episode flown again, with what it did at every tick.
pub struct Replay {
    /// Which episode.
    pub id: EpisodeId,
    /// The scene it was flown on.
    pub world: World,
    /// Its rows and log.
    pub episode: Episode,
    /// Every tick, in order.
    pub ticks: Vec<Tick>,
    /// Every detection, with its time.
    pub detections: Vec<(f64, DVec2)>,
    /// The animation's frames (empty unless asked for).
    pub frames: Vec<Frame>,
    /// Whether it was flown on its jittered scene variant (else on the scene as
    /// written).
    pub jittered: bool,
}

/// Flies `id` of `experiment` on its jittered variant (`jittered`) or on the scene as
/// written, keeping a frame every `frame_dt` seconds of flight if asked.
///
/// # Errors
/// A scene that cannot be built or a flight the planner refuses.
pub fn replay(experiment: &Experiment, id: EpisodeId, jittered: bool, frame_dt: Option<f64>) -> anyhow::Result<Replay> {
    let cell = &experiment.cells[id.cell];
    let world =
        world(experiment, cell, id.seed, jittered).map_err(|e| anyhow::anyhow!("scene seed {}: {e}", id.seed))?;
    replay_on(experiment, id, world, jittered, frame_dt)
}

/// [`replay`] on a world of the caller's (a figure that flies several cells on its
/// first cell's scene); `jittered` says what the world is, for the title.
///
/// # Errors
/// A flight the planner refuses.
pub fn replay_on(
    experiment: &Experiment,
    id: EpisodeId,
    world: World,
    jittered: bool,
    frame_dt: Option<f64>,
) -> anyhow::Result<Replay> {
    let cell = &experiment.cells[id.cell];
    let planner = &cell.planners[id.planner];
    let safe = planner.safe_distance().unwrap_or(f64::NEG_INFINITY);
    let range = cell.sensor.range;
    let (mut ticks, mut detections, mut frames) = (Vec::new(), Vec::new(), Vec::new());
    let mut next_frame = 0.0;
    let episode = fly_episode(experiment, id, &world, |flight| {
        let tick = *flight.last_tick();
        ticks.push(tick);
        let readings = if tick.decision.is_some() { flight.readings() } else { &[] };
        detections.extend(readings.iter().filter(|r| r.hit.distance <= safe).map(|r| (tick.time, r.hit.point)));
        if let Some(dt) = frame_dt.filter(|_| tick.time >= next_frame) {
            while next_frame <= tick.time {
                next_frame += dt;
            }
            let p = tick.pose.position;
            let mut rays: Vec<(DVec2, DVec2, bool)> = readings.iter().map(|r| (p, r.hit.point, true)).collect();
            if rays.is_empty() && tick.decision.is_some() {
                rays.push((p, p + range * tick.pose.direction(), false));
            }
            frames.push(Frame { time: tick.time, pose: tick.pose, rays });
        }
    })
    .map_err(|e| anyhow::anyhow!(e))?;
    let m = episode.log.metrics;
    if frame_dt.is_some() {
        frames.push(Frame { time: m.flight_time, pose: episode.log.end, rays: Vec::new() });
    }
    Ok(Replay { id, world, episode, ticks, detections, frames, jittered })
}

/// One row of a trace.
#[derive(Serialize)]
struct TraceRow {
    t: Num,
    x: Num,
    y: Num,
    heading: Num,
    hit_distance: Num,
    detection: Option<u32>,
    track: Option<u32>,
    replan: Option<u8>,
    estimate_x: Num,
    estimate_y: Num,
    estimate_r: Num,
    avoid_r: Num,
    decision: Option<TickDecision>,
}

impl TraceRow {
    fn of(t: &Tick) -> TraceRow {
        let senses = t.decision.is_some();
        let or_nan = |v: Option<f64>| Num(v.unwrap_or(f64::NAN));
        TraceRow {
            t: Num(t.time),
            x: Num(t.pose.position.x),
            y: Num(t.pose.position.y),
            heading: Num(t.pose.heading),
            hit_distance: or_nan(t.hit_distance),
            detection: senses.then_some(t.detections),
            track: t.track,
            replan: senses.then_some(u8::from(t.replan)),
            estimate_x: or_nan(t.estimate.map(|c| c.center.x)),
            estimate_y: or_nan(t.estimate.map(|c| c.center.y)),
            estimate_r: or_nan(t.estimate.map(|c| c.radius)),
            avoid_r: or_nan(t.avoidance_radius),
            decision: t.decision,
        }
    }
}

/// Writes the trace: one row per tick (the pose where the sensor was read), then the
/// end pose.
///
/// # Errors
/// An I/O error.
pub fn write_trace(file: &FsPath, r: &Replay) -> anyhow::Result<()> {
    crate::output::write(file, &trace_csv(r)?)
}

/// The trace as CSV text: one row per tick (the pose where the sensor was read), then
/// the end pose.
///
/// # Errors
/// A record that cannot be written (none in practice).
pub fn trace_csv(r: &Replay) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for t in &r.ticks {
        w.serialize(TraceRow::of(t))?;
    }
    // The end pose: a tick with nothing sensed or decided.
    let end = Tick::at(r.episode.log.metrics.flight_time, r.episode.log.end);
    w.serialize(TraceRow::of(&end))?;
    w.into_inner().context("trace buffer")
}

/// Where a collision episode touched: the first point of its last tick's motion that
/// is within the body radius of an obstacle (else the closest one).
fn contact(r: &Replay, experiment: &Experiment) -> Option<DVec2> {
    if r.episode.log.outcome != Outcome::Collision {
        return None;
    }
    let (start, _) = experiment.poses(r.id.seed).ok()?;
    let path = r.episode.log.flown_path(start.heading);
    let cell = &experiment.cells[r.id.cell];
    let body = cell.vehicle.body_radius + sensor::CONTACT_EPS;
    // The last tick's motion.
    let from = (path.length() - cell.vehicle.speed / cell.sensor_rate).max(0.0);
    let mut best: Option<(f64, DVec2)> = None;
    for i in 0..=CONTACT_SAMPLES {
        let s = from + (path.length() - from) * i as f64 / CONTACT_SAMPLES as f64;
        let Some(p) = path.pose_at(s).map(|p| p.position) else { continue };
        // At constant speed the vehicle is `s` metres along at `s / v` seconds: where
        // moving obstacles then are.
        let d = r.world.clearance_at(s / cell.vehicle.speed, p).map_or(f64::INFINITY, |(_, c)| c);
        if d < body {
            return Some(p);
        }
        if best.is_none_or(|(b, _)| d < b) {
            best = Some((d, p));
        }
    }
    best.map(|(_, p)| p)
}

fn title(experiment: &Experiment, r: &Replay) -> String {
    let name = &experiment.cells[r.id.cell].planners[r.id.planner].name;
    let variant = if r.jittered { "its jittered scene variant" } else { "the scene as written" };
    format!("{}: cell {}, {name}, seed {}, on {variant}", experiment.file.name, r.id.cell, r.id.seed)
}

/// Draws the episode: flown path over its true obstacles, every estimate (dashed,
/// numbered), the planned paths (thin), detections (dots), the known-map path and the
/// collision point.
///
/// # Errors
/// A drawing or file error.
pub fn write_plot(file: &FsPath, experiment: &Experiment, r: &Replay) -> anyhow::Result<()> {
    let (start, goal) = experiment.poses(r.id.seed)?;
    let log = &r.episode.log;
    let name = experiment.cells[r.id.cell].planners[r.id.planner].name.clone();
    let look = plot::style::planner(&name);
    let mut f = FlightDrawing::new(name, log.flown_path(start.heading), look);
    f.note = match log.outcome {
        Outcome::Success => String::new(),
        other => format!(", {other}"),
    };
    f.estimates = log.estimates().collect();
    f.numbered = true;
    // The first plan is the start's; the replans' are the rest.
    f.plans = log.plans.iter().skip(1).map(|p| p.path.clone()).collect();
    f.detections = r.detections.iter().map(|(_, p)| *p).collect();
    f.collision = contact(r, experiment);
    let scene = SceneDrawing {
        title: title(experiment, r),
        world: &r.world,
        start,
        goal,
        known: r.episode.reference.as_ref(),
        speed: experiment.cells[r.id.cell].vehicle.speed,
        band: None,
        zoom: None,
    };
    plot::paths(file, &scene, &[f], false).map(|_| ())
}

/// Animates the episode's frames into a GIF played at `fps` frames a second.
///
/// # Errors
/// A drawing or file error.
pub fn write_gif(file: &FsPath, experiment: &Experiment, r: &Replay, fps: f64) -> anyhow::Result<()> {
    let (start, goal) = experiment.poses(r.id.seed)?;
    let log = &r.episode.log;
    let flown = log.flown_path(start.heading);
    let scene = SceneDrawing {
        title: title(experiment, r),
        world: &r.world,
        start,
        goal,
        known: None,
        speed: experiment.cells[r.id.cell].vehicle.speed,
        band: None,
        zoom: None,
    };
    let name = &experiment.cells[r.id.cell].planners[r.id.planner].name;
    let animation = Animation {
        scene,
        look: plot::style::planner(name),
        flown: &flown,
        speed: experiment.cells[r.id.cell].vehicle.speed,
        detections: &r.detections,
        replans: &log.replans,
        plans: &log.plans,
        frames: &r.frames,
        frame_ms: (1000.0 / fps).round().clamp(20.0, 10_000.0) as u32,
    };
    plot::animation(file, &animation)
}
