//! The figures: flown paths over the scene (equal scale, metres), numbers against a
//! swept setting, distributions and outcome breakdowns, and an episode's animation.
//! Every figure takes its colours from one style table ([`style`]), draws its legend
//! in a band of its own below the data, and is anti-aliased ([`canvas`]). Text is
//! drawn with the bundled DejaVu Sans through ab_glyph: no system font library.

use std::sync::Once;

use plotters::prelude::*;

pub mod anim;
pub mod canvas;
pub mod paths;
pub mod style;
pub mod trend;

pub use anim::{Animation, Frame, animation};
pub use canvas::Geometry;
pub use paths::{FlightDrawing, SceneDrawing, paths};
pub use trend::{
    Distribution, EcdfAxis, Heat, Outcomes, Point, Series, TrendDrawing, ecdf, ecdf_on, heatmap, outcomes, trend,
};

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The font is valid TrueType; a failure here is a build defect, not input.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        );
    });
}

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e}")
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

type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Whether a data point is on the chart: inside its axes or on them (both ends
/// count; plotters' ranges are half-open, and a curve ending on the right edge, an
/// ECDF's plateau, is inside).
fn on_chart(chart: &Chart<'_, '_>, p: (f64, f64)) -> bool {
    let (xs, ys) = (chart.x_range(), chart.y_range());
    p.0 >= xs.start && p.0 <= xs.end && p.1 >= ys.start && p.1 <= ys.end
}

/// The part of segment `a`-`b` inside the box (Liang-Barsky), if any.
fn cut(a: (f64, f64), b: (f64, f64), xs: (f64, f64), ys: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    // The kept part's ends as fractions of the segment; `None` while an end is the
    // segment's own (kept exactly, not recomputed).
    let (mut t0, mut t1): (Option<f64>, Option<f64>) = (None, None);
    for (p, q) in [(-dx, a.0 - xs.0), (dx, xs.1 - a.0), (-dy, a.1 - ys.0), (dy, ys.1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
            continue;
        }
        let r = q / p;
        if p < 0.0 && r > t0.unwrap_or(0.0) {
            t0 = Some(r);
        } else if p > 0.0 && r < t1.unwrap_or(1.0) {
            t1 = Some(r);
        }
        if t0.unwrap_or(0.0) > t1.unwrap_or(1.0) {
            return None;
        }
    }
    let at = |t: Option<f64>, end: (f64, f64)| t.map_or(end, |t| (a.0 + dx * t, a.1 + dy * t));
    Some((at(t0, a), at(t1, b)))
}

/// A polyline in data coordinates in `look`'s colour and dash, `width` logical pixels
/// wide (dashes are laid out in pixels, so they look the same at every scale).
/// Returns the device pixels of the points it drew.
fn line(
    chart: &mut Chart<'_, '_>,
    pts: &[(f64, f64)],
    look: style::Look,
    width: f64,
    px: canvas::Px,
) -> anyhow::Result<Vec<(i32, i32)>> {
    // Plotters pins points outside the axes to the frame, which would draw a false
    // stroke along it (a zoomed figure): the line is cut at the frame, each piece
    // inside drawn alone.
    if !pts.iter().all(|p| on_chart(chart, *p)) {
        let (xs, ys) = (chart.x_range(), chart.y_range());
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut run: Vec<(f64, f64)> = Vec::new();
        for pair in pts.windows(2) {
            match cut(pair[0], pair[1], (xs.start, xs.end), (ys.start, ys.end)) {
                Some((a, b)) => {
                    if run.last() != Some(&a) {
                        if run.len() > 1 {
                            runs.push(std::mem::take(&mut run));
                        }
                        run = vec![a];
                    }
                    run.push(b);
                }
                None => {
                    if run.len() > 1 {
                        runs.push(std::mem::take(&mut run));
                    }
                    run.clear();
                }
            }
        }
        if run.len() > 1 {
            runs.push(run);
        }
        let mut drawn = Vec::new();
        for run in runs {
            drawn.extend(line(chart, &run, look, width, px)?);
        }
        return Ok(drawn);
    }
    let pixels: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
    if pts.len() < 2 {
        return Ok(Vec::new());
    }
    let style = canvas::stroke(look.colour, px.stroke(width));
    if look.dash == style::Dash::Solid {
        chart.draw_series(std::iter::once(PathElement::new(pts.to_vec(), style))).map_err(err)?;
        return Ok(pixels);
    }
    let area = chart.plotting_area();
    let (bx, by) = area.get_base_pixel();
    let strip = area.strip_coord_spec();
    for piece in canvas::dashed(&pixels, look.dash, px) {
        let local: Vec<(i32, i32)> = piece.iter().map(|(x, y)| (x - bx, y - by)).collect();
        strip.draw(&PathElement::new(local, style)).map_err(err)?;
    }
    Ok(pixels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_are_cut_at_the_box() {
        let (xs, ys) = ((0.0, 10.0), (0.0, 10.0));
        assert_eq!(cut((1.0, 1.0), (2.0, 2.0), xs, ys), Some(((1.0, 1.0), (2.0, 2.0))));
        assert_eq!(cut((5.0, 5.0), (15.0, 5.0), xs, ys), Some(((5.0, 5.0), (10.0, 5.0))));
        assert_eq!(cut((-5.0, 5.0), (15.0, 5.0), xs, ys), Some(((0.0, 5.0), (10.0, 5.0))));
        assert_eq!(cut((11.0, 0.0), (12.0, 5.0), xs, ys), None);
        // Along an edge: on the chart, kept.
        assert_eq!(cut((10.0, 1.0), (10.0, 2.0), xs, ys), Some(((10.0, 1.0), (10.0, 2.0))));
    }

    #[test]
    fn ticks_have_no_negative_zero_and_no_trailing_zeros() {
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-1e-12), "0");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(10.0), "10");
        assert_eq!(tick(0.12345), "0.1235");
    }
}
