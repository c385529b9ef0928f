//! faer sparse Cholesky backend: one symbolic analysis, numeric refactorisation on
//! the fixed pattern.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;
use std::time::Instant;
use thermofrac_model::{
    BackendReport, LinearBackend, Network, Removal, SolverError, SystemPattern,
};

/// Sparse `L Lᵀ` with an AMD ordering computed once; every change refactors the
/// numeric values on that pattern. Runs sequentially (`Par::Seq`): threads go to
/// samples, not to one factorisation.
pub struct SparseCholesky {
    pattern: Arc<SystemPattern>,
    lower: SymbolicSparseColMat<usize>,
    /// For each lower-triangle entry, its slot in the full pattern's values.
    lower_source: Vec<usize>,
    full_values: Vec<f64>,
    lower_values: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    factor_ready: bool,
    workspace: MemBuffer,
    report: BackendReport,
}

fn faer_error(reason: impl std::fmt::Debug) -> SolverError {
    SolverError::Factorisation {
        backend: "cholesky",
        reason: format!("{reason:?}"),
    }
}

impl SparseCholesky {
    /// Analyses the pattern (ordering and symbolic factor).
    pub fn new(pattern: Arc<SystemPattern>) -> Result<Self, SolverError> {
        let start = Instant::now();
        let n = pattern.dofs();
        let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
        let mut lower_ptr = Vec::with_capacity(n + 1);
        let mut lower_rows = Vec::new();
        let mut lower_source = Vec::new();
        lower_ptr.push(0);
        for col in 0..n {
            for k in col_ptr[col]..col_ptr[col + 1] {
                if row_idx[k] >= col {
                    lower_rows.push(row_idx[k]);
                    lower_source.push(k);
                }
            }
            lower_ptr.push(lower_rows.len());
        }
        let lower = SymbolicSparseColMat::new_checked(n, n, lower_ptr, None, lower_rows);
        let symbolic = factorize_symbolic_cholesky(
            lower.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(faer_error)?;
        let factor_scratch =
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let solve_scratch = symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        let workspace = MemBuffer::try_new(factor_scratch.or(solve_scratch)).map_err(faer_error)?;
        let factor = vec![0.0; symbolic.len_val()];
        let report = BackendReport {
            name: "cholesky",
            unknowns: n,
            nonzeros: symbolic.len_val(),
            factor_time: start.elapsed(),
            ..Default::default()
        };
        Ok(Self {
            full_values: vec![0.0; pattern.nonzeros()],
            lower_values: vec![0.0; lower_source.len()],
            pattern,
            lower,
            lower_source,
            symbolic,
            factor,
            factor_ready: false,
            workspace,
            report,
        })
    }

    fn factorise(&mut self, network: &Network) -> Result<(), SolverError> {
        let start = Instant::now();
        self.pattern.assemble(network, &mut self.full_values);
        for (v, &k) in self.lower_values.iter_mut().zip(&self.lower_source) {
            *v = self.full_values[k];
        }
        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(
                self.lower.nrows(),
                self.lower.ncols(),
                self.lower.col_ptr(),
                None,
                self.lower.row_idx(),
            ),
            &self.lower_values,
        );
        self.factor_ready = false;
        self.symbolic
            .factorize_numeric_llt(
                &mut self.factor,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.workspace),
                Default::default(),
            )
            .map_err(faer_error)?;
        self.factor_ready = true;
        self.report.factorisations += 1;
        self.report.factor_time += start.elapsed();
        Ok(())
    }
}

impl LinearBackend for SparseCholesky {
    fn name(&self) -> &'static str {
        "cholesky"
    }

    fn load(&mut self, network: &Network) -> Result<(), SolverError> {
        self.report = self.report.restarted();
        self.factor_ready = false;
        if network.is_spanning() {
            self.factorise(network)?;
        }
        Ok(())
    }

    fn remove(&mut self, network: &Network, _removal: &Removal) -> Result<(), SolverError> {
        self.factorise(network)
    }

    fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        if !self.factor_ready {
            return Err(faer_error("no factor: the network was not loaded"));
        }
        let start = Instant::now();
        let b = self.pattern.unit_load(network.lattice());
        displacement.copy_from_slice(&b);
        let n = displacement.len();
        let rhs = MatMut::from_column_major_slice_mut(displacement, n, 1);
        LltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.workspace),
        );
        self.report.solves += 1;
        self.report.solve_time += start.elapsed();
        Ok(())
    }

    fn report(&self) -> BackendReport {
        self.report.clone()
    }
}
