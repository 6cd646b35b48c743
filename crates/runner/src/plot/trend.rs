//! Figures of numbers: a metric against a swept setting (a point per measured value,
//! its interval as a bar, its basis printed where it is small), the distribution of
//! each planner's length ratio over all its episodes (ECDF), and each planner's
//! outcomes stacked against a setting.

use std::path::Path as FsPath;

use plotters::prelude::*;

use super::canvas::{self, Area, Entry, Geometry, Px, Sample, stroke};
use super::style::Look;
use super::{Chart, err, line, tick};

/// A point drawn on fewer episodes than this is hollow, has no bar and prints its
/// count: its mean says little.
pub const MIN_BASIS: u64 = 5;

/// One measured value of a series.
#[derive(Debug, Clone, Copy)]
pub struct Point {
    /// The setting.
    pub x: f64,
    /// The value (NaN: nothing to draw, e.g. a mean over no successful episode).
    pub value: f64,
    /// The interval's low end (NaN: none).
    pub lo: f64,
    /// The interval's high end.
    pub hi: f64,
    /// How many episodes the value is over.
    pub n: u64,
}

/// One series of a trend plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// How it is drawn.
    pub look: Look,
    /// Its points, sorted by x.
    pub points: Vec<Point>,
}

/// A number figure's texts and the range its quantity can take.
#[derive(Debug, Clone)]
pub struct TrendDrawing {
    /// Title.
    pub title: String,
    /// The x axis label (with unit).
    pub x_label: String,
    /// The y axis label (with unit).
    pub y_label: String,
    /// What the values and bars are (over which episodes, which interval): a line
    /// of the legend.
    pub note: String,
    /// The smallest and largest values the quantity can take (a rate: 0 and 1; a
    /// count or a length: 0 and none): intervals are clipped to them and the axis
    /// pads past them.
    pub y_bounds: (Option<f64>, Option<f64>),
    /// The values are log10 of the quantity: the axis is labelled with the quantity
    /// (1, 10, 100), for spans of orders of magnitude (planner time).
    pub y_log: bool,
    /// Print a point's count under it where it is well below its series' most (off
    /// for counts that are not episodes, such as plans).
    pub point_counts: bool,
}

/// Logical width of a number figure.
const WIDTH: u32 = 1000;
/// Logical height of its plotting panel (axes included).
const PANEL: f64 = 540.0;

/// The chart of a number figure in `area`.
fn chart<'a, 'b>(
    area: &Area<'b>,
    (x, y): ((f64, f64), (f64, f64)),
    (x_label, y_label, y_log): (&str, &str, bool),
    px: Px,
) -> anyhow::Result<Chart<'a, 'b>>
where
    'b: 'a,
{
    let mut chart = ChartBuilder::on(area)
        .margin_left(px.n(12.0))
        .margin_right(px.n(28.0))
        .margin_top(px.n(8.0))
        .x_label_area_size(px.n(62.0))
        .y_label_area_size(px.n(86.0))
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| if y_log { significant(10f64.powf(*v)) } else { tick(*v) })
        .label_style(px.font(canvas::TICKS))
        .axis_desc_style(px.font(canvas::AXIS))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(WHITE)
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// A positive number to two significant digits, without trailing zeros.
fn significant(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return tick(v);
    }
    let digits = (1 - v.log10().floor() as i32).max(0) as usize;
    let text = format!("{v:.digits$}");
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_string() } else { text }
}

/// The figure's frame: title on top, the panel, the legend below. `body` draws the
/// panel and returns the marks it drew.
fn framed(
    file: &FsPath,
    title: &str,
    entries: &[Entry],
    panel: f64,
    body: impl FnOnce(&Area<'_>, Px) -> anyhow::Result<(canvas::Rect, Vec<(i32, i32)>)>,
) -> anyhow::Result<Geometry> {
    let probe = canvas::measure(title, entries, WIDTH, Px(f64::from(canvas::SUPERSAMPLE)));
    let height = (probe.0 + panel + probe.1 + 6.0).ceil() as u32;
    canvas::png(file, (WIDTH, height), |root, px| {
        let (top, rest) = root.split_vertically(px.n(probe.0));
        canvas::draw_title(&top, title, px)?;
        let (area, below) = rest.split_vertically(px.n(panel));
        let (plot, marks) = body(&area, px)?;
        let legend = canvas::draw_legend(&below, entries, px)?;
        Ok(Geometry { plots: vec![plot], legend, marks, entries: canvas::entry_colours(entries) })
    })
}

/// The plotting area's rectangle in device pixels.
fn plot_rect(chart: &Chart<'_, '_>) -> canvas::Rect {
    let (x, y) = chart.plotting_area().get_pixel_range();
    [x.start, y.start, x.end, y.end]
}

/// The x range of values with a margin: at least 5% of the largest |x| either side, so
/// that a single value still has room.
fn x_range(x0: f64, x1: f64) -> (f64, f64) {
    let pad = ((x1 - x0) * 0.07).max(0.05 * if x1 != 0.0 { x1.abs() } else { 0.5 });
    (x0 - pad, x1 + pad)
}

/// The y range: the data with a margin, padded past the quantity's bounds when the data
/// reach them (a marker at 0 or 1 stays whole inside the frame), never further.
fn y_range(y0: f64, y1: f64, (low, high): (Option<f64>, Option<f64>)) -> (f64, f64) {
    if let (Some(l), Some(h)) = (low, high) {
        // A rate: the whole range, so that figures compare at a glance.
        let pad = (h - l) * 0.05;
        return (l - pad, h + pad);
    }
    let span = (y1 - y0).max(1e-3 * y1.abs().max(1.0));
    let pad = span * 0.1;
    let mut lo = y0 - pad;
    if let Some(l) = low
        && y0 >= l
    {
        // The data never go below the bound: pad a little past it, no further.
        lo = lo.max(l - span * 0.03);
    }
    (lo, y1 + pad)
}

/// Where consecutive measured settings are too far apart to join by a line: further
/// than 1.75 times the median spacing of all the figure's settings (a setting in
/// between was not run).
fn gap_limit(xs: &[f64]) -> f64 {
    let mut gaps: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).filter(|g| *g > 0.0).collect();
    if gaps.len() < 2 {
        return f64::INFINITY;
    }
    gaps.sort_by(f64::total_cmp);
    1.75 * gaps[gaps.len() / 2]
}

/// Draws a metric against a setting into `file` (PNG): each series' points joined
/// where settings are adjacent, intervals as bars (clipped to the quantity's bounds),
/// points on fewer than [`MIN_BASIS`] episodes hollow with their count; series
/// sharing x values offset slightly so that their bars stay apart.
///
/// # Errors
/// A drawing or file error.
pub fn trend(file: &FsPath, drawing: &TrendDrawing, series: &[Series]) -> anyhow::Result<Geometry> {
    let clip = |v: f64| {
        let v = drawing.y_bounds.0.map_or(v, |l| v.max(l));
        drawing.y_bounds.1.map_or(v, |h| v.min(h))
    };
    let drawn = |p: &&Point| p.value.is_finite() && p.n > 0;
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let mut xs: Vec<f64> = Vec::new();
    for p in series.iter().flat_map(|s| s.points.iter()) {
        if p.x.is_finite() {
            xs.push(p.x);
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
        }
    }
    for p in series.iter().flat_map(|s| s.points.iter()).filter(drawn) {
        let (lo, hi) = if p.lo.is_finite() && p.n >= MIN_BASIS { (clip(p.lo), clip(p.hi)) } else { (p.value, p.value) };
        y0 = y0.min(lo.min(p.value));
        y1 = y1.max(hi.max(p.value));
    }
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    if !y0.is_finite() {
        (y0, y1) = (0.0, 1.0);
    }
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let limit = gap_limit(&xs);
    let (xa, xb) = x_range(x0, x1);
    let (ya, yb) = y_range(y0, y1, drawing.y_bounds);
    let mut entries: Vec<Entry> = Vec::new();
    let mut small = false;
    let bases: Vec<(u64, u64)> = series
        .iter()
        .map(|s| {
            let ns = s.points.iter().filter(drawn).map(|p| p.n);
            (ns.clone().min().unwrap_or(0), ns.max().unwrap_or(0))
        })
        .collect();
    // One count for every point of every series: said once.
    let common = bases.first().filter(|b| b.0 == b.1 && bases.iter().all(|c| c == *b)).map(|b| b.0);
    for (s, &(lo, hi)) in series.iter().zip(&bases) {
        small |= lo < MIN_BASIS && hi > 0;
        let basis = if hi == 0 {
            " (nothing to draw)".to_string()
        } else if common.is_some() || !drawing.point_counts {
            String::new()
        } else if lo == hi {
            format!(" (n = {lo} a point)")
        } else {
            format!(" (n = {lo}-{hi} a point)")
        };
        entries.push(Entry::new(format!("{}{basis}", s.label), Sample::Series(s.look)));
    }
    let every =
        common.filter(|_| drawing.point_counts).map_or(String::new(), |n| format!("; every point: n = {n} episodes"));
    if !drawing.note.is_empty() || !every.is_empty() {
        entries.push(Entry::new(format!("{}{every}", drawing.note), Sample::Text));
    }
    if small {
        entries.push(Entry::new(format!("hollow, no bar: fewer than {MIN_BASIS} episodes (n printed)"), Sample::Text));
    }
    // Offsets: 1.2% of the x range between neighbouring series.
    let step = (xb - xa) * 0.012;
    let count = series.len();
    let offset = move |i: usize| if count > 1 { (i as f64 - (count - 1) as f64 / 2.0) * step } else { 0.0 };
    framed(file, &drawing.title, &entries, PANEL, |panel, px| {
        let mut chart = chart(panel, ((xa, xb), (ya, yb)), (&drawing.x_label, &drawing.y_label, drawing.y_log), px)?;
        let mut marks = Vec::new();
        let cap = (xb - xa) * 0.006;
        for (i, s) in series.iter().enumerate() {
            let shift = offset(i);
            let pts: Vec<&Point> = s.points.iter().filter(drawn).collect();
            let most = pts.iter().map(|p| p.n).max().unwrap_or(0);
            // Lines between adjacent measured settings only; dotted into a point on
            // too few episodes to trust.
            let mut run: Vec<(f64, f64)> = Vec::new();
            for pair in s.points.windows(2) {
                let (p, q) = (&pair[0], &pair[1]);
                let joined = drawn(&p) && drawn(&q) && q.x - p.x <= limit;
                let weak = p.n < MIN_BASIS || q.n < MIN_BASIS;
                if joined && !weak {
                    if run.is_empty() {
                        run.push((p.x + shift, p.value));
                    }
                    run.push((q.x + shift, q.value));
                    continue;
                }
                line(&mut chart, &run, s.look, 2.2, px)?;
                run.clear();
                if joined {
                    let dotted = Look { dash: super::style::Dash::Dotted, ..s.look };
                    line(&mut chart, &[(p.x + shift, p.value), (q.x + shift, q.value)], dotted, 1.6, px)?;
                }
            }
            line(&mut chart, &run, s.look, 2.2, px)?;
            for p in &pts {
                let x = p.x + shift;
                let bar = stroke(s.look.colour, px.stroke(1.8));
                if p.n >= MIN_BASIS && p.lo.is_finite() && p.hi.is_finite() {
                    let (lo, hi) = (clip(p.lo), clip(p.hi));
                    chart
                        .draw_series([
                            PathElement::new(vec![(x, lo), (x, hi)], bar),
                            PathElement::new(vec![(x - cap, lo), (x + cap, lo)], bar),
                            PathElement::new(vec![(x - cap, hi), (x + cap, hi)], bar),
                        ])
                        .map_err(err)?;
                    marks.push(chart.backend_coord(&(x, lo)));
                    marks.push(chart.backend_coord(&(x, hi)));
                }
                let look = if p.n < MIN_BASIS { Look { filled: false, ..s.look } } else { s.look };
                canvas::draw_marker(chart.plotting_area(), (x, p.value), look, px.n(6.0), px)?;
                marks.push(chart.backend_coord(&(x, p.value)));
                // A point on clearly fewer episodes than the series' most prints its
                // count, under its bar (under the point when it has none).
                if drawing.point_counts && (p.n < MIN_BASIS || (p.n as f64) < 0.9 * most as f64) {
                    let low = if p.n >= MIN_BASIS && p.lo.is_finite() { clip(p.lo) } else { p.value };
                    note(&chart, (x, low), &format!("n={}", p.n), s.look.colour, true, px)?;
                }
            }
            // Settings measured but with nothing to draw (no successful episode):
            // said at the bottom of the frame, not left blank.
            if !pts.is_empty() {
                for p in s.points.iter().filter(|p| p.n == 0) {
                    note(&chart, (p.x + shift, ya), "n=0", s.look.colour, false, px)?;
                }
            }
        }
        Ok((plot_rect(&chart), marks))
    })
}

/// A small note in `colour` under a data point (`under`), or just right of and above it.
fn note(
    chart: &Chart<'_, '_>,
    at: (f64, f64),
    text: &str,
    colour: RGBColor,
    under: bool,
    px: Px,
) -> anyhow::Result<()> {
    let font = px.font(canvas::NOTE).color(&colour);
    let p = chart.backend_coord(&at);
    let area = chart.plotting_area();
    let (bx, by) = area.get_base_pixel();
    let width = area.estimate_text_size(text, &font).map_or(0, |(w, _)| w as i32);
    let (right, bottom) = area.dim_in_pixel();
    // Centred under the point, or right of it and above; kept inside the frame.
    let x = if under { p.0 - bx - width / 2 } else { p.0 - bx + px.n(7.0) };
    let x = x.clamp(0, (right as i32 - width).max(0));
    let y = if under { p.1 - by + px.n(6.0) } else { p.1 - by - px.n(canvas::NOTE + 4.0) };
    let y = y.clamp(0, (bottom as i32 - px.n(canvas::NOTE * 1.3)).max(0));
    let at = (x, y);
    area.strip_coord_spec().draw(&Text::new(text.to_string(), at, font)).map_err(err)
}

/// One planner's length ratios for an ECDF: its successful episodes' ratios (sorted)
/// out of all its episodes.
#[derive(Debug, Clone)]
pub struct Distribution {
    /// Legend label.
    pub label: String,
    /// How it is drawn.
    pub look: Look,
    /// The successful episodes' values, sorted.
    pub values: Vec<f64>,
    /// All its episodes: the curve ends at `values.len() / episodes`, the failures a
    /// plateau to the right edge.
    pub episodes: u64,
}

/// The largest ratio an ECDF's axis runs to; larger values are counted in the legend.
pub const ECDF_CAP: f64 = 4.0;

/// Draws each distribution's ECDF over all its episodes into `file` (PNG): y is the
/// fraction of episodes that succeeded with a value at or below x, so a curve stops
/// rising at the planner's success rate. The axis runs to the largest value (at most
/// [`ECDF_CAP`]). Distributions with no successful episode are named in a note, not
/// drawn as flat lines.
///
/// # Errors
/// A drawing or file error.
pub fn ecdf(file: &FsPath, drawing: &TrendDrawing, series: &[Distribution]) -> anyhow::Result<Geometry> {
    ecdf_on(file, drawing, series, EcdfAxis { start: 1.0, cap: ECDF_CAP, counted: "succeed" })
}

/// An ECDF's axis: it starts at or below `start` and runs to the largest value, at
/// most `cap`; `counted` names what the values are of ("succeed": successful
/// episodes out of all; empty: every episode has a value).
#[derive(Debug, Clone, Copy)]
pub struct EcdfAxis {
    /// Where the axis starts at the latest.
    pub start: f64,
    /// Where it ends at the furthest.
    pub cap: f64,
    /// The legend's verb for the values' episodes.
    pub counted: &'static str,
}

/// [`ecdf`] on an axis of the caller's: the distributions of any per-episode value
/// (the smallest clearance, from 0).
///
/// # Errors
/// A drawing or file error.
pub fn ecdf_on(
    file: &FsPath,
    drawing: &TrendDrawing,
    series: &[Distribution],
    axis: EcdfAxis,
) -> anyhow::Result<Geometry> {
    let cap = axis.cap;
    let drawn: Vec<&Distribution> = series.iter().filter(|d| !d.values.is_empty() && d.episodes > 0).collect();
    let none: Vec<&str> = series.iter().filter(|d| d.values.is_empty()).map(|d| d.label.as_str()).collect();
    let lowest = drawn.iter().filter_map(|d| d.values.first()).copied().fold(axis.start, f64::min);
    let highest = drawn.iter().filter_map(|d| d.values.last()).copied().fold(axis.start, f64::max);
    let x0 = lowest - 0.02 * (highest.min(cap) - lowest).max(0.1);
    let x_max = highest.min(cap) + 0.03 * (highest.min(cap) - x0);
    let mut entries: Vec<Entry> = drawn
        .iter()
        .map(|d| {
            let beyond = d.values.iter().filter(|v| **v > cap).count();
            let more = if beyond > 0 { format!(", {beyond} beyond {cap}") } else { String::new() };
            let text = if axis.counted.is_empty() {
                format!("{} ({} episodes{more})", d.label, d.values.len())
            } else {
                format!("{}: {} of {} {}{more}", d.label, d.values.len(), d.episodes, axis.counted)
            };
            Entry::new(text, Sample::Line(d.look, 2.4))
        })
        .collect();
    if !none.is_empty() {
        let what = if axis.counted.is_empty() { "no episode" } else { "no successful episode" };
        entries.push(Entry::new(format!("{what}: {}", none.join("; ")), Sample::Text));
    }
    framed(file, &drawing.title, &entries, PANEL, |panel, px| {
        let mut chart = chart(panel, ((x0, x_max), (-0.03, 1.03)), (&drawing.x_label, &drawing.y_label, false), px)?;
        let mut marks = Vec::new();
        for d in &drawn {
            let n = d.episodes as f64;
            // A staircase: up by 1/n at each value.
            let mut pts = vec![(x0, 0.0)];
            for (k, v) in d.values.iter().enumerate() {
                let v = v.min(x_max);
                pts.push((v, k as f64 / n));
                pts.push((v, (k + 1) as f64 / n));
            }
            pts.push((x_max, d.values.len() as f64 / n));
            marks.extend(line(&mut chart, &pts, d.look, 2.4, px)?);
        }
        Ok((plot_rect(&chart), marks))
    })
}

/// One planner's outcome counts at one setting.
#[derive(Debug, Clone, Copy)]
pub struct Outcomes {
    /// The setting.
    pub x: f64,
    /// Successes, collisions, timeouts.
    pub counts: [u64; 3],
}

/// Draws, for each planner, its outcome fractions stacked (success, collision,
/// timeout) at each setting: small multiples side by side, one per planner, sharing
/// the y axis, into `file` (PNG).
///
/// # Errors
/// A drawing or file error.
pub fn outcomes(
    file: &FsPath,
    drawing: &TrendDrawing,
    planners: &[(String, Vec<Outcomes>)],
) -> anyhow::Result<Geometry> {
    const COLOURS: [RGBColor; 3] = [RGBColor(0, 158, 115), RGBColor(213, 94, 0), RGBColor(120, 120, 120)];
    let entries = vec![
        Entry::new("success", Sample::Fill(COLOURS[0])),
        Entry::new("collision", Sample::Fill(COLOURS[1])),
        Entry::new("timeout", Sample::Fill(COLOURS[2])),
    ];
    let settings: Vec<f64> = {
        let mut xs: Vec<f64> = planners.iter().flat_map(|(_, o)| o.iter().map(|o| o.x)).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        xs
    };
    framed(file, &drawing.title, &entries, PANEL, |panel, px| {
        let columns = planners.len().clamp(1, 4);
        let rows = planners.len().div_ceil(columns).max(1);
        let cells = panel.split_evenly((rows, columns));
        let mut plots = Vec::new();
        let mut marks = Vec::new();
        for (cell, (name, outcomes)) in cells.iter().zip(planners) {
            let k = settings.len().max(1) as f64;
            let (head, body) = cell.split_vertically(px.n(26.0));
            let n: Vec<u64> = outcomes.iter().map(|o| o.counts.iter().sum()).collect();
            let (lo, hi) = (n.iter().min().copied().unwrap_or(0), n.iter().max().copied().unwrap_or(0));
            let basis = if lo == hi { format!("n = {lo} a bar") } else { format!("n = {lo}-{hi} a bar") };
            let text = format!("{name} ({basis})");
            head.draw(&Text::new(text, (px.n(64.0), px.n(4.0)), px.font(canvas::NOTE + 1.0))).map_err(err)?;
            let mut chart = ChartBuilder::on(&body)
                .margin_right(px.n(10.0))
                .x_label_area_size(px.n(44.0))
                .y_label_area_size(px.n(60.0))
                .build_cartesian_2d(-0.5..k - 0.5, 0.0..1.0)
                .map_err(err)?;
            let labels: Vec<String> = settings.iter().map(|x| tick(*x)).collect();
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(settings.len())
                .y_labels(5)
                .x_label_formatter(&|v| {
                    let i = v.round();
                    if (v - i).abs() < 1e-6 && i >= 0.0 {
                        labels.get(i as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .y_label_formatter(&|v| tick(*v))
                .label_style(px.font(canvas::NOTE))
                .x_desc(&drawing.x_label)
                .axis_desc_style(px.font(canvas::NOTE))
                .bold_line_style(RGBColor(225, 225, 225))
                .light_line_style(WHITE)
                .draw()
                .map_err(err)?;
            for o in outcomes {
                let Some(i) = settings.iter().position(|x| x.to_bits() == o.x.to_bits()) else { continue };
                let total = o.counts.iter().sum::<u64>().max(1) as f64;
                let mut base = 0.0;
                let i = i as f64;
                for (c, &count) in o.counts.iter().enumerate() {
                    let top = base + count as f64 / total;
                    if count > 0 {
                        chart
                            .draw_series(std::iter::once(Rectangle::new(
                                [(i - 0.35, base), (i + 0.35, top)],
                                COLOURS[c].filled(),
                            )))
                            .map_err(err)?;
                    }
                    base = top;
                }
                marks.push(chart.backend_coord(&(i, 1.0)));
                marks.push(chart.backend_coord(&(i, 0.0)));
            }
            plots.push(plot_rect(&chart));
        }
        let first = plots.first().copied().unwrap_or_default();
        let union = plots.iter().fold(first, |a, b| [a[0].min(b[0]), a[1].min(b[1]), a[2].max(b[2]), a[3].max(b[3])]);
        Ok((union, marks))
    })
}

/// One panel of a heat map: a planner a row, a setting a column, each cell its
/// (successes, episodes).
#[derive(Debug, Clone)]
pub struct Heat {
    /// The panel's heading.
    pub title: String,
    /// The settings, left to right.
    pub columns: Vec<f64>,
    /// Each planner's cells, top to bottom.
    pub rows: Vec<(String, Vec<HeatCell>)>,
}

/// A heat map cell: (successes, episodes), `None` where the setting was not run.
pub type HeatCell = Option<(u64, u64)>;

/// A success rate's colour: pale for 0, dark blue for 1 (ColorBrewer's Blues).
fn rate_colour(rate: f64) -> RGBColor {
    let (a, b) = ((247.0, 251.0, 255.0), (8.0, 48.0, 107.0));
    let t = rate.clamp(0.0, 1.0);
    let mix = |x: f64, y: f64| (x + (y - x) * t).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Draws success rates as heat maps into `file` (PNG): a panel per encounter (or any
/// grouping), a row per planner, a column per setting, each cell shaded by its rate
/// and printing it; a cell not run is left blank.
///
/// # Errors
/// A drawing or file error.
pub fn heatmap(file: &FsPath, drawing: &TrendDrawing, panels: &[Heat]) -> anyhow::Result<Geometry> {
    let mut entries: Vec<Entry> =
        [0.0, 0.25, 0.5, 0.75, 1.0].iter().map(|r| Entry::new(format!("{r}"), Sample::Fill(rate_colour(*r)))).collect();
    let counts: Vec<u64> =
        panels.iter().flat_map(|p| p.rows.iter().flat_map(|r| r.1.iter().flatten().map(|c| c.1))).collect();
    let (lo, hi) = (counts.iter().min().copied().unwrap_or(0), counts.iter().max().copied().unwrap_or(0));
    let basis = if lo == hi { format!("n = {lo} episodes a cell") } else { format!("n = {lo}-{hi} episodes a cell") };
    entries.push(Entry::new(format!("{}; {basis}", drawing.note), Sample::Text));
    // A row of cells 30 pixels high, a heading and an axis per panel.
    let heights: Vec<f64> = panels
        .iter()
        .enumerate()
        .map(|(i, h)| h.rows.len() as f64 * 30.0 + 26.0 + if i + 1 == panels.len() { 56.0 } else { 30.0 })
        .collect();
    framed(file, &drawing.title, &entries, heights.iter().sum(), |panel, px| {
        let mut parts = Vec::new();
        let mut rest = panel.clone();
        for h in &heights {
            let (a, b) = rest.split_vertically(px.n(*h));
            parts.push(a);
            rest = b;
        }
        let mut plots = Vec::new();
        let mut marks = Vec::new();
        for (area, heat) in parts.iter().zip(panels) {
            let (head, body) = area.split_vertically(px.n(26.0));
            head.draw(&Text::new(heat.title.clone(), (px.n(230.0), px.n(4.0)), px.font(canvas::LEGEND)))
                .map_err(err)?;
            let (k, rows) = (heat.columns.len().max(1) as f64, heat.rows.len().max(1) as f64);
            let mut chart = ChartBuilder::on(&body)
                .margin_right(px.n(10.0))
                .x_label_area_size(px.n(if std::ptr::eq(heat, panels.last().unwrap_or(heat)) { 56.0 } else { 26.0 }))
                .y_label_area_size(px.n(220.0))
                .build_cartesian_2d(-0.5..k - 0.5, -0.5..rows - 0.5)
                .map_err(err)?;
            let columns: Vec<String> = heat.columns.iter().map(|x| tick(*x)).collect();
            let names: Vec<String> = heat.rows.iter().map(|r| r.0.clone()).collect();
            let last = std::ptr::eq(heat, panels.last().unwrap_or(heat));
            let label = |labels: &[String], v: f64| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 {
                    labels.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            };
            let x_text = |v: &f64| label(&columns, *v);
            // Top to bottom: row 0 at the top.
            let y_text = |v: &f64| label(&names, rows - 1.0 - *v);
            let mut mesh = chart.configure_mesh();
            mesh.disable_mesh()
                .x_labels(heat.columns.len())
                .y_labels(heat.rows.len())
                .x_label_formatter(&x_text)
                .y_label_formatter(&y_text)
                .label_style(px.font(canvas::NOTE + 1.0));
            if last {
                mesh.x_desc(&drawing.x_label).axis_desc_style(px.font(canvas::AXIS));
            }
            mesh.draw().map_err(err)?;
            for (r, (_, cells)) in heat.rows.iter().enumerate() {
                let y = rows - 1.0 - r as f64;
                for (c, cell) in cells.iter().enumerate() {
                    let Some((successes, count)) = *cell else { continue };
                    let rate = if count == 0 { f64::NAN } else { successes as f64 / count as f64 };
                    let x = c as f64;
                    let fill = if rate.is_finite() { rate_colour(rate) } else { WHITE };
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.48, y - 0.45), (x + 0.48, y + 0.45)],
                            fill.filled(),
                        )))
                        .map_err(err)?;
                    let ink = if rate > 0.55 { WHITE } else { BLACK };
                    let text = if rate.is_finite() { format!("{rate:.2}") } else { "-".into() };
                    let at = chart.backend_coord(&(x, y));
                    let font = px.font(canvas::NOTE).color(&ink);
                    let (bx, by) = chart.plotting_area().get_base_pixel();
                    let w = chart.plotting_area().estimate_text_size(&text, &font).map_or(0, |(w, _)| w as i32);
                    chart
                        .plotting_area()
                        .strip_coord_spec()
                        .draw(&Text::new(text, (at.0 - bx - w / 2, at.1 - by - px.n(canvas::NOTE * 0.5)), font))
                        .map_err(err)?;
                    marks.push(at);
                }
            }
            plots.push(plot_rect(&chart));
        }
        let first = plots.first().copied().unwrap_or_default();
        let union = plots.iter().fold(first, |a, b| [a[0].min(b[0]), a[1].min(b[1]), a[2].max(b[2]), a[3].max(b[3])]);
        Ok((union, marks))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rate_axis_pads_past_both_ends() {
        let (lo, hi) = y_range(0.0, 1.0, (Some(0.0), Some(1.0)));
        assert!(lo < 0.0 && hi > 1.0);
    }

    #[test]
    fn a_count_axis_pads_only_a_little_below_zero() {
        let (lo, hi) = y_range(0.0, 10.0, (Some(0.0), None));
        assert!((-0.31..0.0).contains(&lo), "{lo}");
        assert!(hi > 10.0);
        let (lo, _) = y_range(4.0, 10.0, (Some(0.0), None));
        assert!(lo > 3.0);
    }

    #[test]
    fn no_interval_leaves_its_quantitys_range() {
        // A count whose mean +- CI reaches -3.5 (growth_dense_replans.png did): the bar
        // stops at 0, and nothing is drawn below the pixel of 0.
        let dir = tempfile::tempdir().unwrap();
        let look = super::super::style::planner("online");
        let points = vec![
            Point { x: 1.0, value: 1.0, lo: -3.5, hi: 5.5, n: 50 },
            Point { x: 2.0, value: 2.0, lo: 1.0, hi: 3.0, n: 50 },
        ];
        let series = [Series { label: "online".into(), look, points }];
        let drawing = TrendDrawing {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "replans".into(),
            note: String::new(),
            y_bounds: (Some(0.0), None),
            y_log: false,
            point_counts: true,
        };
        let g = trend(&dir.path().join("t.png"), &drawing, &series).unwrap();
        let [_, top, _, bottom] = g.plots[0];
        let (lo, hi) = y_range(0.0, 5.5, (Some(0.0), None));
        let zero = f64::from(top) + (hi - 0.0) / (hi - lo) * f64::from(bottom - 1 - top);
        for &(_, y) in &g.marks {
            assert!(f64::from(y) <= zero + 1.5, "a mark at y = {y} px, below 0 at {zero:.1} px");
        }
        // The clipped bar's end is at 0.
        assert!(g.marks.iter().any(|&(_, y)| (f64::from(y) - zero).abs() <= 1.5));
    }

    #[test]
    fn a_setting_left_out_breaks_the_line() {
        // The overtaking sweep: 0, 0.5, 1, 1.5, then 3 m/s.
        let limit = gap_limit(&[0.0, 0.5, 1.0, 1.5, 3.0]);
        assert!((0.5..1.5).contains(&limit));
        // A geometric grid (field counts) stays joined.
        let limit = gap_limit(&[16.0, 32.0, 64.0]);
        assert!(32.0 <= limit);
    }
}
