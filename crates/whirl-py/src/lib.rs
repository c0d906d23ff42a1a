//! `whirl._whirl`: the Python face of the library (PyO3 + numpy), wrapped by
//! the `whirl` package in `python/whirl`. Thin: every function calls the same
//! library code as the CLI. Results are numpy arrays and plain dicts; errors
//! are `whirl.WhirlError` subclasses (`InputError` for models and arguments,
//! `SolveError` for analyses). Rust work runs with the GIL released; a long
//! run (simulate, sweep) polls for Ctrl-C and stops cleanly
//! (`KeyboardInterrupt` after the worker has stopped).

use numpy::{IntoPyArray, PyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sha2::{Digest, Sha256};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use whirl::model::Model as CoreModel;
use whirl::sweep::{Mode, Param, Revolutions, Sweep};

create_exception!(
    _whirl,
    WhirlError,
    PyException,
    "Base class of every whirl error."
);
create_exception!(
    _whirl,
    InputError,
    WhirlError,
    "A model file, a model field or an argument is not acceptable (file, field and reason in the message)."
);
create_exception!(
    _whirl,
    SolveError,
    WhirlError,
    "An analysis failed (singular system, diverged run, output not written)."
);

fn input(e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(e.to_string())
}

fn solve_err(e: whirl::SolveError) -> PyErr {
    match e {
        whirl::SolveError::Input(i) => InputError::new_err(i.to_string()),
        whirl::SolveError::Argument { .. } => InputError::new_err(e.to_string()),
        other => SolveError::new_err(other.to_string()),
    }
}

/// A validated model (immutable: `set` returns a changed copy).
#[pyclass(module = "whirl._whirl", name = "Model", frozen)]
#[derive(Clone)]
struct Model {
    inner: CoreModel,
    /// File it came from, or `<string>`.
    source: String,
    /// SHA-256 of the source text (the sweep manifest's model hash).
    sha256: String,
}

#[pymethods]
impl Model {
    /// Read, parse and validate a model file (with its includes).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Model> {
        let inner = CoreModel::from_file(&path).map_err(input)?;
        let src = std::fs::read(&path).unwrap_or_default();
        Ok(Model {
            inner,
            source: path.display().to_string(),
            sha256: format!("{:x}", Sha256::digest(&src)),
        })
    }

    /// Parse and validate a model from TOML text (no includes).
    #[staticmethod]
    fn loads(text: &str) -> PyResult<Model> {
        let inner = CoreModel::from_toml_str(text, "<string>").map_err(input)?;
        Ok(Model {
            inner,
            source: "<string>".into(),
            sha256: format!("{:x}", Sha256::digest(text.as_bytes())),
        })
    }

    /// A copy with the number at a dotted path (`speed.rpm`,
    /// `contact[0].clearance`, …) set to `value`, validated.
    fn set(&self, path: &str, value: f64) -> PyResult<Model> {
        let inner = whirl::model::path::set_number(&self.inner, path, value).map_err(input)?;
        Ok(Model {
            inner,
            source: self.source.clone(),
            sha256: self.sha256.clone(),
        })
    }

    /// The number at a dotted path, or None.
    fn get(&self, path: &str) -> Option<f64> {
        whirl::model::path::get_number(&self.inner, path)
    }

    /// The model as TOML text (includes resolved): what to send to another
    /// process.
    fn to_toml(&self) -> PyResult<String> {
        let mut m = self.inner.clone();
        m.include.clear(); // resolved already
        toml::to_string(&m).map_err(|e| SolveError::new_err(e.to_string()))
    }

    /// Where the model came from.
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// SHA-256 of the model's source text.
    #[getter]
    fn sha256(&self) -> String {
        self.sha256.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "whirl.Model({:?}, name={:?})",
            self.source, self.inner.meta.name
        )
    }
}

/// Run `work` on a worker thread with the GIL released, polling for Ctrl-C
/// every 50 ms; on Ctrl-C set `cancel`, wait for the worker, raise
/// KeyboardInterrupt.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    cancel: Arc<AtomicBool>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let handle = std::thread::spawn(work);
    loop {
        let finished = py.allow_threads(|| {
            let t0 = std::time::Instant::now();
            while !handle.is_finished() && t0.elapsed() < Duration::from_millis(50) {
                std::thread::sleep(Duration::from_millis(2));
            }
            handle.is_finished()
        });
        if finished {
            break;
        }
        if let Err(e) = py.check_signals() {
            cancel.store(true, Ordering::Relaxed);
            let _ = py.allow_threads(|| handle.join());
            // KeyboardInterrupt (or whatever a signal handler raised)
            return Err(e);
        }
    }
    handle
        .join()
        .map_err(|_| SolveError::new_err("the worker thread panicked"))
}

/// Modes at one speed: dict of numpy arrays (natural and damped frequency
/// in Hz, damping ratio, log decrement, forward fraction) and the whirl
/// directions. Ball bearings are linearised about the static equilibrium
/// under gravity, as in `whirl modal` (also in `campbell`, `unbalance`).
#[pyfunction]
#[pyo3(signature = (model, speed_rpm = 0.0, modes = 8))]
fn modal<'py>(
    py: Python<'py>,
    model: &Model,
    speed_rpm: f64,
    modes: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let m = model.inner.clone();
    let res = py
        .allow_threads(move || {
            let (sys, _) = whirl::build_linear_system(&m)?;
            let mut solver = whirl::solve::modal::ModalSolver::new(&sys, modes)?;
            solver.solve(whirl::rpm_to_rad_s(speed_rpm))
        })
        .map_err(solve_err)?;
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&whirl::solve::modal::Mode) -> f64| -> Vec<f64> {
        res.modes.iter().map(f).collect()
    };
    d.set_item(
        "natural_frequency_hz",
        col(&|m| m.natural_frequency_hz).into_pyarray(py),
    )?;
    d.set_item(
        "damped_frequency_hz",
        col(&|m| m.damped_frequency_hz).into_pyarray(py),
    )?;
    d.set_item("damping_ratio", col(&|m| m.damping_ratio).into_pyarray(py))?;
    d.set_item("log_dec", col(&|m| m.log_dec).into_pyarray(py))?;
    d.set_item(
        "forward_fraction",
        col(&|m| m.forward_fraction).into_pyarray(py),
    )?;
    let whirl: Vec<String> = res
        .modes
        .iter()
        .map(|m| format!("{:?}", m.whirl).to_lowercase())
        .collect();
    d.set_item("whirl", whirl)?;
    d.set_item("speed_rpm", speed_rpm)?;
    Ok(d)
}

/// Campbell diagram over `speeds_rpm` (increasing): dict with `speeds_rpm`,
/// `frequency_hz` and `damping_ratio` (modes × speeds numpy arrays, one row
/// per tracked branch), `critical_speeds` (list of dicts: speed_rpm,
/// frequency_hz, whirl, damping_ratio) for excitation `order`.
#[pyfunction]
#[pyo3(signature = (model, speeds_rpm, modes = 8, order = 1.0))]
fn campbell<'py>(
    py: Python<'py>,
    model: &Model,
    speeds_rpm: Vec<f64>,
    modes: usize,
    order: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let m = model.inner.clone();
    let c = py
        .allow_threads(move || {
            let (sys, _) = whirl::build_linear_system(&m)?;
            whirl::solve::campbell::campbell(&sys, &speeds_rpm, modes, order)
        })
        .map_err(solve_err)?;
    let d = PyDict::new(py);
    d.set_item("speeds_rpm", c.speeds_rpm.clone().into_pyarray(py))?;
    let rows = |f: &dyn Fn(&whirl::solve::campbell::Branch) -> Vec<f64>| -> Vec<Vec<f64>> {
        c.branches.iter().map(f).collect()
    };
    let freq = numpy::PyArray2::from_vec2(py, &rows(&|b| b.frequency_hz.clone()))
        .map_err(|e| SolveError::new_err(e.to_string()))?;
    let zeta = numpy::PyArray2::from_vec2(py, &rows(&|b| b.damping_ratio.clone()))
        .map_err(|e| SolveError::new_err(e.to_string()))?;
    d.set_item("frequency_hz", freq)?;
    d.set_item("damping_ratio", zeta)?;
    let crit = PyList::empty(py);
    for k in &c.critical_speeds {
        let e = PyDict::new(py);
        e.set_item("speed_rpm", k.speed_rpm)?;
        e.set_item("frequency_hz", k.frequency_hz)?;
        e.set_item("whirl", format!("{:?}", k.whirl).to_lowercase())?;
        e.set_item("damping_ratio", k.damping_ratio)?;
        crit.append(e)?;
    }
    d.set_item("critical_speeds", crit)?;
    Ok(d)
}

/// Steady unbalance response at rotor `nodes` (1-based, rotor 0) over
/// `speeds_rpm`: dict of node label → dict with complex numpy arrays `y`, `z`
/// (m) and `speeds_rpm`.
#[pyfunction]
fn unbalance<'py>(
    py: Python<'py>,
    model: &Model,
    speeds_rpm: Vec<f64>,
    nodes: Vec<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = model.inner.clone();
    let pairs: Vec<(usize, usize)> = nodes.iter().map(|&n| (0, n)).collect();
    let r = py
        .allow_threads(move || {
            let (sys, _) = whirl::build_linear_system(&m)?;
            whirl::solve::unbalance::unbalance_response(&sys, &speeds_rpm, &pairs)
        })
        .map_err(solve_err)?;
    let d = PyDict::new(py);
    d.set_item("speeds_rpm", r.speeds_rpm.clone().into_pyarray(py))?;
    for n in &r.nodes {
        let e = PyDict::new(py);
        e.set_item("y", n.y.clone().into_pyarray(py))?;
        e.set_item("z", n.z.clone().into_pyarray(py))?;
        d.set_item(&n.label, e)?;
    }
    Ok(d)
}

/// A transient run of a model with a [solver] section: dict with `t`
/// (numpy), `channels` (name → numpy array), `status`, `diagnosis`,
/// `steps`, `energy_residual`, `contacts` (per contact: fraction, impacts,
/// longest contact, max and mean normal force).
#[pyfunction]
fn simulate<'py>(py: Python<'py>, model: &Model) -> PyResult<Bound<'py, PyDict>> {
    let m = model.inner.clone();
    let cancel = Arc::new(AtomicBool::new(false));
    let c2 = cancel.clone();
    let r = interruptible(py, cancel.clone(), move || {
        let sys = whirl::build_system(&m)?;
        let mut run = whirl::solve::problem::TransientProblem::from_model(&m, &sys)?;
        run.set_control(whirl::solve::transient::Control {
            cancel: Some(c2),
            progress: None,
        });
        run.run(&sys)
    })?
    .map_err(solve_err)?;
    let d = PyDict::new(py);
    d.set_item("t", r.t.clone().into_pyarray(py))?;
    let ch = PyDict::new(py);
    for (p, x) in &r.channels {
        ch.set_item(&p.name, PyArray1::from_slice(py, x))?;
    }
    d.set_item("channels", ch)?;
    d.set_item("status", r.status.as_str())?;
    d.set_item("diagnosis", r.diagnosis.clone())?;
    d.set_item("steps", r.steps)?;
    d.set_item("energy_residual", r.energy.relative_residual)?;
    let contacts = PyList::empty(py);
    for s in &r.contact_stats {
        let c = PyDict::new(py);
        c.set_item("name", &s.name)?;
        c.set_item("contact_fraction", s.fraction())?;
        c.set_item("impacts", s.impacts)?;
        c.set_item("longest_contact_s", s.longest)?;
        c.set_item("max_normal_force_n", s.max_normal)?;
        c.set_item("mean_normal_force_n", s.mean_normal())?;
        contacts.append(c)?;
    }
    d.set_item("contacts", contacts)?;
    Ok(d)
}

/// A sweep (see docs/sweeps.md): `params` a list of (path, values) — a
/// grid, first fastest, or with `listed=True` a list of cases; `continuation`
/// None, "up", "down" or "both"; the window in revolutions. With `out` the
/// results go to the same resumable store as `whirl sweep --out` (stored
/// cases are skipped) and `shard=(i, n)` runs lines i, i + n, …. Returns the
/// results of the cases run now as a dict of columns (numpy arrays for
/// numbers, lists for texts), in case order.
#[pyfunction]
#[pyo3(signature = (model, params, continuation = None, discard_revs = None, record_revs = None, steps_per_rev = None, listed = false, out = None, shard = None, chunk = 8, threads = 0, timeseries = false))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    model: &Model,
    params: Vec<(String, Vec<f64>)>,
    continuation: Option<&str>,
    discard_revs: Option<f64>,
    record_revs: Option<f64>,
    steps_per_rev: Option<f64>,
    listed: bool,
    out: Option<PathBuf>,
    shard: Option<(usize, usize)>,
    chunk: usize,
    threads: usize,
    timeseries: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let params: Vec<Param> = params
        .into_iter()
        .map(|(path, values)| Param { path, values })
        .collect();
    if params.is_empty() {
        return Err(InputError::new_err(
            "nothing to sweep: give at least one (path, values)",
        ));
    }
    if listed
        && params
            .iter()
            .any(|p| p.values.len() != params[0].values.len())
    {
        return Err(InputError::new_err(
            "listed=True needs the same number of values for every path",
        ));
    }
    let mode =
        Mode::parse(continuation).map_err(|e| InputError::new_err(format!("continuation {e}")))?;
    if let Some((i, n)) = shard {
        if n == 0 || i >= n {
            return Err(InputError::new_err(format!(
                "shard ({i}, {n}): need 0 ≤ i < n"
            )));
        }
    }
    let revolutions = match (discard_revs, record_revs, steps_per_rev) {
        (None, None, None) => None,
        (d, r, n) => Some(Revolutions {
            discard: d.unwrap_or(0.0),
            record: r.unwrap_or(50.0),
            steps_per_rev: n,
        }),
    };
    let sw = Sweep {
        params,
        mode,
        revolutions,
        listed,
        keep_series: timeseries,
    };
    if let Some(c) = sw.cases().first() {
        sw.case_model(&model.inner, c).map_err(input)?;
    }
    let base = model.inner.clone();
    let (source, sha) = (model.source.clone(), model.sha256.clone());
    let cancel = Arc::new(AtomicBool::new(false));
    let c2 = cancel.clone();
    let sw2 = sw.clone();
    let results = interruptible(py, cancel, move || -> Result<_, String> {
        let schema = whirl::sweep::schema(&base).map_err(|e| e.to_string())?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| e.to_string())?;
        let results = match &out {
            Some(dir) => {
                let mut man = whirl_io::sweep::manifest(&source, &sha, &sw2, &schema, chunk.max(1));
                man["shard"] = match shard {
                    Some((i, n)) => whirl_io::JsonValue::Array(vec![i.into(), n.into()]),
                    None => whirl_io::JsonValue::Null,
                };
                let store = whirl_io::sweep::Store::open(dir, &man).map_err(|e| e.to_string())?;
                let plan =
                    whirl_io::sweep::plan(&store, &sw2, shard, chunk).map_err(|e| e.to_string())?;
                pool.install(|| {
                    whirl_io::sweep::execute(
                        &store,
                        &sw2,
                        &base,
                        &schema,
                        &plan,
                        &|_| {},
                        Some(&c2),
                    )
                })
                .map_err(|e| e.to_string())?
                .results
            }
            None => {
                let cases: Vec<_> = sw2
                    .cases()
                    .into_iter()
                    .filter(|c| shard.is_none_or(|(i, n)| c.line % n == i))
                    .collect();
                pool.install(|| whirl::sweep::run(&sw2, &base, &schema, &cases, &|_| {}, Some(&c2)))
            }
        };
        Ok((schema, results))
    })?
    .map_err(SolveError::new_err)?;
    let (schema, results) = results;
    let (cols, _) = whirl_io::sweep::result_columns(&sw, &schema, &results);
    let d = PyDict::new(py);
    for (name, c) in cols {
        match c {
            whirl_io::Column::F64(v) => d.set_item(name, v.into_pyarray(py))?,
            whirl_io::Column::I64(v) => d.set_item(name, v.into_pyarray(py))?,
            whirl_io::Column::Bool(v) => d.set_item(name, v)?,
            whirl_io::Column::Str(v) => d.set_item(name, v)?,
        }
    }
    Ok(d)
}

/// Merge the stores of a sharded sweep into `out`; the number of cases.
#[pyfunction]
fn merge(py: Python<'_>, dirs: Vec<PathBuf>, out: PathBuf) -> PyResult<usize> {
    py.allow_threads(move || whirl_io::sweep::merge(&dirs, &out))
        .map_err(|e| SolveError::new_err(e.to_string()))
}

/// Periodic steady states by harmonic balance and continuation (see
/// docs/harmonic-balance.md): `param` is "speed.rpm", "speed.rad_s",
/// "speed.hz", "excitation.frequency_hz" or any number of the model by its
/// dotted path ("contact[0].clearance", as `Model.set` takes it, in the
/// file's unit), from `start` to `end` in its unit. `start_transient`
/// (revolutions): start from the steady state a transient run of the
/// model's `[solver]` reaches at `start`, not from the linear response
/// (`whirl branch --start-transient`). Returns a dict: `parameter`, `lambda_rad_s`, `arclength`,
/// `max_multiplier` (numpy arrays), `stable` (list of True/False/None),
/// `probes` (name → dict of numpy `max_abs`, `rms`), `bifurcations` (list of
/// dicts: kind, parameter, multiplier), `stop`, `diagnosis`, `notes`, and
/// `orbits`: at each value of `orbits` (in the parameter's unit), every
/// passage of the branch solved there (`whirl branch --orbits`), as dicts
/// of `parameter`, `stable`, `max_multiplier`, `t` (s, one period, numpy)
/// and `channels` (probe name → numpy samples).
#[pyfunction]
#[pyo3(signature = (model, param, start, end, harmonics = 7, subharmonic = 1, stability = true, max_points = 2000, start_transient = None, orbits = Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn branch<'py>(
    py: Python<'py>,
    model: &Model,
    param: String,
    start: f64,
    end: f64,
    harmonics: usize,
    subharmonic: usize,
    stability: bool,
    max_points: usize,
    start_transient: Option<f64>,
    orbits: Vec<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = model.inner.clone();
    let p2 = param.clone();
    // λ per unit of the parameter (a model field: its own unit)
    let per_unit = whirl::solve::hb::parameter_path(&param).map_or(1.0, |p| p.1);
    let mb = py
        .allow_threads(move || {
            let settings = whirl::solve::hb::HbSettings {
                harmonics,
                subharmonic,
                samples: None,
            };
            let mut set = whirl::solve::hb::continuation::ContinuationSettings::new((start, end));
            set.stability = stability;
            set.max_points = max_points.max(2);
            set.at = orbits.iter().map(|v| v * per_unit).collect();
            whirl::solve::hb::model_branch(&m, &p2, (start, end), settings, set, start_transient)
        })
        .map_err(solve_err)?;
    let (b, scale) = (&mb.branch, mb.unit.1);
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&whirl::solve::hb::continuation::BranchPoint) -> f64| -> Vec<f64> {
        b.points.iter().map(f).collect()
    };
    d.set_item("parameter", col(&|p| p.lambda / scale).into_pyarray(py))?;
    d.set_item("unit", mb.unit.0)?;
    d.set_item("lambda_rad_s", col(&|p| p.lambda).into_pyarray(py))?;
    d.set_item("arclength", col(&|p| p.arclength).into_pyarray(py))?;
    d.set_item(
        "max_multiplier",
        col(&|p| p.max_multiplier()).into_pyarray(py),
    )?;
    d.set_item(
        "stable",
        b.points.iter().map(|p| p.stable).collect::<Vec<_>>(),
    )?;
    let probes = PyDict::new(py);
    if let Some(first) = mb.responses.first() {
        for (i, pr) in first.probes.iter().enumerate() {
            let e = PyDict::new(py);
            let get = |f: &dyn Fn(&whirl::solve::hb::response::ProbeResponse) -> f64| -> Vec<f64> {
                mb.responses.iter().map(|r| f(&r.probes[i])).collect()
            };
            e.set_item("max_abs", get(&|x| x.max_abs).into_pyarray(py))?;
            e.set_item("rms", get(&|x| x.rms).into_pyarray(py))?;
            probes.set_item(&pr.name, e)?;
        }
    }
    d.set_item("probes", probes)?;
    let bif = PyList::empty(py);
    for f in &b.bifurcations {
        let e = PyDict::new(py);
        e.set_item("kind", f.kind.as_str())?;
        e.set_item("parameter", f.lambda / scale)?;
        e.set_item("multiplier", (f.multiplier.0, f.multiplier.1))?;
        bif.append(e)?;
    }
    d.set_item("bifurcations", bif)?;
    let orbit_list = PyList::empty(py);
    for (k, a) in b.at.iter().enumerate() {
        let o = mb.orbit_at(k, &[], 512);
        let e = PyDict::new(py);
        e.set_item("parameter", a.requested / scale)?;
        e.set_item("stable", a.point.stable)?;
        e.set_item("max_multiplier", a.point.max_multiplier())?;
        e.set_item("t", o.t.into_pyarray(py))?;
        let ch = PyDict::new(py);
        for (name, x) in o.channels {
            ch.set_item(name, x.into_pyarray(py))?;
        }
        e.set_item("channels", ch)?;
        orbit_list.append(e)?;
    }
    d.set_item("orbits", orbit_list)?;
    d.set_item("stop", b.stop.as_str())?;
    d.set_item("diagnosis", b.diagnosis.clone())?;
    d.set_item("notes", b.notes.clone())?;
    Ok(d)
}

#[pymodule]
fn _whirl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("WhirlError", py.get_type::<WhirlError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("SolveError", py.get_type::<SolveError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(modal, m)?)?;
    m.add_function(wrap_pyfunction!(campbell, m)?)?;
    m.add_function(wrap_pyfunction!(unbalance, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(branch, m)?)?;
    Ok(())
}
