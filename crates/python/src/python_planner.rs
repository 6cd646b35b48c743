//! Planners written in Python, flown by the Rust flight loop: the planner kind
//! `python` (an experiment file names the class with `class = "..."`, and may give it
//! a `params` table), the decisions a Python planner returns, and the observation it
//! is given each tick.
//!
//! A Python planner is a class whose constructor takes the episode's problem (a dict:
//! vehicle, sensor, start, goal, params), with `begin(start, goal)` returning
//! `Follow(path)` (or `None`: no path) and `tick(observation)` returning `Keep()`,
//! `Follow(path)`, `Turn(side)` or `Steer(curvature)`; optionally `counters()`
//! returning `(replans, infeasible_replans, detections)` and a class attribute
//! `senses = False` for a planner that reads no sensor. Its episodes hold the GIL at
//! every call, so they run one at a time; the other planners' episodes run in
//! parallel with the GIL released.
//!
//! When a Python planner raises (or returns something that is not a decision), the
//! flight stops with [`Decision::Fail`], the run stops as an interrupted one (the
//! episodes already written are kept and can be resumed), and the exception is
//! raised again from `Experiment.run`, as the cause of a `RuntimeError` that names the
//! episode.

use std::collections::BTreeMap;
use std::sync::Mutex;

use geometry::{Path, Pose};
use numpy::PyArray1;
use planner::describe::{Description, FIELD_OF_VIEW, Key, Kind, Needs, Problem, RANGE_RATE, RAYS};
use planner::{Begin, Counters, Decision, Planner};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::{Deserialize, Serialize};

use crate::PyDubinsPath;

/// The classes a run was given, by the name `class` gives them.
static SUPPLIED: Mutex<BTreeMap<String, Py<PyAny>>> = Mutex::new(BTreeMap::new());
/// The first exception a Python planner raised in the current run.
static FAILURE: Mutex<Option<PyErr>> = Mutex::new(None);

thread_local! {
    /// Whether this thread has a Python thread state of its own that outlives each
    /// call ([`keep_thread_state`]).
    static KEPT: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Gives the current thread (a worker of the run's pool) a Python thread state that
/// stays between calls. Without one, every `Python::attach` from a thread Python did
/// not make creates a thread state and destroys it on release, and the first call on
/// a fresh one allocates its frame stack: measured, 37 µs of a 38 µs tick went there.
/// Called outside any `Python::attach`, once per thread. The thread state is never
/// freed: a few kilobytes per worker thread of each run that flies a Python planner,
/// reclaimed when the interpreter exits.
#[allow(unsafe_code)]
fn keep_thread_state() {
    KEPT.with(|kept| {
        if !kept.get() {
            // SAFETY: the interpreter is initialised (this runs inside a call from
            // Python), and the thread is not attached to it here (the callers run
            // outside `Python::attach`). `PyGILState_Ensure` makes or finds the
            // thread's state and takes the GIL; `PyEval_SaveThread` releases the GIL
            // and keeps the state, whose count `PyGILState_Ensure` left above zero, so
            // later attaches reuse it instead of making and freeing one each time.
            unsafe {
                let _ = pyo3::ffi::PyGILState_Ensure();
                let _ = pyo3::ffi::PyEval_SaveThread();
            }
            kept.set(true);
        }
    });
}

/// A `python` planner's keys.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PythonConfig {
    /// The name under which `Experiment.run(planners={...})` supplies its class.
    pub(crate) class: String,
    /// Passed to its constructor as `problem["params"]`.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub(crate) params: toml::Table,
}

/// The kind `python`.
pub(crate) struct PythonKind;

impl Kind for PythonKind {
    type Config = PythonConfig;
    const DESCRIPTION: Description = Description {
        name: "python",
        summary: "a planner written in Python, supplied by the dubins_avoid package's Experiment.run(planners=...)",
        keys: &[
            RAYS,
            FIELD_OF_VIEW,
            RANGE_RATE,
            Key { name: "class", unit: "", what: "the name its class is supplied under" },
            Key { name: "params", unit: "", what: "a table passed to its constructor as problem[\"params\"]" },
        ],
        needs: Needs { senses: true, knows_map: false, range_rates: true, moving: true },
    };

    fn build<'w>(config: &PythonConfig, problem: &Problem<'w>) -> Box<dyn Planner + 'w> {
        keep_thread_state();
        Box::new(Python::attach(|py| PyPlanner::new(py, config, problem)))
    }
}

/// Keeps the classes of a run's `python` planners while it runs; forgets them and the
/// run's failure when dropped.
pub(crate) struct Supplied;

impl Drop for Supplied {
    fn drop(&mut self) {
        lock(&SUPPLIED).clear();
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Checks that `planners` supplies every class the experiment's `python` planners
/// name, and keeps them for the run.
///
/// # Errors
/// `ValueError` naming a class that is not supplied or not callable.
pub(crate) fn supply(
    experiment: &runner::config::Experiment,
    planners: Option<&Bound<'_, PyDict>>,
) -> PyResult<Supplied> {
    let mut supplied = BTreeMap::new();
    for p in experiment.planners.iter().filter(|p| p.kind.name() == "python") {
        let Some(class) = p.keys.get("class").and_then(|c| c.as_str()) else { continue };
        let given = planners.map(|d| d.get_item(class)).transpose()?.flatten();
        let Some(cls) = given else {
            return Err(PyValueError::new_err(format!(
                "planner {:?} names class {class:?}: pass it as planners={{{class:?}: YourPlanner}}",
                p.name
            )));
        };
        if !cls.is_callable() {
            return Err(PyValueError::new_err(format!("planners[{class:?}] is not a class: {}", cls.repr()?)));
        }
        supplied.insert(class.to_string(), cls.unbind());
    }
    *lock(&FAILURE) = None;
    *lock(&SUPPLIED) = supplied;
    Ok(Supplied)
}

/// The Python exception of a failed run (exit code 2: bad input), with the planner's
/// own exception as its cause when a Python planner raised.
pub(crate) fn raise(py: Python<'_>, code: u8, error: &anyhow::Error) -> PyErr {
    let message = format!("{error:#}");
    if let Some(cause) = lock(&FAILURE).take() {
        let e = PyRuntimeError::new_err(message);
        e.set_cause(py, Some(cause));
        return e;
    }
    if code == 2 { PyValueError::new_err(message) } else { PyRuntimeError::new_err(message) }
}

/// A TOML value as a Python object.
fn to_python<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => x.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let items = a.iter().map(|x| to_python(py, x)).collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => table(py, t)?.into_any(),
    })
}

fn table<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, to_python(py, v)?)?;
    }
    Ok(d)
}

fn pose_tuple(p: Pose) -> (f64, f64, f64) {
    (p.position.x, p.position.y, p.heading)
}

/// What a Python planner's constructor is given.
fn problem_dict<'py>(py: Python<'py>, config: &PythonConfig, p: &Problem<'_>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("speed", p.vehicle.speed)?;
    d.set_item("turn_radius", p.vehicle.turn_radius)?;
    d.set_item("body_radius", p.vehicle.body_radius)?;
    d.set_item("sensor_range", p.sensor.range)?;
    d.set_item("rays", p.sensor.rays)?;
    d.set_item("field_of_view", p.sensor.field_of_view)?;
    d.set_item("range_rate", p.sensor.range_rate)?;
    d.set_item("start", pose_tuple(p.start))?;
    d.set_item("goal", pose_tuple(p.goal))?;
    d.set_item("params", table(py, &config.params)?)?;
    Ok(d)
}

/// One episode's Python planner.
struct PyPlanner {
    /// The instance (`None` if it could not be made).
    obj: Option<Py<PyAny>>,
    /// Why it stopped, once it has.
    failed: Option<String>,
    counters: Counters,
    has_counters: bool,
    senses: bool,
}

impl PyPlanner {
    fn new(py: Python<'_>, config: &PythonConfig, problem: &Problem<'_>) -> PyPlanner {
        let mut planner =
            PyPlanner { obj: None, failed: None, counters: Counters::default(), has_counters: false, senses: true };
        let made = (|| -> PyResult<Py<PyAny>> {
            let cls = lock(&SUPPLIED).get(&config.class).map(|c| c.clone_ref(py)).ok_or_else(|| {
                PyValueError::new_err(format!("class {:?} was not supplied to this run", config.class))
            })?;
            let obj = cls.call1(py, (problem_dict(py, config, problem)?,))?;
            let b = obj.bind(py);
            planner.has_counters = b.hasattr("counters")?;
            if b.hasattr("senses")? {
                planner.senses = b.getattr("senses")?.extract()?;
            }
            Ok(obj)
        })();
        match made {
            Ok(obj) => planner.obj = Some(obj),
            Err(e) => {
                planner.fail(py, e);
            }
        }
        planner
    }

    /// Keeps the first exception for the run and returns the flight's message.
    fn fail(&mut self, py: Python<'_>, e: PyErr) -> String {
        let message = match e.traceback(py).and_then(|t| t.format().ok()) {
            Some(trace) => format!("{e}\n{trace}"),
            None => e.to_string(),
        };
        let mut first = lock(&FAILURE);
        if first.is_none() {
            *first = Some(e);
        }
        self.failed = Some(message.clone());
        message
    }

    fn read_counters(&mut self, obj: &Bound<'_, PyAny>) -> PyResult<()> {
        if self.has_counters {
            let (replans, infeasible_replans, detections): (u32, u32, u32) = obj.call_method0("counters")?.extract()?;
            self.counters = Counters { replans, infeasible_replans, detections };
        }
        Ok(())
    }
}

/// `Follow`'s path, which must start at the pose the vehicle is at.
fn follow(path: &Path, pose: Pose) -> PyResult<Decision> {
    let at = path.start_pose().unwrap_or(pose);
    let off = at.position.distance(pose.position);
    let turned = geometry::wrap_pi(at.heading - pose.heading).abs();
    if off > 1e-6 || turned > 1e-9 {
        return Err(PyValueError::new_err(format!(
            "Follow's path starts at ({}, {}, {}), not at the vehicle's pose ({}, {}, {}): plan from observation.pose",
            at.position.x, at.position.y, at.heading, pose.position.x, pose.position.y, pose.heading
        )));
    }
    Ok(Decision::Follow(path.clone()))
}

/// A decision returned by Python.
fn decision(d: &Bound<'_, PyAny>, pose: Pose) -> PyResult<Decision> {
    if d.extract::<PyRef<'_, Keep>>().is_ok() {
        return Ok(Decision::Keep);
    }
    if let Ok(f) = d.extract::<PyRef<'_, Follow>>() {
        return follow(&f.path, pose);
    }
    if let Ok(t) = d.extract::<PyRef<'_, Turn>>() {
        return Ok(Decision::Turn(t.turn));
    }
    if let Ok(s) = d.extract::<PyRef<'_, Steer>>() {
        return Ok(Decision::Steer(s.curvature));
    }
    Err(PyTypeError::new_err(format!(
        "tick returned {}, not a decision: Keep(), Follow(path), Turn(\"left\" or \"right\") or Steer(curvature)",
        d.repr()?
    )))
}

impl Planner for PyPlanner {
    fn begin(&mut self, start: Pose, goal: Pose) -> Begin {
        if self.failed.is_some() {
            return Begin::Fail;
        }
        Python::attach(|py| {
            let obj = self.obj.as_ref().expect("made when not failed").clone_ref(py);
            let begun = (|| -> PyResult<Begin> {
                let b = obj.bind(py).call_method1("begin", (pose_tuple(start), pose_tuple(goal)))?;
                if b.is_none() {
                    return Ok(Begin::NoPath);
                }
                if let Ok(p) = b.extract::<PyRef<'_, PyDubinsPath>>() {
                    return Ok(Begin::Follow(p.inner.to_path()));
                }
                match decision(&b, start)? {
                    Decision::Follow(path) => Ok(Begin::Follow(path)),
                    _ => Err(PyTypeError::new_err(format!(
                        "begin returned {}: return Follow(path), or None for no path",
                        b.repr()?
                    ))),
                }
            })();
            begun.unwrap_or_else(|e| {
                self.fail(py, e);
                Begin::Fail
            })
        })
    }

    fn senses(&self) -> bool {
        self.senses
    }

    fn tick(&mut self, o: &planner::Observation<'_>) -> Decision {
        if self.failed.is_some() {
            return Decision::Fail;
        }
        Python::attach(|py| {
            let obj = self.obj.as_ref().expect("made when not failed").clone_ref(py);
            let decided = (|| -> PyResult<Decision> {
                let observation = Py::new(py, Observation::new(py, o))?;
                let d = obj.bind(py).call_method1("tick", (observation,))?;
                let d = decision(&d, o.pose)?;
                self.read_counters(obj.bind(py))?;
                Ok(d)
            })();
            decided.unwrap_or_else(|e| {
                self.fail(py, e);
                Decision::Fail
            })
        })
    }

    fn counters(&self) -> Counters {
        self.counters
    }

    fn failure(&self) -> Option<String> {
        self.failed.clone()
    }
}

/// Go on with the current path, turn or steering.
#[pyclass(module = "dubins_avoid", frozen)]
pub struct Keep;

#[pymethods]
impl Keep {
    #[new]
    fn new() -> Keep {
        Keep
    }

    fn __repr__(&self) -> &'static str {
        "Keep()"
    }
}

/// Fly this path from the vehicle's pose (a `DubinsPath` planned from
/// `observation.pose`; it must turn no tighter than the vehicle's radius).
#[pyclass(module = "dubins_avoid", frozen)]
pub struct Follow {
    path: Path,
}

#[pymethods]
impl Follow {
    #[new]
    fn new(path: PyRef<'_, PyDubinsPath>) -> Follow {
        Follow { path: path.inner.to_path() }
    }

    fn __repr__(&self) -> String {
        format!("Follow(<path of {} m>)", self.path.length())
    }
}

/// Turn at the full rate (curvature 1/r), `"left"` or `"right"`.
#[pyclass(module = "dubins_avoid", frozen)]
pub struct Turn {
    turn: geometry::Turn,
}

#[pymethods]
impl Turn {
    #[new]
    fn new(side: &str) -> PyResult<Turn> {
        let turn = match side {
            "left" => geometry::Turn::Left,
            "right" => geometry::Turn::Right,
            other => return Err(PyValueError::new_err(format!("Turn takes \"left\" or \"right\", got {other:?}"))),
        };
        Ok(Turn { turn })
    }

    fn __repr__(&self) -> String {
        format!("Turn({:?})", if self.turn == geometry::Turn::Left { "left" } else { "right" })
    }
}

/// Steer at `curvature` (1/m, positive to the left) from now on, clamped to the
/// vehicle's `[-1/r, 1/r]`.
#[pyclass(module = "dubins_avoid", frozen)]
pub struct Steer {
    curvature: f64,
}

#[pymethods]
impl Steer {
    #[new]
    fn new(curvature: f64) -> Steer {
        Steer { curvature }
    }

    fn __repr__(&self) -> String {
        format!("Steer({})", self.curvature)
    }
}

/// What a Python planner is told each tick: the time (s), the pose `(x, y, heading)`
/// (m, rad), the hits in ray order as arrays (`bearing` from the heading, rad;
/// `distance`, m; the hit point `x`, `y`, m; `range_rate`, m/s, NaN without range
/// rates) and how the vehicle turned in the last tick (`"left"`, `"right"` or `None`).
#[pyclass(module = "dubins_avoid", frozen, get_all)]
pub struct Observation {
    time: f64,
    pose: (f64, f64, f64),
    bearing: Py<PyArray1<f64>>,
    distance: Py<PyArray1<f64>>,
    x: Py<PyArray1<f64>>,
    y: Py<PyArray1<f64>>,
    range_rate: Py<PyArray1<f64>>,
    turn_flown: Option<&'static str>,
}

impl Observation {
    fn new(py: Python<'_>, o: &planner::Observation<'_>) -> Observation {
        let column = |f: &dyn Fn(&sensor::Reading) -> f64| PyArray1::from_iter(py, o.hits.iter().map(f)).unbind();
        Observation {
            time: o.time,
            pose: pose_tuple(o.pose),
            bearing: column(&|r| r.bearing),
            distance: column(&|r| r.hit.distance),
            x: column(&|r| r.hit.point.x),
            y: column(&|r| r.hit.point.y),
            range_rate: column(&|r| r.range_rate.unwrap_or(f64::NAN)),
            turn_flown: o.turn_flown.map(|t| if t == geometry::Turn::Left { "left" } else { "right" }),
        }
    }
}

#[pymethods]
impl Observation {
    fn __repr__(&self) -> String {
        format!("Observation(time={}, pose={:?})", self.time, self.pose)
    }
}
