//! The preconditioned conjugate gradient iteration that the iterative backends (`cg`,
//! `cg-cholesky`, `multigrid`) share; each supplies its matrix product and its
//! preconditioner.

use thermofrac_model::SolverError;

/// How an iteration ended: its iterations, and the relative residuals `|b − Ax| / |b|`
/// it started and ended at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iterated {
    /// Iterations run.
    pub iterations: usize,
    /// The relative residual of the starting guess.
    pub initial: f64,
    /// The relative residual reached.
    pub residual: f64,
}

/// Preconditioned conjugate gradient for `A x = b` from the guess in `x`, until the
/// relative residual is at most `tolerance`, `max_iterations` have run, or the residual
/// is no longer finite (the caller judges which: `residual > tolerance` is a failure).
/// `multiply` writes `A v` and `precondition` writes `M⁻¹ r`; a guess already within
/// the tolerance is returned without preconditioning.
pub fn conjugate_gradient(
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
    mut multiply: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&[f64], &mut [f64]) -> Result<(), SolverError>,
) -> Result<Iterated, SolverError> {
    let n = b.len();
    let b_norm = dot(b, b).sqrt();
    let mut r = vec![0.0; n];
    multiply(x, &mut r);
    for (ri, bi) in r.iter_mut().zip(b) {
        *ri = bi - *ri;
    }
    let mut residual = dot(&r, &r).sqrt() / b_norm;
    let initial = residual;
    let mut iterations = 0;
    if residual <= tolerance {
        return Ok(Iterated {
            iterations,
            initial,
            residual,
        });
    }
    let mut z = vec![0.0; n];
    precondition(&r, &mut z)?;
    let mut p = z.clone();
    let mut q = vec![0.0; n];
    let mut rz = dot(&r, &z);
    while residual > tolerance && residual.is_finite() && iterations < max_iterations {
        multiply(&p, &mut q);
        let alpha = rz / dot(&p, &q);
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        }
        precondition(&r, &mut z)?;
        let rz_next = dot(&r, &z);
        let beta = rz_next / rz;
        rz = rz_next;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
        residual = dot(&r, &r).sqrt() / b_norm;
        iterations += 1;
    }
    Ok(Iterated {
        iterations,
        initial,
        residual,
    })
}

/// `a · b`.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
