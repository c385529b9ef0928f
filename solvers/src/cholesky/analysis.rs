//! The symbolic analysis of a stiffness pattern: the lower triangle faer factors, the
//! fill-reducing ordering (AMD, or for the updating backend nested dissection;
//! postordered for it, so every elimination subtree is a range of columns) and the
//! layouts it is factored in; and the errors faer's steps become.

use super::ordering::{FillOrdering, nested_dissection};
use crate::BackendKind;
use crate::updown::{ROOT, children, elimination_tree};
use faer::Side;
use faer::perm::Perm;
use faer::sparse::SymbolicSparseColMat;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use thermofrac_model::{SolverError, SparsityPattern};

/// How [`Factor::analyse`] orders and lays out the factor.
pub(super) enum Layout {
    /// faer picks simplicial or supernodal on the AMD ordering (`cholesky-refactor`).
    Auto,
    /// Simplicial, in `ordering` postordered (the updates and the search need it),
    /// computed through a supernodal analysis of the same ordering when
    /// `through_blocks`.
    Simplicial {
        through_blocks: bool,
        ordering: FillOrdering,
    },
}

/// The lower triangle of the pattern's symmetric matrix, and for each of its entries
/// the position of the full matrix's entry it copies.
pub(super) fn lower_triangle(
    pattern: &SparsityPattern,
) -> (SymbolicSparseColMat<usize>, Vec<usize>) {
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
    (lower, lower_source)
}

/// The symbolic factor `layout` asks for (and, for a simplicial factor computed
/// through blocks, the supernodal analysis of the same ordering).
pub(super) fn symbolic_analyses(
    lower: &SymbolicSparseColMat<usize>,
    name: &'static str,
    layout: Layout,
) -> Result<(SymbolicCholesky<usize>, Option<SymbolicCholesky<usize>>), SolverError> {
    let analyse = |ordering: SymmetricOrdering<'_, usize>, threshold| {
        factorize_symbolic_cholesky(
            lower.as_ref(),
            Side::Lower,
            ordering,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: threshold,
                ..Default::default()
            },
        )
        .map_err(|e| faer_error(name, e))
    };
    let (symbolic, supernodal) = match layout {
        Layout::Auto => (
            analyse(SymmetricOrdering::Amd, SupernodalThreshold::AUTO)?,
            None,
        ),
        Layout::Simplicial {
            through_blocks,
            ordering,
        } => {
            // The search needs every subtree of the elimination tree to be a range
            // of columns: the ordering, then postordered (the same fill).
            let dissected;
            let first = match ordering {
                FillOrdering::Amd => SymmetricOrdering::Amd,
                FillOrdering::NestedDissection => {
                    // The top bar is the last unknown (see `SparsityPattern::top_dof`).
                    dissected = nested_dissection(lower, lower.nrows() - 1);
                    SymmetricOrdering::Custom(dissected.as_ref())
                }
            };
            let ordered = analyse(first, SupernodalThreshold::FORCE_SIMPLICIAL)?;
            let postordered = postorder(&ordered)?;
            let symbolic = analyse(
                SymmetricOrdering::Custom(postordered.as_ref()),
                SupernodalThreshold::FORCE_SIMPLICIAL,
            )?;
            let supernodal = if through_blocks {
                let perm = symbolic
                    .perm()
                    .ok_or_else(|| faer_error(name, "expected a permutation"))?;
                Some(analyse(
                    SymmetricOrdering::Custom(perm),
                    SupernodalThreshold::FORCE_SUPERNODAL,
                )?)
            } else {
                None
            };
            (symbolic, supernodal)
        }
    };
    Ok((symbolic, supernodal))
}

/// The ordering of a simplicial analysis followed by a postorder of its elimination
/// tree (children in increasing order), so that every subtree is a range of columns.
pub(super) fn postorder(symbolic: &SymbolicCholesky<usize>) -> Result<Perm<usize>, SolverError> {
    let (SymbolicCholeskyRaw::Simplicial(simplicial), Some(perm)) =
        (symbolic.raw(), symbolic.perm())
    else {
        return Err(updating_error(
            "expected a simplicial analysis with a permutation",
        ));
    };
    let n = simplicial.nrows();
    let parent = elimination_tree(simplicial.col_ptr(), simplicial.row_idx());
    let (ptr, children) = children(&parent);
    // A depth-first walk from each root: (node, its next child to visit).
    let mut order = Vec::with_capacity(n);
    let mut stack = Vec::new();
    for root in (0..n).filter(|&j| parent[j] == ROOT) {
        stack.push((root, ptr[root]));
        while let Some((node, next)) = stack.pop() {
            if next == ptr[node + 1] {
                order.push(node);
            } else {
                stack.push((node, next + 1));
                let child = children[next as usize] as usize;
                stack.push((child, ptr[child]));
            }
        }
    }
    let ordered = perm.arrays().0;
    let forward: Box<[usize]> = order.iter().map(|&k| ordered[k]).collect();
    let mut inverse = vec![0; n].into_boxed_slice();
    for (k, &d) in forward.iter().enumerate() {
        inverse[d] = k;
    }
    Ok(Perm::new_checked(forward, inverse, n))
}

/// A faer error (or a broken expectation) as the [`SolverError`] of `backend`.
pub(super) fn faer_error(backend: &'static str, reason: impl std::fmt::Debug) -> SolverError {
    SolverError::Factorisation {
        backend,
        reason: format!("{reason:?}"),
    }
}

/// An error of the updating backend's own steps (only it takes them).
pub(super) fn updating_error(reason: impl std::fmt::Debug) -> SolverError {
    faer_error(BackendKind::Cholesky.name(), reason)
}
