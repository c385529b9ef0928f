//! The smoothed-aggregation hierarchy and its symmetric V-cycle.
//!
//! Each level's unknowns are grouped into aggregates by the strength of their
//! connections; the tentative prolongator is the aggregates' normalised indicator
//! vectors (the constant, the Laplacian's near null space, is represented exactly),
//! smoothed by one damped Jacobi step; the coarse operator is the Galerkin product
//! `Pᵀ A P`. Below a few unknowns the last level is factorised densely (Cholesky).
//! The V-cycle pre-smooths with a forward Gauss–Seidel sweep and post-smooths with a
//! backward one, so it is a symmetric positive definite operator whatever the coarse
//! levels approximate: `M = S̄ + (I − SᵀA) P B Pᵀ (I − A S)` with `S̄` the symmetrised
//! Gauss–Seidel sweep (positive definite) and `B` the coarse cycle (positive definite).

use nalgebra::{DMatrix, DVector, Dyn, linalg::Cholesky};

/// No aggregate (an unknown left out of the coarse space).
const NONE: u32 = u32::MAX;

/// A sparse matrix in compressed rows.
#[derive(Debug, Clone)]
pub(crate) struct Csr {
    cols: usize,
    ptr: Vec<usize>,
    idx: Vec<u32>,
    val: Vec<f64>,
}

impl Csr {
    /// A matrix from its compressed rows (column indices below `cols`).
    pub(crate) fn new(cols: usize, ptr: Vec<usize>, idx: Vec<u32>, val: Vec<f64>) -> Self {
        debug_assert_eq!(idx.len(), val.len());
        debug_assert_eq!(*ptr.last().unwrap_or(&0), idx.len());
        Self {
            cols,
            ptr,
            idx,
            val,
        }
    }

    /// Rows.
    pub(crate) fn rows(&self) -> usize {
        self.ptr.len() - 1
    }

    /// Stored entries.
    pub(crate) fn nonzeros(&self) -> usize {
        self.idx.len()
    }

    /// The values, in storage order (to refill a matrix of a fixed pattern).
    pub(crate) fn values_mut(&mut self) -> &mut [f64] {
        &mut self.val
    }

    fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let range = self.ptr[i]..self.ptr[i + 1];
        (&self.idx[range.clone()], &self.val[range])
    }

    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (idx, val) = self.row(i);
        idx.iter().zip(val).map(|(&j, a)| a * x[j as usize]).sum()
    }

    /// `y = A x`.
    pub(crate) fn multiply(&self, x: &[f64], y: &mut [f64]) {
        for (i, y) in y.iter_mut().enumerate() {
            *y = self.row_dot(i, x);
        }
    }

    /// The diagonal entries (0 where none is stored).
    fn diagonal(&self) -> Vec<f64> {
        (0..self.rows())
            .map(|i| {
                let (idx, val) = self.row(i);
                idx.iter()
                    .zip(val)
                    .filter(|&(&j, _)| j as usize == i)
                    .map(|(_, &a)| a)
                    .sum()
            })
            .collect()
    }

    /// `Aᵀ`.
    fn transpose(&self) -> Csr {
        let mut count = vec![0usize; self.cols + 1];
        for &j in &self.idx {
            count[j as usize + 1] += 1;
        }
        for j in 0..self.cols {
            count[j + 1] += count[j];
        }
        let ptr = count.clone();
        let mut next = count;
        let mut idx = vec![0u32; self.nonzeros()];
        let mut val = vec![0.0; self.nonzeros()];
        for i in 0..self.rows() {
            let (cols, values) = self.row(i);
            for (&j, &a) in cols.iter().zip(values) {
                let slot = &mut next[j as usize];
                idx[*slot] = i as u32;
                val[*slot] = a;
                *slot += 1;
            }
        }
        Csr::new(self.rows(), ptr, idx, val)
    }

    /// `A B` (Gustavson's row-by-row product), exact zeros of `A` skipped.
    fn product(&self, other: &Csr) -> Csr {
        let mut accumulator = vec![0.0; other.cols];
        let mut marker = vec![usize::MAX; other.cols];
        let mut touched = Vec::new();
        let mut ptr = Vec::with_capacity(self.rows() + 1);
        let (mut idx, mut val) = (Vec::new(), Vec::new());
        ptr.push(0);
        for i in 0..self.rows() {
            let (cols, values) = self.row(i);
            for (&k, &a) in cols.iter().zip(values) {
                if a == 0.0 {
                    continue;
                }
                let (other_cols, other_values) = other.row(k as usize);
                for (&j, &b) in other_cols.iter().zip(other_values) {
                    let j = j as usize;
                    if marker[j] != i {
                        marker[j] = i;
                        accumulator[j] = 0.0;
                        touched.push(j);
                    }
                    accumulator[j] += a * b;
                }
            }
            touched.sort_unstable();
            for &j in &touched {
                idx.push(j as u32);
                val.push(accumulator[j]);
            }
            touched.clear();
            ptr.push(idx.len());
        }
        Csr::new(other.cols, ptr, idx, val)
    }
}

/// A level's matrix and the reciprocals of its diagonal (for the smoother).
#[derive(Debug, Clone)]
pub(crate) struct Operator {
    matrix: Csr,
    inverse_diagonal: Vec<f64>,
}

impl Operator {
    /// `matrix` (square, symmetric, with a positive diagonal) as a level's operator.
    pub(crate) fn new(matrix: Csr) -> Self {
        let mut operator = Self {
            inverse_diagonal: Vec::new(),
            matrix,
        };
        operator.refresh();
        operator
    }

    /// The matrix.
    pub(crate) fn matrix(&self) -> &Csr {
        &self.matrix
    }

    /// The matrix, to refill its values; call [`refresh`](Self::refresh) after.
    pub(crate) fn matrix_mut(&mut self) -> &mut Csr {
        &mut self.matrix
    }

    /// Recomputes the smoother's diagonal from the matrix's values.
    pub(crate) fn refresh(&mut self) {
        self.inverse_diagonal = self.matrix.diagonal().iter().map(|d| 1.0 / d).collect();
    }

    /// One Gauss–Seidel sweep on `A x = b`, forward or backward.
    fn sweep(&self, b: &[f64], x: &mut [f64], forward: bool) {
        let mut relax = |i: usize| {
            let update = (b[i] - self.matrix.row_dot(i, x)) * self.inverse_diagonal[i];
            x[i] += update;
        };
        if forward {
            (0..b.len()).for_each(&mut relax);
        } else {
            (0..b.len()).rev().for_each(&mut relax);
        }
    }
}

/// The step from one level to the next coarser one.
struct Transfer {
    /// The prolongator `P` (fine × coarse).
    prolongator: Csr,
    /// `Pᵀ`.
    restrictor: Csr,
    /// The coarser level's operator; `None` when it is the dense coarsest level.
    coarse: Option<Operator>,
    /// Work vectors: the fine residual, the coarse right-hand side and correction.
    residual: Vec<f64>,
    rhs: Vec<f64>,
    correction: Vec<f64>,
}

/// The coarsest level: a dense Cholesky factor.
struct Dense {
    factor: Cholesky<f64, Dyn>,
    work: DVector<f64>,
}

impl Dense {
    fn new(matrix: &Csr) -> Option<Self> {
        let n = matrix.rows();
        let mut dense = DMatrix::zeros(n, n);
        for i in 0..n {
            let (cols, values) = matrix.row(i);
            for (&j, &a) in cols.iter().zip(values) {
                dense[(i, j as usize)] += a;
            }
        }
        // Symmetric up to the Galerkin product's rounding: take the mean.
        let dense = (&dense + dense.transpose()) * 0.5;
        Some(Self {
            factor: Cholesky::new(dense)?,
            work: DVector::zeros(n),
        })
    }

    fn solve(&mut self, b: &[f64], x: &mut [f64]) {
        self.work.as_mut_slice().copy_from_slice(b);
        self.factor.solve_mut(&mut self.work);
        x.copy_from_slice(self.work.as_slice());
    }
}

/// A multigrid hierarchy below a fine operator whose inactive unknowns (an identity
/// block, uncoupled from the rest) are left out of every coarse level.
pub(crate) struct Hierarchy {
    transfers: Vec<Transfer>,
    coarsest: Dense,
    /// Work vector of the coarsest level when it is the fine level itself.
    fine_rhs: Vec<f64>,
}

/// Strength threshold of the finest level; halved at each coarser one.
const STRENGTH: f64 = 0.08;

/// The most levels a hierarchy has.
const MAX_LEVELS: usize = 25;

impl Hierarchy {
    /// The hierarchy below `fine`, whose unknowns with `active[i] == false` form an
    /// identity block; levels are added until one has at most `coarse_size` unknowns
    /// (or coarsening stalls), which is factorised densely. `None` when a level is not
    /// positive definite.
    pub(crate) fn build(fine: &Operator, active: &[bool], coarse_size: usize) -> Option<Self> {
        let mut transfers: Vec<Transfer> = Vec::new();
        let mut theta = STRENGTH;
        loop {
            let (level, mask) = match transfers.last() {
                Some(t) => (t.coarse.as_ref().expect("set below"), None),
                None => (fine, Some(active)),
            };
            if level.matrix.rows() <= coarse_size || transfers.len() + 1 == MAX_LEVELS {
                break;
            }
            let Some(prolongator) = coarsen(level, mask, theta) else {
                break;
            };
            let restrictor = prolongator.transpose();
            let coarse = restrictor.product(&level.matrix.product(&prolongator));
            transfers.push(Transfer {
                residual: vec![0.0; level.matrix.rows()],
                rhs: vec![0.0; coarse.rows()],
                correction: vec![0.0; coarse.rows()],
                prolongator,
                restrictor,
                coarse: Some(Operator::new(coarse)),
            });
            theta *= 0.5;
        }
        let coarsest = match transfers.last_mut() {
            Some(t) => Dense::new(&t.coarse.take().expect("set above").matrix)?,
            None => Dense::new(&fine.matrix)?,
        };
        Some(Self {
            transfers,
            coarsest,
            fine_rhs: vec![0.0; fine.matrix.rows()],
        })
    }

    /// Unknowns of each level, finest first.
    pub(crate) fn level_sizes(&self) -> Vec<usize> {
        let mut sizes: Vec<usize> = self.transfers.iter().map(|t| t.residual.len()).collect();
        sizes.push(self.coarsest.work.len());
        sizes
    }

    /// Stored entries of the coarse levels (prolongators, restrictors, operators, the
    /// dense factor).
    pub(crate) fn nonzeros(&self) -> usize {
        let n = self.coarsest.work.len();
        self.transfers
            .iter()
            .map(|t| {
                t.prolongator.nonzeros()
                    + t.restrictor.nonzeros()
                    + t.coarse.as_ref().map_or(0, |c| c.matrix.nonzeros())
            })
            .sum::<usize>()
            + n * (n + 1) / 2
    }

    /// `z = M r`: one V-cycle on `fine` (the current fine operator, whose inactive
    /// unknowns are those of `active`: `z = r` there, and nothing crosses between them
    /// and the rest).
    pub(crate) fn apply(&mut self, fine: &Operator, active: &[bool], r: &[f64], z: &mut [f64]) {
        if self.transfers.is_empty() {
            for ((b, &r), &a) in self.fine_rhs.iter_mut().zip(r).zip(active) {
                *b = if a { r } else { 0.0 };
            }
            self.coarsest.solve(&self.fine_rhs, z);
            for ((z, &r), &a) in z.iter_mut().zip(r).zip(active) {
                if !a {
                    *z = r;
                }
            }
            return;
        }
        cycle(
            fine,
            Some(active),
            &mut self.transfers,
            &mut self.coarsest,
            r,
            z,
        );
    }
}

/// One V-cycle from zero on the level of `operator` (`mask`: its active unknowns).
fn cycle(
    operator: &Operator,
    mask: Option<&[bool]>,
    transfers: &mut [Transfer],
    coarsest: &mut Dense,
    b: &[f64],
    x: &mut [f64],
) {
    let Some((transfer, below)) = transfers.split_first_mut() else {
        coarsest.solve(b, x);
        return;
    };
    x.fill(0.0);
    operator.sweep(b, x, true);
    let Transfer {
        prolongator,
        restrictor,
        coarse,
        residual,
        rhs,
        correction,
    } = transfer;
    operator.matrix.multiply(x, residual);
    for (i, (res, &b)) in residual.iter_mut().zip(b).enumerate() {
        *res = if mask.is_none_or(|m| m[i]) {
            b - *res
        } else {
            0.0
        };
    }
    restrictor.multiply(residual, rhs);
    match coarse {
        Some(coarse) => cycle(coarse, None, below, coarsest, rhs, correction),
        None => coarsest.solve(rhs, correction),
    }
    for (i, x) in x.iter_mut().enumerate() {
        if mask.is_none_or(|m| m[i]) {
            *x += prolongator.row_dot(i, correction);
        }
    }
    operator.sweep(b, x, false);
}

/// The smoothed prolongator of a level, or `None` when its unknowns do not coarsen
/// (fewer than a tenth would go).
fn coarsen(level: &Operator, mask: Option<&[bool]>, theta: f64) -> Option<Csr> {
    let a = &level.matrix;
    let active = |i: usize| mask.is_none_or(|m| m[i]);
    let unknowns = (0..a.rows()).filter(|&i| active(i)).count();
    let (aggregate, count) = [theta, 0.0]
        .into_iter()
        .map(|theta| aggregates(level, &active, theta))
        .find(|&(_, count)| count * 10 < unknowns * 9)?;
    // The tentative prolongator's weights: 1/√|aggregate|.
    let mut sizes = vec![0usize; count];
    for &g in aggregate.iter().filter(|&&g| g != NONE) {
        sizes[g as usize] += 1;
    }
    let weight = |i: usize| match aggregate[i] {
        NONE => 0.0,
        g => 1.0 / (sizes[g as usize] as f64).sqrt(),
    };
    // One damped Jacobi step, ω = (4/3)/ρ with ρ ≥ ρ(D⁻¹A) Gershgorin's bound.
    let rho = (0..a.rows())
        .filter(|&i| active(i))
        .map(|i| a.row(i).1.iter().map(|v| v.abs()).sum::<f64>() * level.inverse_diagonal[i])
        .fold(0.0, f64::max);
    let omega = 4.0 / 3.0 / rho;
    let mut accumulator = vec![0.0; count];
    let mut marker = vec![usize::MAX; count];
    let mut touched = Vec::new();
    let mut ptr = Vec::with_capacity(a.rows() + 1);
    let (mut idx, mut val) = (Vec::new(), Vec::new());
    ptr.push(0);
    for i in 0..a.rows() {
        if active(i) {
            let mut add = |g: u32, v: f64| {
                let g = g as usize;
                if marker[g] != i {
                    marker[g] = i;
                    accumulator[g] = 0.0;
                    touched.push(g);
                }
                accumulator[g] += v;
            };
            if aggregate[i] != NONE {
                add(aggregate[i], weight(i));
            }
            let scale = omega * level.inverse_diagonal[i];
            let (cols, values) = a.row(i);
            for (&j, &v) in cols.iter().zip(values) {
                let j = j as usize;
                if v != 0.0 && aggregate[j] != NONE {
                    add(aggregate[j], -scale * v * weight(j));
                }
            }
            touched.sort_unstable();
            for &g in &touched {
                idx.push(g as u32);
                val.push(accumulator[g]);
            }
            touched.clear();
        }
        ptr.push(idx.len());
    }
    Some(Csr::new(count, ptr, idx, val))
}

/// Greedy aggregation of the active unknowns by strong connections
/// (`|a_ij| ≥ θ √(a_ii a_jj)`): first every unknown whose strong neighbours are all
/// free takes them as its aggregate; then each unknown left joins the first-pass
/// aggregate it is most strongly connected to; the rest form aggregates with their free
/// strong neighbours (or alone). Returns each unknown's aggregate and their count.
fn aggregates(level: &Operator, active: &impl Fn(usize) -> bool, theta: f64) -> (Vec<u32>, usize) {
    let a = &level.matrix;
    let n = a.rows();
    let diagonal: Vec<f64> = level.inverse_diagonal.iter().map(|d| 1.0 / d).collect();
    let diagonal = &diagonal;
    let strong = |i: usize| {
        let (cols, values) = a.row(i);
        cols.iter().zip(values).filter_map(move |(&j, &v)| {
            let j = j as usize;
            let strength = v.abs();
            (j != i && v != 0.0 && strength >= theta * (diagonal[i] * diagonal[j]).sqrt())
                .then_some((j, strength))
        })
    };
    let mut aggregate = vec![NONE; n];
    let mut count = 0u32;
    for i in (0..n).filter(|&i| active(i)) {
        if aggregate[i] == NONE && strong(i).all(|(j, _)| aggregate[j] == NONE) {
            aggregate[i] = count;
            for (j, _) in strong(i) {
                aggregate[j] = count;
            }
            count += 1;
        }
    }
    let first = aggregate.clone();
    for i in (0..n).filter(|&i| active(i) && first[i] == NONE) {
        let best = strong(i).filter(|&(j, _)| first[j] != NONE).fold(
            None,
            |best: Option<(usize, f64)>, (j, s)| match best {
                Some((_, t)) if t >= s => best,
                _ => Some((j, s)),
            },
        );
        if let Some((j, _)) = best {
            aggregate[i] = first[j];
        }
    }
    for i in (0..n).filter(|&i| active(i)) {
        if aggregate[i] == NONE {
            aggregate[i] = count;
            for (j, _) in strong(i) {
                if aggregate[j] == NONE {
                    aggregate[j] = count;
                }
            }
            count += 1;
        }
    }
    (aggregate, count as usize)
}
