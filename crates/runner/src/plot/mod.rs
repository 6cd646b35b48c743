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

/// A polyline in data coordinates in `look`'s colour and dash, `width` logical pixels
/// wide (dashes are laid out in pixels, so they look the same at every scale).
fn line(
    chart: &mut Chart<'_, '_>,
    pts: &[(f64, f64)],
    look: style::Look,
    width: f64,
    px: canvas::Px,
) -> anyhow::Result<()> {
    // Plotters pins points outside the axes to the frame, which would draw a false
    // stroke along it (a zoomed figure): each run of points inside is drawn alone.
    let (xs, ys) = (chart.x_range(), chart.y_range());
    let inside = |p: &(f64, f64)| xs.contains(&p.0) && ys.contains(&p.1);
    if !pts.iter().all(inside) {
        for run in pts.split(|p| !inside(p)) {
            line(chart, run, look, width, px)?;
        }
        return Ok(());
    }
    if pts.len() < 2 {
        return Ok(());
    }
    let style = canvas::stroke(look.colour, px.stroke(width));
    if look.dash == style::Dash::Solid {
        chart.draw_series(std::iter::once(PathElement::new(pts.to_vec(), style))).map_err(err)?;
        return Ok(());
    }
    let pixels: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
    let area = chart.plotting_area();
    let (bx, by) = area.get_base_pixel();
    let strip = area.strip_coord_spec();
    for piece in canvas::dashed(&pixels, look.dash, px) {
        let local: Vec<(i32, i32)> = piece.iter().map(|(x, y)| (x - bx, y - by)).collect();
        strip.draw(&PathElement::new(local, style)).map_err(err)?;
    }
    Ok(())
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
}
