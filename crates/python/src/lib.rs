//! `dubins_avoid._native`: the Rust half of the `dubins_avoid` Python package. The
//! Dubins solver (one query, or many on rayon with the GIL released), experiments
//! loaded, run and replayed by the runner's library, and planners written in Python
//! flown by the Rust flight loop (kind `python`). The Python half
//! (`python/dubins_avoid/__init__.py`) turns what this returns into tables and arrays.
//!
//! Every error is a Python exception with the Rust message: `ValueError` for bad
//! input (a pose, a radius, an array's shape, an experiment file with its line and
//! key), `RuntimeError` for a run that failed, with the planner's own exception as its
//! cause when a Python planner raised.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

mod python_planner;

use python_planner::{Follow, Keep, Observation, PythonKind, Steer, Turn};

/// A pose from Python: `(x, y, heading)`, metres and radians, finite.
fn pose(what: &str, p: (f64, f64, f64)) -> PyResult<geometry::Pose> {
    let pose = geometry::Pose::new(p.0, p.1, p.2);
    pose.validate().map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
    Ok(pose)
}

/// A Dubins path: the shortest path of bounded curvature between two poses.
#[pyclass(name = "DubinsPath", module = "dubins_avoid", frozen)]
pub struct PyDubinsPath {
    pub(crate) inner: geometry::DubinsPath,
}

#[pymethods]
impl PyDubinsPath {
    /// Length, metres.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// The word: `"LSL"`, `"RSR"`, `"LSR"`, `"RSL"`, `"RLR"` or `"LRL"`.
    #[getter]
    fn word(&self) -> String {
        self.inner.word().to_string()
    }

    /// Turning radius, metres.
    #[getter]
    fn turn_radius(&self) -> f64 {
        self.inner.turn_radius()
    }

    /// The three pieces as `(kind, length)`: kind `"L"`, `"R"` (arcs) or `"S"`
    /// (a line), length in metres (zero for a piece the path does not need).
    #[getter]
    fn segments(&self) -> Vec<(String, f64)> {
        let word = self.inner.word().to_string();
        word.chars().map(String::from).zip(self.inner.segment_lengths()).collect()
    }

    /// Poses every `step` metres along the path, the end pose last: an array of shape
    /// `(n, 3)` of `x, y` (metres) and heading (radians, unwrapped along the path).
    fn sample<'py>(&self, py: Python<'py>, step: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if !(step.is_finite() && step > 0.0) {
            return Err(PyValueError::new_err(format!("step must be finite and positive, got {step}")));
        }
        let length = self.inner.length();
        let n = (length / step).floor() as usize;
        if n > 100_000_000 {
            return Err(PyValueError::new_err(format!("{n} samples: the step is too small for this path")));
        }
        let mut rows: Vec<Vec<f64>> = (0..=n)
            .map(|i| {
                let p = self.inner.pose_at(i as f64 * step);
                vec![p.position.x, p.position.y, p.heading]
            })
            .collect();
        if (n as f64) * step < length {
            let p = self.inner.end_pose();
            rows.push(vec![p.position.x, p.position.y, p.heading]);
        }
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!("DubinsPath(word={}, length={})", self.inner.word(), self.inner.length())
    }
}

/// The shortest Dubins path from `start` to `goal` (each `(x, y, heading)`, metres and
/// radians) with minimum turning radius `radius` metres.
///
/// Raises `ValueError` for a pose that is not finite or a radius that is not finite
/// and positive (the Rust solver's messages).
#[pyfunction]
fn shortest_path(start: (f64, f64, f64), goal: (f64, f64, f64), radius: f64) -> PyResult<PyDubinsPath> {
    let (s, g) = (pose("start", start)?, pose("goal", goal)?);
    geometry::DubinsPath::shortest(s, g, radius)
        .map(|inner| PyDubinsPath { inner })
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The shortest Dubins lengths, metres, of many queries: `starts` and `goals` are
/// arrays of shape `(n, 3)` (`x, y, heading`), one radius for all. Runs on every core
/// with the GIL released. Raises `ValueError` naming the first bad row.
#[pyfunction]
fn shortest_lengths<'py>(
    py: Python<'py>,
    starts: PyReadonlyArray2<'py, f64>,
    goals: PyReadonlyArray2<'py, f64>,
    radius: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (a, b) = (starts.shape(), goals.shape());
    if a.len() != 2 || a[1] != 3 || b != a {
        return Err(PyValueError::new_err(format!(
            "starts and goals must both have shape (n, 3), got {a:?} and {b:?}"
        )));
    }
    let (starts, goals) = (starts.as_array(), goals.as_array());
    let rows: Vec<[f64; 6]> = (0..a[0])
        .map(|i| [starts[(i, 0)], starts[(i, 1)], starts[(i, 2)], goals[(i, 0)], goals[(i, 1)], goals[(i, 2)]])
        .collect();
    let lengths: Result<Vec<f64>, String> = py.detach(|| {
        rows.par_iter()
            .enumerate()
            .map(|(i, q)| {
                let (s, g) = (geometry::Pose::new(q[0], q[1], q[2]), geometry::Pose::new(q[3], q[4], q[5]));
                geometry::DubinsPath::shortest(s, g, radius).map(|p| p.length()).map_err(|e| format!("row {i}: {e}"))
            })
            .collect()
    });
    lengths.map(|l| PyArray1::from_vec(py, l)).map_err(PyValueError::new_err)
}

/// The kinds an experiment loaded from Python may name: the built-in ones and
/// `python`.
fn registry() -> runner::registry::Registry {
    runner::registry::Registry::new().with::<PythonKind>()
}

/// An experiment file, read and validated.
#[pyclass(name = "_Experiment", module = "dubins_avoid", frozen)]
struct PyExperiment {
    inner: runner::config::Experiment,
}

#[pymethods]
impl PyExperiment {
    /// Its name (the output folder's).
    #[getter]
    fn name(&self) -> String {
        self.inner.file.name.clone()
    }

    /// Episodes: cells x planners x seeds.
    #[getter]
    fn episode_count(&self) -> u64 {
        self.inner.episode_count()
    }

    /// The number of cells.
    #[getter]
    fn cell_count(&self) -> usize {
        self.inner.cells.len()
    }

    /// The planners' names, in the file's order.
    #[getter]
    fn planner_names(&self) -> Vec<String> {
        self.inner.planner_names()
    }

    /// The scene seeds, `(start, count)`.
    #[getter]
    fn seeds(&self) -> (u64, u64) {
        (self.inner.file.seeds.start, self.inner.file.seeds.count)
    }

    /// Runs every episode into `out` as `runner FILE --out OUT` does (the GIL released
    /// while Rust planners fly; a Python planner's episodes take it at every tick),
    /// with `planners` the classes of the experiment's `python` planners. Returns the
    /// output folder.
    #[pyo3(signature = (out, threads=None, resume=false, progress=false, planners=None))]
    fn run(
        &self,
        py: Python<'_>,
        out: PathBuf,
        threads: Option<usize>,
        resume: bool,
        progress: bool,
        planners: Option<Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<PathBuf> {
        let supplied = python_planner::supply(&self.inner, planners.as_ref())?;
        let total = self.inner.episode_count();
        let done = std::sync::atomic::AtomicU64::new(0);
        let tell = |n: u64| {
            let k = done.fetch_add(n, std::sync::atomic::Ordering::Relaxed) + n;
            if progress && (k == total || k.is_multiple_of(256)) {
                eprint!("\r{k}/{total} episodes");
                if k == total {
                    eprintln!();
                }
            }
        };
        let notice = |m: &str| eprintln!("{m}");
        let options = runner::run::RunOptions { out, threads, resume, shard: None, progress: &tell, notice: &notice };
        let result = py.detach(|| runner::run::run(&self.inner, &options));
        drop(supplied);
        match result {
            Ok(finished) => Ok(finished.dir),
            Err(f) => Err(python_planner::raise(py, f.code, &f.error)),
        }
    }

    /// Flies one episode again (its cell, planner index and seed) as `runner fly` does:
    /// the record's `(column, value)` pairs and the per-tick trace as CSV text.
    #[pyo3(signature = (cell, planner, seed, planners=None))]
    fn fly(
        &self,
        py: Python<'_>,
        cell: usize,
        planner: usize,
        seed: u64,
        planners: Option<Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<(Vec<(String, String)>, String)> {
        let e = &self.inner;
        if cell >= e.cells.len() || planner >= e.planners.len() {
            return Err(PyValueError::new_err(format!(
                "no cell {cell} or planner {planner}: the experiment has {} cells and {} planners",
                e.cells.len(),
                e.planners.len()
            )));
        }
        let id = runner::sweep::episodes(e)
            .find(|id| id.cell == cell && id.planner == planner && id.seed == seed)
            .ok_or_else(|| {
                let (start, count) = (e.file.seeds.start, e.file.seeds.count);
                PyValueError::new_err(format!(
                    "seed {seed} is not one of the experiment's ({start}..{})",
                    start + count
                ))
            })?;
        let supplied = python_planner::supply(e, planners.as_ref())?;
        let replayed = py.detach(|| runner::replay::replay(e, id, true, None));
        drop(supplied);
        let r = replayed.map_err(|err| python_planner::raise(py, 1, &err))?;
        let record = r.episode.record.fields().into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        let trace = runner::replay::trace_csv(&r).map_err(|err| PyRuntimeError::new_err(err.to_string()))?;
        let trace = String::from_utf8(trace).map_err(|err| PyRuntimeError::new_err(err.to_string()));
        Ok((record, trace?))
    }
}

/// Reads and validates the experiment file `path`; raises `ValueError` naming the
/// file, line and key of what is wrong.
#[pyfunction]
fn load(path: PathBuf) -> PyResult<PyExperiment> {
    runner::config::Experiment::load_with(&path, &registry())
        .map(|inner| PyExperiment { inner })
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Parses and validates experiment text as if read from `path`.
#[pyfunction]
#[pyo3(signature = (text, path="experiment.toml"))]
fn parse(text: &str, path: &str) -> PyResult<PyExperiment> {
    runner::config::Experiment::parse_with(std::path::Path::new(path), text, &registry())
        .map(|inner| PyExperiment { inner })
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDubinsPath>()?;
    m.add_class::<PyExperiment>()?;
    m.add_class::<Keep>()?;
    m.add_class::<Follow>()?;
    m.add_class::<Turn>()?;
    m.add_class::<Steer>()?;
    m.add_class::<Observation>()?;
    m.add_function(wrap_pyfunction!(shortest_path, m)?)?;
    m.add_function(wrap_pyfunction!(shortest_lengths, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(parse, m)?)?;
    Ok(())
}
