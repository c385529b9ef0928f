//! The project's least squares: weighted linear least squares with parameter errors
//! ([`weighted_least_squares`], nalgebra's Cholesky on the normal equations), and
//! linear least squares under linear inequality constraints, `min ‖X β − y‖²` subject
//! to `G β ≥ h`, solved as a quadratic program with clarabel
//! ([`constrained_least_squares`]).
//!
//! Columns are scaled to unit size first (regressors of physical data can be 1e25).
//! clarabel's interior-point solution identifies the binding constraints; the fit is
//! then polished by solving the least-squares problem with exactly those constraints
//! as equalities, so a binding bound holds to rounding, not to the solver's tolerance.
//! Standard errors come from the residual variance and the curvature on the subspace
//! the binding constraints leave free (a parameter held at its bound has error 0).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::Serialize;
use thiserror::Error;

/// A weighted linear least-squares fit `y ≈ Σ_k β_k φ_k(x)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearFit {
    /// Fitted coefficients `β`.
    pub params: Vec<f64>,
    /// Their covariance: `(Xᵀ W X)⁻¹`, scaled by `χ²/dof` when that exceeds 1 (so
    /// scatter beyond the stated errors widens the parameter errors).
    pub covariance: Vec<Vec<f64>>,
    /// `Σ ((y − ŷ)/σ)²`.
    pub chi2: f64,
    /// Points minus parameters.
    pub dof: usize,
    /// Weighted coefficient of determination.
    pub r_squared: f64,
}

impl LinearFit {
    /// Standard error of parameter `k`.
    pub fn error(&self, k: usize) -> f64 {
        self.covariance[k][k].sqrt()
    }

    /// `χ²/dof` (NaN with no degrees of freedom).
    pub fn reduced_chi2(&self) -> f64 {
        self.chi2 / self.dof as f64
    }

    /// The fitted value at a design row.
    pub fn predict(&self, row: &[f64]) -> f64 {
        row.iter().zip(&self.params).map(|(a, b)| a * b).sum()
    }
}

/// Fits `y_i ≈ Σ_k β_k X_ik` with weights `1/σ_i²`. `None` when there are fewer points
/// than parameters, a σ is not positive and finite, or the design is singular.
pub fn weighted_least_squares(design: &[Vec<f64>], y: &[f64], sigma: &[f64]) -> Option<LinearFit> {
    let n = y.len();
    let p = design.first()?.len();
    if n < p || p == 0 || design.len() != n || sigma.len() != n {
        return None;
    }
    if sigma.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return None;
    }
    let mut normal = DMatrix::<f64>::zeros(p, p);
    let mut rhs = DVector::<f64>::zeros(p);
    for ((row, &yi), &si) in design.iter().zip(y).zip(sigma) {
        let w = 1.0 / (si * si);
        for a in 0..p {
            rhs[a] += w * row[a] * yi;
            for b in 0..p {
                normal[(a, b)] += w * row[a] * row[b];
            }
        }
    }
    // The normal matrix is symmetric positive definite unless the design is singular.
    let inverse = nalgebra::Cholesky::new(normal)?.inverse();
    if inverse.iter().any(|c| !c.is_finite()) {
        return None;
    }
    let params: Vec<f64> = (&inverse * rhs).iter().copied().collect();
    let weights: Vec<f64> = sigma.iter().map(|s| 1.0 / (s * s)).collect();
    let w_sum: f64 = weights.iter().sum();
    let y_mean = y.iter().zip(&weights).map(|(y, w)| y * w).sum::<f64>() / w_sum;
    let (mut chi2, mut total) = (0.0, 0.0);
    for ((row, &yi), &w) in design.iter().zip(y).zip(&weights) {
        let fitted: f64 = row.iter().zip(&params).map(|(a, b)| a * b).sum();
        chi2 += w * (yi - fitted).powi(2);
        total += w * (yi - y_mean).powi(2);
    }
    let dof = n - p;
    let scale = if dof > 0 {
        (chi2 / dof as f64).max(1.0)
    } else {
        1.0
    };
    let covariance = inverse
        .row_iter()
        .map(|row| row.iter().map(|c| c * scale).collect())
        .collect();
    Some(LinearFit {
        params,
        covariance,
        chi2,
        dof,
        r_squared: 1.0 - chi2 / total,
    })
}

/// A constraint `coefficients · β ≥ bound`.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// One coefficient per parameter.
    pub coefficients: Vec<f64>,
    /// Right-hand side.
    pub bound: f64,
}

impl Constraint {
    /// `β_j ≥ bound`.
    pub fn lower_bound(parameters: usize, j: usize, bound: f64) -> Self {
        let mut coefficients = vec![0.0; parameters];
        coefficients[j] = 1.0;
        Self {
            coefficients,
            bound,
        }
    }
}

/// A fit that could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LsqError {
    /// Fewer observations than free parameters plus one.
    #[error("{rows} data rows for {parameters} parameters: at least {} are needed", parameters + 1)]
    TooFewRows {
        /// Rows given.
        rows: usize,
        /// Parameters.
        parameters: usize,
    },
    /// The regressors do not determine the parameters.
    #[error("the data do not determine the parameters (the regressors are collinear)")]
    Singular,
    /// clarabel did not solve the program.
    #[error("the constrained fit did not converge (clarabel: {0})")]
    Solver(String),
}

/// A constrained least-squares fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedFit {
    /// `β`.
    pub estimate: Vec<f64>,
    /// Covariance of `β` (zero along directions fixed by binding constraints).
    pub covariance: DMatrix<f64>,
    /// `y − X β`, per row.
    pub residuals: Vec<f64>,
    /// Residual sum of squares.
    pub rss: f64,
    /// Indices of the constraints that bind.
    pub active: Vec<usize>,
}

impl ConstrainedFit {
    /// Standard error of `β_j`.
    pub fn stderr(&self, j: usize) -> f64 {
        self.covariance[(j, j)].max(0.0).sqrt()
    }

    /// Parameters not held by binding constraints.
    pub fn free_parameters(&self) -> usize {
        self.estimate.len() - self.active.len()
    }
}

/// Relative slack under which a constraint counts as binding.
const ACTIVE_SLACK: f64 = 1e-7;

/// `min ‖X β − y‖²` subject to `G β ≥ h`.
pub fn constrained_least_squares(
    x: &DMatrix<f64>,
    y: &[f64],
    constraints: &[Constraint],
) -> Result<ConstrainedFit, LsqError> {
    let (n, k) = x.shape();
    if n < k + 1 {
        return Err(LsqError::TooFewRows {
            rows: n,
            parameters: k,
        });
    }
    // Scale each column to unit largest magnitude: β = D⁻¹ β̃.
    let scale: Vec<f64> = (0..k)
        .map(|j| {
            let m = x.column(j).amax();
            if m > 0.0 { m } else { 1.0 }
        })
        .collect();
    let xs = DMatrix::from_fn(n, k, |i, j| x[(i, j)] / scale[j]);
    let ys = DVector::from_column_slice(y);
    let p = xs.transpose() * &xs;
    let q = -(xs.transpose() * &ys);
    let (g, h) = scaled_constraints(constraints, &scale);
    let start = if constraints.is_empty() {
        None
    } else {
        Some(solve_qp(&p, &q, &g, &h)?)
    };
    // Binding constraints at the QP solution, then the exact fit with those as
    // equalities (falling back to the QP solution if that is not optimal).
    let active: Vec<usize> = match &start {
        None => Vec::new(),
        Some(beta) => binding(&g, &h, beta),
    };
    let mut beta = match polish(&p, &q, &g, &h, &active) {
        Some(b) => b,
        None => start.ok_or(LsqError::Singular)?,
    };
    make_binding_exact(&mut beta, &g, &h, &active);
    let residual = &ys - &xs * &beta;
    let rss = residual.norm_squared();
    let covariance = covariance(&p, &g, &active, rss, n, &scale)?;
    Ok(ConstrainedFit {
        estimate: (0..k).map(|j| beta[j] / scale[j]).collect(),
        covariance,
        residuals: residual.iter().copied().collect(),
        rss,
        active,
    })
}

/// The constraints in the scaled parameters `β̃ = D β` (`scale`: the diagonal of `D`),
/// each row normalised so that slacks compare with `β̃`: `(G̃, h̃)`.
fn scaled_constraints(constraints: &[Constraint], scale: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let k = scale.len();
    let mut g = DMatrix::from_fn(constraints.len(), k, |i, j| {
        constraints[i].coefficients[j] / scale[j]
    });
    let mut h = DVector::from_iterator(constraints.len(), constraints.iter().map(|c| c.bound));
    for i in 0..constraints.len() {
        let norm = g.row(i).norm();
        if norm > 0.0 {
            g.row_mut(i).unscale_mut(norm);
            h[i] /= norm;
        }
    }
    (g, h)
}

/// The constraints `G β ≥ h` that bind at `beta`, to a relative slack of `ACTIVE_SLACK`.
fn binding(g: &DMatrix<f64>, h: &DVector<f64>, beta: &DVector<f64>) -> Vec<usize> {
    (0..g.nrows())
        .filter(|&i| {
            let row = g.row(i);
            let slack = row.dot(&beta.transpose()) - h[i];
            slack <= ACTIVE_SLACK * (1.0 + h[i].abs() + row.abs().dot(&beta.abs().transpose()))
        })
        .collect()
}

/// The covariance of `β` from the scaled problem (`p = X̃ᵀ X̃`, constraints `g` of which
/// `active` bind, residual sum of squares `rss` over `n` rows, column scales `scale`):
/// on the null space Z of the binding rows, `σ² Z (Zᵀ P Z)⁻¹ Zᵀ`, then unscaled.
fn covariance(
    p: &DMatrix<f64>,
    g: &DMatrix<f64>,
    active: &[usize],
    rss: f64,
    n: usize,
    scale: &[f64],
) -> Result<DMatrix<f64>, LsqError> {
    let k = scale.len();
    let z = null_space(g, active, k);
    let free = z.ncols();
    let sigma2 = if n > free {
        rss / (n - free) as f64
    } else {
        0.0
    };
    let reduced = z.transpose() * p * &z;
    let inverse = if free == 0 {
        DMatrix::zeros(0, 0)
    } else {
        reduced.try_inverse().ok_or(LsqError::Singular)?
    };
    let cov_scaled = &z * inverse * z.transpose() * sigma2;
    Ok(DMatrix::from_fn(k, k, |i, j| {
        cov_scaled[(i, j)] / (scale[i] * scale[j])
    }))
}

/// Makes each binding constraint hold exactly rather than to the rounding of the
/// KKT solve: constraint by constraint (simple bounds first), the free coordinate with
/// the largest coefficient is solved for and then held.
fn make_binding_exact(
    beta: &mut DVector<f64>,
    g: &DMatrix<f64>,
    h: &DVector<f64>,
    active: &[usize],
) {
    let k = beta.len();
    let mut order = active.to_vec();
    order.sort_by_key(|&i| (0..k).filter(|&j| g[(i, j)] != 0.0).count());
    let mut held = vec![false; k];
    for i in order {
        let Some(j) = (0..k)
            .filter(|&j| !held[j] && g[(i, j)] != 0.0)
            .max_by(|&a, &b| g[(i, a)].abs().total_cmp(&g[(i, b)].abs()))
        else {
            continue;
        };
        let rest: f64 = (0..k)
            .filter(|&l| l != j)
            .map(|l| g[(i, l)] * beta[l])
            .sum();
        beta[j] = (h[i] - rest) / g[(i, j)];
        held[j] = true;
    }
}

/// clarabel on `min ½βᵀPβ + qᵀβ` s.t. `Gβ ≥ h` (as `−Gβ + s = −h`, `s ≥ 0`).
fn solve_qp(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    g: &DMatrix<f64>,
    h: &DVector<f64>,
) -> Result<DVector<f64>, LsqError> {
    let k = p.nrows();
    let m = g.nrows();
    let triplets = |rows: usize, cols: usize, entry: &dyn Fn(usize, usize) -> Option<f64>| {
        let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..cols {
            for i in 0..rows {
                if let Some(v) = entry(i, j).filter(|v| *v != 0.0) {
                    ii.push(i);
                    jj.push(j);
                    vv.push(v);
                }
            }
        }
        CscMatrix::new_from_triplets(rows, cols, ii, jj, vv)
    };
    // clarabel takes the upper triangle of P.
    let pc = triplets(k, k, &|i, j| (i <= j).then(|| p[(i, j)]));
    let ac = triplets(m, k, &|i, j| Some(-g[(i, j)]));
    let b: Vec<f64> = h.iter().map(|v| -v).collect();
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(m)];
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        ..DefaultSettings::default()
    };
    let qv: Vec<f64> = q.iter().copied().collect();
    let mut solver = DefaultSolver::new(&pc, &qv, &ac, &b, &cones, settings)
        .map_err(|e| LsqError::Solver(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Ok(DVector::from_column_slice(&solver.solution.x))
        }
        other => Err(LsqError::Solver(format!("{other:?}"))),
    }
}

/// The least-squares solution with the `active` constraints as equalities, if it
/// satisfies every constraint and its multipliers are non-negative (so it is the
/// constrained optimum).
fn polish(
    p: &DMatrix<f64>,
    q: &DVector<f64>,
    g: &DMatrix<f64>,
    h: &DVector<f64>,
    active: &[usize],
) -> Option<DVector<f64>> {
    let k = p.nrows();
    let a = active.len();
    // KKT: [P −Gₐᵀ; Gₐ 0] [β; λ] = [−q; hₐ].
    let mut kkt = DMatrix::zeros(k + a, k + a);
    kkt.view_mut((0, 0), (k, k)).copy_from(p);
    let mut rhs = DVector::zeros(k + a);
    rhs.rows_mut(0, k).copy_from(&(-q));
    for (r, &i) in active.iter().enumerate() {
        for j in 0..k {
            kkt[(j, k + r)] = -g[(i, j)];
            kkt[(k + r, j)] = g[(i, j)];
        }
        rhs[k + r] = h[i];
    }
    let solution = kkt.lu().solve(&rhs)?;
    let beta = solution.rows(0, k).into_owned();
    let multipliers_ok = (0..a).all(|r| solution[k + r] >= -1e-9 * (1.0 + q.amax()));
    let feasible = (0..g.nrows()).all(|i| {
        let row = g.row(i);
        row.dot(&beta.transpose()) - h[i] >= -1e-9 * (1.0 + h[i].abs())
    });
    (multipliers_ok && feasible && beta.iter().all(|v| v.is_finite())).then_some(beta)
}

/// An orthonormal basis (columns) of `{β : Gₐ β = 0}`.
fn null_space(g: &DMatrix<f64>, active: &[usize], k: usize) -> DMatrix<f64> {
    if active.is_empty() {
        return DMatrix::identity(k, k);
    }
    let ga = DMatrix::from_fn(active.len(), k, |r, j| g[(active[r], j)]);
    let gram = ga.transpose() * &ga;
    let eigen = SymmetricEigen::new(gram);
    let largest = eigen.eigenvalues.amax().max(f64::MIN_POSITIVE);
    let columns: Vec<DVector<f64>> = (0..k)
        .filter(|&i| eigen.eigenvalues[i] <= 1e-12 * largest)
        .map(|i| eigen.eigenvectors.column(i).into_owned())
        .collect();
    if columns.is_empty() {
        DMatrix::zeros(k, 0)
    } else {
        DMatrix::from_columns(&columns)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_fit_recovers_an_exact_line_and_known_errors() {
        // y = 2 + 3x exactly: parameters exact, χ² = 0, errors from (XᵀWX)⁻¹.
        let xs = [0.0, 1.0, 2.0, 3.0];
        let design: Vec<Vec<f64>> = xs.iter().map(|&x| vec![1.0, x]).collect();
        let y: Vec<f64> = xs.iter().map(|x| 2.0 + 3.0 * x).collect();
        let fit = weighted_least_squares(&design, &y, &[0.5; 4]).unwrap();
        assert!((fit.params[0] - 2.0).abs() < 1e-12 && (fit.params[1] - 3.0).abs() < 1e-12);
        assert!(fit.chi2 < 1e-20 && fit.dof == 2);
        // Unweighted slope variance σ²/Σ(x−x̄)² = 0.25/5.
        assert!((fit.error(1) - (0.25f64 / 5.0).sqrt()).abs() < 1e-12);
        assert!(weighted_least_squares(&design[..1], &y[..1], &[1.0]).is_none());
    }

    fn line(xs: &[f64], a: f64, b: f64, noise: &[f64]) -> (DMatrix<f64>, Vec<f64>) {
        let x = DMatrix::from_fn(xs.len(), 2, |i, j| if j == 0 { 1.0 } else { xs[i] });
        let y = xs.iter().zip(noise).map(|(x, e)| a + b * x + e).collect();
        (x, y)
    }

    const NOISE: [f64; 6] = [0.01, -0.02, 0.015, 0.0, -0.01, 0.005];

    #[test]
    fn an_inactive_constraint_gives_ordinary_least_squares() {
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let (x, y) = line(&xs, 1.0, 2.0, &NOISE);
        let free = constrained_least_squares(&x, &y, &[]).unwrap();
        let bounded =
            constrained_least_squares(&x, &y, &[Constraint::lower_bound(2, 1, 0.0)]).unwrap();
        assert!(bounded.active.is_empty());
        for j in 0..2 {
            assert!((free.estimate[j] - bounded.estimate[j]).abs() < 1e-10);
            assert!((free.stderr(j) - bounded.stderr(j)).abs() < 1e-10);
        }
        // OLS slope error: σ / √Σ(x − x̄)², σ² = RSS/(n − 2).
        let sxx: f64 = xs.iter().map(|x| (x - 2.5f64).powi(2)).sum();
        let sigma = (free.rss / 4.0).sqrt();
        assert!((free.stderr(1) - sigma / sxx.sqrt()).abs() < 1e-12);
        assert!((free.estimate[1] - 2.0).abs() < 3.0 * free.stderr(1));
    }

    #[test]
    fn a_binding_bound_holds_exactly() {
        // A falling line fitted with slope ≥ 0: slope exactly 0, intercept the mean.
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let (x, y) = line(&xs, 3.0, -0.5, &NOISE);
        let fit = constrained_least_squares(&x, &y, &[Constraint::lower_bound(2, 1, 0.0)]).unwrap();
        assert_eq!(fit.active, vec![0]);
        assert_eq!(fit.estimate[1], 0.0);
        let mean = y.iter().sum::<f64>() / 6.0;
        assert!((fit.estimate[0] - mean).abs() < 1e-12);
        assert_eq!(fit.stderr(1), 0.0);
        // With one free parameter, σ² = RSS/(n − 1) and the mean's error σ/√n.
        assert!((fit.stderr(0) - (fit.rss / 5.0 / 6.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn huge_regressors_are_scaled() {
        let xs: Vec<f64> = (0..6).map(|i| 1e25 * (1.0 + i as f64)).collect();
        let (x, y) = line(&xs, 2.0, 3e-25, &NOISE);
        let fit = constrained_least_squares(&x, &y, &[Constraint::lower_bound(2, 1, 0.0)]).unwrap();
        assert!(
            (fit.estimate[1] / 3e-25 - 1.0).abs() < 0.01,
            "{:?}",
            fit.estimate
        );
    }

    #[test]
    fn too_few_rows_are_refused() {
        let (x, y) = line(&[1.0, 2.0], 0.0, 1.0, &[0.0, 0.0]);
        assert_eq!(
            constrained_least_squares(&x, &y, &[]),
            Err(LsqError::TooFewRows {
                rows: 2,
                parameters: 2
            })
        );
    }
}
