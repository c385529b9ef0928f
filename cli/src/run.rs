//! Runs the samples of one command in parallel, with progress on stderr.

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;
use thermofrac_analysis::plastic::{self, PlasticError};
use thermofrac_model::{
    Dynamics, Ensemble, Equilibrium, Fate, LinearBackend, SampleError, SolverError, ThermalLoad,
    critical_force, run_lifetime, young_modulus,
};
use thermofrac_solvers::BackendKind;
use thiserror::Error;

/// What each sample measures.
#[derive(Debug, Clone, Copy)]
pub enum Observable {
    /// Young modulus.
    Modulus,
    /// Critical force (and modulus), optionally with the plastic-limit bound.
    Strength {
        /// Also compute the plastic-limit bound `F_plastic ≥ F_c`.
        plastic_bound: bool,
    },
    /// Thermal lifetime, optionally with the sample's own `F_c` and `E`.
    Lifetime {
        /// Load and temperature.
        load: ThermalLoad,
        /// Dynamics.
        dynamics: Dynamics,
        /// Also measure `F_c` and `E`.
        with_strength: bool,
    },
}

/// One sample's results: the row of the csv output and an element of the json
/// `samples` array. Fields that do not apply to the command are left out.
#[derive(Debug, Clone, Serialize)]
pub struct SampleRecord {
    /// Position in the run.
    pub index: u64,
    /// The sample seed: `--sample-seed` with it re-runs this sample alone.
    pub seed: u64,
    /// No intact path joined the bars before loading.
    pub broken_at_start: bool,
    /// Young modulus `E`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modulus: Option<f64>,
    /// Critical force `F_c`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_force: Option<f64>,
    /// Plastic-limit load per column (max flow between the bars), `≥ F_c`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plastic_bound: Option<f64>,
    /// Springs broken one at a time until rupture in the `F_c` run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub breaks_to_rupture: Option<usize>,
    /// Lifetime `τ` in steps (absent when censored).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lifetime: Option<Option<f64>>,
    /// `ln τ`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log_lifetime: Option<Option<f64>>,
    /// The sample did not rupture within the step cap (or can never rupture).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub censored: Option<bool>,
    /// Steps simulated without rupture when censored (`inf`, printed as null, when no
    /// spring can ever break).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub censored_after: Option<Option<f64>>,
    /// Breaks of springs whose static force was below threshold.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thermal_breaks: Option<u64>,
    /// Breaks of statically overloaded springs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overload_breaks: Option<u64>,
    /// Backend that solved it.
    pub backend: &'static str,
    /// Unknowns of its linear system.
    pub unknowns: usize,
    /// Factorisations performed.
    pub factorisations: usize,
    /// Solves performed.
    pub solves: usize,
    /// Iterations (iterative backends).
    pub iterations: usize,
    /// Rank-1 factor modifications (incremental backends).
    pub updates: usize,
    /// Seconds in factorisation.
    pub factor_seconds: f64,
    /// Seconds in solves.
    pub solve_seconds: f64,
    /// Wall time of the whole sample.
    pub wall_seconds: f64,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// A sample that failed.
#[derive(Debug, Error)]
pub enum RunError {
    /// Setting it up or solving it failed.
    #[error(transparent)]
    Sample(#[from] SampleError),
    /// The plastic-limit program failed.
    #[error(transparent)]
    Plastic(#[from] PlasticError),
}

impl From<SolverError> for RunError {
    fn from(e: SolverError) -> Self {
        RunError::Sample(e.into())
    }
}

/// Measures `F_c` and `E` into the record (breaks the network to rupture).
fn measure_strength(eq: &mut Equilibrium, record: &mut SampleRecord) -> Result<(), RunError> {
    let s = critical_force(eq)?;
    record.modulus = Some(s.modulus);
    record.critical_force = Some(s.critical_force);
    record.breaks_to_rupture = Some(s.breaks_to_rupture);
    Ok(())
}

/// Runs one sample on `backend`, which is handed back for the next one.
pub fn run_sample(
    ensemble: &Ensemble,
    observable: Observable,
    index: u64,
    seed: u64,
    backend: Box<dyn LinearBackend>,
) -> Result<(SampleRecord, Box<dyn LinearBackend>), RunError> {
    let start = Instant::now();
    let mut eq = ensemble.equilibrium(seed, backend)?;
    let mut record = SampleRecord {
        index,
        seed,
        broken_at_start: !eq.network().is_spanning(),
        modulus: None,
        critical_force: None,
        plastic_bound: None,
        breaks_to_rupture: None,
        lifetime: None,
        log_lifetime: None,
        censored: None,
        censored_after: None,
        thermal_breaks: None,
        overload_breaks: None,
        backend: "",
        unknowns: 0,
        factorisations: 0,
        solves: 0,
        iterations: 0,
        updates: 0,
        factor_seconds: 0.0,
        solve_seconds: 0.0,
        wall_seconds: 0.0,
    };
    let mut reports = Vec::new();
    match observable {
        Observable::Modulus => record.modulus = Some(young_modulus(&eq)),
        Observable::Strength { plastic_bound } => {
            if plastic_bound {
                record.plastic_bound = Some(plastic::plastic_bound(eq.network())?);
            }
            measure_strength(&mut eq, &mut record)?
        }
        Observable::Lifetime {
            load,
            dynamics,
            with_strength,
        } => {
            if with_strength {
                measure_strength(&mut eq, &mut record)?;
                reports.push(eq.backend_report());
                eq = ensemble.equilibrium(seed, eq.into_backend())?;
            }
            let out = run_lifetime(&mut eq, load, dynamics, &mut ensemble.noise(seed))?;
            let (lifetime, log_lifetime, censored_after) = match out.fate {
                Fate::Ruptured {
                    lifetime,
                    log_lifetime,
                } => (Some(lifetime), Some(log_lifetime), None),
                Fate::Censored { after_steps } => (None, None, Some(after_steps)),
                Fate::Stable => (None, None, Some(f64::INFINITY)),
            };
            record.lifetime = Some(lifetime.and_then(finite));
            record.log_lifetime = Some(log_lifetime.and_then(finite));
            record.censored = Some(censored_after.is_some());
            record.censored_after = censored_after.map(finite);
            record.thermal_breaks = Some(out.thermal_breaks);
            record.overload_breaks = Some(out.overload_breaks);
        }
    }
    reports.push(eq.backend_report());
    for r in &reports {
        record.backend = r.name;
        record.unknowns = r.unknowns;
        record.factorisations += r.factorisations;
        record.solves += r.solves;
        record.iterations += r.iterations;
        record.updates += r.updates;
        record.factor_seconds += (r.factor_time + r.update_time).as_secs_f64();
        record.solve_seconds += r.solve_time.as_secs_f64();
    }
    record.wall_seconds = start.elapsed().as_secs_f64();
    Ok((record, eq.into_backend()))
}

/// Runs the samples `(index, seed)` on `threads` workers. Each worker keeps one
/// backend and reloads it per sample; results come back in input order, identical
/// whatever the thread count.
pub fn run_samples(
    ensemble: &Ensemble,
    backend: BackendKind,
    observable: Observable,
    samples: &[(u64, u64)],
    threads: usize,
) -> Result<Vec<SampleRecord>, RunError> {
    let progress = ProgressBar::new(samples.len() as u64);
    progress.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} samples ({per_sec}, ETA {eta})",
        )
        .expect("valid template"),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| {
            RunError::Sample(SampleError::Solver(SolverError::Factorisation {
                backend: backend.name(),
                reason: format!("cannot start {threads} threads: {e}"),
            }))
        })?;
    let results = pool.install(|| {
        samples
            .par_iter()
            .map_init(
                || None::<Box<dyn LinearBackend>>,
                |slot, &(index, seed)| {
                    let backend = match slot.take() {
                        Some(b) => b,
                        None => backend.create(ensemble.system())?,
                    };
                    let (record, backend) = run_sample(ensemble, observable, index, seed, backend)?;
                    *slot = Some(backend);
                    progress.inc(1);
                    Ok(record)
                },
            )
            .collect::<Result<Vec<_>, RunError>>()
    });
    progress.finish_and_clear();
    results
}
