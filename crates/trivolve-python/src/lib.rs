//! `trivolve._native`: the in-process optimizer and evaluator for Python.
//!
//! A thin layer over `trivolve-run`, the same code `trivolve optimize` runs,
//! so that `trivolve.optimize(...)` gives the CLI's BEST.json byte for byte.
//! The Python side (`trivolve/in_process.py`) checks shapes, converts numpy
//! arrays to raw native-endian bytes (f64 points, u32 triangles) and back,
//! and spells the options as keyword arguments; everything a value can be
//! refused for is decided here, by the CLI's rules and with its messages
//! (naming the keyword instead of the flag), raised as `ValueError`.
//!
//! The run happens on threads of its own with the GIL released; the calling
//! thread waits for epochs, calls the progress callback and checks for
//! signals, so Ctrl-C stops the run at its next safe point with its best.

use std::sync::{mpsc, Mutex};
use std::time::Duration;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use trivolve_criteria::{evaluate_all, Evaluator};
use trivolve_evolve::{StopFlag, StopReason};
use trivolve_geom::{DuplicatePolicy, Point, PointSet, Triangulation};
use trivolve_run::{
    best_json, Choice, CrossoverArg, InitKindArg, NormalizeArg, Plan, Preset, RunError, RunOptions, Start, TimeLimit,
    TopologyArg, VertexOrderArg,
};

/// How often the waiting thread looks for signals (Ctrl-C) while no epoch ends.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

fn value_error(e: RunError) -> PyErr {
    PyValueError::new_err(e.keyword_message())
}

/// `bytes` as points: consecutive native-endian f64 pairs.
fn points_from_bytes(bytes: &[u8]) -> PyResult<Vec<Point>> {
    if !bytes.len().is_multiple_of(16) {
        return Err(PyValueError::new_err("points: expected pairs of 8-byte floats"));
    }
    let f = |b: &[u8]| f64::from_ne_bytes(b.try_into().unwrap_or_default());
    Ok(bytes.chunks_exact(16).map(|c| Point::new(f(&c[..8]), f(&c[8..]))).collect())
}

fn point_set(bytes: &[u8], policy: DuplicatePolicy) -> PyResult<PointSet> {
    PointSet::with_policy(points_from_bytes(bytes)?, policy)
        .map(|d| d.points)
        .map_err(|e| PyValueError::new_err(format!("points: {e}")))
}

fn floats_to_bytes(values: impl Iterator<Item = f64>) -> Vec<u8> {
    values.flat_map(f64::to_ne_bytes).collect()
}

/// Reads one option of `dict` into `slot` (absent or None: left as it is).
fn take<'py, T: FromPyObjectOwned<'py>>(dict: &Bound<'py, PyDict>, key: &str, slot: &mut T) -> PyResult<()> {
    if let Some(value) = dict.get_item(key)?.filter(|v| !v.is_none()) {
        *slot =
            value.extract::<T>().map_err(|e| PyValueError::new_err(format!("{key}: {}", Into::<PyErr>::into(e))))?;
    }
    Ok(())
}

/// Reads a choice option spelt as the CLI spells it (`preset="paper"`).
fn take_choice<T: Choice>(dict: &Bound<'_, PyDict>, key: &str, slot: &mut Option<T>) -> PyResult<()> {
    let mut text: Option<String> = None;
    take(dict, key, &mut text)?;
    if let Some(text) = text {
        *slot = Some(T::from_name(&text).map_err(value_error)?);
    }
    Ok(())
}

/// The run options in `dict`, keyed by the CLI's flags in snake case;
/// an unknown key is refused.
fn run_options(dict: &Bound<'_, PyDict>) -> PyResult<RunOptions> {
    const KEYS: [&str; 31] = [
        "objective",
        "normalize",
        "preset",
        "population",
        "generations",
        "pc",
        "pm",
        "crossover",
        "tournament",
        "elitism",
        "init_kind",
        "init_p_flip",
        "islands",
        "migration_interval",
        "migrants",
        "topology",
        "seed",
        "stagnation",
        "time_limit",
        "target",
        "initial",
        "local_p",
        "windows",
        "window_size",
        "descent_flips",
        "edge_insertions",
        "vertex_windows",
        "vertex_window_max",
        "no_local",
        "no_partition_crossover",
        "vertex_order",
    ];
    for key in dict.keys() {
        let key: String = key.extract()?;
        if !KEYS.contains(&key.as_str()) {
            return Err(PyValueError::new_err(format!("unknown option '{key}' (valid: {})", KEYS.join(", "))));
        }
    }
    let mut o = RunOptions::default();
    take(dict, "objective", &mut o.objective)?;
    take_choice::<NormalizeArg>(dict, "normalize", &mut o.normalize)?;
    let mut preset = None;
    take_choice::<Preset>(dict, "preset", &mut preset)?;
    o.preset = preset.unwrap_or(o.preset);
    take(dict, "population", &mut o.population)?;
    take(dict, "generations", &mut o.generations)?;
    take(dict, "pc", &mut o.pc)?;
    take(dict, "pm", &mut o.pm)?;
    take_choice::<CrossoverArg>(dict, "crossover", &mut o.crossover)?;
    take(dict, "tournament", &mut o.tournament)?;
    take(dict, "elitism", &mut o.elitism)?;
    take_choice::<InitKindArg>(dict, "init_kind", &mut o.init_kind)?;
    take(dict, "init_p_flip", &mut o.init_p_flip)?;
    take(dict, "islands", &mut o.islands)?;
    take(dict, "migration_interval", &mut o.migration_interval)?;
    take(dict, "migrants", &mut o.migrants)?;
    take_choice::<TopologyArg>(dict, "topology", &mut o.topology)?;
    take_choice::<VertexOrderArg>(dict, "vertex_order", &mut o.vertex_order)?;
    take(dict, "seed", &mut o.seed)?;
    take(dict, "stagnation", &mut o.stagnation)?;
    take(dict, "time_limit", &mut o.time_limit)?;
    take(dict, "target", &mut o.target)?;
    take(dict, "initial", &mut o.initial)?;
    take(dict, "local_p", &mut o.local_p)?;
    take(dict, "windows", &mut o.windows)?;
    take(dict, "window_size", &mut o.window_size)?;
    take(dict, "descent_flips", &mut o.descent_flips)?;
    take(dict, "edge_insertions", &mut o.edge_insertions)?;
    take(dict, "vertex_windows", &mut o.vertex_windows)?;
    take(dict, "vertex_window_max", &mut o.vertex_window_max)?;
    take(dict, "no_local", &mut o.no_local)?;
    take(dict, "no_partition_crossover", &mut o.no_partition_crossover)?;
    Ok(o)
}

/// Optimizes `points` (native-endian f64 pairs) with `options` (see
/// `run_options`) on `threads` threads (None or 0: all cores, as `--threads`), calling
/// `progress(generation, best_cost)` after every epoch. Returns a dict of
/// the result; its `"error"` is the exception (KeyboardInterrupt, or one
/// the callback raised) that stopped the run early, else None.
#[pyfunction]
#[pyo3(signature = (points, options, threads=None, progress=None))]
fn optimize<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyBytes>,
    options: &Bound<'py, PyDict>,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let options = run_options(options)?;
    // Bad options are refused before the points are looked at, as in the CLI.
    let spec = options.resolve().map_err(value_error)?;
    options.initial(&spec.objective).map_err(value_error)?;
    let stop = StopFlag::new();
    let _time_limit = spec.termination.time_limit.map(|limit| TimeLimit::arm(&stop, limit));
    let points = point_set(points.as_bytes(), DuplicatePolicy::Merge)?;
    let plan = Plan::new(&options, points.len()).map_err(value_error)?;

    let (epochs, epoch_ends) = mpsc::channel::<(u64, f64)>();
    // Waited on with the GIL released, so from a closure that must be Send:
    // a receiver is, a reference to one is not, a reference to its mutex is.
    let epoch_ends = Mutex::new(epoch_ends);
    let mut early: Option<PyErr> = None;
    let outcome = std::thread::scope(|scope| {
        let (plan, points, stop) = (&plan, &points, &stop);
        let run = scope.spawn(move || {
            let epochs = epochs;
            plan.execute(
                points,
                Start::Fresh { warm: None },
                threads,
                stop,
                || {},
                |_, p| {
                    // The receiver lives until the run ends; a failed send cannot happen.
                    let _ = epochs.send((p.generation, p.best_cost));
                },
            )
        });
        loop {
            let next = py.detach(|| {
                // Nothing panics while holding the lock: it cannot be poisoned.
                epoch_ends.lock().unwrap_or_else(|p| p.into_inner()).recv_timeout(SIGNAL_POLL)
            });
            match next {
                Ok((generation, best)) => {
                    if let Some(callback) = &progress {
                        if let Err(e) = callback.call1(py, (generation, best)) {
                            early.get_or_insert(e);
                            stop.raise(StopReason::Interrupted);
                        }
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            if early.is_none() {
                if let Err(e) = py.check_signals() {
                    early = Some(e);
                    stop.raise(StopReason::Interrupted);
                }
            }
        }
        py.detach(|| run.join())
    });
    let outcome = outcome
        .map_err(|_| PyRuntimeError::new_err("trivolve: the optimizer panicked (a bug: please report it)"))?
        .map_err(value_error)?;
    let (result, spec) = (&outcome.result, &plan.spec);
    let best = &result.best.tri;
    let out = PyDict::new(py);
    out.set_item("points", PyBytes::new(py, &floats_to_bytes(best.points().points().iter().flat_map(|p| [p.x, p.y]))))?;
    let triangles: Vec<u8> = best.triangles().iter().flatten().flat_map(|v| v.to_ne_bytes()).collect();
    out.set_item("triangles", PyBytes::new(py, &triangles))?;
    out.set_item("cost", result.best.cost)?;
    out.set_item("criteria", evaluate_all(best).iter().map(|(c, v)| (c.code(), *v)).collect::<Vec<_>>())?;
    let stats = PyList::empty(py);
    for island in &result.stats {
        let rows: Vec<_> = island
            .iter()
            .map(|s| {
                (s.generation, s.best_ever, s.best, s.mean, s.worst, s.crossovers, s.crossovers_incomplete, s.flips)
            })
            .collect();
        stats.append(rows)?;
    }
    out.set_item("stats", stats)?;
    out.set_item("stop_reason", result.stop.name())?;
    out.set_item("generations", result.generations)?;
    out.set_item("best_island", result.best_island)?;
    out.set_item("initial_best_cost", result.initial_best.cost)?;
    out.set_item("objective", spec.objective.to_string())?;
    out.set_item("seed", spec.seed)?;
    out.set_item("evolve_seconds", result.elapsed.as_secs_f64())?;
    out.set_item("best_json", best_json(result, spec))?;
    out.set_item("error", early.map(|e| e.into_value(py)))?;
    Ok(out)
}

/// The cost of `objective` (normalized as `normalize` or its own
/// `;normalize=` says) and every criterion, in `Criterion::ALL` order, of
/// the triangulation `triangles` (native-endian u32 triples) of `points`,
/// as `trivolve eval MESH --objective ... --json` computes them.
#[pyfunction]
#[pyo3(signature = (points, triangles, objective, normalize=None))]
fn evaluate(
    points: &Bound<'_, PyBytes>,
    triangles: &Bound<'_, PyBytes>,
    objective: &str,
    normalize: Option<&str>,
) -> PyResult<(f64, Vec<(&'static str, f64)>)> {
    let normalize = normalize.map(NormalizeArg::from_name).transpose().map_err(value_error)?;
    let objective = trivolve_run::objective(objective, normalize).map_err(value_error)?;
    // The triangles index the points as given: duplicates cannot be merged away.
    let points = point_set(points.as_bytes(), DuplicatePolicy::Refuse)?;
    let bytes = triangles.as_bytes();
    if !bytes.len().is_multiple_of(12) {
        return Err(PyValueError::new_err("triangles: expected triples of 4-byte vertex indices"));
    }
    let u = |b: &[u8]| u32::from_ne_bytes(b.try_into().unwrap_or_default());
    let tris: Vec<[u32; 3]> = bytes.chunks_exact(12).map(|c| [u(&c[..4]), u(&c[4..8]), u(&c[8..])]).collect();
    let t = Triangulation::from_triangles(points, tris)
        .map_err(|e| PyValueError::new_err(format!("triangles: not a valid triangulation: {e}")))?;
    let cost = Evaluator::new(&objective, t.points()).cost(&t);
    Ok((cost, evaluate_all(&t).iter().map(|(c, v)| (c.code(), *v)).collect()))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
