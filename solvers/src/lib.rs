//! Interchangeable linear-solver backends for the thermofrac stiffness system.
//!
//! - [`DenseLu`] (`dense-lu`): nalgebra dense LU inverted once, then Sherman–Morrison
//!   updates of the inverse per break — the dense reference, limited to
//!   [`DENSE_LIMIT`] unknowns.
//! - [`ConjugateGradient`] (`cg`): Jacobi-preconditioned conjugate gradient over a
//!   `sprs` matrix, warm-started from the previous solution;
//!   [`ConjugateGradient::with_last_factor`] (`cg-cholesky`) preconditions with the
//!   last full Cholesky factor instead.
//! - [`SparseCholesky`] (`cholesky`): faer sparse Cholesky; the symbolic analysis
//!   (AMD ordering, elimination tree) is done once per lattice pattern, and as springs
//!   break the simplicial factor is modified by rank-1 downdates (and updates that
//!   ground detached clusters) instead of refactored. In quasi-static runs it finds
//!   each next break with its own search, which solves only the subtrees of the
//!   elimination tree that can hold it (the rest is bounded by the maximum principle).
//! - [`SparseCholesky::refactoring`] (`cholesky-refactor`): the same analysis, with a
//!   numeric refactorisation on the fixed pattern after every change — the baseline.
//!
//! [`BackendKind::Auto`] picks one from the problem size (see [`BackendKind::concrete`]).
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
mod search;
mod updown;

pub use cg::ConjugateGradient;
pub use cholesky::SparseCholesky;
pub use dense::{DENSE_CONTRAST_LIMIT, DENSE_LIMIT, DenseLu};

use std::sync::Arc;
use thermofrac_model::{LinearBackend, SolverError, SparsityPattern, StiffnessLaw};

/// The backends a user can choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum BackendKind {
    /// Chosen from the problem size.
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
    /// Sparse Cholesky (faer) refactored after every change.
    CholeskyRefactor,
}

thermofrac_model::named_enum!(BackendKind {
    Auto => "auto",
    DenseLu => "dense-lu",
    Cg => "cg",
    CgCholesky => "cg-cholesky",
    Cholesky => "cholesky",
    CholeskyRefactor => "cholesky-refactor",
});

impl BackendKind {
    /// Every concrete backend.
    pub const CONCRETE: [BackendKind; 5] = [
        BackendKind::DenseLu,
        BackendKind::Cg,
        BackendKind::CgCholesky,
        BackendKind::Cholesky,
        BackendKind::CholeskyRefactor,
    ];

    /// One-line description.
    pub fn description(self) -> &'static str {
        match self {
            BackendKind::Auto => "picks from the problem size: cholesky at every size measured",
            BackendKind::DenseLu => {
                "nalgebra dense LU inverse, Sherman–Morrison per break; at most 4000 unknowns"
            }
            BackendKind::Cg => "Jacobi-preconditioned CG over sprs, warm start, residual 1e-10",
            BackendKind::CgCholesky => {
                "CG preconditioned by the last full Cholesky factor, refreshed past 16 iterations"
            }
            BackendKind::Cholesky => {
                "faer sparse Cholesky, analysis once, rank-1 downdates per break"
            }
            BackendKind::CholeskyRefactor => {
                "faer sparse Cholesky, analysis once, refactor per change"
            }
        }
    }

    /// The concrete backend this kind means for a system with `unknowns` unknowns.
    ///
    /// `auto` is `cholesky` at every size: measured per `strength` sample at Φ = 0.1
    /// on one thread, it beat `dense-lu` by 1.9× at 37 unknowns (L = 6), 6× at 101,
    /// 25× at 197 and 70× at 401, and `cg` by 3–4× at L = 50–64. The size argument
    /// is the seam for a rule with crossovers once a backend wins somewhere.
    pub fn concrete(self, _unknowns: usize) -> BackendKind {
        match self {
            BackendKind::Auto => BackendKind::Cholesky,
            other => other,
        }
    }

    /// Whether this kind takes a system with `unknowns` unknowns, or why not (the size
    /// limits, checked before any work: `dense-lu` stops at [`DENSE_LIMIT`]).
    pub fn accepts(self, unknowns: usize) -> Result<(), SolverError> {
        match self.concrete(unknowns) {
            BackendKind::DenseLu if unknowns > DENSE_LIMIT => Err(SolverError::TooLarge {
                backend: BackendKind::DenseLu.name(),
                unknowns,
                limit: DENSE_LIMIT,
            }),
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
        self.accepts(unknowns)?;
        let contrast = stiffness.contrast();
        match self.concrete(unknowns) {
            BackendKind::DenseLu if contrast > DENSE_CONTRAST_LIMIT => {
                Err(SolverError::IllConditioned {
                    backend: BackendKind::DenseLu.name(),
                    contrast,
                    limit: DENSE_CONTRAST_LIMIT,
                })
            }
            _ => Ok(()),
        }
    }

    /// A fresh backend for systems of this pattern; refuses sizes the backend cannot
    /// handle.
    pub fn create(
        self,
        pattern: &Arc<SparsityPattern>,
    ) -> Result<Box<dyn LinearBackend>, SolverError> {
        Ok(match self.concrete(pattern.dofs()) {
            BackendKind::DenseLu => Box::new(DenseLu::new(Arc::clone(pattern))?),
            BackendKind::Cg => Box::new(ConjugateGradient::new(Arc::clone(pattern))),
            BackendKind::CgCholesky => {
                Box::new(ConjugateGradient::with_last_factor(Arc::clone(pattern))?)
            }
            BackendKind::Cholesky | BackendKind::Auto => {
                Box::new(SparseCholesky::new(Arc::clone(pattern))?)
            }
            BackendKind::CholeskyRefactor => {
                Box::new(SparseCholesky::refactoring(Arc::clone(pattern))?)
            }
        })
    }
}
