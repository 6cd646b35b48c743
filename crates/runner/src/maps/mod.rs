//! Maps as scenes (`[scene.map]`): a MovingAI `.map` with its `.scen`, an occupancy
//! image (PNG or PGM, or the ROS `map_server` YAML describing one), or GeoJSON
//! building footprints. Grid maps become the merged rectangles of [`grid`], GeoJSON
//! polygons the polygons (or, with holes, the trapezoids) of [`footprints`]; the
//! obstacles are exact, so the collision checks stay exact.

pub mod footprints;
pub mod grid;
pub mod movingai;
pub mod occupancy;

use std::path::{Path, PathBuf};

use geometry::{DVec2, Pose};
use sensor::Obstacle;

use crate::config::MapFile;
use grid::{Grid, Placement};

/// What kind of file a map is, by its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapFormat {
    /// A MovingAI `.map`.
    MovingAi,
    /// A PNG or PGM occupancy image.
    Image,
    /// A ROS `map_server` YAML and its image.
    RosYaml,
    /// GeoJSON polygons.
    GeoJson,
}

impl MapFormat {
    /// The format of `file`, by its extension.
    pub fn of(file: &Path) -> Option<MapFormat> {
        let ext = file.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "map" => MapFormat::MovingAi,
            "png" | "pgm" => MapFormat::Image,
            "yaml" | "yml" => MapFormat::RosYaml,
            "geojson" | "json" => MapFormat::GeoJson,
            _ => return None,
        })
    }

    /// The keys of `[scene.map]` this format takes besides `file`.
    fn keys(self) -> &'static [&'static str] {
        match self {
            MapFormat::MovingAi => &["cell", "origin", "scenario", "buckets", "heading"],
            MapFormat::Image => &["cell", "origin", "negate", "free_threshold"],
            MapFormat::RosYaml => &[],
            MapFormat::GeoJson => &["origin"],
        }
    }
}

/// A map, read: its obstacles and, from a scenario, each seed's start and goal.
#[derive(Debug, Clone)]
pub struct MapScene {
    /// Where the map was read from.
    pub file: PathBuf,
    /// Its format.
    pub format: MapFormat,
    /// The obstacles (static).
    pub obstacles: Vec<Obstacle>,
    /// Blocked cells of a grid map (before they were merged into `obstacles`).
    pub blocked_cells: Option<usize>,
    /// From a scenario: the start and goal of each row of the selected buckets, in
    /// file order (seed `k` flies row `k`), with the row's line and optimal length in
    /// metres.
    pub problems: Option<Vec<Problem>>,
}

impl MapScene {
    /// One line on what was read: `map FILE (FORMAT): N obstacles[ from M blocked
    /// cells][, K scenario problems]`.
    pub fn summary(&self) -> String {
        let cells = self.blocked_cells.map_or(String::new(), |c| format!(" from {c} blocked cells"));
        let problems = self.problems.as_ref().map_or(String::new(), |p| format!(", {} scenario problems", p.len()));
        format!("map {} ({:?}): {} obstacles{cells}{problems}", self.file.display(), self.format, self.obstacles.len())
    }
}

/// One scenario row as an episode's poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem {
    /// The row's line in the `.scen` file.
    pub line: usize,
    /// Its bucket.
    pub bucket: u32,
    /// Start pose: the start cell's centre.
    pub start: Pose,
    /// Goal pose: the goal cell's centre.
    pub goal: Pose,
    /// The row's optimal octile length, converted to metres.
    pub optimal: f64,
}

/// Why a map could not be read.
#[derive(Debug, Clone, PartialEq)]
pub enum MapError {
    /// A `[scene.map]` key of the experiment file.
    Key {
        /// The key.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The map's own file (or its scenario or image).
    File {
        /// The file.
        file: PathBuf,
        /// The line, where there is one.
        line: Option<usize>,
        /// What is wrong (a GeoJSON feature is named in it).
        message: String,
    },
}

fn file_error(file: &Path, line: usize, message: String) -> MapError {
    MapError::File { file: file.to_path_buf(), line: (line > 0).then_some(line), message }
}

/// Reads the map `spec` names, relative to `dir` (the experiment file's folder).
///
/// # Errors
/// [`MapError`]: a key this format does not take or a bad value, a file that cannot
/// be read, a malformed file (with its line or feature).
pub fn load(spec: &MapFile, dir: &Path) -> Result<MapScene, MapError> {
    let key = |key: &'static str, message: String| MapError::Key { key, message };
    let file = dir.join(&spec.file);
    let format = MapFormat::of(&file).ok_or_else(|| {
        key("file", format!("{:?}: unknown map format (by extension: .map, .png, .pgm, .yaml, .geojson)", spec.file))
    })?;
    for (name, _) in spec.given() {
        if !format.keys().contains(&name) {
            let takes: String = format.keys().iter().map(|k| format!(", {k}")).collect();
            return Err(key(name, format!("is not a key of a {format:?} map (it takes: file{takes})")));
        }
    }
    let origin = spec.origin.map_or(DVec2::ZERO, |[x, y]| DVec2::new(x, y));
    if !origin.is_finite() {
        return Err(key("origin", "must be finite".into()));
    }
    let read = |f: &Path| std::fs::read_to_string(f).map_err(|e| file_error(f, 0, format!("cannot read: {e}")));
    let cell = || match spec.cell {
        Some(c) if c.is_finite() && c > 0.0 => Ok(c),
        Some(c) => Err(key("cell", format!("must be a positive number of metres, got {c}"))),
        None => Err(key("cell", "is required: the size of one cell (pixel) in metres".into())),
    };
    let grid_scene = |grid: Grid, at: Placement| -> Result<MapScene, MapError> {
        let obstacles = grid.obstacles(at).map_err(|e| key("origin", e.to_string()))?;
        Ok(MapScene {
            file: file.clone(),
            format,
            obstacles,
            blocked_cells: Some(grid.blocked_count()),
            problems: None,
        })
    };
    match format {
        MapFormat::MovingAi => {
            let grid = movingai::parse_map(&read(&file)?).map_err(|(n, m)| file_error(&file, n, m))?;
            let at = Placement { cell: cell()?, origin };
            let problems = match &spec.scenario {
                Some(s) => Some(scenario(&dir.join(s), &grid, at, spec)?),
                None => None,
            };
            Ok(MapScene { problems, ..grid_scene(grid, at)? })
        }
        MapFormat::Image => {
            let mut t = occupancy::Thresholds { negate: spec.negate.unwrap_or(false), ..Default::default() };
            if let Some(f) = spec.free_threshold {
                if !(0.0..=1.0).contains(&f) {
                    return Err(key("free_threshold", format!("must be from 0 to 1, got {f}")));
                }
                t.free = f;
            }
            let grid = occupancy::read_image(&file, t).map_err(|m| file_error(&file, 0, m))?;
            grid_scene(grid, Placement { cell: cell()?, origin })
        }
        MapFormat::RosYaml => {
            let y = occupancy::parse_yaml(&read(&file)?).map_err(|(n, m)| file_error(&file, n, m))?;
            let image = file.parent().unwrap_or(Path::new(".")).join(&y.image);
            let grid = occupancy::read_image(&image, y.thresholds).map_err(|m| file_error(&image, 0, m))?;
            let placement = Placement { cell: y.resolution, origin: DVec2::new(y.origin[0], y.origin[1]) };
            Ok(MapScene { file: file.clone(), ..grid_scene(grid, placement)? })
        }
        MapFormat::GeoJson => {
            let obstacles = footprints::read(&read(&file)?, origin).map_err(|(feature, m)| {
                let message = match feature {
                    Some(i) => format!("feature {i} (counting from 0) {m}"),
                    None => m,
                };
                file_error(&file, 0, message)
            })?;
            Ok(MapScene { file, format, obstacles, blocked_cells: None, problems: None })
        }
    }
}

/// The problems of a scenario on `grid`: rows of the selected buckets, each checked
/// against the map (its size, the start and goal free and apart).
fn scenario(file: &Path, grid: &Grid, at: Placement, spec: &MapFile) -> Result<Vec<Problem>, MapError> {
    let text = std::fs::read_to_string(file).map_err(|e| file_error(file, 0, format!("cannot read: {e}")))?;
    let rows = movingai::parse_scenario(&text).map_err(|(n, m)| file_error(file, n, m))?;
    let mut problems = Vec::new();
    for row in rows {
        let fail = |m: String| file_error(file, row.line, m);
        if row.size != (grid.width, grid.height) {
            return Err(fail(format!(
                "the row's map is {}x{}, the map is {}x{}",
                row.size.0, row.size.1, grid.width, grid.height
            )));
        }
        for (what, (x, y)) in [("start", row.start), ("goal", row.goal)] {
            if x >= grid.width || y >= grid.height {
                return Err(fail(format!(
                    "the {what} cell ({x}, {y}) is outside the {}x{} map",
                    grid.width, grid.height
                )));
            }
            if grid.is_blocked(x, y) {
                return Err(fail(format!("the {what} cell ({x}, {y}) is blocked")));
            }
        }
        if row.start == row.goal {
            return Err(fail("the start and goal are the same cell".into()));
        }
        if spec.buckets.as_ref().is_some_and(|b| !b.contains(&row.bucket)) {
            continue;
        }
        let (s, g) = (at.center(row.start.0, row.start.1, grid.height), at.center(row.goal.0, row.goal.1, grid.height));
        let heading = spec.heading.unwrap_or_else(|| libm::atan2(g.y - s.y, g.x - s.x));
        problems.push(Problem {
            line: row.line,
            bucket: row.bucket,
            start: Pose::new(s.x, s.y, heading),
            goal: Pose::new(g.x, g.y, heading),
            optimal: row.optimal * at.cell,
        });
    }
    if problems.is_empty() {
        return Err(file_error(
            file,
            0,
            format!("no rows in the buckets {:?}", spec.buckets.as_deref().unwrap_or(&[])),
        ));
    }
    Ok(problems)
}
