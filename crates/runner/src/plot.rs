//! The figures: flown paths over the scene (equal aspect, metres), trends of a metric
//! against a swept parameter (mean with 95% CI bars), and an episode's animation.
//! Text is drawn with the bundled DejaVu Sans through ab_glyph: no system font library.

use std::path::Path as FsPath;
use std::sync::Once;

use geometry::{Circle, DVec2, Path, Pose};
use plotters::coord::CoordTranslate;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;
use sensor::{Footprint, World};

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The font is valid TrueType; a failure here is a build defect, not input.
        let _ =
            plotters::style::register_font("sans-serif", FontStyle::Normal, include_bytes!("../assets/DejaVuSans.ttf"));
    });
}

/// Okabe–Ito colours: distinguishable with every common colour-vision deficiency.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
    RGBColor(120, 120, 120),
];

/// The known-map path's colour: the paper's red.
const KNOWN: RGBColor = RGBColor(200, 30, 30);
/// True obstacles' fill.
const OBSTACLE: RGBColor = RGBColor(150, 150, 150);
/// Points per drawn circle.
const CIRCLE_POINTS: usize = 96;
/// Spacing of the points a drawn path is sampled at, metres.
const PATH_STEP: f64 = 0.25;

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
    /// The known-map path, drawn in red.
    pub known: Option<&'a Path>,
    /// The vehicle's speed, m/s: with moving obstacles, a paths figure marks where the
    /// obstacles and each flight are every [`STAMP_SECONDS`].
    pub speed: f64,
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
    /// Colour index into [`PALETTE`].
    pub colour: usize,
    /// Outcome marker text ("" for success).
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
    pub fn new(label: String, path: Path, colour: usize) -> FlightDrawing {
        FlightDrawing {
            label,
            path,
            colour,
            note: String::new(),
            estimates: Vec::new(),
            numbered: false,
            plans: Vec::new(),
            detections: Vec::new(),
            collision: None,
        }
    }
}

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e}")
}

type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The legend box, the same on every figure.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 18))
        .position(position)
        .draw()
        .map_err(err)
}

fn circle_points(c: &Circle, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            (c.center.x + c.radius * a.cos(), c.center.y + c.radius * a.sin())
        })
        .collect()
}

fn path_points(path: &Path) -> Vec<(f64, f64)> {
    path.sample(PATH_STEP).map(|p| (p.position.x, p.position.y)).collect()
}

/// A tick label: no `-0`, at most four decimals, no trailing zeros.
fn tick(v: f64) -> String {
    if v.abs() < 1e-9 {
        return "0".into();
    }
    let text = format!("{v:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    text.to_string()
}

/// Axis ranges with equal scale for a plot area of `w` x `h` pixels.
fn equal_aspect(lo: DVec2, hi: DVec2, w: f64, h: f64) -> (DVec2, DVec2) {
    let pad = (hi - lo).max_element() * 0.05 + 1.0;
    let (mut lo, mut hi) = (lo - DVec2::splat(pad), hi + DVec2::splat(pad));
    let size = hi - lo;
    let scale = (size.x / w).max(size.y / h);
    let want = DVec2::new(w, h) * scale;
    let grow = (want - size) / 2.0;
    lo -= grow;
    hi += grow;
    (lo, hi)
}

/// The bounds of everything on a scene figure.
fn bounds<'p>(scene: &SceneDrawing<'p>, paths: impl Iterator<Item = &'p Path>) -> (DVec2, DVec2) {
    let mut lo = scene.start.position.min(scene.goal.position);
    let mut hi = scene.start.position.max(scene.goal.position);
    for o in scene.world.obstacles() {
        let (a, b) = o.aabb();
        lo = lo.min(a);
        hi = hi.max(b);
    }
    let mut longest = 0.0f64;
    for path in paths.chain(scene.known) {
        longest = longest.max(path.length());
        for (x, y) in path_points(path) {
            lo = lo.min(DVec2::new(x, y));
            hi = hi.max(DVec2::new(x, y));
        }
    }
    // Moving obstacles where the figure stamps them.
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

/// Pixel size and data ranges of a scene figure `width` wide with `legend_rows`
/// rows of legend in a band above the data (so that it covers no path).
struct Layout {
    size: (u32, u32),
    lo: DVec2,
    hi: DVec2,
}

fn layout(lo: DVec2, hi: DVec2, width: u32, legend_rows: usize) -> Layout {
    let (margin, x_area, y_area, caption) = (20u32, 60u32, 80u32, 50u32);
    let plot_w = f64::from(width - 2 * margin - y_area);
    let aspect = ((hi.y - lo.y) / (hi.x - lo.x).max(1e-9)).clamp(0.3, 1.2);
    let plot_h = (plot_w * aspect).round();
    let band = if legend_rows == 0 { 0.0 } else { (24 * legend_rows + 24) as f64 };
    let height = (plot_h + band) as u32 + 2 * margin + x_area + caption;
    let (lo, mut hi) = equal_aspect(lo, hi, plot_w, plot_h);
    hi.y += band * (hi.x - lo.x) / plot_w;
    Layout { size: (width, height), lo, hi }
}

fn scene_chart<'a, 'b>(
    root: &DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    title: &str,
    l: &Layout,
) -> anyhow::Result<Chart<'a, 'b>>
where
    'b: 'a,
{
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 30))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(80)
        .build_cartesian_2d(l.lo.x..l.hi.x, l.lo.y..l.hi.y)
        .map_err(err)?;
    mesh(&mut chart, "x (m)", "y (m)")?;
    Ok(chart)
}

/// The axes and grid, the same on every figure.
fn mesh<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, x_label: &str, y_label: &str) -> anyhow::Result<()> {
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 22))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)
}

/// The boundary points of an obstacle.
fn footprint_points(o: &sensor::Obstacle) -> Vec<(f64, f64)> {
    match o.footprint() {
        Footprint::Circle(c) => circle_points(c, CIRCLE_POINTS),
        Footprint::Polygon(p) => p.vertices().iter().map(|v| (v.x, v.y)).collect(),
    }
}

/// Obstacle `id` where it is at time `t`.
fn obstacle_then(world: &World, id: sensor::ObstacleId, t: f64) -> std::borrow::Cow<'_, sensor::Obstacle> {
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

/// True obstacles where they are at time `t`, filled; the first one labelled.
fn draw_obstacles<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, world: &World, labelled: bool, t: f64) -> anyhow::Result<()> {
    for i in 0..world.len() {
        let pts = footprint_points(&obstacle_then(world, sensor::ObstacleId(i as u32), t));
        let series = chart.draw_series(std::iter::once(Polygon::new(pts, OBSTACLE.mix(0.7).filled()))).map_err(err)?;
        if i == 0 && labelled {
            series
                .label("obstacle (true)")
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], OBSTACLE.filled()));
        }
    }
    Ok(())
}

/// With moving obstacles: each moving one outlined where it is every
/// [`STAMP_SECONDS`] (labelled with the time), and each flight marked where it is then,
/// up to the longest flight.
fn draw_stamps<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    scene: &SceneDrawing<'_>,
    flights: &[FlightDrawing],
) -> anyhow::Result<()> {
    let world = scene.world;
    if world.is_static() || scene.speed <= 0.0 {
        return Ok(());
    }
    let longest = flights.iter().map(|f| f.path.length()).fold(0.0, f64::max) / scene.speed;
    let style = ShapeStyle { color: OBSTACLE.mix(0.9), filled: false, stroke_width: 1 };
    let text = ("sans-serif", 15).into_font().color(&BLACK);
    for (k, t) in stamp_times(longest).enumerate() {
        for (i, id) in world.movers().enumerate() {
            let then = obstacle_then(world, id, t);
            let mut pts = footprint_points(&then);
            pts.push(pts[0]);
            let series = chart.draw_series(std::iter::once(PathElement::new(pts, style))).map_err(err)?;
            if k == 0 && i == 0 {
                series
                    .label(format!("moving obstacle every {STAMP_SECONDS} s (outline; dots: each flight then)"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
            let c = then.enclosing_circle().center;
            chart.draw_series(std::iter::once(Text::new(format!("{t} s"), (c.x, c.y), text.clone()))).map_err(err)?;
        }
        for f in flights {
            if let Some(p) = f.path.pose_at((scene.speed * t).min(f.path.length())) {
                let colour = PALETTE[f.colour % PALETTE.len()];
                let (x, y) = (p.position.x, p.position.y);
                chart
                    .draw_series(std::iter::once(plotters::element::Circle::new((x, y), 4, colour.filled())))
                    .map_err(err)?;
            }
        }
    }
    Ok(())
}

/// Estimates dashed in `colour`, numbered if asked; the first labelled if `label`.
fn draw_estimates<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    estimates: &[Circle],
    colour: RGBColor,
    numbered: bool,
    label: bool,
) -> anyhow::Result<()> {
    for (i, c) in estimates.iter().enumerate() {
        let style = ShapeStyle { color: colour.mix(0.55), filled: false, stroke_width: 1 };
        let series =
            chart.draw_series(DashedLineSeries::new(circle_points(c, CIRCLE_POINTS), 6, 5, style)).map_err(err)?;
        if i == 0 && label {
            series.label("estimated circles (dashed)").legend(move |(x, y)| {
                let grey = ShapeStyle { color: RGBColor(90, 90, 90).to_rgba(), filled: false, stroke_width: 2 };
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (6, 0)], grey)
                    + PathElement::new(vec![(10, 0), (16, 0)], grey)
            });
        }
        if numbered {
            let at = (
                c.center.x + c.radius * std::f64::consts::FRAC_1_SQRT_2,
                c.center.y + c.radius * std::f64::consts::FRAC_1_SQRT_2,
            );
            let font = ("sans-serif", 16).into_font().color(&colour.mix(0.9));
            chart.draw_series(std::iter::once(Text::new(format!("{}", i + 1), at, font))).map_err(err)?;
        }
    }
    Ok(())
}

/// Start and goal as arrows.
fn draw_poses<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, scene: &SceneDrawing<'_>, span: f64) -> anyhow::Result<()> {
    for (pose, name) in [(scene.start, "start"), (scene.goal, "goal")] {
        let len = span * 0.04;
        let d = pose.direction();
        let tip = pose.position + len * d;
        let left = tip - 0.35 * len * d + 0.2 * len * d.perp();
        let right = tip - 0.35 * len * d - 0.2 * len * d.perp();
        let style = ShapeStyle { color: BLACK.to_rgba(), filled: false, stroke_width: 3 };
        let shaft = [(pose.position.x, pose.position.y), (tip.x, tip.y)];
        let head = [(left.x, left.y), (tip.x, tip.y), (right.x, right.y)];
        chart
            .draw_series([PathElement::new(shaft.to_vec(), style), PathElement::new(head.to_vec(), style)])
            .map_err(err)?;
        let font = ("sans-serif", 20).into_font().color(&BLACK);
        let at = (pose.position.x, pose.position.y - span * 0.02);
        chart.draw_series(std::iter::once(Text::new(name.to_string(), at, font))).map_err(err)?;
    }
    Ok(())
}

fn draw_known<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, known: &Path) -> anyhow::Result<()> {
    let style = ShapeStyle { color: KNOWN.to_rgba(), filled: false, stroke_width: 3 };
    chart
        .draw_series(LineSeries::new(path_points(known), style))
        .map_err(err)?
        .label(format!("known-map optimum ({:.1} m)", known.length()))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    Ok(())
}

/// A flight's own layers: planned paths (thin), detections (dots), the flown path
/// (labelled) and the collision point (a cross).
fn draw_flight<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, f: &FlightDrawing, span: f64) -> anyhow::Result<()> {
    let colour = PALETTE[f.colour % PALETTE.len()];
    let thin = ShapeStyle { color: colour.mix(0.45), filled: false, stroke_width: 1 };
    for (i, plan) in f.plans.iter().enumerate() {
        let series = chart.draw_series(LineSeries::new(path_points(plan), thin)).map_err(err)?;
        if i == 0 {
            series
                .label("planned at each replan (thin)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], thin));
        }
    }
    if !f.detections.is_empty() {
        let dot = RGBColor(20, 20, 20);
        chart
            .draw_series(f.detections.iter().map(|p| plotters::element::Circle::new((p.x, p.y), 3, dot.filled())))
            .map_err(err)?
            .label("detections")
            .legend(move |(x, y)| plotters::element::Circle::new((x + 10, y), 3, dot.filled()));
    }
    let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 3 };
    let label = format!("{} ({:.1} m{})", f.label, f.path.length(), f.note);
    chart
        .draw_series(LineSeries::new(path_points(&f.path), style))
        .map_err(err)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    if let Some(p) = f.collision {
        let red = ShapeStyle { color: RGBColor(220, 0, 0).to_rgba(), filled: false, stroke_width: 4 };
        let d = span * 0.012;
        chart
            .draw_series([
                PathElement::new(vec![(p.x - d, p.y - d), (p.x + d, p.y + d)], red),
                PathElement::new(vec![(p.x - d, p.y + d), (p.x + d, p.y - d)], red),
            ])
            .map_err(err)?
            .label("collision")
            .legend(move |(x, y)| PathElement::new(vec![(x + 4, y - 6), (x + 16, y + 6)], red));
    }
    Ok(())
}

/// Draws flown paths over the scene into `file` (PNG).
///
/// # Errors
/// A drawing or file error.
pub fn paths(file: &FsPath, scene: &SceneDrawing<'_>, flights: &[FlightDrawing]) -> anyhow::Result<()> {
    register_font();
    let (lo, hi) = bounds(scene, flights.iter().map(|f| &f.path));
    let extra: usize = flights
        .iter()
        .map(|f| {
            usize::from(!f.plans.is_empty())
                + usize::from(!f.detections.is_empty())
                + usize::from(f.collision.is_some())
        })
        .sum();
    let rows = 2 + flights.len() + usize::from(scene.known.is_some()) + extra;
    let l = layout(lo, hi, 1400, rows);
    let tmp = crate::output::temporary(file);
    {
        let root = BitMapBackend::new(&tmp, l.size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = scene_chart(&root, &scene.title, &l)?;
        draw_obstacles(&mut chart, scene.world, true, 0.0)?;
        draw_stamps(&mut chart, scene, flights)?;
        let mut labelled = false;
        for f in flights {
            draw_estimates(&mut chart, &f.estimates, PALETTE[f.colour % PALETTE.len()], f.numbered, !labelled)?;
            labelled |= !f.estimates.is_empty();
        }
        if let Some(k) = scene.known {
            draw_known(&mut chart, k)?;
        }
        let span = (l.hi - l.lo).max_element();
        for f in flights {
            draw_flight(&mut chart, f, span)?;
        }
        draw_poses(&mut chart, scene, span)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(err)?;
    }
    crate::output::commit(&tmp, file)
}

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
    /// The scene (its title heads every frame).
    pub scene: SceneDrawing<'a>,
    /// The flown path.
    pub flown: &'a Path,
    /// Speed, m/s (the path flown by time t is its first `speed * t` metres).
    pub speed: f64,
    /// Detections, with their times.
    pub detections: &'a [(f64, DVec2)],
    /// The replans, with the times their estimates were made.
    pub replans: &'a [planner::PlanEvent],
    /// The planned paths, with the times they were made.
    pub plans: &'a [planner::PlannedPath],
    /// The frames.
    pub frames: &'a [Frame],
    /// Milliseconds between frames.
    pub frame_ms: u32,
}

/// Draws an episode's animation into `file` (GIF): vehicle, rays, detections and
/// estimates as they appear, the current plan; the last frame held for two seconds.
///
/// # Errors
/// A drawing or file error.
pub fn animation(file: &FsPath, a: &Animation<'_>) -> anyhow::Result<()> {
    register_font();
    let (lo, hi) = bounds(&a.scene, std::iter::once(a.flown).chain(a.plans.iter().map(|p| &p.path)));
    let l = layout(lo, hi, 760, 0);
    let span = (l.hi - l.lo).max_element();
    let flown = path_points(a.flown);
    let tmp = crate::output::temporary(file);
    {
        let root = BitMapBackend::gif(&tmp, l.size, a.frame_ms).map_err(err)?.into_drawing_area();
        for (i, frame) in a.frames.iter().enumerate() {
            let last = i + 1 == a.frames.len();
            // The last frame is held: drawn again for two seconds' worth of frames.
            let copies = if last { (2000 / a.frame_ms.max(1)).max(1) } else { 1 };
            for _ in 0..copies {
                root.fill(&WHITE).map_err(err)?;
                let title = format!("{}: t = {:.2} s", a.scene.title, frame.time);
                let mut chart = scene_chart(&root, &title, &l)?;
                draw_frame(&mut chart, a, frame, &flown, span)?;
                root.present().map_err(err)?;
            }
        }
    }
    crate::output::commit(&tmp, file)
}

fn draw_frame<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    a: &Animation<'_>,
    frame: &Frame,
    flown: &[(f64, f64)],
    span: f64,
) -> anyhow::Result<()> {
    let t = frame.time;
    draw_obstacles(chart, a.scene.world, false, frame.time)?;
    let colour = PALETTE[0];
    let estimates: Vec<Circle> =
        a.replans.iter().filter(|e| e.time <= t).filter_map(|e| e.note.map(|n| n.estimate)).collect();
    draw_estimates(chart, &estimates, colour, true, false)?;
    if let Some(plan) = a.plans.iter().rev().find(|p| p.time <= t).map(|p| &p.path) {
        let thin = ShapeStyle { color: colour.mix(0.5), filled: false, stroke_width: 1 };
        chart.draw_series(LineSeries::new(path_points(plan), thin)).map_err(err)?;
    }
    let n = ((a.speed * t / PATH_STEP).floor() as usize + 1).min(flown.len());
    let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 3 };
    chart.draw_series(LineSeries::new(flown[..n].iter().copied(), style)).map_err(err)?;
    let dot = RGBColor(20, 20, 20);
    chart
        .draw_series(
            a.detections
                .iter()
                .filter(|(at, _)| *at <= t)
                .map(|(_, p)| plotters::element::Circle::new((p.x, p.y), 3, dot.filled())),
        )
        .map_err(err)?;
    for (from, to, hit) in &frame.rays {
        let c = if *hit { RGBColor(213, 94, 0) } else { RGBColor(120, 120, 120) };
        let ray = ShapeStyle { color: c.mix(0.8), filled: false, stroke_width: 1 };
        chart.draw_series(std::iter::once(PathElement::new(vec![(from.x, from.y), (to.x, to.y)], ray))).map_err(err)?;
    }
    // The vehicle: a triangle along its heading.
    let (p, d) = (frame.pose.position, frame.pose.direction());
    let len = span * 0.02;
    let tip = p + len * d;
    let back = p - 0.5 * len * d;
    let corners = [tip, back + 0.5 * len * d.perp(), back - 0.5 * len * d.perp()].map(|v| (v.x, v.y));
    chart.draw_series(std::iter::once(Polygon::new(corners.to_vec(), BLACK.filled()))).map_err(err)?;
    draw_poses(chart, &a.scene, span)?;
    Ok(())
}

/// One series of a trend plot: `(x, value, low, high)` points, the interval drawn as a
/// bar.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points, sorted by x.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// A trend figure's texts.
pub struct TrendDrawing {
    /// Title.
    pub title: String,
    /// The x axis label (with unit).
    pub x_label: String,
    /// The y axis label (with unit and interval).
    pub y_label: String,
    /// The largest value the metric can take (1 for a rate): the axis stops just
    /// above it.
    pub y_max: Option<f64>,
    /// Where the legend goes (`None`: the emptiest corner).
    pub legend: Option<crate::config::LegendPlace>,
}

/// A 1200 x 800 chart with the drawing's title and axes over `x` and `y`.
fn xy_chart<'a, 'b>(
    root: &DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    drawing: &TrendDrawing,
    x: (f64, f64),
    y: (f64, f64),
) -> anyhow::Result<Chart<'a, 'b>>
where
    'b: 'a,
{
    let mut chart = ChartBuilder::on(root)
        .caption(&drawing.title, ("sans-serif", 28))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    mesh(&mut chart, &drawing.x_label, &drawing.y_label)?;
    Ok(chart)
}

/// A data range with a margin, never below zero when the data are not (every swept
/// key and every metric is non-negative).
fn padded(lo: f64, hi: f64, fraction: f64, least: f64) -> (f64, f64) {
    let pad = ((hi - lo) * fraction).max(least);
    let low = if lo >= 0.0 { (lo - pad).max(0.0) } else { lo - pad };
    (low, hi + pad)
}

/// Draws a metric against a parameter, mean with 95% CI bars, into `file` (PNG).
/// Series that share x values are offset slightly in x so that their bars do not
/// cover each other.
///
/// # Errors
/// A drawing or file error.
pub fn trend(file: &FsPath, drawing: &TrendDrawing, series: &[Series]) -> anyhow::Result<()> {
    register_font();
    let finite = series.iter().flat_map(|s| s.points.iter()).filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, m, lo, hi) in finite {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(if lo.is_finite() { lo } else { m });
        y1 = y1.max(if hi.is_finite() { hi } else { m });
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    // At least 5% of the largest x (of 0.5 when that is 0), so that one x value still
    // has room either side; not a fixed 0.025, which dwarfs an axis of small values
    // (a forest's density, trees per m²).
    let (xa, xb) = padded(x0, x1, 0.08, 0.05 * if x1 != 0.0 { x1.abs() } else { 0.5 });
    let (ya, mut yb) = padded(y0, y1, 0.12, 0.05 * y1.abs().max(1e-3));
    if let Some(top) = drawing.y_max {
        yb = yb.min(top + 0.02 * (top - ya));
    }
    // Offsets: 1.2% of the x range between neighbouring series.
    let step = (xb - xa) * 0.012;
    let offset = |i: usize| if series.len() > 1 { (i as f64 - (series.len() - 1) as f64 / 2.0) * step } else { 0.0 };
    let tmp = crate::output::temporary(file);
    {
        let root = BitMapBackend::new(&tmp, (1200, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = xy_chart(&root, drawing, (xa, xb), (ya, yb))?;
        let dx = (xb - xa) * 0.006;
        for (i, s) in series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 2 };
            let shift = offset(i);
            let pts: Vec<(f64, f64)> =
                s.points.iter().filter(|p| p.1.is_finite()).map(|p| (p.0 + shift, p.1)).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(err)?
                .label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            chart
                .draw_series(pts.iter().map(|&p| plotters::element::Circle::new(p, 5, colour.filled())))
                .map_err(err)?;
            for &(x, _, lo, hi) in s.points.iter().filter(|p| p.1.is_finite() && p.2.is_finite() && p.3.is_finite()) {
                let x = x + shift;
                let bar = vec![
                    PathElement::new(vec![(x, lo), (x, hi)], style),
                    PathElement::new(vec![(x - dx, lo), (x + dx, lo)], style),
                    PathElement::new(vec![(x - dx, hi), (x + dx, hi)], style),
                ];
                chart.draw_series(bar).map_err(err)?;
            }
        }
        let place = drawing.legend.map_or_else(|| emptiest_corner(series, (xa, xb), (ya, yb)), legend_position);
        legend(&mut chart, place)?;
        root.present().map_err(err)?;
    }
    crate::output::commit(&tmp, file)
}

/// Draws the empirical distribution (ECDF) of each series' values into `file` (PNG):
/// x from the smallest value (1 at most) to `x_max` (values above it run off the right
/// edge), y the fraction of the series' values at or below x.
///
/// # Errors
/// A drawing or file error.
pub fn ecdf(file: &FsPath, drawing: &TrendDrawing, series: &[(String, Vec<f64>)], x_max: f64) -> anyhow::Result<()> {
    register_font();
    let x0 = series.iter().flat_map(|(_, v)| v.first()).copied().fold(1.0, f64::min).min(1.0);
    let tmp = crate::output::temporary(file);
    {
        let root = BitMapBackend::new(&tmp, (1200, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = xy_chart(&root, drawing, (x0 - 0.01, x_max), (0.0, 1.02))?;
        for (i, (label, values)) in series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 2 };
            let n = values.len().max(1) as f64;
            // A staircase: up by 1/n at each value.
            let mut pts = vec![(x0 - 0.01, 0.0)];
            for (k, v) in values.iter().enumerate() {
                let v = v.min(x_max);
                pts.push((v, k as f64 / n));
                pts.push((v, (k + 1) as f64 / n));
            }
            pts.push((x_max, values.len() as f64 / n));
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(err)?
                .label(format!("{label} ({} episodes)", values.len()))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        root.present().map_err(err)?;
    }
    crate::output::commit(&tmp, file)
}

/// Plotters' position of a legend place.
fn legend_position(place: crate::config::LegendPlace) -> SeriesLabelPosition {
    use crate::config::LegendPlace as L;
    match place {
        L::UpperLeft => SeriesLabelPosition::UpperLeft,
        L::UpperRight => SeriesLabelPosition::UpperRight,
        L::MiddleLeft => SeriesLabelPosition::MiddleLeft,
        L::MiddleRight => SeriesLabelPosition::MiddleRight,
        L::Middle => SeriesLabelPosition::MiddleMiddle,
        L::LowerLeft => SeriesLabelPosition::LowerLeft,
        L::LowerRight => SeriesLabelPosition::LowerRight,
    }
}

/// The corner of the plot whose quarter holds the fewest points and bars, for the
/// legend (ties go to the upper left).
fn emptiest_corner(series: &[Series], (xa, xb): (f64, f64), (ya, yb): (f64, f64)) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::LowerLeft, false, false),
        (SeriesLabelPosition::LowerRight, true, false),
    ];
    let mut counts = [0usize; 4];
    for &(x, m, lo, hi) in series.iter().flat_map(|s| s.points.iter()) {
        let right = (x - xa) / (xb - xa) > 0.5;
        for y in [m, lo, hi].into_iter().filter(|y| y.is_finite()) {
            let top = (y - ya) / (yb - ya) > 0.5;
            if let Some(i) = corners.iter().position(|c| c.1 == right && c.2 == top) {
                counts[i] += 1;
            }
        }
    }
    let best = (0..4).min_by_key(|&i| (counts[i], i)).unwrap_or(0);
    corners[best].0.clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_have_no_negative_zero_and_no_trailing_zeros() {
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-1e-12), "0");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(10.0), "10");
        assert_eq!(tick(0.12345), "0.1235");
    }

    #[test]
    fn ranges_stay_non_negative_for_non_negative_data() {
        let (lo, hi) = padded(0.0, 0.5, 0.08, 0.025);
        assert!(lo >= 0.0 && hi > 0.5);
        assert!(padded(0.0, 1.0, 0.12, 0.05).0.abs() < 1e-15);
    }
}
