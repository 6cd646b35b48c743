//! Occupancy images (PNG or PGM) and the ROS `map_server` YAML that describes one.
//!
//! A pixel's occupancy is `(255 - v) / 255` for its grey value `v` (`v / 255` when
//! negated), as `map_server` reads it: above the occupied threshold it is blocked,
//! below the free threshold free, and in between unknown, which is blocked here too
//! (the vehicle is never sent through space the map does not know to be free).

use std::path::{Path, PathBuf};

use super::grid::Grid;
use super::movingai::LineError;

/// How to read an image's pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Occupancy above which a pixel is blocked (`occupied_thresh`, 0.65 in ROS).
    pub occupied: f64,
    /// Occupancy below which a pixel is free (`free_thresh`, 0.196 in ROS).
    pub free: f64,
    /// White is occupied (`negate: 1`).
    pub negate: bool,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds { occupied: 0.65, free: 0.196, negate: false }
    }
}

/// Reads an image into a grid (row 0 at the top, as images are stored).
///
/// # Errors
/// The image library's message for a file that cannot be read or decoded.
pub fn read_image(file: &Path, t: Thresholds) -> Result<Grid, String> {
    let image = image::open(file).map_err(|e| format!("cannot read the image: {e}"))?;
    let grey = image.to_luma8();
    let (width, height) = (grey.width() as usize, grey.height() as usize);
    if width == 0 || height == 0 {
        return Err("the image has no pixels".into());
    }
    let blocked = grey
        .pixels()
        .map(|p| {
            let v = f64::from(p.0[0]) / 255.0;
            let occupancy = if t.negate { v } else { 1.0 - v };
            // Occupied or unknown: only a pixel known to be free is free.
            occupancy >= t.free
        })
        .collect();
    Ok(Grid { width, height, blocked })
}

/// What a `map_server` YAML gives.
#[derive(Debug, Clone, PartialEq)]
pub struct MapYaml {
    /// The image, relative to the YAML's folder.
    pub image: PathBuf,
    /// Metres per pixel.
    pub resolution: f64,
    /// The lower-left pixel's corner in the world, metres.
    pub origin: [f64; 2],
    /// Thresholds and negation.
    pub thresholds: Thresholds,
}

/// Reads a `map_server` YAML: `key: value` lines (`image`, `resolution`, `origin`
/// `[x, y, yaw]` with yaw 0, `negate`, `occupied_thresh`, `free_thresh`, `mode:
/// trinary`); `#` starts a comment.
///
/// # Errors
/// The line of an unknown or repeated key, a value that is not of its kind, a rotated
/// origin, a mode other than trinary; line 0 for a missing key.
pub fn parse_yaml(text: &str) -> Result<MapYaml, LineError> {
    let (mut image, mut resolution, mut origin) = (None, None, None);
    let mut t = Thresholds::default();
    let mut seen: Vec<&str> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let n = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let (key, value) = line.split_once(':').ok_or((n, format!("expected `key: value`, found {line:?}")))?;
        let (key, value) = (key.trim(), value.trim().trim_matches(['"', '\'']));
        if seen.contains(&key) {
            return Err((n, format!("`{key}` is given twice")));
        }
        let number = |what: &str| -> Result<f64, LineError> {
            value
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or((n, format!("`{what}` must be a number, found {value:?}")))
        };
        match key {
            "image" if !value.is_empty() => image = Some(PathBuf::from(value)),
            "resolution" => {
                let r = number("resolution")?;
                if r <= 0.0 {
                    return Err((n, format!("`resolution` must be positive, found {r}")));
                }
                resolution = Some(r);
            }
            "origin" => origin = Some(parse_origin(n, value)?),
            "negate" => {
                t.negate = match value {
                    "0" | "false" => false,
                    "1" | "true" => true,
                    _ => return Err((n, format!("`negate` must be 0 or 1, found {value:?}"))),
                }
            }
            "occupied_thresh" => t.occupied = number("occupied_thresh")?,
            "free_thresh" => t.free = number("free_thresh")?,
            "mode" if value == "trinary" => {}
            "mode" => return Err((n, format!("mode {value:?} is not supported (only trinary)"))),
            other => {
                return Err((
                    n,
                    format!(
                        "unknown key `{other}` (a map_server YAML has image, resolution, origin, negate, occupied_thresh, free_thresh, mode)"
                    ),
                ));
            }
        }
        seen.push(key);
    }
    if !(0.0..=1.0).contains(&t.free) || !(0.0..=1.0).contains(&t.occupied) || t.free > t.occupied {
        return Err((
            0,
            format!("thresholds must satisfy 0 <= free_thresh ({}) <= occupied_thresh ({}) <= 1", t.free, t.occupied),
        ));
    }
    let missing = |k: &str| (0, format!("no `{k}` key"));
    Ok(MapYaml {
        image: image.ok_or_else(|| missing("image"))?,
        resolution: resolution.ok_or_else(|| missing("resolution"))?,
        origin: origin.ok_or_else(|| missing("origin"))?,
        thresholds: t,
    })
}

/// `[x, y, yaw]` with yaw 0, as `[x, y]`.
fn parse_origin(n: usize, value: &str) -> Result<[f64; 2], LineError> {
    let inner = value
        .strip_prefix('[')
        .and_then(|v| v.strip_suffix(']'))
        .ok_or((n, format!("`origin` must be `[x, y, yaw]`, found {value:?}")))?;
    let parts: Vec<f64> = inner
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| (n, format!("`origin` must be three numbers, found {value:?}")))?;
    if parts.len() != 3 || parts.iter().any(|p| !p.is_finite()) {
        return Err((n, format!("`origin` must be three finite numbers `[x, y, yaw]`, found {value:?}")));
    }
    if parts[2] != 0.0 {
        return Err((n, format!("a rotated map (origin yaw {}) is not supported: rotate the image instead", parts[2])));
    }
    Ok([parts[0], parts[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_map_server_yaml() {
        let y = parse_yaml("image: room.pgm\nresolution: 0.05  # m\norigin: [-1.5, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
        assert_eq!(y.image, PathBuf::from("room.pgm"));
        assert_eq!((y.resolution, y.origin), (0.05, [-1.5, 2.0]));
        for (text, line, message) in [
            ("image: a.png\nresolution: 0\norigin: [0, 0, 0]\n", 2, "positive"),
            ("image: a.png\nresolution: 1\norigin: [0, 0, 0.5]\n", 3, "rotated"),
            ("image: a.png\nresolution: 1\norigin: [0, 0]\n", 3, "three"),
            ("image: a.png\nresolution: 1\nscale: 2\n", 3, "unknown key"),
            ("image: a.png\norigin: [0, 0, 0]\n", 0, "resolution"),
        ] {
            let (n, m) = parse_yaml(text).unwrap_err();
            assert_eq!(n, line, "{text:?}: {m}");
            assert!(m.contains(message), "{text:?}: {m}");
        }
    }
}
