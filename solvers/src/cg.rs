//! Preconditioned conjugate gradient over `sprs`: Jacobi (`cg`), or the last full
//! Cholesky factor (`cg-cholesky`).

use crate::BackendKind;
use crate::cholesky::RefactoringCholesky;
use crate::krylov::conjugate_gradient;
use crate::setting_rules::{SettingsError, fraction, positive};
use sprs::CsMat;
use std::sync::Arc;
use thermofrac_model::{
    BackendReport, LinearBackend, Network, Removal, SolverError, SparsityPattern, timed,
};

/// How CG preconditions.
enum Preconditioner {
    /// `diag(K)⁻¹`.
    Jacobi(Vec<f64>),
    /// The Cholesky factor of `K` as it was when last refactored.
    LastFactor {
        factor: Box<RefactoringCholesky>,
        stale: bool,
    },
}

/// Preconditioned CG on the assembled `sprs` matrix, warm-started from the previous
/// solution. Fails with [`SolverError::NotConverged`] rather than return an answer
/// above its tolerance.
pub struct ConjugateGradient {
    name: &'static str,
    pattern: Arc<SparsityPattern>,
    matrix: CsMat<f64>,
    preconditioner: Preconditioner,
    previous: Vec<f64>,
    tolerance: f64,
    /// `cg-cholesky`: see [`CgSettings::refresh_iterations`].
    refresh_iterations: usize,
    max_iterations: usize,
    report: BackendReport,
}

/// The tunables of the CG backends (`cg` and `cg-cholesky` each have their own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgSettings {
    /// Relative-residual tolerance `‖b − Kx‖ / ‖b‖` a solve must reach (default
    /// `1e-10`), in `(0, 1)`.
    pub tolerance: f64,
    /// `cg-cholesky` only: refactor the preconditioner once a solve needs more
    /// iterations than this (default 16): each removal since the factor adds one to the
    /// rank of `M⁻¹K − I`, so the count grows by about one per break. At least 1.
    pub refresh_iterations: usize,
}

impl CgSettings {
    /// Today's values (see the fields).
    pub const DEFAULT: Self = Self {
        tolerance: 1e-10,
        refresh_iterations: 16,
    };

    /// Refuses a tolerance outside `(0, 1)` and a zero refresh count.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.validate_for(BackendKind::Cg)
    }

    /// [`validate`](Self::validate), naming `backend` in the error.
    pub(crate) fn validate_for(&self, backend: BackendKind) -> Result<(), SettingsError> {
        fraction(backend, "tolerance", self.tolerance)?;
        positive(backend, "refresh_iterations", self.refresh_iterations)
    }
}

impl Default for CgSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl ConjugateGradient {
    /// A Jacobi-preconditioned CG backend (`cg`) with these settings (unchecked:
    /// [`BackendKind::create_with`] validates them first).
    pub fn jacobi(pattern: Arc<SparsityPattern>, settings: &CgSettings) -> Self {
        let n = pattern.dofs();
        Self::build(
            BackendKind::Cg.name(),
            pattern,
            Preconditioner::Jacobi(vec![1.0; n]),
            settings,
        )
    }

    /// CG preconditioned by the last full Cholesky factor (`cg-cholesky`), with these
    /// settings (unchecked): after `k` removals since the factor it converges in about
    /// `k + 1` iterations; the factor is refreshed when a solve needs more than
    /// [`CgSettings::refresh_iterations`] (16 by default).
    pub fn last_factor(
        pattern: Arc<SparsityPattern>,
        settings: &CgSettings,
    ) -> Result<Self, SolverError> {
        let name = BackendKind::CgCholesky.name();
        let factor = Box::new(RefactoringCholesky::named(Arc::clone(&pattern), name)?);
        Ok(Self::build(
            name,
            pattern,
            Preconditioner::LastFactor {
                factor,
                stale: true,
            },
            settings,
        ))
    }

    fn build(
        name: &'static str,
        pattern: Arc<SparsityPattern>,
        preconditioner: Preconditioner,
        settings: &CgSettings,
    ) -> Self {
        let n = pattern.dofs();
        let matrix = CsMat::new_csc(
            (n, n),
            pattern.col_ptr().to_vec(),
            pattern.row_idx().to_vec(),
            vec![0.0; pattern.nonzeros()],
        );
        Self {
            name,
            report: BackendReport {
                name,
                unknowns: n,
                nonzeros: pattern.nonzeros(),
                ..Default::default()
            },
            matrix,
            preconditioner,
            previous: vec![0.0; n],
            tolerance: settings.tolerance,
            refresh_iterations: settings.refresh_iterations,
            max_iterations: 20 * n + 100,
            pattern,
        }
    }

    fn assemble(&mut self, network: &Network) -> Result<(), SolverError> {
        let (assembled, took) = timed(|| {
            self.pattern.assemble(network, self.matrix.data_mut());
            match &mut self.preconditioner {
                Preconditioner::Jacobi(inverse_diagonal) => {
                    for (d, inv) in inverse_diagonal.iter_mut().enumerate() {
                        *inv = 1.0 / self.matrix.get(d, d).copied().unwrap_or(1.0);
                    }
                }
                Preconditioner::LastFactor { factor, stale } => {
                    if *stale && network.is_spanning() {
                        factor.load(network)?;
                        *stale = false;
                        self.report.factorisations += 1;
                    }
                }
            }
            Ok(())
        });
        self.report.factor_time += took;
        assembled
    }

    /// The body of [`LinearBackend::solve_unit_load`]: preconditioned CG from the last
    /// solution until the relative residual is below the tolerance, or an error.
    fn iterate(&mut self, network: &Network, displacement: &mut [f64]) -> Result<(), SolverError> {
        let b = self.pattern.unit_load(network.lattice());
        let mut x = self.previous.clone();
        let matrix = &self.matrix;
        let preconditioner = &mut self.preconditioner;
        let run = conjugate_gradient(
            &b,
            &mut x,
            self.tolerance,
            self.max_iterations,
            |v, y| multiply(matrix, v, y),
            |r, z| precondition(preconditioner, r, z),
        )?;
        self.report.iterations += run.iterations;
        // A NaN residual is no convergence either.
        let converged = run.residual <= self.tolerance;
        if !converged {
            return Err(SolverError::NotConverged {
                backend: self.name,
                iterations: run.iterations,
                residual: run.residual,
                tolerance: self.tolerance,
            });
        }
        displacement.copy_from_slice(&x);
        self.previous = x;
        if let Preconditioner::LastFactor { stale, .. } = &mut self.preconditioner {
            *stale = run.iterations > self.refresh_iterations;
        }
        self.report.solves += 1;
        Ok(())
    }
}

/// `z = M⁻¹ r`.
fn precondition(
    preconditioner: &mut Preconditioner,
    r: &[f64],
    z: &mut [f64],
) -> Result<(), SolverError> {
    match preconditioner {
        Preconditioner::Jacobi(inverse_diagonal) => {
            for ((z, r), d) in z.iter_mut().zip(r).zip(inverse_diagonal.iter()) {
                *z = r * d;
            }
            Ok(())
        }
        Preconditioner::LastFactor { factor, .. } => {
            z.copy_from_slice(r);
            factor.solve_in_place(z)
        }
    }
}

/// `y = A x` (the matrix is symmetric, so its CSC arrays are also its CSR arrays).
fn multiply(matrix: &CsMat<f64>, x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    sprs::prod::mul_acc_mat_vec_csr(matrix.transpose_view(), x, &mut *y);
}

impl LinearBackend for ConjugateGradient {
    fn name(&self) -> &'static str {
        self.name
    }

    fn load(&mut self, network: &Network) -> Result<(), SolverError> {
        self.previous.fill(0.0);
        self.report = self.report.restarted();
        if let Preconditioner::LastFactor { stale, .. } = &mut self.preconditioner {
            *stale = true;
        }
        self.assemble(network)
    }

    fn remove(&mut self, network: &Network, removal: &Removal) -> Result<(), SolverError> {
        self.assemble(network)?;
        for &n in &removal.detached_nodes {
            self.previous[n] = 0.0;
        }
        Ok(())
    }

    fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        let (solved, took) = timed(|| self.iterate(network, displacement));
        self.report.solve_time += took;
        solved
    }

    fn report(&self) -> BackendReport {
        self.report.clone()
    }
}
