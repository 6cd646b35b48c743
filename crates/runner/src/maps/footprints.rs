//! Building footprints from GeoJSON: `Polygon` and `MultiPolygon` features in a
//! projected, metric frame. A polygon without holes is one obstacle; a polygon with
//! holes is cut into vertical slabs at its vertices, each slab's inside into
//! trapezoids, which together cover it exactly (the holes stay free).

use geojson::{GeoJson, GeometryValue, Position};
use geometry::DVec2;
use sensor::{Obstacle, Polygon};

/// A problem with one feature (0-based, in file order) or with the file (`None`).
pub type FeatureError = (Option<usize>, String);

/// The obstacles of every polygon of every feature, shifted by `origin`.
///
/// # Errors
/// Malformed JSON (with its line), geographic coordinates (longitude and latitude),
/// a feature that is not a polygon, a ring with fewer than four positions or not
/// closed, a self-intersecting ring, a hole outside its polygon or crossing it.
pub fn read(text: &str, origin: DVec2) -> Result<Vec<Obstacle>, FeatureError> {
    let json: serde_json::Value =
        serde_json::from_str(text).map_err(|e| (None, format!("line {} column {}: {e}", e.line(), e.column())))?;
    if let Some(name) = json.pointer("/crs/properties/name").and_then(|n| n.as_str())
        && (name.contains("CRS84") || name.contains("4326"))
    {
        return Err((None, geographic(&format!("its crs is {name}"))));
    }
    let geojson: GeoJson = serde_json::from_value(json).map_err(|e| (None, format!("not GeoJSON: {e}")))?;
    let features = match geojson {
        GeoJson::FeatureCollection(c) => c.features,
        GeoJson::Feature(f) => vec![f],
        GeoJson::Geometry(g) => vec![geojson::Feature::from(g)],
    };
    let mut polygons: Vec<(usize, Vec<Vec<DVec2>>)> = Vec::new();
    for (i, f) in features.iter().enumerate() {
        let geometry = f.geometry.as_ref().ok_or((Some(i), "has no geometry".to_string()))?;
        match &geometry.value {
            GeometryValue::Polygon { coordinates } => polygons.push((i, rings(i, coordinates)?)),
            GeometryValue::MultiPolygon { coordinates } => {
                for p in coordinates {
                    polygons.push((i, rings(i, p)?));
                }
            }
            other => {
                return Err((
                    Some(i),
                    format!("is a {}: only Polygon and MultiPolygon features are obstacles", other.type_name()),
                ));
            }
        }
    }
    if polygons.is_empty() {
        return Err((None, "has no polygon features".into()));
    }
    let all = polygons.iter().flat_map(|(_, rings)| rings.iter().flatten());
    let (lo, hi) = all.fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    let extent = hi - lo;
    if lo.x >= -180.0 && hi.x <= 180.0 && lo.y >= -90.0 && hi.y <= 90.0 && extent.x < 1.0 && extent.y < 1.0 {
        return Err((
            None,
            geographic(&format!(
                "all its coordinates lie within {extent:.3?} of each other inside [-180, 180] x [-90, 90]"
            )),
        ));
    }
    let mut obstacles = Vec::new();
    for (i, rings) in polygons {
        let shifted: Vec<Vec<DVec2>> = rings.iter().map(|r| r.iter().map(|p| *p + origin).collect()).collect();
        obstacles.extend(polygon_obstacles(&shifted).map_err(|m| (Some(i), m))?);
    }
    Ok(obstacles)
}

fn geographic(why: &str) -> String {
    format!(
        "looks like longitude and latitude in degrees ({why}): project it to a metric frame first (UTM or a \
         local tangent plane, e.g. `ogr2ogr -t_srs EPSG:32633 out.geojson in.geojson`) and place it with `origin`"
    )
}

/// A polygon's rings as points, each ring's closing position dropped.
fn rings(feature: usize, coordinates: &[Vec<Position>]) -> Result<Vec<Vec<DVec2>>, FeatureError> {
    if coordinates.is_empty() {
        return Err((Some(feature), "has a polygon without rings".into()));
    }
    coordinates
        .iter()
        .enumerate()
        .map(|(k, ring)| {
            let what = if k == 0 { "its outer ring".to_string() } else { format!("hole {k}") };
            if ring.len() < 4 {
                return Err((
                    Some(feature),
                    format!(
                        "{what} has {} positions; a ring needs at least 4, the last equal to the first",
                        ring.len()
                    ),
                ));
            }
            let points: Vec<DVec2> = ring.iter().map(|p| DVec2::new(p[0], p[1])).collect();
            if points.first() != points.last() {
                return Err((Some(feature), format!("{what} is not closed: its last position differs from its first")));
            }
            Ok(points[..points.len() - 1].to_vec())
        })
        .collect()
}

/// One polygon with its holes as obstacles.
fn polygon_obstacles(rings: &[Vec<DVec2>]) -> Result<Vec<Obstacle>, String> {
    let outer = Polygon::new(rings[0].clone()).map_err(|e| format!("its outer ring: {e}"))?;
    if rings.len() == 1 {
        return Obstacle::polygon(rings[0].clone()).map(|o| vec![o]).map_err(|e| e.to_string());
    }
    let mut holes: Vec<(&[DVec2], Polygon)> = Vec::new();
    for (k, ring) in rings.iter().enumerate().skip(1) {
        let hole = Polygon::new(ring.clone()).map_err(|e| format!("hole {k}: {e}"))?;
        if !ring.iter().all(|p| outer.contains(*p)) || crosses(&rings[0], ring) {
            return Err(format!("hole {k} is not inside its polygon's outer ring"));
        }
        for (j, (other, other_polygon)) in holes.iter().enumerate() {
            let nested = ring.iter().any(|p| other_polygon.contains(*p)) || other.iter().any(|p| hole.contains(*p));
            if crosses(ring, other) || nested {
                return Err(format!("hole {k} overlaps hole {}", j + 1));
            }
        }
        holes.push((ring, hole));
    }
    trapezoids(rings).into_iter().map(|q| Obstacle::convex_polygon(q).map_err(|e| e.to_string())).collect()
}

/// Whether an edge of ring `a` properly crosses an edge of ring `b`.
fn crosses(a: &[DVec2], b: &[DVec2]) -> bool {
    let edges = |r: &[DVec2]| (0..r.len()).map(|i| (r[i], r[(i + 1) % r.len()])).collect::<Vec<_>>();
    let orient = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    edges(a).iter().any(|&(p, q)| {
        edges(b).iter().any(|&(r, s)| {
            let (d1, d2) = (orient(p, q, r), orient(p, q, s));
            let (d3, d4) = (orient(r, s, p), orient(r, s, q));
            d1 * d2 < 0.0 && d3 * d4 < 0.0
        })
    })
}

/// The inside of the rings (even-odd) cut into convex pieces: between consecutive
/// vertex abscissae, the edges crossing the slab sorted by height and paired. Exact
/// comparisons on purpose: an edge evaluated at a vertex's abscissa gives that vertex,
/// so neighbouring pieces share their corners bit for bit.
#[allow(clippy::float_cmp)]
fn trapezoids(rings: &[Vec<DVec2>]) -> Vec<Vec<DVec2>> {
    // Each non-vertical edge, left end first.
    let mut edges: Vec<(DVec2, DVec2)> = Vec::new();
    for r in rings {
        for i in 0..r.len() {
            let (p, q) = (r[i], r[(i + 1) % r.len()]);
            if p.x != q.x {
                edges.push(if p.x < q.x { (p, q) } else { (q, p) });
            }
        }
    }
    let y_at = |(p, q): (DVec2, DVec2), x: f64| {
        if x == p.x {
            p.y
        } else if x == q.x {
            q.y
        } else {
            p.y + (x - p.x) * (q.y - p.y) / (q.x - p.x)
        }
    };
    let mut xs: Vec<f64> = rings.iter().flatten().map(|p| p.x).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mut pieces = Vec::new();
    for w in xs.windows(2) {
        let (a, b) = (w[0], w[1]);
        let mid = 0.5 * (a + b);
        let mut crossing: Vec<(DVec2, DVec2)> = edges.iter().copied().filter(|(p, q)| p.x <= a && q.x >= b).collect();
        crossing.sort_by(|e, f| y_at(*e, mid).total_cmp(&y_at(*f, mid)));
        for pair in crossing.chunks_exact(2) {
            let (lower, upper) = (pair[0], pair[1]);
            let mut quad = vec![
                DVec2::new(a, y_at(lower, a)),
                DVec2::new(b, y_at(lower, b)),
                DVec2::new(b, y_at(upper, b)),
                DVec2::new(a, y_at(upper, a)),
            ];
            quad.dedup();
            if quad.first() == quad.last() && quad.len() > 1 {
                quad.pop();
            }
            // A sliver too thin to be a polygon (slab narrower than the vertex
            // tolerance) is left out.
            if quad.len() >= 3 && Polygon::new(quad.clone()).is_ok() {
                pieces.push(quad);
            }
        }
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(c: DVec2, h: f64) -> Vec<DVec2> {
        vec![c + DVec2::new(-h, -h), c + DVec2::new(h, -h), c + DVec2::new(h, h), c + DVec2::new(-h, h)]
    }

    #[test]
    fn a_courtyard_stays_free_and_the_walls_are_covered() {
        let rings = [square(DVec2::ZERO, 10.0), square(DVec2::new(1.0, 2.0), 3.0)];
        let pieces = polygon_obstacles(&rings).unwrap();
        let inside = |p: DVec2| pieces.iter().filter(|o| o.contains(p)).count();
        // Sample a grid off the piece boundaries: inside the walls exactly once.
        for i in 0..40 {
            for j in 0..40 {
                let p = DVec2::new(-11.0 + 0.55 * f64::from(i) + 0.013, -11.0 + 0.55 * f64::from(j) + 0.007);
                let wall =
                    p.x.abs() < 10.0 && p.y.abs() < 10.0 && !((p.x - 1.0).abs() < 3.0 && (p.y - 2.0).abs() < 3.0);
                assert_eq!(inside(p) >= 1, wall, "{p}");
            }
        }
        let area: f64 = pieces
            .iter()
            .map(|o| match o.footprint() {
                sensor::Footprint::Polygon(p) => {
                    let v = p.vertices();
                    (0..v.len()).map(|i| v[i].perp_dot(v[(i + 1) % v.len()])).sum::<f64>() / 2.0
                }
                sensor::Footprint::Circle(_) => unreachable!(),
            })
            .sum();
        assert!((area - (400.0 - 36.0)).abs() < 1e-9, "{area}");
    }

    #[test]
    fn bad_polygons_are_refused() {
        let bow_tie = vec![DVec2::new(0.0, 0.0), DVec2::new(10.0, 10.0), DVec2::new(10.0, 0.0), DVec2::new(0.0, 6.0)];
        assert!(polygon_obstacles(&[bow_tie]).unwrap_err().contains("not simple"));
        let outside = [square(DVec2::ZERO, 5.0), square(DVec2::new(20.0, 0.0), 1.0)];
        assert!(polygon_obstacles(&outside).unwrap_err().contains("not inside"));
    }
}
