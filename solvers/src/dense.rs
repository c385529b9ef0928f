//! Dense LU reference backend.

use nalgebra::{DMatrix, DVector};
use std::sync::Arc;
use std::time::Instant;
use thermofrac_model::{
    BackendReport, LinearBackend, Network, Removal, SolverError, SystemPattern,
};

/// Largest system the dense backend accepts: a 4000² matrix is 128 MB and one LU about
/// 4·10¹⁰ flops, already seconds per factorisation.
pub const DENSE_LIMIT: usize = 4000;

/// nalgebra dense LU, refactored from the assembled matrix after every change.
pub struct DenseLu {
    pattern: Arc<SystemPattern>,
    values: Vec<f64>,
    lu: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
    report: BackendReport,
}

impl DenseLu {
    /// A dense backend for this pattern, or [`SolverError::TooLarge`].
    pub fn new(pattern: Arc<SystemPattern>) -> Result<Self, SolverError> {
        if pattern.dofs() > DENSE_LIMIT {
            return Err(SolverError::TooLarge {
                backend: "dense-lu",
                unknowns: pattern.dofs(),
                limit: DENSE_LIMIT,
            });
        }
        let n = pattern.dofs();
        Ok(Self {
            values: vec![0.0; pattern.nonzeros()],
            report: BackendReport {
                name: "dense-lu",
                unknowns: n,
                nonzeros: n * n,
                ..Default::default()
            },
            pattern,
            lu: None,
        })
    }

    fn factorise(&mut self, network: &Network) {
        let start = Instant::now();
        self.pattern.assemble(network, &mut self.values);
        let n = self.pattern.dofs();
        let mut dense = DMatrix::<f64>::zeros(n, n);
        let (col_ptr, row_idx) = (self.pattern.col_ptr(), self.pattern.row_idx());
        for col in 0..n {
            for k in col_ptr[col]..col_ptr[col + 1] {
                dense[(row_idx[k], col)] = self.values[k];
            }
        }
        self.lu = Some(dense.lu());
        self.report.factorisations += 1;
        self.report.factor_time += start.elapsed();
    }
}

impl LinearBackend for DenseLu {
    fn name(&self) -> &'static str {
        "dense-lu"
    }

    fn load(&mut self, network: &Network) -> Result<(), SolverError> {
        self.report = self.report.restarted();
        self.lu = None;
        if network.is_spanning() {
            self.factorise(network);
        }
        Ok(())
    }

    fn remove(&mut self, network: &Network, _removal: &Removal) -> Result<(), SolverError> {
        self.factorise(network);
        Ok(())
    }

    fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        let start = Instant::now();
        let lu = self.lu.as_ref().ok_or_else(|| SolverError::Factorisation {
            backend: "dense-lu",
            reason: "no factor: the network was not loaded".into(),
        })?;
        let b = DVector::from_vec(self.pattern.unit_load(network.lattice()));
        let x = lu.solve(&b).ok_or_else(|| SolverError::Factorisation {
            backend: "dense-lu",
            reason: "singular matrix".into(),
        })?;
        displacement.copy_from_slice(x.as_slice());
        self.report.solves += 1;
        self.report.solve_time += start.elapsed();
        Ok(())
    }

    fn report(&self) -> BackendReport {
        self.report.clone()
    }
}
