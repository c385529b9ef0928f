//! A batch: `n` samples (or one replayed sample) of one scenario, run in parallel —
//! what `thermofrac modulus|strength|lifetime` runs, and the events of its samples'
//! runs (bursts, cascades) when they are asked for.

use crate::memory::{self, Need, TooLarge};
use crate::runner::{Interrupted, Progress, Runner, RunnerError};
use crate::sample::{Observable, RunError, SampleRecord, run_sample};
use serde_json::{Value, json};
use std::sync::Arc;
use thermofrac_model::{
    Burst, Cascade, Ensemble, Equilibrium, Geometry, Lattice, ParameterError, Scenario,
    ScenarioSpec, SolverError, critical_force_with_bursts, parameters::stepped_cap_warning,
    run_lifetime_or_stop,
};
use thermofrac_model::{Field, ThermalParameters};
use thermofrac_solvers::BackendKind;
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
/// a thermal run adds), then the memory of `workers` factors and networks and of the
/// results of `samples` samples of `observable` — so that no front end allocates what
/// would not fit. [`Batch::run`] asks it; so does Python's network by hand (one worker,
/// no results).
pub fn check_scenario(
    scenario: &ScenarioSpec,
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
            memory::worker_bytes(scenario) * workers.min(samples.max(1) as usize) as f64,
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
        "kt": thermal.load.kt,
        "dynamics": thermal.dynamics,
        "max_steps": thermal.max_steps,
        "criterion": thermal.criterion,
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
        check_scenario(&self.scenario, Some(self.observable), count, threads)?;
        // A backend that cannot take this size or contrast is refused before anything
        // is built.
        let unknowns = self.scenario.unknowns() as usize;
        self.backend
            .accepts_scenario(unknowns, self.scenario.stiffness)
            .map_err(BatchError::Backend)?;
        let scenario = Scenario::new(self.scenario).map_err(BatchError::Parameter)?;
        let ensemble = scenario.ensemble(self.seed);
        let backend = self.backend.concrete(ensemble.system().dofs());
        backend
            .create(ensemble.system())
            .map_err(BatchError::Backend)?;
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
        if let Observable::Lifetime { load, dynamics, .. } = self.observable
            && let Some(warning) = stepped_cap_warning(&load, dynamics, self.scenario.springs())
        {
            progress.message(&warning);
        }
    }

    /// Runs every sample; results in sample order, whatever the thread count.
    pub fn run(&self, progress: &dyn Progress) -> Result<BatchResults, BatchError> {
        let p = self.prepare()?;
        self.warn(progress);
        let records = p.runner.run(
            "samples",
            &p.samples,
            progress,
            |&(index, seed), backends| {
                backends
                    .with(p.backend, &p.ensemble, |b| {
                        run_sample(&p.ensemble, self.observable, index, seed, b, &|| {
                            progress.cancelled()
                        })
                    })
                    .map_err(BatchError::from_run)
            },
        )?;
        Ok(BatchResults {
            records,
            backend: p.backend,
            threads: p.runner.threads(),
            lattice: Arc::clone(p.scenario.lattice()),
        })
    }

    /// Every sample's quasi-static run again, keeping all its bursts (what `strength
    /// --bursts FILE` writes), in sample order.
    pub fn bursts(&self, progress: &dyn Progress) -> Result<Vec<SampleEvents<Burst>>, BatchError> {
        self.events("bursts", progress, |_, _, eq| {
            let bursts = critical_force_with_bursts(eq)?.1;
            let ruptured = !bursts.is_empty();
            Ok((bursts, ruptured))
        })
    }

    /// Every sample's thermal run again, keeping all its cascades (what `lifetime
    /// --cascades FILE` writes), in sample order; no cascades for another observable.
    pub fn cascades(
        &self,
        progress: &dyn Progress,
    ) -> Result<Vec<SampleEvents<Cascade>>, BatchError> {
        let Observable::Lifetime { load, dynamics, .. } = self.observable else {
            return Ok(Vec::new());
        };
        self.events("cascades", progress, |ensemble, seed, eq| {
            let mut noise = ensemble.noise(seed);
            let run =
                run_lifetime_or_stop(eq, load, dynamics, &mut noise, &|| progress.cancelled())?;
            let ruptured = run.precursors().1.is_some();
            Ok((run.cascades, ruptured))
        })
    }

    /// `run` on every sample's network in equilibrium, in parallel, in sample order:
    /// its events and whether the last ruptured the sample.
    #[allow(clippy::type_complexity)]
    fn events<E: Send>(
        &self,
        what: &str,
        progress: &dyn Progress,
        run: impl Fn(&Ensemble, u64, &mut Equilibrium) -> Result<(Vec<E>, bool), RunError> + Sync,
    ) -> Result<Vec<SampleEvents<E>>, BatchError> {
        let p = self.prepare()?;
        self.warn(progress);
        p.runner
            .run(what, &p.samples, progress, |&(index, seed), backends| {
                backends
                    .with(p.backend, &p.ensemble, |b| {
                        let mut eq = p.ensemble.equilibrium(seed, b)?;
                        let (events, ruptured) = run(&p.ensemble, seed, &mut eq)?;
                        Ok::<_, RunError>((
                            SampleEvents {
                                index,
                                seed,
                                events,
                                ruptured,
                            },
                            eq.into_backend(),
                        ))
                    })
                    .map_err(BatchError::from_run)
            })
    }
}
