//! Flown paths over the scene, at equal scale in metres and cropped to what is drawn:
//! one panel with every flight, or small multiples (a panel per flight, the same
//! scale in each). Estimates are dashed in their flight's colour, collisions crossed,
//! the clearance band shaded where a figure is about it.

use std::path::Path as FsPath;

use geometry::{Circle, DVec2, Path, Pose};
use plotters::prelude::*;
use sensor::{Footprint, World};

use super::canvas::{self, Area, Entry, Geometry, Px, Sample, stroke};
use super::style::{Dash, Look};
use super::{err, tick};

/// True obstacles' fill.
pub const OBSTACLE: RGBColor = RGBColor(165, 165, 165);
/// The clearance band's fill.
const BAND: RGBColor = RGBColor(240, 214, 160);
/// The collision cross.
pub const COLLISION: RGBColor = RGBColor(220, 0, 0);
/// Points per drawn circle.
const CIRCLE_POINTS: usize = 96;
/// Spacing of the points a drawn path is sampled at, metres.
pub(super) const PATH_STEP: f64 = 0.25;
/// Logical width of a paths figure.
pub const WIDTH: u32 = 1000;

/// The scene a paths figure is drawn on.
pub struct SceneDrawing<'a> {
    /// Title.
    pub title: String,
    /// The true obstacles.
    pub world: &'a World,
    /// Start pose (an arrow).
    pub start: Pose,
    /// Goal pose (an arrow).
    pub goal: Pose,
    /// The map-knowing reference path (the tangent graph's), drawn in black.
    pub known: Option<&'a Path>,
    /// The vehicle's speed, m/s: with moving obstacles, a paths figure marks where the
    /// obstacles and each flight are every [`STAMP_SECONDS`].
    pub speed: f64,
    /// Shade each obstacle's band of this width (the planners' clearance), metres.
    pub band: Option<f64>,
    /// Show only this window (lower left, upper right), metres.
    pub zoom: Option<(DVec2, DVec2)>,
}

/// With moving obstacles, a paths figure draws them, and marks each flight, every so
/// many seconds.
pub const STAMP_SECONDS: f64 = 10.0;

/// One flown episode for a paths figure.
pub struct FlightDrawing {
    /// Legend label.
    pub label: String,
    /// The flown path.
    pub path: Path,
    /// Its look (from the planner's name, or the setting's place on a scale).
    pub look: Look,
    /// Outcome text ("" for success).
    pub note: String,
    /// Estimate circles made on the way (dashed).
    pub estimates: Vec<Circle>,
    /// Number the estimates in order.
    pub numbered: bool,
    /// The paths planned at each replan (thin).
    pub plans: Vec<Path>,
    /// Detected points (dots).
    pub detections: Vec<DVec2>,
    /// Where the flight collided (a cross).
    pub collision: Option<DVec2>,
}

impl FlightDrawing {
    /// A flight with only its path.
    pub fn new(label: String, path: Path, look: Look) -> FlightDrawing {
        FlightDrawing {
            label,
            path,
            look,
            note: String::new(),
            estimates: Vec::new(),
            numbered: false,
            plans: Vec::new(),
            detections: Vec::new(),
            collision: None,
        }
    }

    /// The legend text: label, length and outcome ("no path" for a planner that flew
    /// nothing).
    fn legend(&self) -> String {
        if self.path.length() <= 0.0 {
            return format!("{}: no path{}", self.label, self.note);
        }
        format!("{} ({:.1} m{})", self.label, self.path.length(), self.note)
    }
}

pub(super) fn circle_points(c: &Circle, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            (c.center.x + c.radius * a.cos(), c.center.y + c.radius * a.sin())
        })
        .collect()
}

pub(super) fn path_points(path: &Path) -> Vec<(f64, f64)> {
    path.sample(PATH_STEP).map(|p| (p.position.x, p.position.y)).collect()
}

/// Data ranges with equal scale for a plot of `w` x `h` pixels: `lo..hi` with its
/// margin, grown along one axis to the pixel aspect.
pub(super) fn equal_aspect(lo: DVec2, hi: DVec2, w: f64, h: f64) -> (DVec2, DVec2) {
    let (mut lo, mut hi) = with_margin(lo, hi);
    let size = hi - lo;
    let scale = (size.x / w).max(size.y / h);
    let want = DVec2::new(w, h) * scale;
    let grow = (want - size) / 2.0;
    lo -= grow;
    hi += grow;
    (lo, hi)
}

/// `lo..hi` with a margin of 6% of its larger side (and half a metre): room for the
/// start and goal arrows, 4% long, and their labels.
fn with_margin(lo: DVec2, hi: DVec2) -> (DVec2, DVec2) {
    let pad = (hi - lo).max_element() * 0.06 + 0.5;
    (lo - DVec2::splat(pad), hi + DVec2::splat(pad))
}

/// The bounds of everything on a scene figure: obstacles, poses, paths, estimates and
/// the moving obstacles where the figure stamps them.
pub(super) fn bounds<'p>(
    scene: &SceneDrawing<'p>,
    paths: impl Iterator<Item = &'p Path>,
    circles: impl Iterator<Item = &'p Circle>,
) -> (DVec2, DVec2) {
    let mut lo = scene.start.position.min(scene.goal.position);
    let mut hi = scene.start.position.max(scene.goal.position);
    let grow = scene.band.unwrap_or(0.0);
    for o in scene.world.obstacles() {
        let (a, b) = o.aabb();
        lo = lo.min(a - DVec2::splat(grow));
        hi = hi.max(b + DVec2::splat(grow));
    }
    let mut longest = 0.0f64;
    for path in paths.chain(scene.known) {
        longest = longest.max(path.length());
        for (x, y) in path_points(path) {
            lo = lo.min(DVec2::new(x, y));
            hi = hi.max(DVec2::new(x, y));
        }
    }
    for c in circles {
        lo = lo.min(c.center - DVec2::splat(c.radius));
        hi = hi.max(c.center + DVec2::splat(c.radius));
    }
    if !scene.world.is_static() && scene.speed > 0.0 {
        for t in stamp_times(longest / scene.speed) {
            for id in scene.world.movers() {
                let (a, b) = obstacle_then(scene.world, id, t).aabb();
                lo = lo.min(a);
                hi = hi.max(b);
            }
        }
    }
    (lo, hi)
}

/// The plotting panel's size in logical pixels for data `lo..hi` in a column `width`
/// wide: equal scale, the height following the data's aspect within limits.
pub(super) fn panel_size(lo: DVec2, hi: DVec2, width: f64) -> (f64, f64) {
    let (lo, hi) = with_margin(lo, hi);
    let plot_w = width - 96.0;
    let aspect = ((hi.y - lo.y) / (hi.x - lo.x).max(1e-9)).clamp(0.15, 1.15);
    (width, plot_w * aspect + 62.0 + 10.0)
}

pub(super) use super::Chart;

/// The scene's chart in `area`, equal scale over `lo..hi`.
pub(super) fn scene_chart<'a, 'b>(area: &Area<'b>, lo: DVec2, hi: DVec2, px: Px) -> anyhow::Result<Chart<'a, 'b>>
where
    'b: 'a,
{
    let (x_area, y_area, margin) = (px.n(52.0), px.n(76.0), px.n(10.0));
    let build = |lo: DVec2, hi: DVec2| {
        ChartBuilder::on(area)
            .margin(margin)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)
            .map_err(err)
    };
    // The plotting area's pixels as plotters lays them out (a first build, nothing
    // drawn): equal scale is exact only against those.
    let (xs, ys) = build(lo, hi)?.plotting_area().get_pixel_range();
    let (plot_w, plot_h) = (f64::from(xs.end - xs.start - 1), f64::from(ys.end - ys.start - 1));
    let (lo, hi) = equal_aspect(lo, hi, plot_w, plot_h);
    let mut chart = build(lo, hi)?;
    // About a label every 100 pixels across and every 45 up: never crowded.
    let (x_ticks, y_ticks) = ((plot_w / px.0 / 100.0).max(2.0) as usize, (plot_h / px.0 / 45.0).max(2.0) as usize);
    chart
        .configure_mesh()
        .x_labels(x_ticks)
        .y_labels(y_ticks)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(px.font(canvas::TICKS))
        .axis_desc_style(px.font(canvas::AXIS))
        .bold_line_style(RGBColor(232, 232, 232))
        .light_line_style(WHITE)
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// A polygon cut to the chart's axes (Sutherland-Hodgman): plotters would pin the
/// vertices outside to the frame, which bends the shape (or draws a sliver along the
/// edge for one entirely outside).
pub(super) fn clip(chart: &Chart<'_, '_>, pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if pts.iter().all(|p| super::on_chart(chart, *p)) {
        return pts;
    }
    let (xs, ys) = (chart.x_range(), chart.y_range());
    // Each edge: its axis, where it is, and whether the inside is above it.
    let edges = [(0, xs.start, true), (0, xs.end, false), (1, ys.start, true), (1, ys.end, false)];
    let mut out = pts;
    for (axis, at, above) in edges {
        let keep = |p: (f64, f64)| {
            let v = if axis == 0 { p.0 } else { p.1 };
            if above { v >= at } else { v <= at }
        };
        let input = std::mem::take(&mut out);
        for (i, &q) in input.iter().enumerate() {
            let p = input[(i + input.len() - 1) % input.len()];
            let cross = |p: (f64, f64), q: (f64, f64)| {
                let (a, b) = if axis == 0 { (p.0, q.0) } else { (p.1, q.1) };
                let t = (at - a) / (b - a);
                (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t)
            };
            match (keep(p), keep(q)) {
                (true, true) => out.push(q),
                (true, false) => out.push(cross(p, q)),
                (false, true) => {
                    out.push(cross(p, q));
                    out.push(q);
                }
                (false, false) => {}
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// The boundary points of an obstacle.
fn footprint_points(o: &sensor::Obstacle) -> Vec<(f64, f64)> {
    match o.footprint() {
        Footprint::Circle(c) => circle_points(c, CIRCLE_POINTS),
        Footprint::Polygon(p) => p.vertices().iter().map(|v| (v.x, v.y)).collect(),
    }
}

/// Obstacle `id` where it is at time `t`.
pub(super) fn obstacle_then(world: &World, id: sensor::ObstacleId, t: f64) -> std::borrow::Cow<'_, sensor::Obstacle> {
    match world.obstacle_at(id, t) {
        Ok(o) if !world.motion(id).is_static() => std::borrow::Cow::Owned(o),
        _ => std::borrow::Cow::Borrowed(world.obstacle(id)),
    }
}

/// The times a paths figure stamps moving obstacles at: every [`STAMP_SECONDS`] up to
/// `seconds` (at most 12).
fn stamp_times(seconds: f64) -> impl Iterator<Item = f64> {
    (1..=12).map(|k| f64::from(k) * STAMP_SECONDS).take_while(move |t| *t <= seconds + 1e-9)
}

/// True obstacles where they are at time `t`, filled, over their clearance band.
pub(super) fn draw_obstacles(
    chart: &mut Chart<'_, '_>,
    world: &World,
    band: Option<f64>,
    t: f64,
) -> anyhow::Result<()> {
    if let Some(c) = band.filter(|c| *c > 0.0) {
        // The band: every point within `c` of an obstacle, as discs along each edge
        // (exact for a circle's outline, the rounded offset for a polygon's).
        for i in 0..world.len() {
            let o = obstacle_then(world, sensor::ObstacleId(i as u32), t);
            match o.footprint() {
                Footprint::Circle(k) => {
                    let grown = Circle { center: k.center, radius: k.radius + c };
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            clip(chart, circle_points(&grown, CIRCLE_POINTS)),
                            BAND.filled(),
                        )))
                        .map_err(err)?;
                }
                Footprint::Polygon(p) => {
                    let v = p.vertices();
                    for k in 0..v.len() {
                        let (a, b) = (v[k], v[(k + 1) % v.len()]);
                        let steps = ((b - a).length() / (c / 3.0)).ceil().max(1.0) as usize;
                        for s in 0..=steps {
                            let q = a + (b - a) * (s as f64 / steps as f64);
                            let disc = Circle { center: q, radius: c };
                            chart
                                .draw_series(std::iter::once(Polygon::new(
                                    clip(chart, circle_points(&disc, 24)),
                                    BAND.filled(),
                                )))
                                .map_err(err)?;
                        }
                    }
                }
            }
        }
    }
    for i in 0..world.len() {
        let pts = clip(chart, footprint_points(&obstacle_then(world, sensor::ObstacleId(i as u32), t)));
        if pts.is_empty() {
            continue;
        }
        // Plotters fills a polygon's rows half-open (its last row left out) and its
        // columns closed: a disc came out a pixel short. The outline, one device pixel
        // in the same grey, puts the row back.
        let mut outline = pts.clone();
        outline.push(pts[0]);
        chart.draw_series(std::iter::once(Polygon::new(pts, OBSTACLE.filled()))).map_err(err)?;
        chart.draw_series(std::iter::once(PathElement::new(outline, stroke(OBSTACLE, 1)))).map_err(err)?;
    }
    Ok(())
}

/// With moving obstacles: each moving one outlined where it is every
/// [`STAMP_SECONDS`] (labelled with the time), and each flight marked where it is then.
fn draw_stamps(
    chart: &mut Chart<'_, '_>,
    scene: &SceneDrawing<'_>,
    flights: &[&FlightDrawing],
    px: Px,
) -> anyhow::Result<bool> {
    let world = scene.world;
    if world.is_static() || scene.speed <= 0.0 {
        return Ok(false);
    }
    let longest = flights.iter().map(|f| f.path.length()).fold(0.0, f64::max) / scene.speed;
    let text = px.font(canvas::NOTE).color(&BLACK);
    let mut any = false;
    for t in stamp_times(longest) {
        any = true;
        for id in world.movers() {
            let then = obstacle_then(world, id, t);
            let mut pts = footprint_points(&then);
            pts.push(pts[0]);
            let outline = Look { colour: RGBColor(110, 110, 110), dash: Dash::Solid, ..REFERENCE };
            super::line(chart, &pts, outline, 1.2, px)?;
            let c = then.enclosing_circle().center;
            if super::on_chart(chart, (c.x, c.y)) {
                chart
                    .draw_series(std::iter::once(Text::new(format!("{t} s"), (c.x, c.y), text.clone())))
                    .map_err(err)?;
            }
        }
        for f in flights {
            if let Some(p) = f.path.pose_at((scene.speed * t).min(f.path.length())) {
                let at = (p.position.x, p.position.y);
                if super::on_chart(chart, at) {
                    canvas::draw_marker(chart.plotting_area(), at, f.look, px.n(5.0), px)?;
                }
            }
        }
    }
    Ok(any)
}

/// Estimates dashed in `colour` over a faint fill, numbered if asked.
fn draw_estimates(
    chart: &mut Chart<'_, '_>,
    estimates: &[Circle],
    look: Look,
    numbered: bool,
    px: Px,
) -> anyhow::Result<()> {
    for (i, c) in estimates.iter().enumerate() {
        let pts = circle_points(c, CIRCLE_POINTS);
        chart
            .draw_series(std::iter::once(Polygon::new(clip(chart, pts.clone()), look.colour.mix(0.07).filled())))
            .map_err(err)?;
        let dashed = Look { dash: Dash::Dashed, ..look };
        super::line(chart, &pts, dashed, 2.0, px)?;
        let at = (
            c.center.x + c.radius * std::f64::consts::FRAC_1_SQRT_2,
            c.center.y + c.radius * std::f64::consts::FRAC_1_SQRT_2,
        );
        if numbered && super::on_chart(chart, at) {
            let font = px.font(canvas::NOTE).color(&look.colour);
            chart.draw_series(std::iter::once(Text::new(format!("{}", i + 1), at, font))).map_err(err)?;
        }
    }
    Ok(())
}

/// Start and goal as arrows, `span` the panel's extent in metres.
pub(super) fn draw_poses(chart: &mut Chart<'_, '_>, scene: &SceneDrawing<'_>, span: f64, px: Px) -> anyhow::Result<()> {
    for (pose, name) in [(scene.start, "start"), (scene.goal, "goal")] {
        // Outside a zoomed window a pose is not drawn (its label would sit on the
        // frame).
        if !super::on_chart(chart, (pose.position.x, pose.position.y)) {
            continue;
        }
        let len = span * 0.04;
        let d = pose.direction();
        let tip = pose.position + len * d;
        let left = tip - 0.35 * len * d + 0.2 * len * d.perp();
        let right = tip - 0.35 * len * d - 0.2 * len * d.perp();
        let style = stroke(BLACK, px.stroke(2.5));
        let shaft = [(pose.position.x, pose.position.y), (tip.x, tip.y)];
        let head = [(left.x, left.y), (tip.x, tip.y), (right.x, right.y)];
        chart
            .draw_series([PathElement::new(shaft.to_vec(), style), PathElement::new(head.to_vec(), style)])
            .map_err(err)?;
        let font = px.font(canvas::NOTE).color(&BLACK);
        let at = (pose.position.x, pose.position.y - span * 0.015);
        chart.draw_series(std::iter::once(Text::new(name.to_string(), at, font))).map_err(err)?;
    }
    Ok(())
}

/// The reference path's look: black, dotted under the flights.
pub const REFERENCE: Look =
    Look { colour: RGBColor(0, 0, 0), shape: super::style::Shape::Square, filled: true, dash: Dash::Dotted };

/// A flight's own layers: planned paths (thin), detections (dots), the flown path and
/// the collision point (a cross). Returns the flown path's pixels.
fn draw_flight(chart: &mut Chart<'_, '_>, f: &FlightDrawing, span: f64, px: Px) -> anyhow::Result<Vec<(i32, i32)>> {
    let thin = Look { dash: Dash::Solid, colour: canvas::pale(f.look.colour, 0.45), ..f.look };
    for plan in &f.plans {
        super::line(chart, &path_points(plan), thin, 1.0, px)?;
    }
    if !f.detections.is_empty() {
        let dot = RGBColor(20, 20, 20);
        chart
            .draw_series(
                f.detections
                    .iter()
                    .filter(|p| super::on_chart(chart, (p.x, p.y)))
                    .map(|p| plotters::element::Circle::new((p.x, p.y), px.n(2.5), dot.filled()))
                    .collect::<Vec<_>>(),
            )
            .map_err(err)?;
    }
    let drawn = super::line(chart, &path_points(&f.path), f.look, 3.0, px)?;
    if let Some(p) = f.collision.filter(|p| super::on_chart(chart, (p.x, p.y))) {
        let red = stroke(COLLISION, px.stroke(3.5));
        let d = span * 0.012;
        chart
            .draw_series([
                PathElement::new(vec![(p.x - d, p.y - d), (p.x + d, p.y + d)], red),
                PathElement::new(vec![(p.x - d, p.y + d), (p.x + d, p.y - d)], red),
            ])
            .map_err(err)?;
    }
    Ok(drawn.into_iter().step_by(8).collect())
}

/// The legend of a paths figure: what the scene shows, then each flight.
fn entries(scene: &SceneDrawing<'_>, flights: &[FlightDrawing], stamps: bool, per_flight: bool) -> Vec<Entry> {
    let mut e = vec![Entry::new("obstacle (true)", Sample::Fill(OBSTACLE))];
    if let Some(c) = scene.band {
        e.push(Entry::new(format!("within the {c} m clearance"), Sample::Fill(BAND)));
    }
    if let Some(k) = scene.known {
        e.push(Entry::new(format!("tangent-graph reference ({:.1} m)", k.length()), Sample::Line(REFERENCE, 2.5)));
    }
    if per_flight {
        for f in flights {
            e.push(Entry::new(f.legend(), Sample::Line(f.look, 3.0)));
        }
    }
    if flights.iter().any(|f| !f.estimates.is_empty()) {
        let c = if flights.len() == 1 { flights[0].look.colour } else { RGBColor(90, 90, 90) };
        e.push(Entry::new("estimated circles (dashed, in the flight's colour)", Sample::Dashed(c)));
    }
    if flights.iter().any(|f| !f.plans.is_empty()) {
        e.push(Entry::new(
            "planned at each replan (thin)",
            Sample::Line(Look { dash: Dash::Solid, ..flights[0].look }, 1.0),
        ));
    }
    if flights.iter().any(|f| !f.detections.is_empty()) {
        e.push(Entry::new("detections", Sample::Dot(RGBColor(20, 20, 20))));
    }
    if flights.iter().any(|f| f.collision.is_some()) {
        e.push(Entry::new("collision", Sample::Cross(COLLISION)));
    }
    if stamps {
        e.push(Entry::new(
            format!("moving obstacle every {STAMP_SECONDS} s (markers: each flight then)"),
            Sample::Line(Look { colour: RGBColor(110, 110, 110), ..REFERENCE }, 1.2),
        ));
    }
    e
}

/// Draws flown paths over the scene into `file` (PNG): all in one panel, or with
/// `panels` one panel per flight at the same scale (small multiples, for many flights
/// on one field).
///
/// # Errors
/// A drawing or file error.
pub fn paths(
    file: &FsPath,
    scene: &SceneDrawing<'_>,
    flights: &[FlightDrawing],
    panels: bool,
) -> anyhow::Result<Geometry> {
    let (lo, hi) = scene.zoom.unwrap_or_else(|| {
        bounds(
            scene,
            flights.iter().map(|f| &f.path).chain(flights.iter().flat_map(|f| f.plans.iter())),
            flights.iter().flat_map(|f| f.estimates.iter()),
        )
    });
    let panels = panels && flights.len() > 1;
    let aspect = (hi.y - lo.y) / (hi.x - lo.x).max(1e-9);
    // Wide fields stack their panels; others sit two or three abreast.
    let columns = if !panels || aspect < 0.3 || (flights.len() <= 2 && aspect < 0.7) {
        1
    } else if aspect < 0.8 {
        2
    } else {
        3.min(flights.len())
    };
    let rows = if panels { flights.len().div_ceil(columns) } else { 1 };
    let column_w = f64::from(WIDTH) / columns as f64;
    let (_, panel_h) = panel_size(lo, hi, column_w);
    let head = if panels { 28.0 } else { 0.0 };
    let has_stamps = !scene.world.is_static() && scene.speed > 0.0;
    let legend = entries(scene, flights, has_stamps, !panels);
    let (title_h, legend_h) = canvas::measure(&scene.title, &legend, WIDTH, Px(f64::from(canvas::SUPERSAMPLE)));
    let height = (title_h + rows as f64 * (panel_h + head) + legend_h + 6.0).ceil() as u32;
    canvas::png(file, (WIDTH, height), |root, px| {
        let (top, rest) = root.split_vertically(px.n(title_h));
        canvas::draw_title(&top, &scene.title, px)?;
        let (body, below) = rest.split_vertically(px.n(rows as f64 * (panel_h + head)));
        let mut geometry = Geometry::default();
        let groups: Vec<Vec<&FlightDrawing>> =
            if panels { flights.iter().map(|f| vec![f]).collect() } else { vec![flights.iter().collect()] };
        let cells = body.split_evenly((rows, columns));
        for (cell, group) in cells.iter().zip(&groups) {
            let area = if panels {
                let (h, a) = cell.split_vertically(px.n(head));
                let f = group[0];
                let font = px.font(canvas::LEGEND).color(&f.look.colour);
                canvas::draw_marker(&h, (px.n(84.0), px.n(15.0)), f.look, px.n(6.0), px)?;
                h.draw(&Text::new(f.legend(), (px.n(98.0), px.n(4.0)), font)).map_err(err)?;
                a
            } else {
                cell.clone()
            };
            let mut chart = scene_chart(&area, lo, hi, px)?;
            let (x, y) = chart.plotting_area().get_pixel_range();
            geometry.plots.push([x.start, y.start, x.end, y.end]);
            draw_obstacles(&mut chart, scene.world, scene.band, 0.0)?;
            draw_stamps(&mut chart, scene, group, px)?;
            for f in group {
                draw_estimates(&mut chart, &f.estimates, f.look, f.numbered, px)?;
            }
            if let Some(k) = scene.known {
                super::line(&mut chart, &path_points(k), REFERENCE, 2.5, px)?;
            }
            let span = (hi - lo).max_element();
            for f in group {
                geometry.marks.extend(draw_flight(&mut chart, f, span, px)?);
            }
            draw_poses(&mut chart, scene, span, px)?;
        }
        geometry.legend = canvas::draw_legend(&below, &legend, px)?;
        geometry.entries = canvas::entry_colours(&legend);
        if panels {
            geometry.entries.extend(flights.iter().map(|f| (f.legend(), f.look.colour)));
        }
        Ok(geometry)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_are_cut_at_the_frame_not_pinned_to_it() {
        crate::plot::register_font();
        let mut buf = vec![255u8; 400 * 300 * 3];
        let area = BitMapBackend::with_buffer(&mut buf, (400, 300)).into_drawing_area();
        let chart = ChartBuilder::on(&area).build_cartesian_2d(0.0..10.0, 0.0..10.0).unwrap();
        // A square straddling the right edge keeps its inside half.
        let cut = clip(&chart, vec![(8.0, 2.0), (12.0, 2.0), (12.0, 4.0), (8.0, 4.0)]);
        assert!(cut.iter().all(|p| p.0 <= 10.0 && p.0 >= 8.0), "{cut:?}");
        let area_of = |p: &[(f64, f64)]| {
            (0..p.len()).map(|i| p[i].0 * p[(i + 1) % p.len()].1 - p[(i + 1) % p.len()].0 * p[i].1).sum::<f64>().abs()
                / 2.0
        };
        assert!((area_of(&cut) - 4.0).abs() < 1e-9, "{}", area_of(&cut));
        // One wholly outside vanishes.
        assert!(clip(&chart, vec![(11.0, 1.0), (12.0, 1.0), (12.0, 2.0)]).is_empty());
        // One inside is untouched.
        let inside = vec![(1.0, 1.0), (2.0, 1.0), (2.0, 2.0)];
        assert_eq!(clip(&chart, inside.clone()), inside);
    }

    #[test]
    fn a_scene_chart_has_one_scale_on_both_axes() {
        // A wide field and a tall one, in a panel of each shape: a metre is as many
        // pixels across as up, to a tenth of a percent.
        for (lo, hi, size) in [
            (DVec2::new(0.0, -20.0), DVec2::new(160.0, 20.0), (720u32, 300u32)),
            (DVec2::new(-5.0, -50.0), DVec2::new(5.0, 250.0), (500, 700)),
            (DVec2::new(0.0, 0.0), DVec2::new(3000.0, 300.0), (1000, 260)),
        ] {
            crate::plot::register_font();
            let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
            let area = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            let chart = scene_chart(&area, lo, hi, Px(1.0)).unwrap();
            let (x0, y0) = chart.backend_coord(&(lo.x, lo.y));
            let (x1, y1) = chart.backend_coord(&(hi.x, hi.y));
            let sx = f64::from(x1 - x0) / (hi.x - lo.x);
            let sy = f64::from(y0 - y1) / (hi.y - lo.y);
            assert!(
                (sx / sy - 1.0).abs() < 2.0 / f64::from((x1 - x0).min(y0 - y1)),
                "{lo} {hi}: {sx} against {sy} px/m"
            );
            // And everything asked for is inside the frame.
            let (xs, ys) = chart.plotting_area().get_pixel_range();
            assert!(xs.contains(&x0) && xs.contains(&x1) && ys.contains(&y0) && ys.contains(&y1));
        }
    }
}
