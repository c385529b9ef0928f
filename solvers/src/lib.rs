//! Interchangeable linear-solver backends for the thermofrac stiffness system.
//!
//! - [`DenseLu`] (`dense-lu`): nalgebra dense LU, refactored after every change — the
//!   naive reference, limited to [`DENSE_LIMIT`] unknowns.
//! - [`ConjugateGradient`] (`cg`): Jacobi-preconditioned conjugate gradient over a
//!   `sprs` matrix, warm-started from the previous solution.
//! - [`SparseCholesky`] (`cholesky`): faer sparse Cholesky; the symbolic analysis
//!   (AMD ordering, elimination tree) is done once per lattice pattern and the
//!   numeric factor is recomputed on that fixed pattern after removals.
//!
//! [`BackendKind::Auto`] picks one from the problem size (see [`BackendKind::resolve`]).

mod cg;
mod cholesky;
mod dense;

pub use cg::ConjugateGradient;
pub use cholesky::SparseCholesky;
pub use dense::{DENSE_LIMIT, DenseLu};

use std::sync::Arc;
use thermofrac_model::{LinearBackend, SolverError, SystemPattern};

/// The backends a user can choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BackendKind {
    /// Chosen from the problem size.
    Auto,
    /// Dense LU (nalgebra).
    DenseLu,
    /// Preconditioned conjugate gradient (sprs).
    Cg,
    /// Sparse Cholesky (faer).
    Cholesky,
}

impl BackendKind {
    /// Every concrete backend.
    pub const CONCRETE: [BackendKind; 3] =
        [BackendKind::DenseLu, BackendKind::Cg, BackendKind::Cholesky];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Auto => "auto",
            BackendKind::DenseLu => "dense-lu",
            BackendKind::Cg => "cg",
            BackendKind::Cholesky => "cholesky",
        }
    }

    /// One-line description.
    pub fn description(self) -> &'static str {
        match self {
            BackendKind::Auto => {
                "picks a backend from the problem size (cholesky; dense-lu below 200 unknowns)"
            }
            BackendKind::DenseLu => {
                "nalgebra dense LU, refactored per change; reference, at most 4000 unknowns"
            }
            BackendKind::Cg => {
                "Jacobi-preconditioned conjugate gradient over sprs, warm-started, rel. residual 1e-10"
            }
            BackendKind::Cholesky => {
                "faer sparse Cholesky, AMD analysis once, numeric refactor on the fixed pattern"
            }
        }
    }

    /// The concrete backend this kind means for a system with `unknowns` unknowns.
    ///
    /// `auto` is `cholesky` at every size: measured per `strength` sample at Φ = 0.1
    /// on one thread, it beat `dense-lu` by 1.9× at 37 unknowns (L = 6), 6× at 101,
    /// 25× at 197 and 70× at 401, and `cg` by 3–4× at L = 50–64. The size argument
    /// is the seam for a rule with crossovers once a backend wins somewhere.
    pub fn resolve(self, _unknowns: usize) -> BackendKind {
        match self {
            BackendKind::Auto => BackendKind::Cholesky,
            other => other,
        }
    }

    /// A fresh backend for systems of this pattern; refuses sizes the backend cannot
    /// handle.
    pub fn create(
        self,
        pattern: &Arc<SystemPattern>,
    ) -> Result<Box<dyn LinearBackend>, SolverError> {
        Ok(match self.resolve(pattern.dofs()) {
            BackendKind::DenseLu => Box::new(DenseLu::new(Arc::clone(pattern))?),
            BackendKind::Cg => Box::new(ConjugateGradient::new(Arc::clone(pattern))),
            BackendKind::Cholesky | BackendKind::Auto => {
                Box::new(SparseCholesky::new(Arc::clone(pattern))?)
            }
        })
    }
}
