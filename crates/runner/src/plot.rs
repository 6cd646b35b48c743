//! The figures: flown paths over the scene (equal aspect, metres), and trends of a
//! metric against a swept parameter (mean with 95% CI bars). Text is drawn with the
//! bundled DejaVu Sans through ab_glyph: no system font library.

use std::path::Path as FsPath;
use std::sync::Once;

use geometry::{Circle, DVec2, Path, Pose};
use plotters::coord::CoordTranslate;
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

/// One flown episode for a paths figure.
pub struct Flight<'a> {
    /// Legend label.
    pub label: String,
    /// The flown path.
    pub path: Path,
    /// Estimate circles made on the way.
    pub estimates: Vec<Circle>,
    /// Colour index into [`PALETTE`].
    pub colour: usize,
    /// Outcome marker text ("" for success).
    pub note: &'a str,
}

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e}")
}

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
    path.sample(0.25).map(|p| (p.position.x, p.position.y)).collect()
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

/// Draws flown paths over the scene into `file` (PNG).
///
/// # Errors
/// A drawing or file error.
pub fn paths(
    file: &FsPath,
    title: &str,
    world: &World,
    start: Pose,
    goal: Pose,
    flights: &[Flight<'_>],
    known: Option<&Path>,
) -> anyhow::Result<()> {
    register_font();
    // Data bounds: obstacles, poses, paths.
    let mut lo = start.position.min(goal.position);
    let mut hi = start.position.max(goal.position);
    for o in world.obstacles() {
        let (a, b) = o.aabb();
        lo = lo.min(a);
        hi = hi.max(b);
    }
    for path in flights.iter().map(|f| &f.path).chain(known) {
        for (x, y) in path_points(path) {
            lo = lo.min(DVec2::new(x, y));
            hi = hi.max(DVec2::new(x, y));
        }
    }
    let width = 1400u32;
    let (margin, x_area, y_area, caption) = (20u32, 60u32, 80u32, 50u32);
    let plot_w = f64::from(width - 2 * margin - y_area);
    let aspect = ((hi.y - lo.y) / (hi.x - lo.x).max(1e-9)).clamp(0.3, 1.2);
    let plot_h = (plot_w * aspect).round();
    // A band above the data for the legend, so it covers no path: one row per entry.
    let rows = 2 + flights.len() + usize::from(known.is_some());
    let band = (24 * rows + 24) as f64;
    let height = (plot_h + band) as u32 + 2 * margin + x_area + caption;
    let (lo, mut hi) = equal_aspect(lo, hi, plot_w, plot_h);
    hi.y += band * (hi.x - lo.x) / plot_w;

    let tmp = crate::output::temporary(file);
    {
        let root = BitMapBackend::new(&tmp, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 30))
            .margin(margin)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 18))
            .axis_desc_style(("sans-serif", 22))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        // True obstacles, filled.
        let fill = RGBColor(150, 150, 150);
        let mut first = true;
        for o in world.obstacles() {
            let pts: Vec<(f64, f64)> = match o.footprint() {
                Footprint::Circle(c) => circle_points(c, 96),
                Footprint::Polygon(p) => p.vertices().iter().map(|v| (v.x, v.y)).collect(),
            };
            let series = chart.draw_series(std::iter::once(Polygon::new(pts, fill.mix(0.7).filled()))).map_err(err)?;
            if first {
                series
                    .label("obstacle (true)")
                    .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], fill.filled()));
                first = false;
            }
        }
        // Estimates, dashed, in their flight's colour.
        let mut estimates_labelled = false;
        for f in flights {
            let colour = PALETTE[f.colour % PALETTE.len()];
            for c in &f.estimates {
                let style = ShapeStyle { color: colour.mix(0.55), filled: false, stroke_width: 1 };
                let series =
                    chart.draw_series(DashedLineSeries::new(circle_points(c, 96), 6, 5, style)).map_err(err)?;
                if !estimates_labelled {
                    series.label("estimated circles (dashed)").legend(move |(x, y)| {
                        let grey = ShapeStyle { color: RGBColor(90, 90, 90).to_rgba(), filled: false, stroke_width: 2 };
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (6, 0)], grey)
                            + PathElement::new(vec![(10, 0), (16, 0)], grey)
                    });
                    estimates_labelled = true;
                }
            }
        }
        if let Some(k) = known {
            let style = ShapeStyle { color: KNOWN.to_rgba(), filled: false, stroke_width: 3 };
            chart
                .draw_series(LineSeries::new(path_points(k), style))
                .map_err(err)?
                .label(format!("known-map optimum ({:.1} m)", k.length()))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        for f in flights {
            let colour = PALETTE[f.colour % PALETTE.len()];
            let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 3 };
            let label = format!("{} ({:.1} m{})", f.label, f.path.length(), f.note);
            chart
                .draw_series(LineSeries::new(path_points(&f.path), style))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        // Start and goal as arrows.
        let span = (hi - lo).max_element();
        for (pose, name) in [(start, "start"), (goal, "goal")] {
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
            chart
                .draw_series(std::iter::once(Text::new(
                    name.to_string(),
                    (pose.position.x, pose.position.y - span * 0.02),
                    ("sans-serif", 20).into_font().color(&BLACK),
                )))
                .map_err(err)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(err)?;
    }
    crate::output::commit(&tmp, file)
}

/// One series of a trend plot: `(x, value, low, high)` points, the interval drawn as a
/// bar.
pub struct Trend {
    /// Legend label.
    pub label: String,
    /// Points, sorted by x.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// Draws a metric against a parameter, mean with 95% CI bars, into `file` (PNG).
///
/// # Errors
/// A drawing or file error.
pub fn trend(file: &FsPath, title: &str, x_label: &str, y_label: &str, series: &[Trend]) -> anyhow::Result<()> {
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
    let (xp, yp) = (((x1 - x0) * 0.08).max(0.5), ((y1 - y0) * 0.12).max(1e-3));
    let tmp = crate::output::temporary(file);
    {
        let root = BitMapBackend::new(&tmp, (1200, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 28))
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d((x0 - xp)..(x1 + xp), (y0 - yp)..(y1 + yp))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 18))
            .axis_desc_style(("sans-serif", 22))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let dx = (x1 - x0 + 2.0 * xp) * 0.008;
        for (i, s) in series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 2 };
            let pts: Vec<(f64, f64)> = s.points.iter().filter(|p| p.1.is_finite()).map(|p| (p.0, p.1)).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(err)?
                .label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            chart
                .draw_series(pts.iter().map(|&p| plotters::element::Circle::new(p, 5, colour.filled())))
                .map_err(err)?;
            for &(x, _, lo, hi) in s.points.iter().filter(|p| p.1.is_finite() && p.2.is_finite() && p.3.is_finite()) {
                let bar = vec![
                    PathElement::new(vec![(x, lo), (x, hi)], style),
                    PathElement::new(vec![(x - dx, lo), (x + dx, lo)], style),
                    PathElement::new(vec![(x - dx, hi), (x + dx, hi)], style),
                ];
                chart.draw_series(bar).map_err(err)?;
            }
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present().map_err(err)?;
    }
    crate::output::commit(&tmp, file)
}
