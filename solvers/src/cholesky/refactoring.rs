//! `cholesky-refactor`: the factor refactored on its fixed pattern after every change
//! (the baseline, and `cg-cholesky`'s preconditioner).

use super::analysis::*;
use super::factor::*;
use crate::BackendKind;
use std::sync::Arc;
use thermofrac_model::{
    BackendReport, LinearBackend, Network, Removal, SolverError, SparsityPattern,
};

/// Sparse `L Lᵀ` refactored on the fixed pattern after every change
/// (`cholesky-refactor`, the baseline; also `cg-cholesky`'s preconditioner).
pub struct RefactoringCholesky {
    pub(super) factor: Factor,
}

impl RefactoringCholesky {
    /// The baseline (`cholesky-refactor`): faer picks simplicial or supernodal, and
    /// every change refactors the numeric values on the fixed pattern.
    pub fn new(pattern: Arc<SparsityPattern>) -> Result<Self, SolverError> {
        Self::named(pattern, BackendKind::CholeskyRefactor.name())
    }

    /// The same, reporting (and naming in its errors) the backend `name` it serves.
    pub(crate) fn named(
        pattern: Arc<SparsityPattern>,
        name: &'static str,
    ) -> Result<Self, SolverError> {
        Ok(Self {
            factor: Factor::analyse(pattern, name, Layout::Auto)?,
        })
    }

    /// Overwrites `rhs` with `K⁻¹ rhs`: one forward and one backward triangular solve.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        self.factor.solve_in_place(rhs)
    }
}

impl LinearBackend for RefactoringCholesky {
    fn name(&self) -> &'static str {
        self.factor.name
    }

    fn load(&mut self, network: &Network) -> Result<(), SolverError> {
        self.factor.load(network).map(|_| ())
    }

    fn remove(&mut self, network: &Network, _removal: &Removal) -> Result<(), SolverError> {
        self.factor.factorise(network)
    }

    fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        self.factor.solve_unit_load(network, displacement)
    }

    fn report(&self) -> BackendReport {
        self.factor.report.clone()
    }
}
