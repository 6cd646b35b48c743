//! An episode's animation (GIF): the scene at equal scale, the vehicle, its rays, the
//! detections and the current plan's circles as they stand at each frame's time, with
//! a legend and a caption saying which episode it is.

use std::path::Path as FsPath;

use geometry::{Circle, DVec2, Pose};
use plotters::prelude::*;

use super::canvas::{self, Entry, Px, Sample};
use super::err;
use super::paths::{self, SceneDrawing};
use super::style::{Dash, Look};

/// One frame of an episode's animation.
pub struct Frame {
    /// Flight time, seconds.
    pub time: f64,
    /// The vehicle's pose.
    pub pose: Pose,
    /// The sensor rays of the tick, as (from, to) with whether each hit.
    pub rays: Vec<(DVec2, DVec2, bool)>,
}

/// An episode to animate: the scene, the whole flight and what appeared when.
pub struct Animation<'a> {
    /// The scene (its title is the caption: which episode, which variant).
    pub scene: SceneDrawing<'a>,
    /// The flight's look.
    pub look: Look,
    /// The flown path.
    pub flown: &'a geometry::Path,
    /// Speed, m/s (the path flown by time t is its first `speed * t` metres).
    pub speed: f64,
    /// Detections, with their times.
    pub detections: &'a [(f64, DVec2)],
    /// The replans, with the circles each plan kept out of.
    pub replans: &'a [planner::PlanEvent],
    /// The planned paths, with the times they were made.
    pub plans: &'a [planner::PlannedPath],
    /// The frames.
    pub frames: &'a [Frame],
    /// Milliseconds between frames.
    pub frame_ms: u32,
}

/// A ray that hit something: dark, apart from every planner's colour.
const RAY_HIT: RGBColor = RGBColor(60, 60, 60);
/// A ray that saw nothing within range.
const RAY_CLEAR: RGBColor = RGBColor(170, 170, 170);

/// Logical (and device: a GIF is drawn at one sample a pixel, its palette has no room
/// for anti-aliasing) width of an animation.
const GIF_WIDTH: u32 = 720;

/// Draws an episode's animation into `file` (GIF): vehicle, rays, detections as they
/// appear, the circles of the plan in force and that plan; the last frame held for two
/// seconds.
///
/// # Errors
/// A drawing or file error.
pub fn animation(file: &FsPath, a: &Animation<'_>) -> anyhow::Result<()> {
    super::register_font();
    let circles: Vec<Circle> = a.replans.iter().flat_map(|e| e.avoided.iter().copied()).collect();
    let (lo, hi) =
        paths::bounds(&a.scene, std::iter::once(a.flown).chain(a.plans.iter().map(|p| &p.path)), std::iter::empty());
    // Circles far outside the flight (a huge R_max estimate) would shrink the scene:
    // only those near it widen the view.
    let (mut lo, mut hi) = (lo, hi);
    let extent = (hi - lo).max_element();
    for c in circles.iter().filter(|c| c.radius < extent) {
        lo = lo.min(c.center - DVec2::splat(c.radius));
        hi = hi.max(c.center + DVec2::splat(c.radius));
    }
    let px = Px(1.0);
    let (_, panel_h) = paths::panel_size(lo, hi, f64::from(GIF_WIDTH));
    let legend = vec![
        Entry::new("obstacle (true)", Sample::Fill(paths::OBSTACLE)),
        Entry::new("flown", Sample::Line(Look { dash: Dash::Solid, ..a.look }, 3.0)),
        Entry::new("plan in force", Sample::Line(Look { dash: Dash::Solid, ..a.look }, 1.0)),
        Entry::new("circles the plan avoids, where it expects them (dashed)", Sample::Dashed(a.look.colour)),
        Entry::new("ray that hit", Sample::Line(Look { colour: RAY_HIT, dash: Dash::Solid, ..a.look }, 1.0)),
        Entry::new("ray that saw nothing", Sample::Line(Look { colour: RAY_CLEAR, dash: Dash::Solid, ..a.look }, 1.0)),
        Entry::new("detections", Sample::Dot(RGBColor(20, 20, 20))),
    ];
    let (title_h, legend_h) = canvas::measure(&a.scene.title, &legend, GIF_WIDTH, px);
    // A line under the title for the clock.
    let title_h = title_h + 24.0;
    let height = (title_h + panel_h + legend_h).ceil() as u32;
    let flown = paths::path_points(a.flown);
    let (w, h) = (GIF_WIDTH, height);
    let mut bytes = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut bytes, w as u16, h as u16, &[]).map_err(err)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(err)?;
        let mut previous: Option<Vec<u8>> = None;
        let mut buffer = vec![255u8; (w * h * 3) as usize];
        for (i, frame) in a.frames.iter().enumerate() {
            {
                let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(err)?;
                let (top, rest) = root.split_vertically(px.n(title_h));
                canvas::draw_title(&top, &a.scene.title, px)?;
                let clock = format!("t = {:.1} s", frame.time);
                top.draw(&Text::new(clock, (10, (title_h - 24.0) as i32), px.font(canvas::LEGEND))).map_err(err)?;
                let (panel, below) = rest.split_vertically(px.n(panel_h));
                let mut chart = paths::scene_chart(&panel, lo, hi, px)?;
                draw_frame(&mut chart, a, frame, &flown, (hi - lo).max_element(), px)?;
                canvas::draw_legend(&below, &legend, px)?;
                root.present().map_err(err)?;
            }
            // The last frame is held for two seconds.
            let delay = if i + 1 == a.frames.len() { 2000.max(a.frame_ms) } else { a.frame_ms };
            write_changed(&mut encoder, &buffer, previous.as_deref(), (w, h), delay)?;
            previous = Some(buffer.clone());
        }
    }
    crate::output::write(file, &bytes)
}

/// Writes only the rectangle of `rgb` that differs from `previous` (the frame kept
/// under it): a GIF of a vehicle crossing a still scene costs a small box a frame.
fn write_changed(
    encoder: &mut gif::Encoder<&mut Vec<u8>>,
    rgb: &[u8],
    previous: Option<&[u8]>,
    (w, h): (u32, u32),
    delay_ms: u32,
) -> anyhow::Result<()> {
    let (w, h) = (w as usize, h as usize);
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    match previous {
        None => (x0, y0, x1, y1) = (0, 0, w, h),
        Some(prev) => {
            for y in 0..h {
                let row = &rgb[y * w * 3..(y + 1) * w * 3];
                let old = &prev[y * w * 3..(y + 1) * w * 3];
                if row == old {
                    continue;
                }
                let first = (0..w).find(|&x| row[x * 3..x * 3 + 3] != old[x * 3..x * 3 + 3]).unwrap_or(0);
                let last = (0..w).rev().find(|&x| row[x * 3..x * 3 + 3] != old[x * 3..x * 3 + 3]).unwrap_or(0);
                (x0, x1, y0, y1) = (x0.min(first), x1.max(last + 1), y0.min(y), y + 1);
            }
            if x1 <= x0 {
                // Nothing changed: one unchanged pixel carries the delay.
                (x0, y0, x1, y1) = (0, 0, 1, 1);
            }
        }
    }
    let mut crop = Vec::with_capacity((x1 - x0) * (y1 - y0) * 3);
    for y in y0..y1 {
        crop.extend_from_slice(&rgb[(y * w + x0) * 3..(y * w + x1) * 3]);
    }
    let mut frame = gif::Frame::from_rgb_speed((x1 - x0) as u16, (y1 - y0) as u16, &crop, 10);
    frame.left = x0 as u16;
    frame.top = y0 as u16;
    frame.delay = (delay_ms / 10) as u16;
    frame.dispose = gif::DisposalMethod::Keep;
    encoder.write_frame(&frame).map_err(err)
}

fn draw_frame(
    chart: &mut paths::Chart<'_, '_>,
    a: &Animation<'_>,
    frame: &Frame,
    flown: &[(f64, f64)],
    span: f64,
    px: Px,
) -> anyhow::Result<()> {
    let t = frame.time;
    paths::draw_obstacles(chart, a.scene.world, None, t)?;
    // The circles of the plan in force, where that plan expects them at the frame's
    // time (a predictive planner's moving estimate carried along at its predicted
    // velocity), not every estimate ever made where it was made.
    let current = a.replans.iter().rev().find(|e| e.time <= t);
    if let Some(e) = current {
        let dashed = Look { dash: Dash::Dashed, ..a.look };
        for (i, c) in e.avoided.iter().enumerate() {
            let u = e.velocities.get(i).copied().unwrap_or(DVec2::ZERO);
            let then = Circle { center: c.center + u * (t - e.time), radius: c.radius };
            super::line(chart, &paths::circle_points(&then, 96), dashed, 1.6, px)?;
        }
    }
    if let Some(plan) = a.plans.iter().rev().find(|p| p.time <= t).map(|p| &p.path) {
        let thin = Look { colour: canvas::pale(a.look.colour, 0.5), dash: Dash::Solid, ..a.look };
        super::line(chart, &paths::path_points(plan), thin, 1.0, px)?;
    }
    let n = ((a.speed * t / paths::PATH_STEP).floor() as usize + 1).min(flown.len());
    super::line(chart, &flown[..n], Look { dash: Dash::Solid, ..a.look }, 3.0, px)?;
    let dot = RGBColor(20, 20, 20);
    chart
        .draw_series(
            a.detections
                .iter()
                .filter(|(at, _)| *at <= t)
                .map(|(_, p)| plotters::element::Circle::new((p.x, p.y), 2, dot.filled())),
        )
        .map_err(err)?;
    for (from, to, hit) in &frame.rays {
        let colour = if *hit { RAY_HIT } else { RAY_CLEAR };
        let ray = Look { colour, dash: Dash::Solid, ..a.look };
        super::line(chart, &[(from.x, from.y), (to.x, to.y)], ray, 1.0, px)?;
    }
    // The vehicle: a triangle along its heading.
    let (p, d) = (frame.pose.position, frame.pose.direction());
    let len = span * 0.02;
    let tip = p + len * d;
    let back = p - 0.5 * len * d;
    let corners = [tip, back + 0.5 * len * d.perp(), back - 0.5 * len * d.perp()].map(|v| (v.x, v.y));
    chart.draw_series(std::iter::once(Polygon::new(corners.to_vec(), BLACK.filled()))).map_err(err)?;
    paths::draw_poses(chart, &a.scene, span, px)?;
    Ok(())
}
