//! From the file as written to the validated [`Experiment`]: poses, obstacles and
//! their motion, the field, the planners and their keys, the cells of every sweep and
//! the figures, each error naming its file, line and key.

use super::*;

/// Where the base value of `field` is written, for planner `planner`.
pub(super) fn base_path(field: ConfigField, planner: usize) -> String {
    match field {
        ConfigField::Speed => "vehicle.speed".into(),
        ConfigField::TurnRadius => "vehicle.turn_radius".into(),
        ConfigField::BodyRadius => "vehicle.body_radius".into(),
        ConfigField::SensorRate => "sensor.rate".into(),
        ConfigField::MaxTime => "max_time".into(),
        ConfigField::Sensor(SensorField::Range) => "sensor.range".into(),
        ConfigField::Sensor(SensorField::Rays) => "sensor.rays".into(),
        ConfigField::Sensor(SensorField::FieldOfView) => "sensor.field_of_view".into(),
        ConfigField::Sensor(SensorField::Noise) => "sensor.noise".into(),
        ConfigField::Sensor(SensorField::Dropout) => "sensor.dropout".into(),
        ConfigField::Sensor(SensorField::RangeRateNoise) => "sensor.range_rate_noise".into(),
        ConfigField::Sensor(_) => "sensor".into(),
        ConfigField::Pose => "scene".into(),
        // A kind's own refusal names its planner's table (its line).
        ConfigField::Params => format!("planners[{planner}]"),
        other => format!("planners[{planner}].{}", other.name()),
    }
}

pub(super) type Fail<'a> = dyn Fn(&str, String) -> ExperimentError + 'a;

pub(super) fn pose(v: [f64; 3]) -> Pose {
    Pose::new(v[0], v[1], v[2])
}

pub(super) fn point(v: [f64; 2]) -> DVec2 {
    DVec2::new(v[0], v[1])
}

pub(super) fn build_obstacle(o: &ObstacleFile) -> Result<Obstacle, sensor::SensorError> {
    match &o.shape {
        ShapeFile::Circle(c) => Obstacle::circle(point(c.center), c.radius),
        ShapeFile::Rectangle(r) => Obstacle::rectangle(point(r.center), r.width, r.height, r.rotation),
        ShapeFile::ConvexPolygon(p) => Obstacle::convex_polygon(p.vertices.iter().map(|v| point(*v)).collect()),
        ShapeFile::Polygon(p) => Obstacle::polygon(p.vertices.iter().map(|v| point(*v)).collect()),
        ShapeFile::LShape(a) => Obstacle::l_shape(a.arms()),
        ShapeFile::UShape(a) => Obstacle::u_shape(a.arms()),
    }
}

pub(super) fn resolve(
    file: ExperimentFile,
    planners: Vec<PlannerSpec>,
    dir: &Path,
    fail: &Fail<'_>,
) -> Result<Experiment, ExperimentError> {
    check_top(&file, &planners, fail)?;
    let map = file.scene.map.as_ref().map(|m| map(&file, m, dir, fail)).transpose()?;
    let (start, goal) = poses(&file, map.as_ref(), fail)?;
    for (what, p) in [("scene.start", start), ("scene.goal", goal)] {
        p.validate().map_err(|e| fail(what, e.to_string()))?;
    }
    let (obstacle_files, obstacles, motions) = obstacles(&file.scene, fail)?;
    let (field, field_motion) = field(&file.scene, start, goal, fail)?;
    let forest = forest(&file.scene, start, goal, fail)?;
    let scene_movers = motions.iter().any(|m| m.moving);
    let cells = cells(&file, &planners, scene_movers, fail)?;
    let plots =
        file.plots.iter().enumerate().map(|(i, p)| plot(&file, &cells, i, p, fail)).collect::<Result<_, _>>()?;
    let moving = moves(&motions, field_motion, &cells);
    let experiment = Experiment {
        moving,
        path: PathBuf::new(),
        source: String::new(),
        file,
        planners,
        obstacle_files,
        cells,
        obstacles,
        start,
        goal,
        map,
        field,
        forest,
        motions,
        field_motion,
        plots,
        stepping: planner::Stepping::default(),
    };
    if experiment.is_moving() {
        for (i, p) in experiment.planners.iter().enumerate() {
            if !p.kind.description.needs.moving {
                return Err(fail(
                    &format!("planners[{i}].kind"),
                    format!(
                        "kind {:?} plans on a static map and the scene has moving obstacles (kinds that fly \
                         among them: {})",
                        p.kind.name(),
                        planner::describe::DESCRIPTIONS
                            .iter()
                            .filter(|d| d.needs.moving)
                            .map(|d| d.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        }
    }
    check_body_clearance(&experiment, fail)?;
    check_map_clearance(&experiment, fail)?;
    check_launch_discs(&experiment, fail)?;
    if experiment.episode_count() > MAX_EPISODES {
        return Err(fail(
            "seeds",
            format!("{} episodes requested, above the limit of {MAX_EPISODES}", experiment.episode_count()),
        ));
    }
    Ok(experiment)
}

/// The map of `[scene.map]`, read; with a scenario, the seeds must name its rows and
/// the scene may not draw anything around poses (a field, a forest, a jitter).
fn map(file: &ExperimentFile, m: &MapFile, dir: &Path, fail: &Fail<'_>) -> Result<MapScene, ExperimentError> {
    let scene = crate::maps::load(m, dir).map_err(|e| match e {
        MapError::Key { key, message } => fail(&format!("scene.map.{key}"), message),
        MapError::File { file, line, message } => ExperimentError { file, line, field: None, message },
    })?;
    if let Some(problems) = &scene.problems {
        let drawn = [
            ("field", file.scene.field.is_some()),
            ("forest", file.scene.forest.is_some()),
            ("jitter", file.scene.jitter.is_some()),
        ];
        if let Some((what, _)) = drawn.iter().find(|(_, given)| *given) {
            return Err(fail(
                "scene.map.scenario",
                format!(
                    "a scenario gives each seed its own start and goal; scene.{what} is drawn around one start and goal and cannot be used with it"
                ),
            ));
        }
        let end = file.seeds.start + file.seeds.count;
        if end > problems.len() as u64 {
            return Err(fail(
                "seeds",
                format!(
                    "seed k flies row k of the scenario's selected rows, and it has {} (seeds {}..{end} asked for)",
                    problems.len(),
                    file.seeds.start
                ),
            ));
        }
    }
    Ok(scene)
}

/// The scene's start and goal: as written, or (with a map's scenario, which must
/// then be the only source) the first problem's, for the pictures.
fn poses(file: &ExperimentFile, map: Option<&MapScene>, fail: &Fail<'_>) -> Result<(Pose, Pose), ExperimentError> {
    let problems = map.and_then(|m| m.problems.as_ref());
    match (file.scene.start, file.scene.goal, problems) {
        (Some(s), Some(g), None) => Ok((pose(s), pose(g))),
        (None, None, Some(p)) => Ok((p[0].start, p[0].goal)),
        (_, _, Some(_)) => Err(fail(
            if file.scene.start.is_some() { "scene.start" } else { "scene.goal" },
            "a map's scenario gives each seed its start and goal: leave out scene.start and scene.goal".into(),
        )),
        (None, _, None) => Err(fail("scene", "needs `start = [x, y, heading]` (or a map with a scenario)".into())),
        (_, None, None) => Err(fail("scene", "needs `goal = [x, y, heading]` (or a map with a scenario)".into())),
    }
}

/// A `safe` planner's launch disc (its `launch_radius`, or one loiter circle's) holds
/// no obstacle at time 0, in every cell: the fixed obstacles and the map's are
/// measured; a random field or forest keeps clear only its `keep_out`, or the gap from
/// the start to its region less its largest obstacle, whichever is more.
pub(super) fn check_launch_discs(experiment: &Experiment, fail: &Fail<'_>) -> Result<(), ExperimentError> {
    let start = experiment.start.position;
    let box_gap = |region: [[f64; 2]; 2]| {
        let (lo, hi) = (point(region[0]), point(region[1]));
        (lo - start).max(start - hi).max(DVec2::ZERO).length()
    };
    let drawn: Vec<(&str, f64)> = [
        experiment.file.scene.field.as_ref().map(|f| ("scene.field", f.keep_out.max(box_gap(f.region) - f.size[1]))),
        experiment
            .file
            .scene
            .forest
            .as_ref()
            .map(|f| ("scene.forest", f.keep_out.max(box_gap(f.region) - f.radius[1]))),
    ]
    .into_iter()
    .flatten()
    .collect();
    for (c, cell) in experiment.cells.iter().enumerate() {
        for (i, p) in cell.planners.iter().enumerate() {
            if p.description().name != "safe" {
                continue;
            }
            let body = cell.vehicle.body_radius;
            let resolution = p.number("resolution").unwrap_or(0.5);
            let margin = p.number("clearance").unwrap_or(1.0) + body;
            let launch =
                p.number("launch_radius").unwrap_or(2.0 * cell.vehicle.turn_radius + margin + 2.0 * resolution);
            let at = format!("planners[{i}].launch_radius");
            for (what, clear) in &drawn {
                if launch > *clear + 1e-9 {
                    return Err(fail(
                        &at,
                        format!(
                            "the launch disc of {launch} m round the start (cell {c}) may hold an obstacle of {what}, which keeps only {clear} m clear: set launch_radius to at most that, or keep the field farther off"
                        ),
                    ));
                }
            }
            let fixed =
                experiment.obstacles.iter().zip(&experiment.motions).map(|(o, m)| m.place(o, cell).map(|p| p.0));
            let map = experiment.map.iter().flat_map(|m| m.obstacles.iter().cloned().map(Ok));
            let starts: Vec<DVec2> = match experiment.map.as_ref().and_then(|m| m.problems.as_ref()) {
                Some(problems) => problems.iter().map(|p| p.start.position).collect(),
                None => vec![start],
            };
            for o in fixed.chain(map) {
                let o = o.map_err(|e| fail(&at, e.to_string()))?;
                for s in &starts {
                    let d = if o.contains(*s) { 0.0 } else { o.distance_to_point(*s) };
                    if d < launch {
                        return Err(fail(
                            &at,
                            format!(
                                "the launch disc of {launch} m round the start ({}, {}) (cell {c}) holds an obstacle {d:.3} m away",
                                s.x, s.y
                            ),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// Every start and goal an episode can fly from and to, named for messages: the
/// scene's, or each scenario row's.
fn pose_list(experiment: &Experiment) -> Vec<(String, DVec2)> {
    match experiment.map.as_ref().and_then(|m| m.problems.as_ref()) {
        None => vec![("start".into(), experiment.start.position), ("goal".into(), experiment.goal.position)],
        Some(problems) => problems
            .iter()
            .flat_map(|p| {
                [
                    (format!("start (scenario line {})", p.line), p.start.position),
                    (format!("goal (scenario line {})", p.line), p.goal.position),
                ]
            })
            .collect(),
    }
}

/// Every start and goal clear of the map's obstacles by the largest body radius of
/// any cell.
pub(super) fn check_map_clearance(experiment: &Experiment, fail: &Fail<'_>) -> Result<(), ExperimentError> {
    let Some(map) = &experiment.map else { return Ok(()) };
    let body = experiment.cells.iter().map(|c| c.vehicle.body_radius).fold(0.0, f64::max);
    let at = if map.problems.is_some() { "scene.map.scenario" } else { "scene.map.file" };
    let world = sensor::World::new(map.obstacles.clone());
    for (what, p) in pose_list(experiment) {
        let Some((_, d)) = world.clearance(p) else { continue };
        if world.containing(p).is_some() {
            return Err(fail(at, format!("the {what} pose ({}, {}) is inside the map's obstacles", p.x, p.y)));
        }
        if body > 0.0 && d < body + sensor::CONTACT_EPS {
            return Err(fail(
                at,
                format!(
                    "the {what} pose ({}, {}) is {d:.3} m from the map's obstacles, within the vehicle's body radius of {body} m",
                    p.x, p.y
                ),
            ));
        }
    }
    Ok(())
}

/// The start and goal poses at least the vehicle's body radius (plus
/// [`sensor::CONTACT_EPS`]) from every fixed obstacle at time 0, in every cell (a cell
/// may sweep the body radius or the obstacles' velocity, which moves where an
/// encounter's obstacle is at time 0); and a random field kept at least that far from
/// them. Such a flight would start or end in contact.
///
/// A scene with jitter is checked as the file places it (with the file's velocities):
/// its variants are drawn again until they keep the poses clear ([`crate::scene`]), so
/// a cell whose obstacle, as written, would sit on the goal at time 0 may still fly
/// (`moving.toml`'s head-on cell at 2 m/s).
pub(super) fn check_body_clearance(experiment: &Experiment, fail: &Fail<'_>) -> Result<(), ExperimentError> {
    let poses = pose_list(experiment);
    let jittered = experiment.file.scene.jitter.is_some();
    for (c, cell) in experiment.cells.iter().enumerate() {
        let body = cell.vehicle.body_radius;
        let in_cell = if experiment.cells.len() > 1 {
            let set: Vec<String> = cell.set.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            format!(" in cell {c} (sweep {:?}: {})", cell.sweep, set.join(", "))
        } else {
            String::new()
        };
        for (i, (o, spec)) in experiment.obstacles.iter().zip(&experiment.motions).enumerate() {
            let at = format!("scene.obstacles[{i}]");
            let placed = if jittered { spec.at_time_zero(o, spec.velocity) } else { spec.place(o, cell).map(|p| p.0) };
            let placed = placed.map_err(|e| fail(&at, e.to_string()))?;
            if let Some((what, p)) = poses.iter().find(|(_, p)| !crate::scene::clear_of(&placed, *p, body)) {
                let p = *p;
                let message = if placed.contains(p) {
                    format!("the {what} pose is inside this obstacle at time 0{in_cell}")
                } else {
                    // To the nanometre (the contact tolerance), not to the ulp.
                    let d = (placed.distance_to_point(p) * 1e9).round() / 1e9;
                    format!(
                        "the {what} pose is {d} m from this obstacle at time 0{in_cell}, within the vehicle's \
                         body radius of {body} m: the flight would begin or end in contact"
                    )
                };
                return Err(fail(&at, message));
            }
        }
        let keep_outs = [
            ("scene.field.keep_out", "a field obstacle", experiment.file.scene.field.as_ref().map(|f| f.keep_out)),
            ("scene.forest.keep_out", "a tree", experiment.file.scene.forest.as_ref().map(|f| f.keep_out)),
        ];
        for (at, what, keep_out) in keep_outs {
            if let Some(keep_out) = keep_out.filter(|k| *k < body) {
                return Err(fail(
                    at,
                    format!(
                        "is {keep_out} m, below the vehicle's body radius of {body} m{in_cell}: {what} could be \
                         placed within the body radius of the start or goal pose"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Reads every planner's table: the runner's keys ([`PlannerCommon`]), its kind (a
/// kind of `registry`), and its own keys into the kind's configuration. A key its kind
/// does not take is refused, naming its line, the kinds it belongs to and the keys this
/// kind takes; a bad value names its line and key.
pub(super) fn planner_specs(
    file: &ExperimentFile,
    locator: &Locator<'_>,
    registry: &Registry,
    fail: &Fail<'_>,
) -> Result<Vec<PlannerSpec>, ExperimentError> {
    let mut specs = Vec::with_capacity(file.planners.len());
    for (i, table) in file.planners.iter().enumerate() {
        let at = format!("planners[{i}]");
        let key_error =
            |e: TableError| fail(&if e.path.is_empty() { at.clone() } else { format!("{at}.{}", e.path) }, e.message);
        let (mut common, mut keys) = (toml::Table::new(), toml::Table::new());
        for (k, v) in table {
            let side = if PlannerCommon::KEYS.contains(&k.as_str()) { &mut common } else { &mut keys };
            side.insert(k.clone(), v.clone());
        }
        let common: PlannerCommon = read_table(common).map_err(key_error)?;
        let name = common.kind.as_deref().unwrap_or("online");
        let kind = *registry.get(name).ok_or_else(|| {
            let message = match registry.reserved(name) {
                Some(why) => format!("kind {name:?} is {why}"),
                None => {
                    let known: Vec<&str> = registry.names().collect();
                    format!("unknown planner kind {name:?}: expected one of {}", known.join(", "))
                }
            };
            fail(&format!("{at}.kind"), message)
        })?;
        let d = kind.description;
        if let Some(key) = locator.keys(&at).into_iter().find(|key| d.key(key).is_none()) {
            let owners: Vec<String> = registry.kinds_taking(key).map(|k| format!("{k:?}")).collect();
            let takes: Vec<&str> = d.key_names().collect();
            let whose = if owners.is_empty() {
                format!("{key} is not a key of any planner kind")
            } else {
                format!("{key} is a key of kind {}", owners.join(" and "))
            };
            return Err(fail(
                &format!("{at}.{key}"),
                format!("{whose}, not of kind {:?}, which takes: {}", d.name, takes.join(", ")),
            ));
        }
        let base = kind.configure(&keys).map_err(key_error)?;
        let name = common.name.clone().unwrap_or_else(|| kind.name().to_string());
        specs.push(PlannerSpec { name, kind, common, keys, base });
    }
    Ok(specs)
}

/// Whether any obstacle moves in some cell: a fixed or field velocity, or a swept
/// obstacle speed above zero for obstacles that have one.
pub(super) fn moves(motions: &[MotionSpec], field: Option<FieldMotion>, cells: &[Cell]) -> bool {
    let swept = cells.iter().any(|c| c.obstacle_speed.is_some_and(|s| s > 0.0));
    field.is_some_and(|m| m.speed.1 > 0.0)
        || motions.iter().any(|m| m.velocity != DVec2::ZERO || (m.moving && swept))
        || (field.is_some() && swept)
}

/// The name, the seeds, the planners' range rates and names.
pub(super) fn check_top(
    file: &ExperimentFile,
    planners: &[PlannerSpec],
    fail: &Fail<'_>,
) -> Result<(), ExperimentError> {
    if file.name.trim().is_empty() || file.name.contains(['/', '\\']) || file.name.starts_with('.') {
        return Err(fail("name", "must be a plain, non-empty folder name".into()));
    }
    if file.seeds.count == 0 {
        return Err(fail("seeds", "the seed range is empty: count must be at least 1".into()));
    }
    file.seeds.start.checked_add(file.seeds.count).ok_or_else(|| fail("seeds", "start + count overflows".into()))?;
    if planners.is_empty() {
        return Err(fail("planners", "at least one planner is needed".into()));
    }
    for (i, p) in planners.iter().enumerate() {
        if p.common.range_rate.unwrap_or(file.sensor.range_rate) && !resolved(p, &p.base).reads_range_rates() {
            let at = if p.common.range_rate.is_some() {
                format!("planners[{i}].range_rate")
            } else {
                "sensor.range_rate".into()
            };
            let readers: Vec<&str> =
                planner::describe::DESCRIPTIONS.iter().filter(|d| d.needs.range_rates).map(|d| d.name).collect();
            // Only a kind that takes the key can switch range rates off for itself.
            let or_off =
                if p.kind.description.key("range_rate").is_some() { ", or range_rate = false on this one" } else { "" };
            return Err(fail(
                &at,
                format!(
                    "planner {:?} cannot use range rates: only kinds {} read them (\"online\" with \
                     prediction = \"constant_velocity\"; set range_rate on those planners{or_off})",
                    p.name,
                    readers.join(" and ")
                ),
            ));
        }
    }
    let mut names = std::collections::HashSet::new();
    for (i, p) in planners.iter().enumerate() {
        if !names.insert(p.name.clone()) {
            return Err(fail(&format!("planners[{i}].name"), format!("planner name {:?} is used twice", p.name)));
        }
    }
    for r in &file.references {
        if !names.contains(r) {
            let have: Vec<&str> = planners.iter().map(|p| p.name.as_str()).collect();
            return Err(fail("references", format!("no planner named {r:?} (have: {})", have.join(", "))));
        }
    }
    Ok(())
}

/// Planner `p` of a cell with `configured` as its configuration.
pub(super) fn resolved(p: &PlannerSpec, configured: &Configured) -> ResolvedPlanner {
    ResolvedPlanner {
        name: p.name.clone(),
        kind: p.kind,
        fan: (p.common.rays, p.common.field_of_view),
        range_rate: p.common.range_rate,
        configured: configured.clone(),
    }
}

/// The motion keys of fixed obstacle `i`.
pub(super) fn motion_spec(o: &ObstacleFile, i: usize, fail: &Fail<'_>) -> Result<MotionSpec, ExperimentError> {
    let at_key = |key: &str| format!("scene.obstacles[{i}].{key}");
    let MotionFile { velocity, ref motion, region, at: when } = o.motion;
    let motion = motion.as_deref();
    let Some(v) = velocity else {
        if when.is_some() {
            return Err(fail(&at_key("at"), "needs a velocity = [vx, vy] (m/s) on this obstacle".into()));
        }
        if motion.is_some() {
            return Err(fail(&at_key("motion"), "needs a velocity = [vx, vy] (m/s) on this obstacle".into()));
        }
        if region.is_some() {
            return Err(fail(&at_key("region"), "is only for motion = \"bounce\", which needs a velocity".into()));
        }
        return Ok(MotionSpec::default());
    };
    let velocity = point(v);
    Motion::linear(velocity).map_err(|e| fail(&at_key("velocity"), e.to_string()))?;
    let kind = match motion {
        None | Some("linear") => MotionKind::Linear,
        Some("bounce") => MotionKind::Bounce,
        Some(other) => {
            return Err(fail(
                &at_key("motion"),
                format!("unknown motion {other:?}: expected \"linear\" or \"bounce\""),
            ));
        }
    };
    let bounce = match (kind, region) {
        (MotionKind::Linear, None) => None,
        (MotionKind::Linear, Some(_)) => {
            return Err(fail(&at_key("region"), "is only for motion = \"bounce\"".into()));
        }
        (MotionKind::Bounce, None) => {
            return Err(fail(&at_key("motion"), "\"bounce\" needs region = [[min_x, min_y], [max_x, max_y]]".into()));
        }
        (MotionKind::Bounce, Some(r)) => {
            let region = (point(r[0]), point(r[1]));
            Motion::bounce(velocity, (region.0, region.0), region)
                .map_err(|e| fail(&at_key("region"), e.to_string()))?;
            Some(region)
        }
    };
    let at = match when {
        Some(t) if !t.is_finite() => return Err(fail(&at_key("at"), format!("must be finite, got {t}"))),
        Some(t) => t,
        None => 0.0,
    };
    Ok(MotionSpec { velocity, bounce, at, moving: true })
}

pub(super) type Fixed = (Vec<ObstacleFile>, Vec<Obstacle>, Vec<MotionSpec>);

/// Reads and builds the fixed obstacles: each table read into its shape and motion
/// ([`ObstacleFile::read`]), an error naming the key's line.
pub(super) fn obstacles(scene: &SceneFile, fail: &Fail<'_>) -> Result<Fixed, ExperimentError> {
    let mut files = Vec::with_capacity(scene.obstacles.len());
    let mut obstacles = Vec::with_capacity(scene.obstacles.len());
    let mut motions = Vec::with_capacity(scene.obstacles.len());
    for (i, table) in scene.obstacles.iter().enumerate() {
        let at = format!("scene.obstacles[{i}]");
        let o = ObstacleFile::read(table)
            .map_err(|e| fail(&if e.path.is_empty() { at.clone() } else { format!("{at}.{}", e.path) }, e.message))?;
        let built = build_obstacle(&o).map_err(|e| fail(&at, e.to_string()))?;
        // Clear of the start and goal poses in every cell: `check_body_clearance`.
        motions.push(motion_spec(&o, i, fail)?);
        obstacles.push(built);
        files.push(o);
    }
    if let Some(j) = &scene.jitter {
        for (k, v) in [("position", j.position), ("rotation", j.rotation), ("scale", j.scale)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(fail(&format!("scene.jitter.{k}"), format!("must be finite and non-negative, got {v}")));
            }
        }
        if j.scale >= 1.0 {
            return Err(fail("scene.jitter.scale", format!("must be below 1, got {}", j.scale)));
        }
    }
    Ok((files, obstacles, motions))
}

/// The field's motion keys.
pub(super) fn field_motion(f: &FieldFile, fail: &Fail<'_>) -> Result<Option<FieldMotion>, ExperimentError> {
    let Some(speed) = f.speed else {
        for (key, set) in [("heading", f.heading.is_some()), ("motion", f.motion.is_some())] {
            if set {
                return Err(fail(&format!("scene.field.{key}"), "needs speed = [min, max] (m/s)".into()));
            }
        }
        return Ok(None);
    };
    let motion = FieldMotion {
        speed: (speed[0], speed[1]),
        heading: f.heading.map_or((0.0, std::f64::consts::TAU), |h| (h[0], h[1])),
        bounce: f.motion == Some(MotionKind::Bounce),
    };
    for (key, (lo, hi)) in [("speed", motion.speed), ("heading", motion.heading)] {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(fail(&format!("scene.field.{key}"), format!("must be finite, got [{lo}, {hi}]")));
        }
        if lo > hi {
            return Err(fail(&format!("scene.field.{key}"), format!("min must not exceed max, got [{lo}, {hi}]")));
        }
    }
    if motion.speed.0 < 0.0 {
        return Err(fail("scene.field.speed", format!("must not be negative, got [{}, {}]", speed[0], speed[1])));
    }
    Ok(Some(motion))
}

pub(super) type FieldParts = (Option<FieldSpec>, Option<FieldMotion>);

pub(super) fn field(
    scene: &SceneFile,
    start: Pose,
    goal: Pose,
    fail: &Fail<'_>,
) -> Result<FieldParts, ExperimentError> {
    let Some(f) = &scene.field else { return Ok((None, None)) };
    if !(f.keep_out.is_finite() && f.keep_out >= 0.0) {
        return Err(fail("scene.field.keep_out", format!("must be finite and non-negative, got {}", f.keep_out)));
    }
    let s = f.shapes;
    let spec = FieldSpec {
        count: f.count,
        region: (point(f.region[0]), point(f.region[1])),
        shapes: ShapeMix {
            circle: s.circle,
            rectangle: s.rectangle,
            convex: s.convex,
            l_shape: s.l_shape,
            u_shape: s.u_shape,
        },
        size: (f.size[0], f.size[1]),
        rotate: f.rotate,
        keep_out: vec![Circle::new(start.position, f.keep_out), Circle::new(goal.position, f.keep_out)],
        min_gap: f.min_gap,
        max_attempts: f.max_attempts,
    };
    spec.validate().map_err(|e| fail("scene.field", e.to_string()))?;
    Ok((Some(spec), field_motion(f, fail)?))
}

/// The Poisson forest, checked.
pub(super) fn forest(
    scene: &SceneFile,
    start: Pose,
    goal: Pose,
    fail: &Fail<'_>,
) -> Result<Option<sensor::ForestSpec>, ExperimentError> {
    let Some(f) = &scene.forest else { return Ok(None) };
    if !(f.keep_out.is_finite() && f.keep_out >= 0.0) {
        return Err(fail("scene.forest.keep_out", format!("must be finite and non-negative, got {}", f.keep_out)));
    }
    let keep_out = vec![Circle::new(start.position, f.keep_out), Circle::new(goal.position, f.keep_out)];
    let spec = f.spec(f.density, keep_out);
    spec.validate().map_err(|e| fail("scene.forest", e.to_string()))?;
    Ok(Some(spec))
}

/// The cell every sweep starts from: the file's base values.
pub(super) fn base_cell(file: &ExperimentFile, planners: &[PlannerSpec]) -> Cell {
    let (v, s) = (file.vehicle, file.sensor);
    let planners = planners.iter().map(|p| resolved(p, &p.base)).collect();
    Cell {
        sweep: "base".into(),
        set: Vec::new(),
        vehicle: Vehicle { speed: v.speed, turn_radius: v.turn_radius, body_radius: v.body_radius },
        sensor: SensorConfig {
            range: s.range,
            rays: s.rays,
            field_of_view: s.field_of_view,
            noise_std: s.noise,
            dropout: s.dropout,
            range_rate: s.range_rate,
            range_rate_noise: s.range_rate_noise,
        },
        sensor_rate: s.rate,
        max_time: file.max_time,
        field_count: None,
        forest_density: None,
        obstacle_speed: None,
        obstacle_heading: None,
        planners,
    }
}

/// Expands the sweeps into cells and validates each.
pub(super) fn cells(
    file: &ExperimentFile,
    planners: &[PlannerSpec],
    scene_movers: bool,
    fail: &Fail<'_>,
) -> Result<Vec<Cell>, ExperimentError> {
    let base = base_cell(file, planners);
    let default_sweep = [SweepFile { name: "base".into(), ..SweepFile::default() }];
    let sweeps = if file.sweep.is_empty() { &default_sweep[..] } else { &file.sweep[..] };
    let mut out = Vec::new();
    for (si, sweep) in sweeps.iter().enumerate() {
        if let Some(key) = sweep.unknown.first() {
            let e = key.parse::<SweepKey>().expect_err("an unknown key");
            return Err(fail(&format!("sweep[{si}].{key}"), format!("{e} (or name)")));
        }
        let axes: Vec<(SweepKey, &[SweepValue])> = sweep.values.iter().map(|(k, v)| (*k, &v[..])).collect();
        if let Some((key, _)) = axes.iter().find(|(_, v)| v.is_empty()) {
            return Err(fail(&format!("sweep[{si}].{key}"), "the sweep list is empty".into()));
        }
        let total: usize =
            axes.iter().map(|(_, v)| v.len()).try_fold(1usize, |a, n| a.checked_mul(n)).unwrap_or(usize::MAX);
        if total.saturating_add(out.len()) > MAX_CELLS {
            return Err(fail(
                &format!("sweep[{si}].name"),
                format!("{total} cells requested, above the limit of {MAX_CELLS}"),
            ));
        }
        for index in 0..total {
            // Last axis varies fastest.
            let mut rest = index;
            let mut chosen = vec![0usize; axes.len()];
            for (a, (_, values)) in axes.iter().enumerate().rev() {
                chosen[a] = rest % values.len();
                rest /= values.len();
            }
            let mut cell = Cell { sweep: sweep.name.clone(), ..base.clone() };
            for ((key, values), &j) in axes.iter().zip(&chosen) {
                let at = format!("sweep[{si}].{key}[{j}]");
                match key {
                    SweepKey::FieldCount => check_field_count(file, values[j], &at, fail)?,
                    SweepKey::ForestDensity => check_forest_density(file, values[j], &at, fail)?,
                    SweepKey::ObstacleSpeed | SweepKey::ObstacleHeading => {
                        check_obstacle_motion(file, scene_movers, *key, values[j], &at, fail)?;
                    }
                    _ => {}
                }
                key.apply(&values[j], &mut cell);
                cell.set.push((*key, values[j]));
            }
            let swept = |key: SweepKey| {
                format!("sweep[{si}].{key}[{}]", chosen[axes.iter().position(|(k, _)| *k == key).unwrap_or(0)])
            };
            configure_planners(&mut cell, planners, &swept, fail)?;
            validate_cell(&cell, swept, fail)?;
            out.push(cell);
        }
    }
    Ok(out)
}

/// Each planner's configuration in `cell`: its own keys as written, with the value
/// `cell` gives each swept planner key its kind takes (a kind that does not take a
/// swept key is flown as written: sweeping `r1` leaves `bug` alone).
pub(super) fn configure_planners(
    cell: &mut Cell,
    planners: &[PlannerSpec],
    swept: &dyn Fn(SweepKey) -> String,
    fail: &Fail<'_>,
) -> Result<(), ExperimentError> {
    for (p, spec) in cell.planners.iter_mut().zip(planners) {
        let mut keys = spec.keys.clone();
        let mut changed = None;
        for (key, value) in &cell.set {
            if key.is_planner_key() && spec.kind.description.key(key.name()).is_some() {
                keys.insert(key.name().to_string(), value.to_toml());
                changed = Some(*key);
            }
        }
        let Some(last) = changed else { continue };
        p.configured = spec.kind.configure(&keys).map_err(|e| {
            let at = cell.set.iter().map(|(k, _)| *k).find(|k| k.name() == e.path).unwrap_or(last);
            fail(&swept(at), e.message)
        })?;
    }
    Ok(())
}

/// A field count must be a whole number within the sensor crate's limit, for a file
/// with a random field.
pub(super) fn check_field_count(
    file: &ExperimentFile,
    v: SweepValue,
    at: &str,
    fail: &Fail<'_>,
) -> Result<(), ExperimentError> {
    let x = v.number().unwrap_or(f64::NAN);
    if file.scene.field.is_none() {
        return Err(fail(at, "field_count needs a [scene.field]".into()));
    }
    if !(x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x <= sensor::MAX_OBSTACLES as f64) {
        return Err(fail(at, format!("must be a whole number in 0..={}, got {x}", sensor::MAX_OBSTACLES)));
    }
    Ok(())
}

/// A forest density must be finite and non-negative, with a mean tree count within
/// the sensor crate's limit, for a file with a forest.
pub(super) fn check_forest_density(
    file: &ExperimentFile,
    v: SweepValue,
    at: &str,
    fail: &Fail<'_>,
) -> Result<(), ExperimentError> {
    let Some(f) = &file.scene.forest else {
        return Err(fail(at, "forest_density needs a [scene.forest]".into()));
    };
    f.spec(v.number().unwrap_or(f64::NAN), Vec::new()).validate().map_err(|e| fail(at, e.to_string()))
}

/// An obstacle speed must be finite and non-negative and a heading finite, for a file
/// with something to move.
pub(super) fn check_obstacle_motion(
    file: &ExperimentFile,
    scene_movers: bool,
    key: SweepKey,
    v: SweepValue,
    at: &str,
    fail: &Fail<'_>,
) -> Result<(), ExperimentError> {
    let x = v.number().unwrap_or(f64::NAN);
    let field_movers = file.scene.field.as_ref().is_some_and(|f| f.speed.is_some());
    let movers = scene_movers || (key == SweepKey::ObstacleSpeed && field_movers);
    if !movers {
        return Err(fail(at, format!("{key} needs an obstacle with a velocity (or, for the speed, a field speed)")));
    }
    if !x.is_finite() || (key == SweepKey::ObstacleSpeed && x < 0.0) {
        return Err(fail(
            at,
            format!("must be finite{}, got {x}", if key == SweepKey::ObstacleSpeed { " and non-negative" } else { "" }),
        ));
    }
    Ok(())
}

/// Validates every planner's flight configuration of `cell`; an error points at the
/// swept value that set the bad field (`swept(key)`), else at its base value.
pub(super) fn validate_cell(
    cell: &Cell,
    swept: impl Fn(SweepKey) -> String,
    fail: &Fail<'_>,
) -> Result<(), ExperimentError> {
    for p in 0..cell.planners.len() {
        cell.flight(p).validate().map_err(|e| {
            let field = e.field();
            let at = match SweepKey::for_field(field).filter(|k| cell.value(*k).is_some()) {
                Some(key) => swept(key),
                None => base_path(field, p),
            };
            fail(&at, e.to_string())
        })?;
    }
    Ok(())
}

/// Resolves figure `i`: its cells, planners and axes, all checked before any episode
/// runs.
pub(super) fn plot(
    file: &ExperimentFile,
    cells: &[Cell],
    i: usize,
    p: &PlotFile,
    fail: &Fail<'_>,
) -> Result<PlotSpec, ExperimentError> {
    let at = |key: &str| format!("plots[{i}].{key}");
    // A key that does nothing for the figure's kind is refused, not ignored.
    let paths_only = [("panels", p.panels), ("band", p.band), ("detections", p.detections), ("zoom", p.zoom.is_some())];
    let trend_only = [("y", p.y.is_some()), ("series", p.series.is_some())];
    let kind_name = match p.kind {
        PlotKind::Paths => "paths",
        PlotKind::Trend => "trend",
        PlotKind::Outcomes => "outcomes",
        PlotKind::Heatmap => "heatmap",
    };
    let misplaced = match p.kind {
        PlotKind::Paths => trend_only.iter().chain([("x", p.x.is_some())].iter()).find(|k| k.1).map(|k| k.0),
        PlotKind::Trend => paths_only.iter().find(|k| k.1).map(|k| k.0),
        PlotKind::Outcomes | PlotKind::Heatmap => paths_only.iter().chain(trend_only.iter()).find(|k| k.1).map(|k| k.0),
    };
    if let Some(key) = misplaced {
        return Err(fail(&at(key), format!("a {kind_name} figure has no `{key}`")));
    }
    if p.file.is_empty() || p.file.contains(['/', '\\']) || p.file.starts_with('.') || !p.file.ends_with(".png") {
        return Err(fail(&at("file"), format!("must be a plain file name ending in .png, got {:?}", p.file)));
    }
    let names: Vec<String> =
        cells.first().map(|c| c.planners.iter().map(|p| p.name.clone()).collect()).unwrap_or_default();
    let planners = match &p.planners {
        None => (0..names.len()).collect(),
        Some(wanted) => wanted
            .iter()
            .map(|w| {
                names.iter().position(|n| n == w).ok_or_else(|| {
                    fail(&at("planners"), format!("no planner named {w:?} (have: {})", names.join(", ")))
                })
            })
            .collect::<Result<Vec<_>, _>>()?,
    };
    if let Some(sweep) = &p.sweep
        && !cells.iter().any(|c| c.sweep == *sweep)
    {
        let sweeps: Vec<&str> = file.sweep.iter().map(|s| s.name.as_str()).collect();
        return Err(fail(&at("sweep"), format!("no sweep named {sweep:?} (have: {})", sweeps.join(", "))));
    }
    let in_sweep = |c: &Cell| p.sweep.as_ref().is_none_or(|s| *s == c.sweep);
    for key in p.fix.keys() {
        if key.info().kind != ValueKind::Number
            || !cells.iter().filter(|c| in_sweep(c)).any(|c| c.value(*key).is_some())
        {
            return Err(fail(&at("fix"), format!("{key} is not a swept number in the cells this figure shows")));
        }
    }
    let shown: Vec<usize> = (0..cells.len())
        .filter(|&c| {
            in_sweep(&cells[c])
                && p.fix.iter().all(|(k, v)| {
                    cells[c].value(*k).and_then(|x| x.number()).is_some_and(|x| x.to_bits() == v.to_bits())
                })
        })
        .collect();
    if shown.is_empty() {
        return Err(fail(&at("fix"), "no cell has these values".into()));
    }
    let kind = match p.kind {
        PlotKind::Paths => {
            if let Some([[x0, y0], [x1, y1]]) = p.zoom
                && !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite() && x1 > x0 && y1 > y0)
            {
                let why = format!(
                    "[[{x0}, {y0}], [{x1}, {y1}]] is not a window: give [[x0, y0], [x1, y1]] with x1 > x0 and y1 > y0"
                );
                return Err(fail(&at("zoom"), why));
            }
            let clearance = planners.first().and_then(|&q| cells[shown[0]].planners[q].number("clearance"));
            if p.band && !clearance.is_some_and(|c| c > 0.0) {
                let name = planners.first().map_or("none", |&q| cells[shown[0]].planners[q].name.as_str());
                return Err(fail(
                    &at("band"),
                    format!("the band is the first shown planner's clearance, and {name:?} keeps none"),
                ));
            }
            PlotSpecKind::Paths(PathLayers {
                known: p.known,
                estimates: p.estimates,
                panels: p.panels,
                band: p.band,
                detections: p.detections,
                zoom: p.zoom,
            })
        }
        PlotKind::Trend | PlotKind::Outcomes | PlotKind::Heatmap => {
            let x = p.x.unwrap_or(SweepKey::TurnRadius);
            let swept = |key: SweepKey| shown.iter().any(|&c| cells[c].value(key).is_some());
            if x.info().kind != ValueKind::Number || !swept(x) {
                return Err(fail(&at("x"), format!("{x} is not a swept number in the cells this figure shows")));
            }
            if p.kind == PlotKind::Heatmap {
                let kind = PlotSpecKind::Heatmap { x };
                return Ok(PlotSpec { file: p.file.clone(), title: p.title.clone(), cells: shown, planners, kind });
            }
            if p.kind == PlotKind::Outcomes {
                return Ok(PlotSpec {
                    file: p.file.clone(),
                    title: p.title.clone(),
                    cells: shown,
                    planners,
                    kind: PlotSpecKind::Outcomes { x },
                });
            }
            if let Some(s) = p.series.filter(|s| !swept(*s)) {
                return Err(fail(&at("series"), format!("{s} is not swept in the cells this figure shows")));
            }
            let y = p.y.unwrap_or(Metric::FlownLength);
            if y == Metric::ReferenceRatio && file.references.is_empty() {
                return Err(fail(&at("y"), "reference_ratio needs the experiment's `references`".into()));
            }
            PlotSpecKind::Trend { x, y, series: p.series }
        }
    };
    Ok(PlotSpec { file: p.file.clone(), title: p.title.clone(), cells: shown, planners, kind })
}
