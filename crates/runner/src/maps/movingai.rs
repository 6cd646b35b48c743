//! The MovingAI grid benchmark formats (Sturtevant, "Benchmarks for Grid-Based
//! Pathfinding", 2012): the `.map` octile grid and the `.scen` scenario list.

use super::grid::Grid;

/// A problem with one line of a file: the line (1-based) and what is wrong.
pub type LineError = (usize, String);

/// Reads a `.map`: `type octile`, `height H`, `width W`, `map`, then `H` rows of `W`
/// characters; `.`, `G` and `S` are passable, `@`, `O`, `T` and `W` blocked.
///
/// # Errors
/// The line of a missing or malformed header, a short or long row, an unknown
/// character (with its column), a row count that does not match `height`.
pub fn parse_map(text: &str) -> Result<Grid, LineError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let mut header = |key: &str| -> Result<(usize, String), LineError> {
        let (n, line) = lines.next().ok_or((0, format!("ends before the `{key}` line (truncated?)")))?;
        let mut words = line.split_whitespace();
        if words.next() != Some(key) {
            return Err((n, format!("expected `{key}{}`, found {line:?}", if key == "map" { "" } else { " ..." })));
        }
        Ok((n, words.collect::<Vec<_>>().join(" ")))
    };
    let (n, kind) = header("type")?;
    if kind != "octile" {
        return Err((n, format!("map type {kind:?} is not supported (only `octile`)")));
    }
    let size = |(n, value): (usize, String), what: &str| -> Result<usize, LineError> {
        value
            .parse::<usize>()
            .ok()
            .filter(|v| *v > 0 && *v <= 1 << 14)
            .ok_or((n, format!("{what} must be a whole number from 1 to 16384, found {value:?}")))
    };
    let height = size(header("height")?, "height")?;
    let width = size(header("width")?, "width")?;
    let (map_line, _) = header("map")?;
    let mut blocked = Vec::with_capacity(width * height);
    let mut rows = 0;
    for (n, row) in lines {
        if rows == height {
            if row.trim().is_empty() {
                continue;
            }
            return Err((n, format!("more than the {height} rows `height` gives")));
        }
        if row.chars().count() != width {
            return Err((n, format!("row {} has {} characters, `width` is {width}", rows + 1, row.chars().count())));
        }
        for (column, c) in row.chars().enumerate() {
            blocked.push(match c {
                '.' | 'G' | 'S' => false,
                '@' | 'O' | 'T' | 'W' => true,
                other => {
                    return Err((
                        n,
                        format!(
                            "unknown character {other:?} at column {} (passable: . G S; blocked: @ O T W)",
                            column + 1
                        ),
                    ));
                }
            });
        }
        rows += 1;
    }
    if rows < height {
        return Err((map_line + rows, format!("{rows} rows after `map`, `height` is {height} (truncated?)")));
    }
    Ok(Grid { width, height, blocked })
}

/// One row of a `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioRow {
    /// Its line in the file.
    pub line: usize,
    /// The bucket (problems of similar optimal length).
    pub bucket: u32,
    /// The map's width and height as the row gives them.
    pub size: (usize, usize),
    /// Start cell `(x, y)`, row `y` from the top.
    pub start: (usize, usize),
    /// Goal cell.
    pub goal: (usize, usize),
    /// The optimal octile length, in cells.
    pub optimal: f64,
}

/// Reads a `.scen`: `version 1`, then one problem per line: bucket, map, width,
/// height, start x, start y, goal x, goal y, optimal length (tab or space separated).
///
/// # Errors
/// The line of a missing version, a row without nine fields or with a field that is
/// not a number of its kind.
pub fn parse_scenario(text: &str) -> Result<Vec<ScenarioRow>, LineError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    match lines.next() {
        Some((_, l)) if l.split_whitespace().next() == Some("version") => {}
        Some((n, l)) => return Err((n, format!("expected `version 1`, found {l:?}"))),
        None => return Err((1, "empty file: expected `version 1`".into())),
    }
    let mut rows = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(['\t', ' ']).filter(|f| !f.is_empty()).collect();
        if fields.len() != 9 {
            return Err((
                n,
                format!(
                    "{} fields, expected 9 (bucket, map, width, height, start x, start y, goal x, goal y, optimal length)",
                    fields.len()
                ),
            ));
        }
        let whole = |i: usize, what: &str| {
            fields[i].parse::<usize>().map_err(|_| (n, format!("{what} must be a whole number, found {:?}", fields[i])))
        };
        let optimal = fields[8]
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && *x >= 0.0)
            .ok_or((n, format!("optimal length must be a non-negative number, found {:?}", fields[8])))?;
        rows.push(ScenarioRow {
            line: n,
            bucket: u32::try_from(whole(0, "bucket")?).map_err(|_| (n, "bucket is too large".to_string()))?,
            size: (whole(2, "width")?, whole(3, "height")?),
            start: (whole(4, "start x")?, whole(5, "start y")?),
            goal: (whole(6, "goal x")?, whole(7, "goal y")?),
            optimal,
        });
    }
    Ok(rows)
}

/// The octile distance between two cells on an empty grid.
pub fn octile(a: (usize, usize), b: (usize, usize)) -> f64 {
    let dx = a.0.abs_diff(b.0) as f64;
    let dy = a.1.abs_diff(b.1) as f64;
    dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_map_and_its_scenario() {
        let g = parse_map("type octile\nheight 2\nwidth 3\nmap\n.@G\nTS.\n").unwrap();
        assert_eq!((g.width, g.height), (3, 2));
        assert_eq!(g.blocked, [false, true, false, true, false, false]);
        let s = parse_scenario("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\t2.41421356\n").unwrap();
        assert_eq!(s[0].start, (0, 0));
        assert_eq!(s[0].goal, (2, 1));
        assert_eq!(s[0].line, 2);
        assert!((octile((0, 0), (2, 1)) - 2.414_213_562_373_095).abs() < 1e-12);
    }

    #[test]
    fn bad_maps_name_their_line() {
        let cases = [
            ("", 0, "truncated"),
            ("type tile\nheight 1\nwidth 1\nmap\n.\n", 1, "not supported"),
            ("type octile\nheight x\nwidth 1\nmap\n.\n", 2, "height"),
            ("type octile\nheight 2\nwidth 2\nmap\n..\n", 5, "truncated"),
            ("type octile\nheight 1\nwidth 2\nmap\n...\n", 5, "3 characters"),
            ("type octile\nheight 1\nwidth 2\nmap\n.x\n", 5, "column 2"),
            ("type octile\nheight 1\nwidth 1\nmap\n.\n.\n", 6, "more than"),
        ];
        for (text, line, message) in cases {
            let (n, m) = parse_map(text).unwrap_err();
            assert_eq!(n, line, "{text:?}: {m}");
            assert!(m.contains(message), "{text:?}: {m}");
        }
    }
}
