//! A batch: `n` samples (or one replayed sample) of one scenario, run in parallel —
//! what `thermofrac modulus|strength|lifetime` runs.

use crate::runner::{Progress, Runner, RunnerError};
use crate::sample::{Observable, RunError, SampleRecord, run_sample};
use thermofrac_model::{Scenario, SolverError};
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
    /// Lattice, porosity and porosity ensemble.
    pub scenario: Scenario,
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
}

/// Why a batch did not run.
#[derive(Debug, Error)]
pub enum BatchError {
    /// The backend refuses the problem (its size): bad input.
    #[error(transparent)]
    Backend(SolverError),
    /// The threads could not start.
    #[error(transparent)]
    Runner(#[from] RunnerError),
    /// A sample failed.
    #[error(transparent)]
    Sample(#[from] RunError),
}

impl Batch {
    /// Runs every sample; results in sample order, whatever the thread count.
    pub fn run(&self, progress: &dyn Progress) -> Result<BatchResults, BatchError> {
        let ensemble = self.scenario.ensemble(self.seed);
        let backend = self.backend.concrete(ensemble.system().dofs());
        // Refuse a backend that cannot take this size before any work starts.
        backend
            .create(ensemble.system())
            .map_err(BatchError::Backend)?;
        let samples: Vec<(u64, u64)> = match self.samples {
            Samples::Replay(seed) => vec![(0, seed)],
            Samples::First(n) => (0..n).map(|i| (i, ensemble.sample_seed(i))).collect(),
        };
        let runner = Runner::new(self.threads)?;
        let records = runner.run("samples", &samples, progress, |&(index, seed), backends| {
            backends.with(backend, &ensemble, |b| {
                run_sample(&ensemble, self.observable, index, seed, b)
            })
        })?;
        Ok(BatchResults {
            records,
            backend,
            threads: runner.threads(),
        })
    }
}
