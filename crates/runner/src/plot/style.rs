//! The one style table of every figure: a planner's colour, marker and line dash come
//! from its name, never from its place in a list, so that `vo` is the same wine red in
//! every figure of every run. Ordered settings (r, D_safe, growth) take a sequential
//! scale instead, so that a larger value reads darker.
//!
//! The colours are Paul Tol's and Okabe and Ito's colour-blind-safe sets; the markers
//! and dashes keep planners apart in grey print.

use plotters::style::RGBColor;

/// A marker's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shape {
    /// A disc.
    Circle,
    /// A square.
    Square,
    /// A triangle pointing up.
    TriangleUp,
    /// A triangle pointing down.
    TriangleDown,
    /// A diamond.
    Diamond,
    /// A five-pointed star.
    Star,
    /// A plus sign.
    Plus,
    /// A pentagon.
    Pentagon,
}

/// A line's dash pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dash {
    /// Unbroken.
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dots.
    Dotted,
}

/// How one planner (or one setting) is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Look {
    /// Line and marker colour.
    pub colour: RGBColor,
    /// Marker shape.
    pub shape: Shape,
    /// Whether the marker is filled (hollow for a variant of a base planner).
    pub filled: bool,
    /// The line's dash.
    pub dash: Dash,
}

const BLACK: RGBColor = RGBColor(0, 0, 0);
const GREY: RGBColor = RGBColor(119, 119, 119);
const BLUE: RGBColor = RGBColor(0, 114, 178);
const SKY: RGBColor = RGBColor(86, 180, 233);
const VERMILION: RGBColor = RGBColor(213, 94, 0);
const GREEN: RGBColor = RGBColor(0, 158, 115);
const PURPLE: RGBColor = RGBColor(204, 121, 167);
const ORANGE: RGBColor = RGBColor(230, 159, 0);
const WINE: RGBColor = RGBColor(136, 34, 85);
const OLIVE: RGBColor = RGBColor(153, 153, 51);
const INDIGO: RGBColor = RGBColor(51, 34, 136);
const TEAL: RGBColor = RGBColor(68, 170, 153);
const CYAN: RGBColor = RGBColor(17, 119, 51);

/// Every planner name the committed experiments use, with its look: (name, colour,
/// shape, filled, dash). A name's variants (", fan", ", clearance 0.1") share its base's
/// colour and differ in fill and dash.
const TABLE: [(&str, RGBColor, Shape, bool, Dash); 19] = [
    ("known-map", BLACK, Shape::Square, true, Dash::Solid),
    ("known", BLACK, Shape::Square, true, Dash::Solid),
    ("known-grid", GREY, Shape::Square, false, Dash::Dashed),
    ("online", BLUE, Shape::Circle, true, Dash::Solid),
    ("online+", SKY, Shape::Diamond, true, Dash::Solid),
    ("bug", VERMILION, Shape::TriangleUp, true, Dash::Solid),
    ("grid", GREEN, Shape::Square, true, Dash::Solid),
    ("safe", PURPLE, Shape::Star, true, Dash::Solid),
    ("safe, fan", PURPLE, Shape::Star, false, Dash::Dashed),
    ("predictive", ORANGE, Shape::TriangleDown, true, Dash::Solid),
    ("predictive, fan", ORANGE, Shape::TriangleDown, false, Dash::Dashed),
    ("predictive, fan, no rates", ORANGE, Shape::TriangleDown, false, Dash::Dotted),
    ("vo", WINE, Shape::Diamond, true, Dash::Solid),
    ("vo, fan", WINE, Shape::Diamond, false, Dash::Dashed),
    ("direct", OLIVE, Shape::Plus, true, Dash::Solid),
    ("dynamic", INDIGO, Shape::Circle, true, Dash::Solid),
    ("dynamic, least squares", TEAL, Shape::Diamond, true, Dash::Solid),
    ("dynamic, shape known", CYAN, Shape::Square, true, Dash::Solid),
    ("dynamic, clearance 0.1", INDIGO, Shape::Circle, false, Dash::Dashed),
];

/// Colours for names the table does not hold (a user's own planner), chosen by a hash
/// of the name so that the same name has the same look in every figure.
const SPARE: [RGBColor; 8] = [
    RGBColor(238, 102, 119),
    RGBColor(34, 136, 51),
    RGBColor(102, 204, 238),
    RGBColor(170, 51, 119),
    RGBColor(204, 187, 68),
    RGBColor(68, 119, 170),
    RGBColor(187, 187, 187),
    RGBColor(153, 68, 85),
];

const SHAPES: [Shape; 8] = [
    Shape::Circle,
    Shape::Square,
    Shape::TriangleUp,
    Shape::TriangleDown,
    Shape::Diamond,
    Shape::Star,
    Shape::Plus,
    Shape::Pentagon,
];

/// FNV-1a of a name: a hash that is the same on every machine and build.
fn fnv(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// A planner's look, from its name alone.
pub fn planner(name: &str) -> Look {
    if let Some(&(_, colour, shape, filled, dash)) = TABLE.iter().find(|e| e.0 == name) {
        return Look { colour, shape, filled, dash };
    }
    // A variant of a known base ("dynamic, shape known, clearance 0.1"): the base's
    // colour and shape, hollow and dashed.
    if let Some((base, _)) = name.rsplit_once(", ")
        && TABLE.iter().any(|e| e.0 == base)
    {
        let b = planner(base);
        return Look { filled: false, dash: Dash::Dashed, ..b };
    }
    let h = fnv(name);
    Look {
        colour: SPARE[(h % SPARE.len() as u64) as usize],
        shape: SHAPES[((h >> 8) % SHAPES.len() as u64) as usize],
        filled: (h >> 16).is_multiple_of(2),
        dash: Dash::Solid,
    }
}

/// The `i`th of `n` ordered values on a sequential scale (viridis, light to dark, its
/// yellow end left out: too pale on white), with a marker of its own.
pub fn ordered(i: usize, n: usize) -> Look {
    // Viridis at 0.85 .. 0: from green through teal and blue to dark purple.
    const STOPS: [(f64, f64, f64); 6] = [
        (68.0, 1.0, 84.0),
        (65.0, 68.0, 135.0),
        (42.0, 120.0, 142.0),
        (34.0, 168.0, 132.0),
        (122.0, 209.0, 81.0),
        (189.0, 223.0, 38.0),
    ];
    let t = if n <= 1 { 0.3 } else { 0.8 * (1.0 - i as f64 / (n - 1) as f64) };
    let at = t * (STOPS.len() - 1) as f64;
    let k = (at.floor() as usize).min(STOPS.len() - 2);
    let f = at - k as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    Look {
        colour: RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2)),
        shape: SHAPES[i % SHAPES.len()],
        filled: true,
        dash: Dash::Solid,
    }
}

/// The `k`th dash for a second series key under a planner's colour.
pub fn dash(k: usize) -> Dash {
    [Dash::Solid, Dash::Dashed, Dash::Dotted][k % 3]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_table_name_has_a_look_of_its_own() {
        for (i, a) in TABLE.iter().enumerate() {
            for b in &TABLE[i + 1..] {
                let (la, lb) = (planner(a.0), planner(b.0));
                // "known" and "known-map" are the same reference under two names.
                if a.0.starts_with("known") && b.0.starts_with("known") && a.1 == b.1 {
                    continue;
                }
                assert_ne!(la, lb, "{} and {} look alike", a.0, b.0);
            }
        }
    }

    #[test]
    fn a_name_has_one_look_whatever_else_is_drawn() {
        assert_eq!(planner("vo"), planner("vo"));
        assert_eq!(planner("my planner"), planner("my planner"));
        let v = planner("dynamic, shape known, clearance 0.1");
        assert_eq!(v.colour, planner("dynamic, shape known").colour);
        assert!(!v.filled);
    }

    #[test]
    fn the_ordered_scale_darkens_with_the_value() {
        let lum = |c: RGBColor| 0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2);
        let n = 6;
        for i in 1..n {
            assert!(lum(ordered(i, n).colour) < lum(ordered(i - 1, n).colour), "step {i}");
        }
    }
}
