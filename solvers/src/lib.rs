//! Interchangeable linear-solver backends for the thermofrac stiffness system.
//!
//! - [`DenseLu`] (`dense-lu`): nalgebra dense LU inverted once, then Sherman–Morrison
//!   updates of the inverse per break — the dense reference, limited to
//!   [`DenseLuSettings::limit`] unknowns.
//! - [`ConjugateGradient`] (`cg`): Jacobi-preconditioned conjugate gradient over a
//!   `sprs` matrix, warm-started from the previous solution;
//!   [`ConjugateGradient::last_factor`] (`cg-cholesky`) preconditions with the
//!   last full Cholesky factor instead.
//! - [`SparseCholesky`] (`cholesky`): faer sparse Cholesky; the symbolic analysis
//!   (AMD ordering, elimination tree) is done once per lattice pattern, and as springs
//!   break the simplicial factor is modified by rank-1 downdates (and updates that
//!   ground detached clusters) instead of refactored. In quasi-static runs it finds
//!   each next break with its own search, which solves only the subtrees of the
//!   elimination tree that can hold it (the rest is bounded by the maximum principle).
//!   `cholesky-nd` is the same in a nested-dissection ordering ([`FillOrdering`]):
//!   compact elimination subtrees, fewer entries read per break.
//! - [`RefactoringCholesky`] (`cholesky-refactor`): the same analysis, with a
//!   numeric refactorisation on the fixed pattern after every change — the baseline.
//! - [`Multigrid`] (`multigrid`): conjugate gradient preconditioned by a
//!   smoothed-aggregation multigrid V-cycle (aggregates that are 3 × 3 × 3 blocks of
//!   the lattice, 3 × 3 in 2D, a Jacobi-smoothed prolongator, Galerkin coarse
//!   operators down to a dense Cholesky factor, forward/backward Gauss–Seidel so the
//!   cycle is symmetric positive definite), warm-started from the previous solution.
//!   Its memory and cost per iteration grow linearly with the unknowns; the hierarchy
//!   is kept as springs break (the fine level is always the current matrix, dofs
//!   outside the force-carrying cluster an identity block it keeps apart) and rebuilt
//!   when the solves' iterations per decade of residual grow by
//!   [`MultigridSettings::rebuild_slowdown`]. In quasi-static runs its search for the
//!   next break solves to [`MultigridSettings::search_tolerance`] first and on to
//!   the full tolerance only where the pick is close or could set a record.
//!
//! [`BackendKind::Auto`] picks one from the problem size (see [`BackendKind::concrete`]).
//!
//! Each backend's tunables are its settings ([`DenseLuSettings`], [`CgSettings`],
//! [`CholeskySettings`], [`MultigridSettings`]; `cholesky-refactor` has none), gathered in [`BackendSettings`]
//! for [`BackendKind::create_with`]; [`BackendKind::create`] takes the defaults.
//!
//! Every backend solves the same system: the modulus of one sample by two of them.
//!
//! ```
//! use std::sync::Arc;
//! use thermofrac_model::{Ensemble, LateralBoundary, Lattice, PorosityEnsemble, young_modulus};
//! use thermofrac_solvers::BackendKind;
//!
//! let lattice = Arc::new(Lattice::square(6, 6, LateralBoundary::Periodic)?);
//! let ensemble = Ensemble::homogeneous(lattice, 0.2, 3, PorosityEnsemble::Redrawn)?;
//! let seed = ensemble.sample_seed(0);
//! let modulus = |kind: BackendKind| -> Result<f64, Box<dyn std::error::Error>> {
//!     let backend = kind.create(ensemble.system())?;
//!     Ok(young_modulus(&ensemble.equilibrium(seed, backend)?))
//! };
//! let (dense, sparse) = (modulus(BackendKind::DenseLu)?, modulus(BackendKind::Cholesky)?);
//! assert!((dense - sparse).abs() < 1e-10 * dense.abs().max(1e-300));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cg;
mod cholesky;
mod dense;
mod krylov;
mod multigrid;
mod search;
mod setting_rules;
mod settings;
mod updown;

pub use cg::{CgSettings, ConjugateGradient};
pub use cholesky::{
    CholeskySettings, FillOrdering, RefactoringCholesky, SearchCounts, SparseCholesky,
};
pub use dense::{DENSE_CONTRAST_LIMIT, DENSE_LIMIT, DenseLu, DenseLuSettings};
pub use multigrid::{Multigrid, MultigridSettings, SEARCH_MARGIN};
pub use setting_rules::SettingsError;
pub use settings::BackendSettings;

use std::sync::{Arc, OnceLock};
use thermofrac_model::{
    Geometry, LinearBackend, ScenarioSpec, SolverError, SparsityPattern, StiffnessLaw,
};

/// Unknowns from which `auto` picks `multigrid` on a three-dimensional lattice: 64³.
/// Whole `F_c` runs on one thread at Φ = 0.1 (docs/src/cubic.md): at 48³ `cholesky`
/// took 329 s and 2.6 GB, `multigrid` 841 s and 128 MB; at 64³ `cholesky` about 94
/// minutes and 10.3 GB, `multigrid` 45 minutes and 293 MB (its factor grows as
/// `n^{4/3}`, `multigrid`'s memory linearly).
pub const AUTO_MULTIGRID_FROM: usize = 64 * 64 * 64;

/// What `auto` decides by: a system's unknowns and whether its lattice extends in
/// three directions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SystemSize {
    /// Unknowns (free nodes and the top bar).
    pub unknowns: usize,
    /// A cubic lattice deeper than one node.
    pub three_dimensional: bool,
}

impl SystemSize {
    /// The size of a lattice's system.
    pub fn of(pattern: &SparsityPattern) -> Self {
        Self {
            unknowns: pattern.dofs(),
            three_dimensional: pattern.is_three_dimensional(),
        }
    }

    /// The size of a scenario's system, before its lattice is built.
    pub fn of_scenario(scenario: &ScenarioSpec) -> Self {
        Self {
            unknowns: scenario.unknowns() as usize,
            three_dimensional: scenario.geometry == Geometry::Cubic && scenario.depth > 1,
        }
    }
}

/// The backends a user can choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum BackendKind {
    /// Chosen from the problem's size and dimension (see [`BackendKind::concrete`]).
    #[default]
    Auto,
    /// Dense LU (nalgebra).
    DenseLu,
    /// Jacobi-preconditioned conjugate gradient (sprs).
    Cg,
    /// Conjugate gradient preconditioned by the last full Cholesky factor.
    CgCholesky,
    /// Sparse Cholesky (faer) with rank-1 updates.
    Cholesky,
    /// The same in a nested-dissection ordering.
    CholeskyNd,
    /// Sparse Cholesky (faer) refactored after every change.
    CholeskyRefactor,
    /// Conjugate gradient preconditioned by an algebraic multigrid V-cycle.
    Multigrid,
}

thermofrac_model::named_enum!(BackendKind {
    Auto => "auto",
    DenseLu => "dense-lu",
    Cg => "cg",
    CgCholesky => "cg-cholesky",
    Cholesky => "cholesky",
    CholeskyNd => "cholesky-nd",
    CholeskyRefactor => "cholesky-refactor",
    Multigrid => "multigrid",
});

impl BackendKind {
    /// Every kind, `auto` first.
    const ALL: [BackendKind; 8] = [
        BackendKind::Auto,
        BackendKind::DenseLu,
        BackendKind::Cg,
        BackendKind::CgCholesky,
        BackendKind::Cholesky,
        BackendKind::CholeskyNd,
        BackendKind::CholeskyRefactor,
        BackendKind::Multigrid,
    ];

    /// Every concrete backend.
    pub const CONCRETE: [BackendKind; 7] = [
        BackendKind::DenseLu,
        BackendKind::Cg,
        BackendKind::CgCholesky,
        BackendKind::Cholesky,
        BackendKind::CholeskyNd,
        BackendKind::CholeskyRefactor,
        BackendKind::Multigrid,
    ];

    /// One-line description, with the default settings' values
    /// ([`describe`](Self::describe) of [`BackendSettings::DEFAULT`]).
    pub fn description(self) -> &'static str {
        static DEFAULTS: OnceLock<Vec<String>> = OnceLock::new();
        let all = DEFAULTS.get_or_init(|| {
            Self::ALL
                .iter()
                .map(|kind| kind.describe(&BackendSettings::DEFAULT))
                .collect()
        });
        let index = Self::ALL.iter().position(|&kind| kind == self);
        &all[index.expect("every kind is in ALL")]
    }

    /// One-line description of this backend with `settings`.
    pub fn describe(self, settings: &BackendSettings) -> String {
        match self {
            BackendKind::Auto => {
                "picks from the problem size: cholesky at every size measured".to_string()
            }
            BackendKind::DenseLu => format!(
                "nalgebra dense LU inverse, Sherman–Morrison per break; at most {} unknowns",
                settings.dense_lu.limit
            ),
            BackendKind::Cg => format!(
                "Jacobi-preconditioned CG over sprs, warm start, residual {:e}",
                settings.cg.tolerance
            ),
            BackendKind::CgCholesky => format!(
                "CG preconditioned by the last full Cholesky factor, refreshed past {} iterations",
                settings.cg_cholesky.refresh_iterations
            ),
            BackendKind::Cholesky => {
                "faer sparse Cholesky, analysis once, rank-1 downdates per break".to_string()
            }
            BackendKind::CholeskyNd => {
                "cholesky in a nested-dissection ordering: fewer entries read per break".to_string()
            }
            BackendKind::CholeskyRefactor => {
                "faer sparse Cholesky, analysis once, refactor per change".to_string()
            }
            BackendKind::Multigrid => format!(
                "CG preconditioned by a smoothed-aggregation multigrid V-cycle, warm start, residual {:e} ({:e} for a clear quasi-static pick)",
                settings.multigrid.tolerance, settings.multigrid.search_tolerance
            ),
        }
    }

    /// The concrete backend this kind means for a system of this size.
    ///
    /// `auto` is `multigrid` on a three-dimensional lattice of at least
    /// [`AUTO_MULTIGRID_FROM`] unknowns and `cholesky` everywhere else. Measured per
    /// whole `strength` sample at Φ = 0.1 on one thread (the benchmark page),
    /// `cholesky` beat `dense-lu` by 1.9× at 37 unknowns (L = 6), 6× at 101, 25× at 197
    /// and 70× at 401, `cg` by 3–4× at L = 50–64, and `multigrid` in 2D at every size
    /// and in 3D up to 48³; at 64³ its factor takes 10 GB and a run about 94 minutes,
    /// where `multigrid` takes 293 MB and 45 minutes (see [`AUTO_MULTIGRID_FROM`]).
    pub fn concrete(self, size: SystemSize) -> BackendKind {
        match self {
            BackendKind::Auto if size.three_dimensional && size.unknowns >= AUTO_MULTIGRID_FROM => {
                BackendKind::Multigrid
            }
            BackendKind::Auto => BackendKind::Cholesky,
            other => other,
        }
    }

    /// Whether this kind takes a system with `unknowns` unknowns, or why not (the size
    /// limits of the default settings, checked before any work: `dense-lu` stops at
    /// [`DENSE_LIMIT`]).
    pub fn accepts(self, unknowns: usize) -> Result<(), SolverError> {
        self.accepts_with(unknowns, &BackendSettings::DEFAULT)
    }

    /// [`accepts`](Self::accepts) under `settings` (`dense-lu` stops at
    /// [`DenseLuSettings::limit`]).
    pub fn accepts_with(
        self,
        unknowns: usize,
        settings: &BackendSettings,
    ) -> Result<(), SolverError> {
        // `auto` is never `dense-lu`: only the kind itself has a size limit.
        match self {
            BackendKind::DenseLu => dense::too_large(unknowns, &settings.dense_lu),
            _ => Ok(()),
        }
    }

    /// Whether this kind takes networks of `unknowns` unknowns with stiffnesses drawn
    /// from `stiffness`, or why not: the size ([`accepts`](Self::accepts)) and, for
    /// `dense-lu`, the law's contrast (at most [`DENSE_CONTRAST_LIMIT`]). The one rule
    /// every front end asks before anything is built.
    pub fn accepts_scenario(
        self,
        unknowns: usize,
        stiffness: StiffnessLaw,
    ) -> Result<(), SolverError> {
        self.accepts_scenario_with(unknowns, stiffness, &BackendSettings::DEFAULT)
    }

    /// [`accepts_scenario`](Self::accepts_scenario) under `settings` (`dense-lu`'s
    /// contrast at most [`DenseLuSettings::contrast_limit`]).
    pub fn accepts_scenario_with(
        self,
        unknowns: usize,
        stiffness: StiffnessLaw,
        settings: &BackendSettings,
    ) -> Result<(), SolverError> {
        self.accepts_with(unknowns, settings)?;
        let contrast = stiffness.contrast();
        let limit = settings.dense_lu.contrast_limit;
        match self {
            BackendKind::DenseLu if contrast > limit => Err(SolverError::IllConditioned {
                backend: BackendKind::DenseLu.name(),
                contrast,
                limit,
            }),
            _ => Ok(()),
        }
    }

    /// A fresh backend with the default settings for systems of this pattern; refuses
    /// sizes the backend cannot handle.
    pub fn create(
        self,
        pattern: &Arc<SparsityPattern>,
    ) -> Result<Box<dyn LinearBackend>, SolverError> {
        self.create_with(pattern, &BackendSettings::DEFAULT)
    }

    /// A fresh backend with `settings` (its own of them, checked first: a
    /// [`SettingsError`] comes back as a [`SolverError::Factorisation`] naming the
    /// setting) for systems of this pattern; refuses sizes the backend cannot handle.
    pub fn create_with(
        self,
        pattern: &Arc<SparsityPattern>,
        settings: &BackendSettings,
    ) -> Result<Box<dyn LinearBackend>, SolverError> {
        let kind = self.concrete(SystemSize::of(pattern));
        settings.validate_for(kind)?;
        let pattern = Arc::clone(pattern);
        Ok(match kind {
            BackendKind::DenseLu => Box::new(DenseLu::with_settings(pattern, &settings.dense_lu)?),
            BackendKind::Cg => Box::new(ConjugateGradient::jacobi(pattern, &settings.cg)),
            BackendKind::CgCholesky => Box::new(ConjugateGradient::last_factor(
                pattern,
                &settings.cg_cholesky,
            )?),
            BackendKind::Cholesky | BackendKind::CholeskyNd | BackendKind::Auto => Box::new(
                SparseCholesky::with_settings(pattern, &settings.cholesky.for_backend(kind))?,
            ),
            BackendKind::CholeskyRefactor => Box::new(RefactoringCholesky::new(pattern)?),
            BackendKind::Multigrid => {
                Box::new(Multigrid::with_settings(pattern, &settings.multigrid))
            }
        })
    }
}
