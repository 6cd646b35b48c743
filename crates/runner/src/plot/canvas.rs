//! What every figure shares: an anti-aliased PNG canvas (drawn at twice the size and
//! averaged down), one pixel scale for fonts and strokes, a title wrapped to the width,
//! a legend laid out in its own band below the data (so that it can cover none of
//! it), and markers and dashed lines in a [`Look`].

use std::path::Path as FsPath;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::err;
use super::style::{Dash, Look, Shape};

/// Figures are drawn at this many device pixels per output pixel and averaged down:
/// four samples a pixel smooth every line and curve.
pub const SUPERSAMPLE: u32 = 2;

/// Output (logical) pixels to device pixels.
#[derive(Debug, Clone, Copy)]
pub struct Px(pub f64);

impl Px {
    /// `v` logical pixels in device pixels.
    pub fn n(self, v: f64) -> i32 {
        (v * self.0).round() as i32
    }

    /// A stroke of `v` logical pixels (at least one device pixel).
    pub fn stroke(self, v: f64) -> u32 {
        ((v * self.0).round() as u32).max(1)
    }

    /// The sans-serif font at `size` logical pixels.
    pub fn font(self, size: f64) -> FontDesc<'static> {
        ("sans-serif", size * self.0).into_font()
    }
}

/// Font sizes in logical pixels, chosen to be read on a 700-pixel-wide display of a
/// figure about 1,000 pixels wide (the README's two-column width).
pub const TITLE: f64 = 23.0;
/// Tick labels.
pub const TICKS: f64 = 19.0;
/// Axis titles.
pub const AXIS: f64 = 21.0;
/// Legend text.
pub const LEGEND: f64 = 19.0;
/// Small notes beside data (counts, times).
pub const NOTE: f64 = 16.0;

/// A drawing area of the bitmap backend.
pub type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

/// Draws a `width` x `height` (logical pixels) PNG into `file`: `draw` gets the root
/// area at [`SUPERSAMPLE`] times that size; the result is averaged down and written
/// atomically.
///
/// # Errors
/// A drawing, encoding or file error.
pub fn png<T>(
    file: &FsPath,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Area<'_>, Px) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    super::register_font();
    let s = SUPERSAMPLE;
    let (w, h) = (width * s, height * s);
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    let out = {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let out = draw(&root, Px(f64::from(s)))?;
        root.present().map_err(err)?;
        out
    };
    let small = downsample(&buffer, width, height, s);
    let mut bytes = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut bytes),
        &small,
        width,
        height,
        image::ColorType::Rgb8,
    )
    .map_err(err)?;
    crate::output::write(file, &bytes)?;
    Ok(out)
}

/// The mean of each `s` x `s` block of an RGB buffer `width * s` wide.
pub fn downsample(buffer: &[u8], width: u32, height: u32, s: u32) -> Vec<u8> {
    let (w, s) = (width as usize, s as usize);
    let mut out = vec![0u8; w * height as usize * 3];
    let row = w * s * 3;
    let n = (s * s) as u32;
    for y in 0..height as usize {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..s {
                    for dx in 0..s {
                        sum += u32::from(buffer[(y * s + dy) * row + (x * s + dx) * 3 + c]);
                    }
                }
                out[(y * w + x) * 3 + c] = ((sum + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// A rectangle in device pixels: left, top, right, bottom.
pub type Rect = [i32; 4];

/// Whether two rectangles share any pixel.
pub fn overlaps(a: Rect, b: Rect) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Where a figure put its parts, in device pixels: for the tests that no legend
/// covers data and that the data stay inside the frame.
#[derive(Debug, Clone, Default)]
pub struct Geometry {
    /// Each plotting area (a figure of small multiples has several).
    pub plots: Vec<Rect>,
    /// The legend band (empty for a figure without one).
    pub legend: Option<Rect>,
    /// Every drawn data mark: points, bar ends, path samples.
    pub marks: Vec<(i32, i32)>,
    /// Each legend entry's label and colour, in order.
    pub entries: Vec<(String, RGBColor)>,
}

/// How a legend entry's sample is drawn.
#[derive(Debug, Clone, Copy)]
pub enum Sample {
    /// A line with its marker.
    Series(Look),
    /// A line only (a flown path).
    Line(Look, f64),
    /// A filled box.
    Fill(RGBColor),
    /// A dashed circle's arc (estimates).
    Dashed(RGBColor),
    /// A cross (a collision).
    Cross(RGBColor),
    /// A dot (detections, stamps).
    Dot(RGBColor),
    /// No sample: a note.
    Text,
}

impl Sample {
    fn colour(self) -> RGBColor {
        match self {
            Sample::Series(l) | Sample::Line(l, _) => l.colour,
            Sample::Fill(c) | Sample::Dashed(c) | Sample::Cross(c) | Sample::Dot(c) => c,
            Sample::Text => BLACK,
        }
    }
}

/// One legend row.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Its text.
    pub label: String,
    /// Its sample.
    pub sample: Sample,
}

impl Entry {
    /// An entry.
    pub fn new(label: impl Into<String>, sample: Sample) -> Entry {
        Entry { label: label.into(), sample }
    }
}

/// Width of a legend sample, logical pixels.
const SAMPLE_W: f64 = 36.0;
/// Height of a legend row, logical pixels.
const ROW_H: f64 = 27.0;

/// The text's width on `area` in device pixels (an estimate from the font's advances).
fn text_width(area: &Area<'_>, text: &str, font: &FontDesc<'_>) -> i32 {
    area.estimate_text_size(text, &TextStyle::from(font.clone())).map_or(text.len() as i32 * 10, |(w, _)| w as i32)
}

/// `text` broken at spaces into lines no wider than `width` device pixels.
pub fn wrap(area: &Area<'_>, text: &str, font: &FontDesc<'_>, width: i32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if text_width(area, &format!("{line} {word}"), font) <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// The title's height in logical pixels when wrapped to the area's width.
pub fn title_height(area: &Area<'_>, title: &str, px: Px) -> f64 {
    let width = area.dim_in_pixel().0 as i32 - px.n(40.0);
    wrap(area, title, &px.font(TITLE), width).len() as f64 * (TITLE * 1.3) + 14.0
}

/// The title's and legend's heights in logical pixels for a figure `width` logical
/// pixels wide drawn at `px` (measured on a one-row probe: they depend on the width
/// only).
pub fn measure(title: &str, legend: &[Entry], width: u32, px: Px) -> (f64, f64) {
    super::register_font();
    let w = (f64::from(width) * px.0).round() as u32;
    let mut buf = vec![0u8; (w * 3) as usize];
    let area = BitMapBackend::with_buffer(&mut buf, (w, 1)).into_drawing_area();
    (title_height(&area, title, px), legend_height(&area, legend, px))
}

/// Draws the title, wrapped and centred, at the top of `area`.
///
/// # Errors
/// A drawing error.
pub fn draw_title(area: &Area<'_>, title: &str, px: Px) -> anyhow::Result<()> {
    let font = px.font(TITLE);
    let width = area.dim_in_pixel().0 as i32;
    for (i, line) in wrap(area, title, &font, width - px.n(40.0)).iter().enumerate() {
        let w = text_width(area, line, &font);
        let y = px.n(10.0 + i as f64 * TITLE * 1.3);
        area.draw(&Text::new(line.clone(), ((width - w) / 2, y), font.clone())).map_err(err)?;
    }
    Ok(())
}

/// The legend's layout in an area `width` device pixels wide: the most columns (filled
/// top to bottom) whose widths, each its widest entry's, fit; and the rows. Notes
/// (entries without a sample) follow, a line each, across the whole width.
fn legend_grid(area: &Area<'_>, entries: &[&Entry], px: Px, width: i32) -> (Vec<i32>, usize) {
    let font = px.font(LEGEND);
    let widths: Vec<i32> = entries.iter().map(|e| text_width(area, &e.label, &font) + px.n(SAMPLE_W + 30.0)).collect();
    let room = width - px.n(20.0);
    for columns in (1..=entries.len().max(1)).rev() {
        let rows = entries.len().div_ceil(columns);
        let column: Vec<i32> = widths.chunks(rows.max(1)).map(|c| c.iter().copied().max().unwrap_or(0)).collect();
        if columns == 1 || column.iter().sum::<i32>() <= room {
            return (column, rows);
        }
    }
    (vec![0], 0)
}

/// The entries with a sample, and the notes.
fn split(entries: &[Entry]) -> (Vec<&Entry>, Vec<&Entry>) {
    entries.iter().partition(|e| !matches!(e.sample, Sample::Text))
}

/// The height in logical pixels of the legend band for `entries` in `area`'s width.
pub fn legend_height(area: &Area<'_>, entries: &[Entry], px: Px) -> f64 {
    if entries.is_empty() {
        return 0.0;
    }
    let (grid, notes) = split(entries);
    let (_, rows) = legend_grid(area, &grid, px, area.dim_in_pixel().0 as i32);
    (rows + notes.len()) as f64 * ROW_H + 16.0
}

/// Draws `entries` in columns filling `area` (the band below the data), centred, the
/// notes below them, and returns the band's rectangle in device pixels.
///
/// # Errors
/// A drawing error.
pub fn draw_legend(area: &Area<'_>, entries: &[Entry], px: Px) -> anyhow::Result<Option<Rect>> {
    if entries.is_empty() {
        return Ok(None);
    }
    let (w, _) = area.dim_in_pixel();
    let (grid, notes) = split(entries);
    let (columns, rows) = legend_grid(area, &grid, px, w as i32);
    let used: i32 = columns.iter().sum();
    // Centred; notes alone start at a margin.
    let left = if grid.is_empty() { px.n(20.0) } else { ((w as i32 - used) / 2).max(0) };
    let font = px.font(LEGEND);
    for (i, e) in grid.iter().enumerate() {
        let (c, r) = (i / rows.max(1), i % rows.max(1));
        let x = left + columns[..c].iter().sum::<i32>();
        let y = px.n(8.0 + (r as f64 + 0.5) * ROW_H);
        draw_sample(area, e.sample, (x, y), px)?;
        let at = (x + px.n(SAMPLE_W + 8.0), y - px.n(LEGEND * 0.55));
        area.draw(&Text::new(e.label.clone(), at, font.clone())).map_err(err)?;
    }
    for (k, e) in notes.iter().enumerate() {
        let y = px.n(8.0 + (rows + k) as f64 * ROW_H + 0.5 * ROW_H - LEGEND * 0.55);
        area.draw(&Text::new(e.label.clone(), (left, y), font.clone())).map_err(err)?;
    }
    let (x0, y0) = area.get_base_pixel();
    let h = px.n((rows + notes.len()) as f64 * ROW_H + 16.0);
    Ok(Some([x0, y0, x0 + w as i32, y0 + h]))
}

/// The entries' labels and colours, for [`Geometry::entries`].
pub fn entry_colours(entries: &[Entry]) -> Vec<(String, RGBColor)> {
    entries.iter().map(|e| (e.label.clone(), e.sample.colour())).collect()
}

fn draw_sample(area: &Area<'_>, sample: Sample, (x, y): (i32, i32), px: Px) -> anyhow::Result<()> {
    let w = px.n(SAMPLE_W);
    let line = |look: Look, width: f64| -> anyhow::Result<()> {
        for piece in dashed(&[(x, y), (x + w, y)], look.dash, px) {
            area.draw(&PathElement::new(piece, stroke(look.colour, px.stroke(width)))).map_err(err)?;
        }
        Ok(())
    };
    match sample {
        Sample::Series(look) => {
            line(look, 2.0)?;
            draw_marker(area, (x + w / 2, y), look, px.n(6.0), px)?;
        }
        Sample::Line(look, width) => line(look, width)?,
        Sample::Fill(c) => {
            let h = px.n(8.0);
            area.draw(&Rectangle::new([(x, y - h), (x + w, y + h)], c.filled())).map_err(err)?;
        }
        Sample::Dashed(c) => {
            let look = Look { colour: c, shape: Shape::Circle, filled: false, dash: Dash::Dashed };
            line(look, 2.0)?;
        }
        Sample::Cross(c) => {
            let d = px.n(7.0);
            let s = stroke(c, px.stroke(3.0));
            let m = x + w / 2;
            area.draw(&PathElement::new(vec![(m - d, y - d), (m + d, y + d)], s)).map_err(err)?;
            area.draw(&PathElement::new(vec![(m - d, y + d), (m + d, y - d)], s)).map_err(err)?;
        }
        Sample::Dot(c) => {
            area.draw(&plotters::element::Circle::new((x + w / 2, y), px.n(4.0), c.filled())).map_err(err)?;
        }
        Sample::Text => {}
    }
    Ok(())
}

/// `colour` at opacity `a` over white.
pub fn pale(colour: RGBColor, a: f64) -> RGBColor {
    let m = |c: u8| (f64::from(c) * a + 255.0 * (1.0 - a)).round() as u8;
    RGBColor(m(colour.0), m(colour.1), m(colour.2))
}

/// A solid stroke.
pub fn stroke(colour: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: width }
}

/// The pieces of a polyline in device pixels under a dash pattern.
pub fn dashed(points: &[(i32, i32)], dash: Dash, px: Px) -> Vec<Vec<(i32, i32)>> {
    let (on, off) = match dash {
        Dash::Solid => return vec![points.to_vec()],
        Dash::Dashed => (px.0 * 11.0, px.0 * 6.0),
        Dash::Dotted => (px.0 * 3.0, px.0 * 4.0),
    };
    let mut pieces = Vec::new();
    let mut current: Vec<(i32, i32)> = Vec::new();
    // Distance into the current on-off period.
    let mut phase = 0.0f64;
    let f = |p: (i32, i32)| (f64::from(p.0), f64::from(p.1));
    for pair in points.windows(2) {
        let (a, b) = (f(pair[0]), f(pair[1]));
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut s = 0.0;
        while s < len {
            let in_on = phase < on;
            let left = if in_on { on - phase } else { on + off - phase };
            let step = left.min(len - s);
            let at =
                |t: f64| ((a.0 + (b.0 - a.0) * t / len).round() as i32, (a.1 + (b.1 - a.1) * t / len).round() as i32);
            if in_on {
                if current.is_empty() {
                    current.push(at(s));
                }
                current.push(at(s + step));
            }
            s += step;
            phase += step;
            if phase >= on + off - 1e-9 {
                phase = 0.0;
            }
            if phase >= on - 1e-9 && !current.is_empty() && in_on {
                pieces.push(std::mem::take(&mut current));
            }
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

/// The marker's outline: offsets in device pixels from its centre (a disc: `None`).
fn outline(shape: Shape, r: i32) -> Option<Vec<(i32, i32)>> {
    let rf = f64::from(r);
    let poly = |n: usize, start: f64, radii: &[f64]| -> Vec<(i32, i32)> {
        (0..n)
            .map(|k| {
                let a = start + std::f64::consts::TAU * k as f64 / n as f64;
                let q = radii[k % radii.len()] * rf;
                ((q * a.cos()).round() as i32, (-q * a.sin()).round() as i32)
            })
            .collect()
    };
    let half = std::f64::consts::FRAC_PI_2;
    Some(match shape {
        Shape::Circle => return None,
        Shape::Square => poly(4, std::f64::consts::FRAC_PI_4, &[1.15]),
        Shape::TriangleUp => poly(3, half, &[1.3]),
        Shape::TriangleDown => poly(3, -half, &[1.3]),
        Shape::Diamond => poly(4, half, &[1.3]),
        Shape::Star => poly(10, half, &[1.45, 0.6]),
        Shape::Pentagon => poly(5, half, &[1.15]),
        Shape::Plus => {
            let (a, b) = (r / 3 + 1, r + r / 3);
            vec![
                (-a, -b),
                (a, -b),
                (a, -a),
                (b, -a),
                (b, a),
                (a, a),
                (a, b),
                (-a, b),
                (-a, a),
                (-b, a),
                (-b, -a),
                (-a, -a),
            ]
        }
    })
}

/// Draws a marker of `look` with radius `r` device pixels at `at`, on any area (a
/// chart's plotting area in data coordinates, or the root in pixels).
///
/// # Errors
/// A drawing error.
pub fn draw_marker<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    at: CT::From,
    look: Look,
    r: i32,
    px: Px,
) -> anyhow::Result<()>
where
    CT::From: Clone,
    DB::ErrorType: 'static,
{
    let fill = if look.filled { look.colour.filled() } else { WHITE.filled() };
    let edge = stroke(look.colour, px.stroke(1.6));
    match outline(look.shape, r) {
        None => {
            area.draw(&(EmptyElement::at(at.clone()) + plotters::element::Circle::new((0, 0), r, fill)))
                .map_err(err)?;
            area.draw(&(EmptyElement::at(at) + plotters::element::Circle::new((0, 0), r, edge))).map_err(err)?;
        }
        Some(mut pts) => {
            area.draw(&(EmptyElement::at(at.clone()) + Polygon::new(pts.clone(), fill))).map_err(err)?;
            pts.push(pts[0]);
            area.draw(&(EmptyElement::at(at) + PathElement::new(pts, edge))).map_err(err)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_averages_each_block() {
        // 2 x 1 output from a 4 x 2 buffer: a black and a white block.
        let mut b = vec![255u8; 4 * 2 * 3];
        for y in 0..2 {
            for x in 0..2 {
                for c in 0..3 {
                    b[(y * 4 + x) * 3 + c] = 0;
                }
            }
        }
        b[0] = 100; // one sample of the first block lighter
        let out = downsample(&b, 2, 1, 2);
        assert_eq!(out, vec![25, 0, 0, 255, 255, 255]);
    }

    #[test]
    fn dashes_cover_about_their_share_of_a_line() {
        let px = Px(2.0);
        let pieces = dashed(&[(0, 0), (340, 0)], Dash::Dashed, px);
        let on: i32 = pieces.iter().map(|p| p.last().unwrap().0 - p[0].0).sum();
        // 22 on, 12 off: 340 holds ten periods, 220 on.
        assert!((on - 220).abs() <= 4, "{on}");
        assert_eq!(dashed(&[(0, 0), (5, 5)], Dash::Solid, px).len(), 1);
    }

    #[test]
    fn rectangles_overlap_only_when_they_share_pixels() {
        assert!(overlaps([0, 0, 10, 10], [5, 5, 15, 15]));
        assert!(!overlaps([0, 0, 10, 10], [10, 0, 20, 10]));
    }
}
