//! A batch: `n` samples (or one replayed sample) of one scenario, run in parallel —
//! what `thermofrac modulus|strength|lifetime` runs, and the events of its samples'
//! runs (bursts, cascades) when they are asked for.

use crate::memory::{self, Need, TooLarge};
use crate::runner::{Interrupted, Progress, Runner, RunnerError};
use crate::sample::{Observable, RunError, RunListener, SampleRecord, run_sample};
use serde_json::{Value, json};
use std::sync::Arc;
use thermofrac_model::{
    Burst, Cascade, Geometry, Lattice, ParameterError, RunObserver, Scenario, ScenarioSpec,
    SolverError, SpringId, TraceEvent, parameters::stepped_cap_warning,
};
use thermofrac_model::{Field, ThermalParameters};
use thermofrac_solvers::{BackendKind, SystemSize};
use thiserror::Error;

/// Which samples a batch runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Samples {
    /// Samples `0..n` of the master seed.
    First(u64),
    /// The one sample with this sample seed (as a run reported it).
    Replay(u64),
}

/// A batch to run.
#[derive(Debug, Clone)]
pub struct Batch {
    /// Lattice, porosity and porosity ensemble (checked by [`Batch::run`]).
    pub scenario: ScenarioSpec,
    /// Master seed.
    pub seed: u64,
    /// Backend asked for.
    pub backend: BackendKind,
    /// What each sample measures.
    pub observable: Observable,
    /// Which samples.
    pub samples: Samples,
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
}

/// A batch's results.
#[derive(Debug, Clone)]
pub struct BatchResults {
    /// One record per sample, in sample order.
    pub records: Vec<SampleRecord>,
    /// The concrete backend that ran them.
    pub backend: BackendKind,
    /// Worker threads used.
    pub threads: usize,
    /// The lattice.
    pub lattice: Arc<Lattice>,
}

/// Checks what a scenario needs before its lattice is built — its dimensions (and what
/// a thermal run adds), then the memory of `workers` solvers of `backend` and networks
/// and of the results of `samples` samples of `observable` — so that no front end
/// allocates what would not fit. [`Batch::run`] asks it; so does Python's network by
/// hand (one worker, no results).
pub fn check_scenario(
    scenario: &ScenarioSpec,
    backend: BackendKind,
    observable: Option<Observable>,
    samples: u64,
    workers: usize,
) -> Result<(), BatchError> {
    // Before the lattice is built: at the largest sizes it alone takes gigabytes.
    scenario.check_dimensions().map_err(BatchError::Parameter)?;
    if matches!(observable, Some(Observable::Lifetime { .. })) {
        scenario.check_thermal().map_err(BatchError::Parameter)?;
    }
    let fields = observable.map_or(0, Observable::reported_fields);
    memory::check(&[
        (Need::Samples, memory::results_bytes(samples, fields)),
        (
            Need::Size,
            memory::worker_bytes(scenario, backend) * workers.min(samples.max(1) as usize) as f64,
        ),
    ])?;
    Ok(())
}

/// Why a batch did not run.
#[derive(Debug, Error)]
pub enum BatchError {
    /// A parameter is not allowed: bad input.
    #[error(transparent)]
    Parameter(ParameterError),
    /// It would need more memory than this process may use: bad input.
    #[error(transparent)]
    TooLarge(#[from] TooLarge),
    /// The backend refuses the problem (its size): bad input.
    #[error(transparent)]
    Backend(SolverError),
    /// The threads could not start.
    #[error(transparent)]
    Runner(#[from] RunnerError),
    /// A sample failed.
    #[error(transparent)]
    Sample(#[from] RunError),
    /// The run was interrupted (its progress was cancelled).
    #[error(transparent)]
    Interrupted(#[from] Interrupted),
}

impl BatchError {
    /// A sample's failure, or [`BatchError::Interrupted`] for a sample stopped at the
    /// run's request.
    fn from_run(e: RunError) -> Self {
        if e.is_interrupted() {
            BatchError::Interrupted(Interrupted)
        } else {
            BatchError::Sample(e)
        }
    }
}

/// What every way of running a batch needs, checked and built.
struct Prepared {
    scenario: Scenario,
    ensemble: thermofrac_model::Ensemble,
    backend: BackendKind,
    samples: Vec<(u64, u64)>,
    runner: Runner,
}

/// What a refused value is, for a front end to name it as its user wrote it (the
/// command line's flags, Python's keyword arguments).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// A scenario or thermal parameter.
    Field(Field),
    /// The sample count.
    Samples,
    /// The backend.
    Backend,
}

impl Input {
    /// Its name as the command line's flag spells it without the dashes (`samples`,
    /// `max-steps`); Python writes `_` for `-`.
    pub fn name(self) -> &'static str {
        match self {
            Input::Field(field) => field.name(),
            Input::Samples => "samples",
            Input::Backend => "backend",
        }
    }

    /// Its name as a Python keyword argument (or a plan key) spells it (`max_steps`).
    pub fn keyword(self) -> String {
        self.name().replace('-', "_")
    }
}

/// The message of a refused parameter, naming it `name`, with the lateral boundary
/// where the rule depends on it (the smallest side).
pub fn refusal(e: &ParameterError, scenario: &ScenarioSpec, name: &str) -> String {
    let lateral = match e.field {
        Field::Width | Field::Height => scenario.geometry != Geometry::Bundle,
        Field::Depth => scenario.geometry == Geometry::Cubic,
        _ => false,
    };
    let context = if lateral {
        format!(" ({} lateral boundary)", scenario.lateral)
    } else {
        String::new()
    };
    format!("invalid value for {name}: {}{context}", e.problem)
}

impl BatchError {
    /// The message of a refused input (the command line's exit code 2, Python's
    /// `ValueError`), naming it with `name`; `None` when the batch failed while
    /// computing.
    pub fn refusal(
        &self,
        scenario: &ScenarioSpec,
        name: impl Fn(Input) -> String,
    ) -> Option<String> {
        Some(match self {
            BatchError::Parameter(e) => refusal(e, scenario, &name(Input::Field(e.field))),
            BatchError::TooLarge(e) => {
                let input = match e.what {
                    Need::Size => Input::Field(Field::Width),
                    Need::Samples => Input::Samples,
                };
                format!("invalid value for {}: {self}", name(input))
            }
            BatchError::Backend(e) => format!("invalid value for {}: {e}", name(Input::Backend)),
            _ => return None,
        })
    }
}

/// The thermal parameters of a `lifetime` document, as [`Batch::parameters`]'s
/// `extra`.
pub fn thermal_parameters(thermal: &ThermalParameters, with_strength: bool) -> Value {
    json!({
        "force": thermal.load.force,
        "kt": thermal.kt,
        "noise_variance": thermal.noise,
        "dynamics": thermal.dynamics,
        "max_steps": thermal.max_steps,
        "criterion": thermal.load.criterion,
        "with_strength": with_strength,
    })
}

/// Every event of one sample's run: the bursts of a quasi-static run, or the
/// cascades of a thermal one.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleEvents<E> {
    /// The sample's index in the batch.
    pub index: u64,
    /// Its sample seed.
    pub seed: u64,
    /// Its events in order.
    pub events: Vec<E>,
    /// Whether the last event ruptured the sample (not when a thermal run was censored).
    pub ruptured: bool,
}

impl Batch {
    /// The `parameters` of its results' JSON document (what the command line prints,
    /// what Python's results carry): the scenario, seeds, the backend asked for and
    /// the one that ran, the threads, then `extra` (the observable's own parameters).
    pub fn parameters(&self, results: &BatchResults, extra: Value) -> Value {
        let spec = &self.scenario;
        let lattice = &results.lattice;
        let mut parameters = json!({
            "lattice": lattice.description(),
            "width": spec.width,
            "height": spec.height,
            "lateral": spec.lateral.name(),
            "springs": lattice.spring_count(),
            "porosity": spec.porosity,
            "absent_springs": thermofrac_model::porosity::absent_count(lattice.spring_count(), spec.porosity).unwrap_or(0),
            "ensemble": spec.ensemble,
            "geometry": spec.geometry,
            "pore_sites": spec.pore_sites,
            "thresholds": spec.thresholds,
            "stiffness": spec.stiffness,
            "samples": results.records.len(),
            "seed": self.seed,
            "sample_seed": match self.samples {
                Samples::Replay(seed) => Some(seed),
                Samples::First(_) => None,
            },
            "backend": results.backend.name(),
            "backend_requested": self.backend.name(),
            "threads": results.threads,
        });
        if let (Some(p), Some(e)) = (parameters.as_object_mut(), extra.as_object()) {
            if spec.geometry == Geometry::Cubic {
                p.insert("depth".into(), json!(spec.depth));
            }
            p.extend(e.clone());
        }
        parameters
    }

    /// Checks the batch (sizes and memory before the lattice is built, the backend's
    /// limits before any work) and builds its ensemble and runner.
    fn prepare(&self) -> Result<Prepared, BatchError> {
        let count = match self.samples {
            Samples::Replay(_) => 1,
            Samples::First(n) => n,
        };
        let threads = self
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        check_scenario(
            &self.scenario,
            self.backend,
            Some(self.observable),
            count,
            threads,
        )?;
        // A backend that cannot take this size or contrast is refused before anything
        // is built.
        let unknowns = self.scenario.unknowns() as usize;
        self.backend
            .accepts_scenario(unknowns, self.scenario.stiffness)
            .map_err(BatchError::Backend)?;
        let scenario = Scenario::new(self.scenario).map_err(BatchError::Parameter)?;
        let ensemble = scenario.ensemble(self.seed);
        let backend = self.backend.concrete(SystemSize::of(ensemble.system()));
        let samples: Vec<(u64, u64)> = match self.samples {
            Samples::Replay(seed) => vec![(0, seed)],
            Samples::First(n) => (0..n).map(|i| (i, ensemble.sample_seed(i))).collect(),
        };
        Ok(Prepared {
            scenario,
            ensemble,
            backend,
            samples,
            runner: Runner::new(self.threads)?,
        })
    }

    /// Tells `progress` what the person running the batch should know before it
    /// starts: a step cap the stepped dynamics cannot reach in reasonable time.
    fn warn(&self, progress: &dyn Progress) {
        if let Observable::Lifetime { thermal, .. } = self.observable
            && let Some(warning) =
                stepped_cap_warning(&thermal.load, thermal.dynamics, self.scenario.springs())
        {
            progress.message(&warning);
        }
    }

    /// Runs every sample; results in sample order, whatever the thread count.
    pub fn run(&self, progress: &dyn Progress) -> Result<BatchResults, BatchError> {
        Ok(self.run_listened(progress, |_, _| ())?.0)
    }

    /// [`run`](Self::run), keeping every sample's events as its run measured them: the
    /// bursts of a quasi-static run (what `strength --bursts FILE` writes) or the cascades
    /// of a thermal one (`lifetime --cascades FILE`), in sample order — one run of each
    /// sample, not two.
    pub fn run_with_events(
        &self,
        progress: &dyn Progress,
    ) -> Result<(BatchResults, BatchEvents), BatchError> {
        let (results, heard) = self.run_listened(progress, |_, _| Heard::default())?;
        let mut events = BatchEvents::default();
        for (record, heard) in results.records.iter().zip(heard) {
            let (index, seed) = (record.index, record.seed);
            if matches!(self.observable, Observable::Strength { .. }) {
                let ruptured = !heard.bursts.is_empty();
                events.bursts.push(SampleEvents {
                    index,
                    seed,
                    events: heard.bursts,
                    ruptured,
                });
            } else if matches!(self.observable, Observable::Lifetime { .. }) {
                events.cascades.push(SampleEvents {
                    index,
                    seed,
                    events: heard.cascades,
                    ruptured: heard.ruptured,
                });
            }
        }
        Ok((results, events))
    }

    /// Runs every sample with a listener of its own, `listener(index, seed)`; the results
    /// and the listeners, in sample order.
    pub(crate) fn run_listened<L: RunListener + Send>(
        &self,
        progress: &dyn Progress,
        listener: impl Fn(u64, u64) -> L + Sync,
    ) -> Result<(BatchResults, Vec<L>), BatchError> {
        let p = self.prepare()?;
        self.warn(progress);
        let samples = p.runner.run(
            "samples",
            &p.samples,
            progress,
            |&(index, seed), backends| {
                backends
                    .with(p.backend, &p.ensemble, |b| {
                        let mut listener = listener(index, seed);
                        let stop = || progress.cancelled();
                        let (record, b) = run_sample(
                            &p.ensemble,
                            self.observable,
                            index,
                            seed,
                            b,
                            &stop,
                            &mut listener,
                        )?;
                        Ok::<_, RunError>(((record, listener), b))
                    })
                    .map_err(BatchError::from_run)
            },
        )?;
        let (records, listeners) = samples.into_iter().unzip();
        Ok((
            BatchResults {
                records,
                backend: p.backend,
                threads: p.runner.threads(),
                lattice: Arc::clone(p.scenario.lattice()),
            },
            listeners,
        ))
    }
}

/// Every sample's events of a batch run with [`Batch::run_with_events`]: bursts for a
/// strength batch, cascades for a lifetime batch (the other list empty).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BatchEvents {
    /// The bursts of each sample's quasi-static run.
    pub bursts: Vec<SampleEvents<Burst>>,
    /// The cascades of each sample's thermal run.
    pub cascades: Vec<SampleEvents<Cascade>>,
}

/// What one sample's run told its listener.
#[derive(Default)]
struct Heard {
    bursts: Vec<Burst>,
    cascades: Vec<Cascade>,
    ruptured: bool,
}

impl RunObserver for Heard {
    fn listening(&self) -> bool {
        false
    }
    fn event(&mut self, _event: &TraceEvent, _broken: &[SpringId]) {}
}

impl RunListener for Heard {
    fn bursts(&mut self, bursts: &[Burst]) {
        self.bursts = bursts.to_vec();
    }

    fn cascades(&mut self, cascades: &[Cascade], ruptured: bool) {
        self.cascades = cascades.to_vec();
        self.ruptured = ruptured;
    }
}
