//! `thermofrac._native`: the engine behind the `thermofrac` Python package — the
//! command line's batches (`modulus`, `strength`, `lifetime`), one network to solve,
//! break and run by hand, and plans run into a sweep store. Every value is checked by
//! the same Rust rules as the command line's; results cross as the command line's
//! JSON documents (or raw arrays as bytes), which the Python layer
//! (`thermofrac/__init__.py`) turns into NumPy arrays and pandas tables.
//!
//! Long work runs on its own thread with the GIL released; the calling thread polls
//! for Ctrl-C (which stops the run from starting further samples) and reports
//! progress to a Python callback.

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use serde_json::{Value, json};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;
use thermofrac_model::parameters::POROSITY;
use thermofrac_model::{
    BreakingCriterion, Dynamics, Ensemble, Equilibrium, Field, Geometry, NoiseVariance, Scenario,
    ScenarioSpec, SolverError as ModelSolverError, Terminal, ThermalParameters, critical_force,
    most_loaded_spring, run_lifetime_observed, young_modulus,
};
use thermofrac_solvers::BackendKind;
use thermofrac_sweep::batch::{
    Batch, BatchError, Input, Samples, check_scenario, refusal, thermal_parameters,
};
use thermofrac_sweep::export::{self, ExportFormat};
use thermofrac_sweep::trace::{self, KeptSteps, TraceError};
use thermofrac_sweep::{
    Observable, Plan, Progress, RunOptions, Shard, Store, StoreError, SweepError, output,
};

pyo3::create_exception!(
    thermofrac,
    SolverError,
    PyRuntimeError,
    "A computation failed: a solver, a sample or the sweep store."
);

/// The Python keyword that sets an input (the command line's flag, as Python spells
/// it); the width is `width` when the call gave one, else `size`.
fn keyword(input: Input, width_given: bool) -> String {
    match input {
        Input::Field(Field::Width) if !width_given => "size".into(),
        _ => input.keyword(),
    }
}

/// A refused value, as `ValueError("invalid value for KEY: PROBLEM")`.
fn invalid(key: &str, problem: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("invalid value for {key}: {problem}"))
}

/// A whole number `≥ 0` given as `key`: a Python `int` or anything with `__index__`
/// (NumPy's integers), never a `bool` or a float; a negative or too large one is named as
/// such. Every whole-number argument is read through it.
fn whole_number(key: &str, value: &Bound<'_, PyAny>) -> PyResult<u64> {
    let repr = value.repr()?;
    let index = if value.is_instance_of::<pyo3::types::PyBool>() {
        None
    } else {
        value.call_method0("__index__").ok()
    };
    let Some(index) = index else {
        return Err(invalid(
            key,
            format!("{repr} is not a non-negative whole number"),
        ));
    };
    index.extract::<u64>().map_err(|_| {
        if index.lt(0).unwrap_or(false) {
            invalid(key, format!("{repr} is not allowed: it must be ≥ 0"))
        } else {
            invalid(key, format!("{repr} is too large: at most {}", u64::MAX))
        }
    })
}

/// Worker threads given as `key`: `None` for one per core, else 1 to 1024.
fn threads_rule(key: &str, threads: Option<u64>) -> PyResult<Option<usize>> {
    match threads {
        Some(t @ 1..=1024) => Ok(Some(t as usize)),
        Some(t) => Err(invalid(
            key,
            format!("{t} is not allowed: it must be in 1..=1024"),
        )),
        None => Ok(None),
    }
}

/// The keyword options of one call, read with the command line's rules.
struct Options<'py> {
    dict: Bound<'py, PyDict>,
}

impl<'py> Options<'py> {
    /// The value of `key`, `None` when it is absent or `None`.
    fn raw(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(self.dict.get_item(key)?.filter(|v| !v.is_none()))
    }

    fn typed<T>(
        &self,
        key: &str,
        what: &str,
        extract: impl Fn(&Bound<'py, PyAny>) -> Option<T>,
    ) -> PyResult<Option<T>> {
        match self.raw(key)? {
            None => Ok(None),
            Some(v) => match extract(&v) {
                Some(t) => Ok(Some(t)),
                None => Err(invalid(key, format!("{} is not {what}", v.repr()?))),
            },
        }
    }

    fn number(&self, key: &str) -> PyResult<Option<f64>> {
        self.typed(key, "a number", |v| {
            // Python's bool is an int: refuse it as a number.
            (!v.is_instance_of::<pyo3::types::PyBool>())
                .then(|| v.extract::<f64>().ok())
                .flatten()
        })
    }

    fn whole(&self, key: &str) -> PyResult<Option<u64>> {
        self.raw(key)?.map(|v| whole_number(key, &v)).transpose()
    }

    fn flag(&self, key: &str) -> PyResult<bool> {
        Ok(self
            .typed(key, "True or False", |v| v.extract::<bool>().ok())?
            .unwrap_or(false))
    }

    /// A named choice or law, parsed by the model's own `FromStr` (the command line's
    /// names and messages).
    fn named<T>(&self, key: &str, default: T) -> PyResult<T>
    where
        T: std::str::FromStr,
        T::Err: std::fmt::Display,
    {
        match self.typed(key, "a string", |v| v.extract::<String>().ok())? {
            None => Ok(default),
            Some(text) => text.parse().map_err(|e| invalid(key, e)),
        }
    }

    /// A lattice side (or a bundle's fibres): a positive whole number.
    fn side(&self, key: &str) -> PyResult<Option<usize>> {
        match self.whole(key)? {
            Some(0) => Err(invalid(
                key,
                "0 is not allowed: a size is a positive whole number",
            )),
            Some(v) => usize::try_from(v)
                .map(Some)
                .map_err(|_| invalid(key, format!("{v} is too large"))),
            None => Ok(None),
        }
    }

    /// The scenario: geometry, sizes, porosity and the disorder laws.
    fn scenario(&self) -> PyResult<ScenarioSpec> {
        const DEFAULT: ScenarioSpec = ScenarioSpec::DEFAULT;
        let geometry: Geometry = self.named("geometry", DEFAULT.geometry)?;
        let size = self.side("size")?.unwrap_or(DEFAULT.width);
        let sized = ScenarioSpec::sized(geometry, size);
        let sides = match (self.side("width")?, self.side("height")?) {
            (Some(w), Some(h)) => sized.with_sides(w, h, self.side("depth")?),
            (None, None) if self.side("depth")?.is_some() => {
                return Err(PyValueError::new_err(
                    "depth goes with width and height (as --depth with --width and --height)",
                ));
            }
            (None, None) => sized,
            _ => {
                return Err(PyValueError::new_err(
                    "width and height go together (or give size alone)",
                ));
            }
        };
        let porosity = self.number("porosity")?.unwrap_or(DEFAULT.porosity);
        POROSITY
            .check(porosity)
            .map_err(|p| invalid("porosity", p))?;
        Ok(ScenarioSpec {
            lateral: self.named("lateral", DEFAULT.lateral)?,
            porosity,
            ensemble: self.named("ensemble", DEFAULT.ensemble)?,
            pore_sites: self.named("pore_sites", DEFAULT.pore_sites)?,
            thresholds: self.named("thresholds", DEFAULT.thresholds)?,
            stiffness: self.named("stiffness", DEFAULT.stiffness)?,
            ..sides
        })
    }

    /// The thermal parameters of a lifetime run.
    fn thermal(&self, scenario: &ScenarioSpec) -> PyResult<ThermalParameters> {
        let required = |key: &str| {
            self.number(key)?
                .ok_or_else(|| invalid(key, "it is required for a lifetime run"))
        };
        let noise = self.named("noise_variance", NoiseVariance::default())?;
        ThermalParameters::new(
            required("force")?,
            required("kt")?,
            self.named("dynamics", Dynamics::default())?,
            self.whole("max_steps")?,
            self.named("criterion", BreakingCriterion::default())?,
        )
        .map(|t| t.with_noise_variance(noise))
        .map_err(|e| {
            PyValueError::new_err(refusal(&e, scenario, &self.keyword(Input::Field(e.field))))
        })
    }

    /// The keyword that set `input` in this call.
    fn keyword(&self, input: Input) -> String {
        let width_given = matches!(self.dict.get_item("width"), Ok(Some(v)) if !v.is_none());
        keyword(input, width_given)
    }

    /// Worker threads: `None` for one per core, else 1 to 1024.
    fn threads(&self) -> PyResult<Option<usize>> {
        threads_rule("threads", self.whole("threads")?)
    }

    /// Which samples: `samples` (at least 1) or the one `sample_seed`.
    fn samples(&self) -> PyResult<Samples> {
        match (self.whole("sample_seed")?, self.whole("samples")?) {
            (Some(seed), _) => Ok(Samples::Replay(seed)),
            (None, Some(0)) => Err(invalid("samples", "0 is not allowed: at least 1 sample")),
            (None, n) => Ok(Samples::First(n.unwrap_or(1))),
        }
    }
}

/// A run's progress, shared between its workers and the Python thread that watches.
#[derive(Default)]
struct Watched {
    label: Mutex<String>,
    total: AtomicU64,
    done: AtomicU64,
    cancelled: AtomicBool,
    /// Warnings for the person running, raised as Python `UserWarning`s.
    warnings: Mutex<Vec<String>>,
}

impl Progress for Watched {
    fn start(&self, label: &str, total: u64) {
        *self.label.lock().unwrap_or_else(|e| e.into_inner()) = label.to_string();
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
    }
    fn advance(&self, done: u64) {
        self.done.fetch_add(done, Ordering::Relaxed);
    }
    fn finish(&self) {}
    fn message(&self, text: &str) {
        if let Some(warning) = text.strip_prefix("warning: ") {
            let mut warnings = self.warnings.lock().unwrap_or_else(|e| e.into_inner());
            warnings.push(warning.to_string());
        }
    }
    fn cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }
}

impl Watched {
    /// Raises the warnings given since the last call as `UserWarning`s.
    fn warn(&self, py: Python<'_>) -> PyResult<()> {
        let warnings =
            std::mem::take(&mut *self.warnings.lock().unwrap_or_else(|e| e.into_inner()));
        for warning in warnings {
            let text = std::ffi::CString::new(warning.replace('\0', " "))
                .expect("NUL bytes were replaced");
            let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
            PyErr::warn(py, category.as_any(), &text, 1)?;
        }
        Ok(())
    }

    /// Tells `callback(label, done, total)` where the run stands.
    fn report(&self, callback: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let Some(callback) = callback else {
            return Ok(());
        };
        let label = self.label.lock().unwrap_or_else(|e| e.into_inner()).clone();
        callback.call1((
            label,
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        ))?;
        Ok(())
    }
}

/// Runs `work` on its own thread with the GIL released, polling for Ctrl-C and
/// reporting progress to `callback` every 100 ms. On Ctrl-C (or an error raised by the
/// callback) the run is cancelled — no further sample starts — and, once the samples
/// in flight end, the error is raised.
fn detached<T: Send>(
    py: Python<'_>,
    callback: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(&Watched) -> T + Send,
) -> PyResult<T> {
    let watched = Watched::default();
    std::thread::scope(|scope| {
        let handle = scope.spawn(|| work(&watched));
        let mut stop: Option<PyErr> = None;
        while !handle.is_finished() {
            py.detach(|| {
                let mut waited = Duration::ZERO;
                while !handle.is_finished() && waited < Duration::from_millis(100) {
                    std::thread::sleep(Duration::from_millis(5));
                    waited += Duration::from_millis(5);
                }
            });
            if stop.is_some() {
                continue;
            }
            let checked = py
                .check_signals()
                .and_then(|()| watched.warn(py))
                .and_then(|()| watched.report(callback));
            if let Err(e) = checked {
                watched.cancelled.store(true, Ordering::Relaxed);
                stop = Some(e);
            }
        }
        let out = handle.join().map_err(|_| {
            SolverError::new_err("the run's thread panicked (a bug: please report it)")
        })?;
        match stop {
            Some(e) => Err(e),
            None => {
                watched.warn(py)?;
                watched.report(callback)?;
                Ok(out)
            }
        }
    })
}

/// A batch that failed: `ValueError` for a refused input (the command line's
/// message, with Python's keyword), `KeyboardInterrupt` when interrupted, else
/// [`SolverError`].
fn batch_error(e: BatchError, scenario: &ScenarioSpec, options: &Options<'_>) -> PyErr {
    if let BatchError::Interrupted(_) = e {
        return PyKeyboardInterrupt::new_err("interrupted");
    }
    match e.refusal(scenario, |input| options.keyword(input)) {
        Some(message) => PyValueError::new_err(message),
        None => SolverError::new_err(e.to_string()),
    }
}

/// Runs `command` (`modulus`, `strength` or `lifetime`) with the keyword `options`
/// and returns the command line's JSON document for it (`--format json`).
/// With `trace` (a lifetime batch), every sample's trace is also written to that CSV
/// file, as `lifetime --trace` writes it.
#[pyfunction]
#[pyo3(signature = (command, options, progress=None, trace=None))]
fn simulate(
    py: Python<'_>,
    command: &str,
    options: Bound<'_, PyDict>,
    progress: Option<Bound<'_, PyAny>>,
    trace: Option<std::path::PathBuf>,
) -> PyResult<String> {
    let options = Options { dict: options };
    let scenario = options.scenario()?;
    let (observable, extra) = match command {
        "modulus" => (Observable::Modulus, json!({})),
        "strength" => {
            let plastic_bound = options.flag("plastic_bound")?;
            (
                Observable::Strength { plastic_bound },
                json!({"plastic_bound": plastic_bound}),
            )
        }
        "lifetime" => {
            let thermal = options.thermal(&scenario)?;
            let with_strength = options.flag("with_strength")?;
            (
                Observable::Lifetime {
                    thermal,
                    with_strength,
                },
                thermal_parameters(&thermal, with_strength),
            )
        }
        other => return Err(invalid("command", format!("'{other}' is not a command"))),
    };
    let batch = Batch {
        scenario,
        seed: options.whole("seed")?.unwrap_or(0),
        backend: options.named("backend", BackendKind::default())?,
        observable,
        samples: options.samples()?,
        threads: options.threads()?,
    };
    let results = match (&trace, batch.observable) {
        (Some(path), Observable::Lifetime { .. }) => detached(py, progress.as_ref(), |watched| {
            trace::run_traced(&batch, watched, path, &[])
        })?
        .map_err(|e| match e {
            TraceError::Batch(e) => batch_error(e, &batch.scenario, &options),
            TraceError::Output(e) => SolverError::new_err(e.to_string()),
        })?,
        (Some(_), _) => return Err(invalid("trace", "only a lifetime batch has a trace")),
        (None, _) => detached(py, progress.as_ref(), |watched| batch.run(watched))?
            .map_err(|e| batch_error(e, &batch.scenario, &options))?,
    };
    let parameters = batch.parameters(&results, extra);
    let document = output::json_document(command, parameters, &results.records);
    Ok(document.to_string())
}

/// The defaults of the keywords that have one in the engine, as JSON: `scenario` (every
/// field of [`ScenarioSpec::DEFAULT`]), `backend`, `dynamics` and `criterion` — what the
/// Python signatures show and what a missing keyword gets.
#[pyfunction]
fn defaults() -> String {
    json!({
        "scenario": ScenarioSpec::DEFAULT,
        "backend": BackendKind::default(),
        "dynamics": Dynamics::default(),
        "criterion": BreakingCriterion::default(),
        "noise_variance": NoiseVariance::default(),
    })
    .to_string()
}

/// The backends, as `(name, description)`, `auto` first.
#[pyfunction]
fn backends() -> Vec<(&'static str, &'static str)> {
    [BackendKind::Auto]
        .into_iter()
        .chain(BackendKind::CONCRETE)
        .map(|k| (k.name(), k.description()))
        .collect()
}

/// One sample's network kept in equilibrium by a backend: its fields at a per-column
/// force of 1, broken by hand, one quasi-static step at a time, or by a thermal run.
#[pyclass(module = "thermofrac._native")]
struct Network {
    spec: ScenarioSpec,
    ensemble: Ensemble,
    seed: u64,
    state: Mutex<Equilibrium>,
}

impl Network {
    fn with<T>(&self, f: impl FnOnce(&mut Equilibrium) -> T) -> T {
        f(&mut self.state.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// A network's thermal run for Python: its JSON document, its trace rows as bytes (on
/// request) and its film's frames as RGB bytes with their width and height (on request).
type ThermalRun<'py> = (
    String,
    Option<Bound<'py, PyBytes>>,
    Option<(u32, u32, Bound<'py, PyBytes>)>,
);

/// The most frames a Python film may ask for (each about 1.8 MB of pixels).
const MAX_FRAMES: usize = 400;

/// `f64` values as native-endian bytes (for `numpy.frombuffer`).
fn float_bytes<'py>(py: Python<'py>, values: impl Iterator<Item = f64>) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = values.flat_map(f64::to_ne_bytes).collect();
    PyBytes::new(py, &bytes)
}

fn solver_error(e: impl std::fmt::Display) -> PyErr {
    SolverError::new_err(e.to_string())
}

#[pymethods]
impl Network {
    /// Builds sample `sample` of the scenario in `options` (the command line's keyword
    /// arguments; `seed` is the master seed, or `sample_seed` the sample's own) and
    /// solves it.
    #[new]
    fn new(options: Bound<'_, PyDict>) -> PyResult<Self> {
        let options = Options { dict: options };
        let spec = options.scenario()?;
        let refused = |e: thermofrac_model::ParameterError| {
            PyValueError::new_err(refusal(&e, &spec, &options.keyword(Input::Field(e.field))))
        };
        let kind: BackendKind = options.named("backend", BackendKind::default())?;
        // Its dimensions and one worker's solver and network, before the lattice is built.
        check_scenario(&spec, kind, None, 0, 1).map_err(|e| batch_error(e, &spec, &options))?;
        let scenario = Scenario::new(spec).map_err(refused)?;
        let ensemble = scenario.ensemble(options.whole("seed")?.unwrap_or(0));
        let seed = match options.samples()? {
            Samples::Replay(seed) => seed,
            Samples::First(_) => ensemble.sample_seed(options.whole("sample")?.unwrap_or(0)),
        };
        let backend = kind
            .create(ensemble.system())
            .map_err(|e| invalid("backend", e))?;
        let eq = ensemble.equilibrium(seed, backend).map_err(solver_error)?;
        Ok(Self {
            spec,
            ensemble,
            seed,
            state: Mutex::new(eq),
        })
    }

    /// The sample seed (`sample_seed=` rebuilds this network).
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// `(width, height, depth)`: the lattice's sides (depth 1 in 2D).
    #[getter]
    fn shape(&self) -> (usize, usize, usize) {
        let l = self.ensemble.lattice();
        (l.width(), l.height(), l.depth())
    }

    /// The lattice's description.
    #[getter]
    fn description(&self) -> String {
        self.ensemble.lattice().description().to_string()
    }

    /// Free nodes.
    #[getter]
    fn node_count(&self) -> usize {
        self.ensemble.lattice().node_count()
    }

    /// Springs of the lattice (intact or not).
    #[getter]
    fn spring_count(&self) -> usize {
        self.ensemble.lattice().spring_count()
    }

    /// Whether an intact path still joins the bars.
    #[getter]
    fn spanning(&self) -> bool {
        self.with(|eq| eq.network().is_spanning())
    }

    /// Per spring, its two ends as node ids (`-1` the bottom bar, `-2` the top bar),
    /// and whether it is vertical (along the load): `(ends as int64 pairs, vertical as
    /// uint8)` bytes.
    fn springs<'py>(&self, py: Python<'py>) -> (Bound<'py, PyBytes>, Bound<'py, PyBytes>) {
        let lattice = self.ensemble.lattice();
        let end = |t: Terminal| match t {
            Terminal::Node(n) => n as i64,
            Terminal::Bottom => -1,
            Terminal::Top => -2,
        };
        let mut ends = Vec::with_capacity(16 * lattice.spring_count());
        let mut vertical = Vec::with_capacity(lattice.spring_count());
        for s in lattice.springs() {
            ends.extend(end(s.lower).to_ne_bytes());
            ends.extend(end(s.upper).to_ne_bytes());
            vertical.push(u8::from(
                s.orientation == thermofrac_model::Orientation::Vertical,
            ));
        }
        (PyBytes::new(py, &ends), PyBytes::new(py, &vertical))
    }

    /// Node coordinates `(x, y, z)` as `f64` triples: 2D nodes at `(column, row, 0)`,
    /// cubic ones at `(i, j, k)` with `k` along the load.
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let lattice = self.ensemble.lattice();
        let (w, d) = (lattice.width(), lattice.depth());
        let cubic = self.spec.geometry == Geometry::Cubic;
        float_bytes(
            py,
            (0..lattice.node_count()).flat_map(move |n| {
                if cubic {
                    [(n % w) as f64, ((n / w) % d) as f64, (n / (w * d)) as f64]
                } else {
                    [(n % w) as f64, (n / w) as f64, 0.0]
                }
            }),
        )
    }

    /// Per spring: intact (uint8 bytes).
    fn intact<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        self.with(|eq| {
            let mask: Vec<u8> = eq
                .network()
                .intact_mask()
                .iter()
                .map(|&b| u8::from(b))
                .collect();
            PyBytes::new(py, &mask)
        })
    }

    /// Per spring: its breaking threshold `f_c` (`f64` bytes).
    fn thresholds<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        self.with(|eq| float_bytes(py, eq.network().thresholds().values().iter().copied()))
    }

    /// Per spring: its stiffness `k` (`f64` bytes).
    fn stiffnesses<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        self.with(|eq| {
            let n = eq.network().lattice().spring_count();
            float_bytes(py, (0..n).map(|s| eq.network().stiffness(s)))
        })
    }

    /// Displacement of every free node, then the top bar, at a per-column force of 1
    /// (`f64` bytes; the field is linear in the load).
    fn displacement<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        self.with(|eq| float_bytes(py, eq.unit_displacement().iter().copied()))
    }

    /// Spring forces at a per-column force of 1 (`f64` bytes; 0 for springs that
    /// carry nothing).
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        self.with(|eq| float_bytes(py, eq.unit_forces().iter().copied()))
    }

    /// Young modulus `E` of the network as it is now.
    fn modulus(&self) -> f64 {
        self.with(|eq| young_modulus(eq))
    }

    /// Breaks the given springs (an iterable of spring ids, each intact, none twice) and
    /// re-solves.
    fn break_springs(&self, springs: &Bound<'_, PyAny>) -> PyResult<()> {
        let items = springs.try_iter().map_err(|_| {
            let repr = springs
                .repr()
                .map_or_else(|_| "?".into(), |r| r.to_string());
            invalid("springs", format!("{repr} is not a sequence of spring ids"))
        })?;
        let springs = items
            .enumerate()
            .map(|(i, item)| {
                let key = format!("springs[{i}]");
                let id = whole_number(&key, &item?)?;
                usize::try_from(id).map_err(|_| invalid(&key, format!("{id} is too large")))
            })
            .collect::<PyResult<Vec<usize>>>()?;
        self.with(|eq| {
            let n = eq.network().lattice().spring_count();
            let mut seen = std::collections::HashSet::new();
            for &s in &springs {
                if s >= n {
                    return Err(invalid("springs", format!("{s} is not a spring (0..{n})")));
                }
                if !eq.network().is_intact(s) || !seen.insert(s) {
                    return Err(invalid("springs", format!("spring {s} is already broken")));
                }
            }
            eq.break_springs(&springs).map(|_| ()).map_err(solver_error)
        })
    }

    /// The next quasi-static break: `(spring, load)`, the spring that breaks first as
    /// the per-column force rises and the force at which it does; `None` once nothing
    /// carries force.
    fn next_break(&self) -> Option<(usize, f64)> {
        self.with(|eq| most_loaded_spring(eq).map(|(s, ratio)| (s, 1.0 / ratio)))
    }

    /// One quasi-static step: breaks the spring [`next_break`](Self::next_break)
    /// names and returns `(spring, load)`; `None` once nothing carries force.
    fn step(&self) -> PyResult<Option<(usize, f64)>> {
        self.with(|eq| match most_loaded_spring(eq) {
            None => Ok(None),
            Some((s, ratio)) => {
                eq.break_springs(&[s]).map_err(solver_error)?;
                Ok(Some((s, 1.0 / ratio)))
            }
        })
    }

    /// The quasi-static run to rupture (`strength`'s): breaks the network and returns
    /// its `Strength` as JSON (`{critical_force, modulus, breaks_to_rupture, bursts,
    /// largest_burst, rupture_burst}`, serialised from the one declaration).
    fn critical_force(&self, py: Python<'_>) -> PyResult<String> {
        let strength = py
            .detach(|| self.with(critical_force))
            .map_err(solver_error)?;
        serde_json::to_string(&strength).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// A thermal run at `force` and `kt` (the keyword options of `lifetime`) with the
    /// sample's own noise, from the network as it is now; it is left broken. Returns
    /// `{lifetime, log_lifetime, censored_after, thermal_breaks, overload_breaks,
    /// cascades: [[time, size], …]}` as JSON; with `trace`, also the run's trace events
    /// as bytes (rows of the [`TraceEvent`] fields as `f64`, in order); with `frames`
    /// `n > 0` (2D square lattice), also `n` frames of its film as RGB bytes with their
    /// width and height.
    #[pyo3(signature = (options, trace=false, frames=0))]
    fn run_lifetime<'py>(
        &self,
        py: Python<'py>,
        options: Bound<'py, PyDict>,
        trace: bool,
        frames: usize,
    ) -> PyResult<ThermalRun<'py>> {
        let options = Options { dict: options };
        let thermal = options.thermal(&self.spec)?;
        if frames > 0 && self.spec.geometry != Geometry::Square {
            return Err(invalid(
                "frames",
                format!(
                    "a film draws the square lattice only, not the {} geometry",
                    self.spec.geometry
                ),
            ));
        }
        if frames > MAX_FRAMES {
            return Err(invalid(
                "frames",
                format!("at most {MAX_FRAMES}, not {frames}"),
            ));
        }
        let mut noise = self.ensemble.noise(self.seed);
        let mut kept = KeptSteps {
            listening: trace || frames > 0,
            steps: Vec::new(),
        };
        let initial = (frames > 0).then(|| self.with(|eq| eq.network().clone()));
        let run = detached(py, None, |watched| {
            self.with(|eq| {
                let stop = || watched.cancelled();
                run_lifetime_observed(
                    eq,
                    thermal.load,
                    thermal.dynamics,
                    &mut noise,
                    &stop,
                    &mut kept,
                )
            })
        })?
        .map_err(|e| match e {
            ModelSolverError::Interrupted => PyKeyboardInterrupt::new_err("interrupted"),
            e => solver_error(e),
        })?;
        let (lifetime, log_lifetime, censored_after) = run.fate.outcome();
        let cascades: Vec<Value> = run
            .cascades
            .iter()
            .map(|c| json!([c.time, c.size]))
            .collect();
        let document = json!({
            "lifetime": lifetime,
            "log_lifetime": log_lifetime.filter(|x| x.is_finite()),
            "censored_after": censored_after,
            "thermal_breaks": run.thermal_breaks,
            "overload_breaks": run.overload_breaks,
            "cascades": cascades,
        })
        .to_string();
        let rows = trace.then(|| {
            float_bytes(
                py,
                kept.steps.iter().flat_map(|(e, _)| {
                    [
                        e.time,
                        e.thermal as f64,
                        e.overload as f64,
                        e.energy,
                        e.largest_energy,
                        e.strain,
                        e.modulus,
                        e.largest_ratio,
                    ]
                }),
            )
        });
        let film = match initial {
            None => None,
            Some(initial) => {
                let run = thermofrac_analysis::film::Run {
                    initial: &initial,
                    steps: &kept.steps,
                };
                let figures = thermofrac_analysis::film::frames(&run, frames);
                let (mut width, mut height, mut pixels) = (0, 0, Vec::new());
                for figure in &figures {
                    let (w, h, rgb) = figure.rgb().map_err(solver_error)?;
                    (width, height) = (w, h);
                    pixels.extend_from_slice(&rgb);
                }
                Some((width, height, PyBytes::new(py, &pixels)))
            }
        };
        Ok((document, rows, film))
    }
}

/// A sweep that failed: `ValueError` for a bad plan or store, `KeyboardInterrupt`
/// when interrupted (what was stored is kept), else [`SolverError`].
fn sweep_error(e: SweepError) -> PyErr {
    match e {
        SweepError::Plan(e) => PyValueError::new_err(e.to_string()),
        SweepError::Store(e) => store_error(e),
        SweepError::Interrupted(_) => PyKeyboardInterrupt::new_err(
            "interrupted: what was stored is kept; run again to resume",
        ),
        other => SolverError::new_err(other.to_string()),
    }
}

/// A store that failed: [`SolverError`] when SQLite failed, `ValueError` when the
/// file is not a usable store (the command line's exit codes 1 and 2).
fn store_error(e: StoreError) -> PyErr {
    match e {
        StoreError::Sqlite { .. } => SolverError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Parses and checks a plan's TOML text (`file` names it in messages and gives the
/// default name); returns its canonical form (defaults filled in) as JSON.
#[pyfunction]
fn check_plan(file: &str, text: &str) -> PyResult<String> {
    let plan =
        Plan::parse(Path::new(file), text).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(plan.canonical())
}

/// Runs a plan (TOML text) into the store `db` — what of it is not stored yet — on
/// `threads` workers (`None`: one per core), shard `shard` (`"i/n"`, default all);
/// returns `{planned, already, written, stored}` as JSON.
#[pyfunction]
#[pyo3(signature = (file, text, db, threads=None, shard=None, replan=false, progress=None))]
#[allow(clippy::too_many_arguments)]
fn run_plan(
    py: Python<'_>,
    file: &str,
    text: &str,
    db: &str,
    threads: Option<Bound<'_, PyAny>>,
    shard: Option<&str>,
    replan: bool,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<String> {
    let plan =
        Plan::parse(Path::new(file), text).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let threads = threads
        .filter(|t| !t.is_none())
        .map(|t| whole_number("threads", &t))
        .transpose()?;
    let threads = threads_rule("threads", threads)?;
    let shard: Shard = match shard {
        Some(s) => s.parse().map_err(|e| invalid("shard", e))?,
        None => Shard::ALL,
    };
    let outcome = detached(py, progress.as_ref(), |watched| {
        thermofrac_sweep::run(
            &plan,
            Path::new(db),
            &RunOptions {
                threads,
                shard,
                replan,
                progress: watched,
            },
        )
    })?
    .map_err(sweep_error)?;
    Ok(json!({
        "planned": outcome.planned,
        "already": outcome.already,
        "written": outcome.written,
        "stored": outcome.stored,
    })
    .to_string())
}

/// A store's contents as the JSON export (`{"plan", "samples", "points"}`).
#[pyfunction]
fn load_store(db: &str) -> PyResult<String> {
    let path = Path::new(db);
    if !path.exists() {
        return Err(PyValueError::new_err(format!(
            "{db}: no such sweep database"
        )));
    }
    let store = Store::open(path).map_err(store_error)?;
    export::export(&store, ExportFormat::Json, false).map_err(store_error)
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SolverError", m.py().get_type::<SolverError>())?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(backends, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(check_plan, m)?)?;
    m.add_function(wrap_pyfunction!(run_plan, m)?)?;
    m.add_function(wrap_pyfunction!(load_store, m)?)?;
    m.add_class::<Network>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
