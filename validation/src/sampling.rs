//! Running samples for the checks: one lattice size per profile, seeded ensembles,
//! parallel jobs on the project's runner (`thermofrac_sweep::Runner`: a fixed thread
//! pool, a backend kept per worker and ensemble, a progress bar). Results are
//! collected in job order, so they do not depend on the thread count.

use crate::error::ValidationError;
use std::sync::Arc;
use std::time::Instant;
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{
    BreakingCriterion, Dynamics, Ensemble, Equilibrium, Fate, LateralBoundary, Lattice,
    PorosityEnsemble, RunObserver, Strength, ThermalLoad, Thresholds, critical_force,
    force_at_reduced_load, run_lifetime_observed, young_modulus,
};
use thermofrac_solvers::BackendKind;
use thermofrac_sweep::{Backends, ProgressLine};

/// The backend every check uses: the sparse Cholesky with rank-1 updates (the
/// backends agree to 1e-9, which the solver tests prove).
pub(crate) const BACKEND: BackendKind = BackendKind::Cholesky;

/// Runs a check's jobs on the project's runner, with a progress bar and a line on
/// stderr when they are done.
pub struct Runner {
    runner: thermofrac_sweep::Runner,
}

impl Runner {
    /// A runner with `threads` workers (`None`: one per core).
    pub fn new(threads: Option<usize>) -> Result<Self, ValidationError> {
        let runner = thermofrac_sweep::Runner::new(threads)
            .map_err(|e| ValidationError::Setup(e.to_string()))?;
        Ok(Self { runner })
    }

    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.runner.threads()
    }

    /// `f` on every job, in parallel, each worker with its own backends; results in
    /// job order; an error stops the run.
    pub fn run<J: Sync, R: Send>(
        &self,
        what: &str,
        jobs: &[J],
        f: impl Fn(&J, &mut Backends) -> Result<R, ValidationError> + Sync,
    ) -> Result<Vec<R>, ValidationError> {
        let start = Instant::now();
        let out = self.runner.run(what, jobs, &ProgressLine::default(), f);
        if out.is_ok() {
            eprintln!(
                "{what:>24}: {} samples in {:.1} s",
                jobs.len(),
                start.elapsed().as_secs_f64()
            );
        }
        out
    }
}

/// The periodic `side × side` lattice of docs/src/model.md.
pub fn square(side: usize) -> Result<Arc<Lattice>, ValidationError> {
    Lattice::square(side, side, LateralBoundary::Periodic)
        .map(Arc::new)
        .map_err(|e| ValidationError::Setup(e.to_string()))
}

/// The periodic `side³` cubic lattice of docs/src/model.md.
pub fn cube(side: usize) -> Result<Arc<Lattice>, ValidationError> {
    Lattice::cubic(side, side, side, LateralBoundary::Periodic)
        .map(Arc::new)
        .map_err(|e| ValidationError::Setup(e.to_string()))
}

/// The homogeneous-threshold (`f_c = 1`) ensemble.
pub fn ensemble(
    lattice: &Arc<Lattice>,
    porosity: f64,
    seed: u64,
    pattern: PorosityEnsemble,
) -> Result<Arc<Ensemble>, ValidationError> {
    Ensemble::homogeneous(Arc::clone(lattice), porosity, seed, pattern)
        .map(Arc::new)
        .map_err(|e| ValidationError::Setup(e.to_string()))
}

/// One redrawn-pattern ensemble per porosity, porosity `k` with master seed
/// `sample_seed(seed, k)`.
pub fn ensembles(
    lattice: &Arc<Lattice>,
    porosities: impl IntoIterator<Item = f64>,
    seed: u64,
) -> Result<Vec<Arc<Ensemble>>, ValidationError> {
    porosities
        .into_iter()
        .enumerate()
        .map(|(k, p)| {
            ensemble(
                lattice,
                p,
                sample_seed(seed, k as u64),
                PorosityEnsemble::Redrawn,
            )
        })
        .collect()
}

/// Intact networks whose every threshold is `threshold` (the homogenised medium).
pub fn uniform_threshold_ensemble(
    lattice: &Arc<Lattice>,
    threshold: f64,
    seed: u64,
) -> Result<Arc<Ensemble>, ValidationError> {
    let thresholds = Thresholds::homogeneous(lattice.spring_count(), threshold)
        .map_err(|e| ValidationError::Setup(e.to_string()))?;
    Ensemble::new(
        Arc::clone(lattice),
        Arc::new(thresholds),
        0.0,
        seed,
        PorosityEnsemble::Fixed,
    )
    .map(Arc::new)
    .map_err(|e| ValidationError::Setup(e.to_string()))
}

/// `F_c` and `E` of sample `index`, on one of the worker's `backends`.
pub fn strength(
    backends: &mut Backends,
    ensemble: &Ensemble,
    index: u64,
) -> Result<Strength, ValidationError> {
    let seed = ensemble.sample_seed(index);
    backends.with(BACKEND, ensemble, |backend| {
        let mut eq = ensemble.equilibrium(seed, backend)?;
        let strength = critical_force(&mut eq)?;
        Ok((strength, eq.into_backend()))
    })
}

/// `E` of sample `index` (no break), on one of the worker's `backends`.
pub fn modulus(
    backends: &mut Backends,
    ensemble: &Ensemble,
    index: u64,
) -> Result<f64, ValidationError> {
    let seed = ensemble.sample_seed(index);
    backends.with(BACKEND, ensemble, |backend| {
        let eq = ensemble.equilibrium(seed, backend)?;
        Ok((young_modulus(&eq), eq.into_backend()))
    })
}

/// How a lifetime sample's load is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Load {
    /// This `F0`.
    Absolute(f64),
    /// `F0 = F_c − √(2 E k_BT x)` from the sample network's `strength` (measured once by
    /// the caller: with a fixed pattern it is the same for every sample), so that its
    /// `(F_c − F0)²/(2E k_BT)` is `x` (clamped at `F0 ≥ 0`).
    Target {
        /// The target `x`.
        x: f64,
        /// `F_c` and `E` of the sample's network.
        strength: Strength,
    },
}

/// One thermal sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LifetimeSample {
    /// The applied `F0`.
    pub force: f64,
    /// `τ` (steps).
    pub lifetime: f64,
    /// `ln τ`.
    pub log_lifetime: f64,
    /// Thermal breaks before rupture.
    pub thermal_breaks: u64,
    /// Cascades before the one that ruptured it (its precursors).
    pub cascades: usize,
    /// The largest of those (springs; 0 when there is none).
    pub largest_cascade: u64,
}

/// Sample `index` of `ensemble` at `k_BT = kt` under `load`, to rupture, with
/// `dynamics`.
pub fn lifetime(
    backends: &mut Backends,
    ensemble: &Ensemble,
    index: u64,
    load: Load,
    kt: f64,
    dynamics: Dynamics,
) -> Result<LifetimeSample, ValidationError> {
    lifetime_by(
        backends,
        ensemble,
        index,
        load,
        kt,
        dynamics,
        BreakingCriterion::TwoSided,
    )
}

/// [`lifetime`] with a breaking criterion (a reading of the paper).
pub fn lifetime_by(
    backends: &mut Backends,
    ensemble: &Ensemble,
    index: u64,
    load: Load,
    kt: f64,
    dynamics: Dynamics,
    criterion: BreakingCriterion,
) -> Result<LifetimeSample, ValidationError> {
    let (sample, eq) = thermal_run(
        backends,
        ensemble,
        index,
        load,
        kt,
        (dynamics, criterion),
        &mut (),
    )?;
    backends.keep(BACKEND, ensemble, eq.into_backend());
    Ok(sample)
}

/// [`lifetime_by`] with `observer` told the run's trace, also returning the ruptured
/// network's equilibrium (with the backend).
pub fn thermal_run(
    backends: &mut Backends,
    ensemble: &Ensemble,
    index: u64,
    load: Load,
    kt: f64,
    (dynamics, criterion): (Dynamics, BreakingCriterion),
    observer: &mut dyn RunObserver,
) -> Result<(LifetimeSample, Equilibrium), ValidationError> {
    let force = match load {
        Load::Absolute(f) => f,
        Load::Target { x, strength } => {
            force_at_reduced_load(strength.critical_force, strength.modulus, kt, x).max(0.0)
        }
    };
    let seed = ensemble.sample_seed(index);
    let backend = backends.take(BACKEND, ensemble)?;
    let mut eq = ensemble.equilibrium(seed, backend)?;
    let thermal = ThermalLoad {
        force,
        kt,
        max_steps: None,
        criterion,
    };
    let run = run_lifetime_observed(
        &mut eq,
        thermal,
        dynamics,
        &mut ensemble.noise(seed),
        &|| false,
        observer,
    )?;
    let (precursors, _) = run.precursors();
    let cascades = precursors.len();
    let largest_cascade = precursors.iter().map(|c| c.size).max().unwrap_or(0);
    match run.fate {
        Fate::Ruptured {
            lifetime,
            log_lifetime,
        } => Ok((
            LifetimeSample {
                force,
                lifetime,
                log_lifetime,
                thermal_breaks: run.thermal_breaks,
                cascades,
                largest_cascade,
            },
            eq,
        )),
        other => Err(ValidationError::Unexpected(format!(
            "sample {index} at F0 = {force}, k_BT = {kt} did not rupture: {other:?}"
        ))),
    }
}
