//! Dense reference backend: nalgebra LU once, then Sherman–Morrison updates of the
//! kept inverse as springs break.

use crate::BackendKind;
use crate::setting_rules::{SettingsError, fraction, positive};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;
use thermofrac_model::{
    BackendReport, LinearBackend, Network, Removal, SolverError, SparsityPattern, timed,
};

/// The tunables of `dense-lu`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseLuSettings {
    /// Largest system the dense backend accepts (default 4000): a 4000² matrix is
    /// 128 MB and one LU about 4·10¹⁰ flops, already seconds per factorisation.
    pub limit: usize,
    /// The largest stiffness contrast (ratio of two stiffnesses of a law) `dense-lu`
    /// takes (default 1e7). Its explicit inverse, refined against the matrix, stays
    /// within 1e-8 of `cholesky`'s forces along whole breaking sequences up to
    /// `log-uniform:8` (a contrast of 9·10⁶; the agreement tests); at `log-uniform:10`
    /// (5·10⁸) the refined solves stall above the 1e-8 floor it accepts.
    pub contrast_limit: f64,
    /// Refactor the inverse from the matrix after this many rank-1 modifications
    /// (default 256; each adds rounding of order `cond · ε`; the backend-agreement tests
    /// hold 1e-9 with it).
    pub refresh: usize,
    /// A solve is accepted once a correction `δ = A⁻¹(b − A x)` through the kept inverse
    /// changes no spring force by more than this, relative to the largest force
    /// (default 1e-10): a tenth of the backends' agreement tolerance (1e-9), so the
    /// rounding the Sherman–Morrison updates accumulate (of order `cond · ε` each, large
    /// under stiffness contrast) never reaches a result. Well-conditioned networks pass
    /// at once, with the plain `A⁻¹ b`.
    pub force_tolerance: f64,
    /// Corrections applied per solve before the inverse is rebuilt from the matrix
    /// (default 6).
    pub max_corrections: usize,
    /// The largest correction a freshly inverted matrix may leave when refinement
    /// stalls at its rounding floor (`cond · ε`; default 1e-8): beyond it the system is
    /// refused as too ill-conditioned for an explicit inverse.
    pub floor_tolerance: f64,
    /// A Sherman–Morrison denominator `1 + c wᵀA⁻¹w` below this (relative to 1; default
    /// 1e-8) means the modified matrix is nearly singular in floating point: refactor
    /// instead.
    pub min_denominator: f64,
}

impl DenseLuSettings {
    /// Today's values (see the fields).
    pub const DEFAULT: Self = Self {
        limit: 4000,
        contrast_limit: 1e7,
        refresh: 256,
        force_tolerance: 1e-10,
        max_corrections: 6,
        floor_tolerance: 1e-8,
        min_denominator: 1e-8,
    };

    /// Refuses zero counts, tolerances outside `(0, 1)`, a floor below the force
    /// tolerance and a contrast limit below 1.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let backend = BackendKind::DenseLu;
        positive(backend, "limit", self.limit)?;
        if self.contrast_limit.is_nan() || self.contrast_limit < 1.0 {
            return Err(SettingsError::new(
                backend,
                "contrast_limit",
                self.contrast_limit,
                "at least 1",
            ));
        }
        positive(backend, "refresh", self.refresh)?;
        fraction(backend, "force_tolerance", self.force_tolerance)?;
        positive(backend, "max_corrections", self.max_corrections)?;
        fraction(backend, "floor_tolerance", self.floor_tolerance)?;
        if self.floor_tolerance < self.force_tolerance {
            return Err(SettingsError::new(
                backend,
                "floor_tolerance",
                self.floor_tolerance,
                "at least force_tolerance",
            ));
        }
        fraction(backend, "min_denominator", self.min_denominator)
    }
}

impl Default for DenseLuSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The default [`DenseLuSettings::limit`]: the largest system `dense-lu` accepts.
pub const DENSE_LIMIT: usize = DenseLuSettings::DEFAULT.limit;

/// The default [`DenseLuSettings::contrast_limit`]: the largest stiffness contrast
/// `dense-lu` takes.
pub const DENSE_CONTRAST_LIMIT: f64 = DenseLuSettings::DEFAULT.contrast_limit;

/// nalgebra dense LU inverted once per load; every break modifies the inverse by
/// Sherman–Morrison in `O(n²)` instead of refactoring in `O(n³)`.
pub struct DenseLu {
    pattern: Arc<SparsityPattern>,
    values: Vec<f64>,
    inverse: Option<DMatrix<f64>>,
    since_refresh: usize,
    settings: DenseLuSettings,
    report: BackendReport,
}

/// [`SolverError::TooLarge`] beyond the settings' limit.
pub(crate) fn too_large(unknowns: usize, settings: &DenseLuSettings) -> Result<(), SolverError> {
    if unknowns > settings.limit {
        return Err(SolverError::TooLarge {
            backend: BackendKind::DenseLu.name(),
            unknowns,
            limit: settings.limit,
        });
    }
    Ok(())
}

fn singular() -> SolverError {
    SolverError::Factorisation {
        backend: BackendKind::DenseLu.name(),
        reason: "singular matrix".into(),
    }
}

impl DenseLu {
    /// A dense backend with these settings (unchecked), or [`SolverError::TooLarge`]
    /// beyond [`DenseLuSettings::limit`].
    pub fn with_settings(
        pattern: Arc<SparsityPattern>,
        settings: &DenseLuSettings,
    ) -> Result<Self, SolverError> {
        too_large(pattern.dofs(), settings)?;
        let n = pattern.dofs();
        Ok(Self {
            values: vec![0.0; pattern.nonzeros()],
            report: BackendReport {
                name: BackendKind::DenseLu.name(),
                unknowns: n,
                nonzeros: n * n,
                ..Default::default()
            },
            pattern,
            inverse: None,
            since_refresh: 0,
            settings: *settings,
        })
    }

    fn factorise(&mut self, network: &Network) -> Result<(), SolverError> {
        let (inverse, took) = timed(|| {
            self.pattern.assemble(network, &mut self.values);
            let n = self.pattern.dofs();
            let mut dense = DMatrix::<f64>::zeros(n, n);
            let (col_ptr, row_idx) = (self.pattern.col_ptr(), self.pattern.row_idx());
            for col in 0..n {
                for k in col_ptr[col]..col_ptr[col + 1] {
                    dense[(row_idx[k], col)] = self.values[k];
                }
            }
            dense.lu().try_inverse().ok_or_else(singular)
        });
        self.inverse = Some(inverse?);
        self.since_refresh = 0;
        self.report.factorisations += 1;
        self.report.factor_time += took;
        Ok(())
    }

    /// `A⁻¹ ← (A + c w wᵀ)⁻¹ = A⁻¹ − c (A⁻¹w)(A⁻¹w)ᵀ / (1 + c wᵀA⁻¹w)` for a sparse `w`
    /// (`A⁻¹` symmetric). False when the denominator is below `min_denominator`.
    fn sherman_morrison(
        inverse: &mut DMatrix<f64>,
        c: f64,
        w: &[(usize, f64)],
        min_denominator: f64,
    ) -> bool {
        let n = inverse.nrows();
        let mut u = DVector::<f64>::zeros(n);
        for &(d, wd) in w {
            u.axpy(wd, &inverse.column(d), 1.0);
        }
        let wu: f64 = w.iter().map(|&(d, wd)| wd * u[d]).sum();
        let denominator = 1.0 + c * wu;
        if denominator.abs() < min_denominator {
            return false;
        }
        inverse.ger(-c / denominator, &u, &u, 1.0);
        true
    }
}

impl DenseLu {
    /// The largest spring force of displacement `u`, through the buffer `forces`.
    fn largest_force(&self, network: &Network, u: &DVector<f64>, forces: &mut [f64]) -> f64 {
        self.pattern.spring_forces(network, u.as_slice(), forces);
        forces.iter().fold(0.0f64, |m, f| m.max(f.abs()))
    }

    /// `b − A x` with the matrix assembled in `values`.
    fn residual(&self, b: &DVector<f64>, x: &DVector<f64>) -> DVector<f64> {
        let mut r = b.clone();
        let (col_ptr, row_idx) = (self.pattern.col_ptr(), self.pattern.row_idx());
        for col in 0..x.len() {
            for k in col_ptr[col]..col_ptr[col + 1] {
                r[row_idx[k]] -= self.values[k] * x[col];
            }
        }
        r
    }

    /// `A⁻¹ b` refined until a correction is below [`DenseLuSettings::force_tolerance`]
    /// of the forces; `None` when the corrections stop shrinking first (or run out),
    /// unless the inverse is `fresh` and they stalled within
    /// [`DenseLuSettings::floor_tolerance`] (its rounding floor).
    fn refined_solve(
        &self,
        network: &Network,
        b: &DVector<f64>,
        forces: &mut [f64],
        fresh: bool,
    ) -> Option<DVector<f64>> {
        let inverse = self.inverse.as_ref()?;
        let mut x = inverse * b;
        let scale = self.largest_force(network, &x, forces);
        if scale == 0.0 {
            return Some(x);
        }
        let mut previous = f64::INFINITY;
        for _ in 0..self.settings.max_corrections {
            let correction = inverse * self.residual(b, &x);
            let size = self.largest_force(network, &correction, forces) / scale;
            if size <= self.settings.force_tolerance {
                return Some(x);
            }
            if size > 0.5 * previous {
                return (fresh && size <= self.settings.floor_tolerance).then_some(x);
            }
            x += correction;
            previous = size;
        }
        None
    }

    /// The body of [`LinearBackend::solve_unit_load`]: the refined solve, rebuilding
    /// the inverse once when a correction stops shrinking.
    fn refine_until_accurate(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        if self.inverse.is_none() {
            return Err(SolverError::Factorisation {
                backend: BackendKind::DenseLu.name(),
                reason: "no factor: the network was not loaded".into(),
            });
        }
        let b = DVector::from_vec(self.pattern.unit_load(network.lattice()));
        self.pattern.assemble(network, &mut self.values);
        let mut forces = vec![0.0; self.pattern.spring_count()];
        let mut fresh = self.since_refresh == 0;
        loop {
            match self.refined_solve(network, &b, &mut forces, fresh) {
                Some(x) => {
                    displacement.copy_from_slice(x.as_slice());
                    break;
                }
                None if !fresh => {
                    self.factorise(network)?;
                    self.pattern.assemble(network, &mut self.values);
                    fresh = true;
                }
                None => {
                    return Err(SolverError::Factorisation {
                        backend: BackendKind::DenseLu.name(),
                        reason: format!(
                            "its explicit inverse cannot solve this network to {:.0e} \
                             of its forces (the stiffness contrast makes the matrix too \
                             ill-conditioned); use --backend cholesky",
                            self.settings.floor_tolerance
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}

impl LinearBackend for DenseLu {
    fn name(&self) -> &'static str {
        BackendKind::DenseLu.name()
    }

    fn load(&mut self, network: &Network) -> Result<(), SolverError> {
        self.report = self.report.restarted();
        self.inverse = None;
        if network.is_spanning() {
            self.factorise(network)?;
        }
        Ok(())
    }

    /// Grounds detached nodes (`+e_d e_dᵀ`) first, then removes each deactivated spring
    /// (`−k_s w wᵀ`, `w = e_a − e_b`), as the Cholesky updates do: every intermediate
    /// matrix stays non-singular.
    fn remove(&mut self, network: &Network, removal: &Removal) -> Result<(), SolverError> {
        let modifications = removal.detached_nodes.len() + removal.deactivated_springs.len();
        let Some(inverse) = self.inverse.as_mut() else {
            return self.factorise(network);
        };
        if self.since_refresh + modifications > self.settings.refresh {
            return self.factorise(network);
        }
        let min_denominator = self.settings.min_denominator;
        let (ok, took) = timed(|| {
            let mut ok = true;
            for &d in &removal.detached_nodes {
                ok = ok && Self::sherman_morrison(inverse, 1.0, &[(d, 1.0)], min_denominator);
            }
            for &s in &removal.deactivated_springs {
                let (a, b) = self.pattern.spring_dofs(s);
                let w: Vec<(usize, f64)> = [(a, 1.0), (b, -1.0)]
                    .into_iter()
                    .filter_map(|(dof, sign)| dof.map(|d| (d, sign)))
                    .collect();
                ok = ok
                    && Self::sherman_morrison(inverse, -network.stiffness(s), &w, min_denominator);
            }
            ok
        });
        if !ok {
            return self.factorise(network);
        }
        self.since_refresh += modifications;
        self.report.updates += modifications;
        self.report.update_time += took;
        Ok(())
    }

    /// `x = A⁻¹ b`, refined by `x ← x + A⁻¹(b − A x)` (the residual from the network's
    /// current matrix) until a correction moves no force by more than the force
    /// tolerance; a correction that stops shrinking rebuilds the inverse, and a fresh
    /// inverse that cannot reach the floor tolerance refuses the system.
    fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        let (solved, took) = timed(|| self.refine_until_accurate(network, displacement));
        solved?;
        self.report.solves += 1;
        self.report.solve_time += took;
        Ok(())
    }

    fn report(&self) -> BackendReport {
        self.report.clone()
    }
}
