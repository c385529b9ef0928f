//! The numeric factor on one symbolic analysis, shared by both Cholesky backends: its
//! assembly, factorisation (simplicial, or through a supernodal one), the copy of a
//! factor loaded before, and the triangular solves.

use super::analysis::*;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, SymbolicCholeskyRaw};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;
use thermofrac_model::{BackendReport, Network, SolverError, SparsityPattern, timed};

/// The layers below the backends: the symbolic analysis of one pattern (an AMD
/// ordering computed once) and the numeric factor on it, with its assembly buffers,
/// the factor of the network loaded last, the scratch and the report. Runs
/// sequentially (`Par::Seq`): threads go to samples, not to one factorisation.
pub(super) struct Factor {
    /// The backend named in reports and errors.
    pub(super) name: &'static str,
    pub(super) pattern: Arc<SparsityPattern>,
    pub(super) lower: SymbolicSparseColMat<usize>,
    /// For each lower-triangle entry, its slot in the full pattern's values.
    pub(super) lower_source: Vec<usize>,
    pub(super) full_values: Vec<f64>,
    pub(super) lower_values: Vec<f64>,
    pub(super) symbolic: SymbolicCholesky<usize>,
    /// The same ordering's supernodal analysis, when the simplicial factor is computed
    /// through it ([`CholeskySettings::supernodal_factor_from`]).
    pub(super) supernodal: Option<SymbolicCholesky<usize>>,
    /// The numeric factor, in the layout of `symbolic`.
    pub(super) values: Vec<f64>,
    pub(super) ready: bool,
    /// The factor of the network last loaded, kept once the same network is loaded
    /// again (a fixed-pattern ensemble starts every sample from one network).
    pub(super) loaded: LoadedFactor,
    pub(super) workspace: MemBuffer,
    pub(super) report: BackendReport,
}

/// The active springs and stiffnesses of the network last loaded and, after it was
/// loaded twice, its factor: the matrix depends only on which springs are active and
/// on their stiffnesses, so an equal mask and equal stiffnesses mean an equal factor
/// (copied bit for bit instead of recomputed).
#[derive(Default)]
pub(super) struct LoadedFactor {
    pub(super) active_springs: Vec<bool>,
    /// `None`: every `k_s = 1`.
    pub(super) stiffnesses: Option<Vec<f64>>,
    pub(super) factor: Option<Vec<f64>>,
}

impl LoadedFactor {
    /// Whether `network` has the matrix of the network last loaded.
    pub(super) fn holds(&self, network: &Network) -> bool {
        self.active_springs == network.active_mask()
            && self.stiffnesses.as_deref() == network.stiffnesses().map(|k| k.values())
    }
}

impl Factor {
    /// The analysis of `pattern` in `layout`, for the backend `name`, timed.
    pub(super) fn analyse(
        pattern: Arc<SparsityPattern>,
        name: &'static str,
        layout: Layout,
    ) -> Result<Self, SolverError> {
        let (factor, took) = timed(|| Self::analysed(pattern, name, layout));
        let mut factor = factor?;
        factor.report.factor_time = took;
        Ok(factor)
    }

    /// The analysis of [`Self::analyse`].
    pub(super) fn analysed(
        pattern: Arc<SparsityPattern>,
        name: &'static str,
        layout: Layout,
    ) -> Result<Self, SolverError> {
        let n = pattern.dofs();
        let (lower, lower_source) = lower_triangle(&pattern);
        let (symbolic, supernodal) = symbolic_analyses(&lower, name, layout)?;
        let mut scratch = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        if let Some(supernodal) = &supernodal {
            scratch = scratch
                .or(supernodal.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
        }
        let workspace = MemBuffer::try_new(scratch).map_err(|e| faer_error(name, e))?;
        let values = vec![0.0; symbolic.len_val()];
        let report = BackendReport {
            name,
            unknowns: n,
            nonzeros: symbolic.len_val(),
            ..Default::default()
        };
        Ok(Self {
            name,
            full_values: vec![0.0; pattern.nonzeros()],
            lower_values: vec![0.0; lower_source.len()],
            pattern,
            lower,
            lower_source,
            symbolic,
            supernodal,
            values,
            ready: false,
            loaded: LoadedFactor::default(),
            workspace,
            report,
        })
    }

    /// Factors the network's matrix afresh.
    pub(super) fn factorise(&mut self, network: &Network) -> Result<(), SolverError> {
        let (factored, took) = timed(|| {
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
            self.ready = false;
            let name = self.name;
            let numeric = |symbolic: &SymbolicCholesky<usize>,
                           values: &mut [f64],
                           workspace: &mut MemBuffer| {
                symbolic
                    .factorize_numeric_llt(
                        values,
                        a,
                        Side::Lower,
                        LltRegularization::default(),
                        Par::Seq,
                        MemStack::new(workspace),
                        Default::default(),
                    )
                    .map(|_| ())
                    .map_err(|e| faer_error(name, e))
            };
            match &self.supernodal {
                Some(supernodal) => {
                    let mut blocks = vec![0.0; supernodal.len_val()];
                    numeric(supernodal, &mut blocks, &mut self.workspace)?;
                    copy_into_simplicial(supernodal, &self.symbolic, &blocks, &mut self.values)?;
                }
                None => numeric(&self.symbolic, &mut self.values, &mut self.workspace)?,
            }
            Ok::<(), SolverError>(())
        });
        self.report.factor_time += took;
        factored?;
        self.ready = true;
        self.report.factorisations += 1;
        Ok(())
    }

    /// Takes a new network for a backend's `load`: restarts the report and, when the
    /// network spans, factors it (see [`Self::factorise_loaded`]); whether it did.
    pub(super) fn load(&mut self, network: &Network) -> Result<bool, SolverError> {
        self.report = self.report.restarted();
        self.ready = false;
        if !network.is_spanning() {
            return Ok(false);
        }
        self.factorise_loaded(network)?;
        Ok(true)
    }

    /// Factors a network about to be loaded, or copies its factor when it is the
    /// network loaded last time.
    pub(super) fn factorise_loaded(&mut self, network: &Network) -> Result<(), SolverError> {
        if !self.loaded.holds(network) {
            self.loaded.active_springs = network.active_mask().to_vec();
            self.loaded.stiffnesses = network.stiffnesses().map(|k| k.values().to_vec());
            self.loaded.factor = None;
            return self.factorise(network);
        }
        match &self.loaded.factor {
            Some(factor) => {
                let ((), took) = timed(|| self.values.copy_from_slice(factor));
                self.ready = true;
                self.report.factorisations += 1;
                self.report.factor_time += took;
            }
            None => {
                self.factorise(network)?;
                self.loaded.factor = Some(self.values.clone());
            }
        }
        Ok(())
    }

    /// Overwrites `rhs` with `K⁻¹ rhs`: one forward and one backward triangular solve.
    pub(super) fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        if !self.ready {
            return Err(faer_error(
                self.name,
                "no factor: the network was not loaded",
            ));
        }
        let n = rhs.len();
        let rhs = MatMut::from_column_major_slice_mut(rhs, n, 1);
        let ((), took) = timed(|| {
            LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
                Conj::No,
                rhs,
                Par::Seq,
                MemStack::new(&mut self.workspace),
            )
        });
        self.report.solves += 1;
        self.report.solve_time += took;
        Ok(())
    }

    /// The unit-load solution, solved in full into `displacement`.
    pub(super) fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        self.pattern
            .write_unit_load(network.lattice(), displacement);
        self.solve_in_place(displacement)
    }
}

/// Copies a supernodal factor's values into the simplicial layout of the same
/// ordering. The supernodal pattern contains the simplicial one (relaxed supernodes
/// add explicit zeros); column `j` of supernode `s` is column `j − begin` of its dense
/// block, whose rows are the supernode's own columns, then its pattern.
pub(super) fn copy_into_simplicial(
    supernodal: &SymbolicCholesky<usize>,
    simplicial: &SymbolicCholesky<usize>,
    blocks: &[f64],
    values: &mut [f64],
) -> Result<(), SolverError> {
    let (SymbolicCholeskyRaw::Supernodal(sn), SymbolicCholeskyRaw::Simplicial(simple)) =
        (supernodal.raw(), simplicial.raw())
    else {
        return Err(updating_error(
            "expected a supernodal and a simplicial analysis",
        ));
    };
    let (col_ptr, row_idx) = (simple.col_ptr(), simple.row_idx());
    // Block row of each pattern row of the current supernode (`usize::MAX` elsewhere,
    // so that an entry missing from the supernodal pattern is an error, not a wrong value).
    let mut block_row = vec![usize::MAX; sn.nrows()];
    for s in 0..sn.n_supernodes() {
        let (begin, end) = (sn.supernode_begin()[s], sn.supernode_end()[s]);
        let width = end - begin;
        let pattern = sn.supernode(s).pattern();
        for (k, &i) in pattern.iter().enumerate() {
            block_row[i] = width + k;
        }
        let height = width + pattern.len();
        let block = &blocks[sn.col_ptr_for_val()[s]..sn.col_ptr_for_val()[s + 1]];
        for (j, column) in (begin..end).zip(block.chunks_exact(height)) {
            for p in col_ptr[j]..col_ptr[j + 1] {
                let i = row_idx[p];
                let r = if i < end { i - begin } else { block_row[i] };
                values[p] = *column
                    .get(r)
                    .ok_or_else(|| updating_error("the supernodal pattern misses an entry"))?;
            }
        }
        for &i in pattern {
            block_row[i] = usize::MAX;
        }
    }
    Ok(())
}
