//! faer sparse Cholesky backends, layered: one symbolic analysis per lattice and the
//! numeric factor on it ([`Factor`], shared); after removals either rank-1 updates of
//! the factor ([`SparseCholesky`], `cholesky`, with the search for quasi-static breaks)
//! or a numeric refactorisation on the fixed pattern ([`RefactoringCholesky`],
//! `cholesky-refactor`, the baseline).

use crate::BackendKind;
use crate::search::Search;
use crate::setting_rules::{SettingsError, positive};
use crate::updown::{
    RANK_BLOCK, ROOT, SimplicialFactor, Workspace, children, elimination_tree, rank_many, rank_one,
    solve_transposed, supernode_ends,
};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::Perm;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;
use thermofrac_model::{
    BackendReport, LinearBackend, MostLoadedSearch, Network, Removal, SolverError, SparsityPattern,
    SpringId, timed,
};

/// The tunables of the updating backend (`cholesky`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CholeskySettings {
    /// Refactor from scratch after this many rank-1 modifications (default 4000),
    /// bounding the rounding they accumulate (measured: after 3000 removals at L = 64
    /// the updated solution is within 1e-12 of a fresh one, see the solvers' tests).
    /// At least 1.
    pub refresh_after_updates: usize,
    /// After a change, the new solution is the previous one plus a correction whose
    /// right-hand side is sparse (the dofs the change touched); a full solve is made
    /// after this many corrections in a row (default 64), bounding the rounding they
    /// accumulate. At least 1.
    pub full_solve_every: usize,
    /// From this many unknowns (default 8192) the updating backend computes its
    /// simplicial factor with faer's supernodal factorisation (dense blocks) and copies
    /// it into the simplicial layout its updates need. Measured on one core: the same
    /// time as the simplicial factorisation at L = 64 (4097 unknowns), 2.2× faster at
    /// 128, 4× at 256, 5.5× at 512.
    pub supernodal_factor_from: usize,
    /// From this many unknowns (default 1024) the updating backend finds quasi-static
    /// breaks with its own search (the `search` module) instead of a full solve and a
    /// scan. Measured on one core (whole `F_c` runs, Φ = 0.1): 1.4× slower at L = 16
    /// (257 unknowns), equal at L = 32 (1025), faster from 64 up (1.3× at 64–128,
    /// 1.5–2.6× at 256, 2.6× at 512 in the bench report).
    pub search_from: usize,
}

impl CholeskySettings {
    /// Today's values (see the fields).
    pub const DEFAULT: Self = Self {
        refresh_after_updates: 4000,
        full_solve_every: 64,
        supernodal_factor_from: 8192,
        search_from: 1024,
    };

    /// Refuses a zero refresh or full-solve count (the two sizes take any value:
    /// 0 means always, `usize::MAX` never).
    pub fn validate(&self) -> Result<(), SettingsError> {
        let backend = BackendKind::Cholesky;
        positive(backend, "refresh_after_updates", self.refresh_after_updates)?;
        positive(backend, "full_solve_every", self.full_solve_every)
    }
}

impl Default for CholeskySettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What a numeric factorisation costs, in rank-1 work (one factor entry that one change
/// streams: at 32³ on one core, 1.5 ns alone, 0.8 ns in a block of [`RANK_BLOCK`]), per
/// unit of `Σ_j c_j²` (`c_j` the entries of column `j`, the factorisation's operation
/// count) through faer's supernodal blocks and through its simplicial factorisation,
/// and per factor entry for copying the blocks into the simplicial layout. Measured on
/// one core: a supernodal factorisation takes 0.08 ns per unit at 32³ (`Σ c_j²` =
/// 1.7·10¹⁰: 1.4 s) and 0.2 ns at 256² (2D); a simplicial one 0.6–1.5 ns (3D, L = 16–20).
/// Each is set here above its measured share (by about 1.3 against changes alone, 2.5
/// against changes in blocks), so that a removal refactors only when its rank-1 changes
/// cost more: at 32³ an overload cascade's steps of 1224 and 289 breaks (6 s and 1.5 s
/// of updates) become two factorisations (with twice this threshold only the first
/// does: the same time, measured alike).
const SUPERNODAL_COST_PER_SQUARE: f64 = 0.1;
/// See [`SUPERNODAL_COST_PER_SQUARE`].
const SIMPLICIAL_COST_PER_SQUARE: f64 = 1.0;
/// See [`SUPERNODAL_COST_PER_SQUARE`].
const COPY_COST_PER_ENTRY: f64 = 3.0;

/// The layers below the backends: the symbolic analysis of one pattern (an AMD
/// ordering computed once) and the numeric factor on it, with its assembly buffers,
/// the factor of the network loaded last, the scratch and the report. Runs
/// sequentially (`Par::Seq`): threads go to samples, not to one factorisation.
struct Factor {
    /// The backend named in reports and errors.
    name: &'static str,
    pattern: Arc<SparsityPattern>,
    lower: SymbolicSparseColMat<usize>,
    /// For each lower-triangle entry, its slot in the full pattern's values.
    lower_source: Vec<usize>,
    full_values: Vec<f64>,
    lower_values: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    /// The same ordering's supernodal analysis, when the simplicial factor is computed
    /// through it ([`CholeskySettings::supernodal_factor_from`]).
    supernodal: Option<SymbolicCholesky<usize>>,
    /// The numeric factor, in the layout of `symbolic`.
    values: Vec<f64>,
    ready: bool,
    /// The factor of the network last loaded, kept once the same network is loaded
    /// again (a fixed-pattern ensemble starts every sample from one network).
    loaded: LoadedFactor,
    workspace: MemBuffer,
    report: BackendReport,
}

/// How [`Factor::analyse`] orders and lays out the factor.
enum Layout {
    /// faer picks simplicial or supernodal on the AMD ordering (`cholesky-refactor`).
    Auto,
    /// Simplicial, AMD postordered (the updates and the search need it), computed
    /// through a supernodal analysis of the same ordering when `through_blocks`.
    Simplicial { through_blocks: bool },
}

/// Sparse `L Lᵀ` modified by rank-1 updates and downdates as springs break
/// (`cholesky`), on a simplicial factor in postorder, with its own search for the next
/// quasi-static break.
pub struct SparseCholesky {
    factor: Factor,
    settings: CholeskySettings,
    /// Elimination-tree parents, the inverse permutation and the update scratch.
    updates: UpdateState,
    /// The search for the next quasi-static break.
    search: Search,
}

/// Sparse `L Lᵀ` refactored on the fixed pattern after every change
/// (`cholesky-refactor`, the baseline; also `cg-cholesky`'s preconditioner).
pub struct RefactoringCholesky {
    factor: Factor,
}

/// One rank-1 change `σ w wᵀ` of the matrix: `w` in permuted rows.
struct Change {
    sigma: f64,
    w: [(usize, f64); 2],
    len: usize,
}

/// The active springs and stiffnesses of the network last loaded and, after it was
/// loaded twice, its factor: the matrix depends only on which springs are active and
/// on their stiffnesses, so an equal mask and equal stiffnesses mean an equal factor
/// (copied bit for bit instead of recomputed).
#[derive(Default)]
struct LoadedFactor {
    active_springs: Vec<bool>,
    /// `None`: every `k_s = 1`.
    stiffnesses: Option<Vec<f64>>,
    factor: Option<Vec<f64>>,
}

impl LoadedFactor {
    /// Whether `network` has the matrix of the network last loaded.
    fn holds(&self, network: &Network) -> bool {
        self.active_springs == network.active_mask()
            && self.stiffnesses.as_deref() == network.stiffnesses().map(|k| k.values())
    }
}

/// The simplicial factor's structure, as the kernels of [`crate::updown`] take it.
struct FactorStructure {
    parent: Vec<usize>,
    /// The last column of each column's fundamental supernode.
    supernode_end: Vec<u32>,
    col_ptr: Vec<usize>,
    /// The factor's pattern with 32-bit indices (the passes over the factor are memory
    /// bound: narrower indices move less); its row indices serve every kernel here.
    pattern: SymbolicSparseColMat<u32>,
}

impl FactorStructure {
    /// The structure, for the kernels.
    fn factor(&self) -> SimplicialFactor<'_> {
        SimplicialFactor {
            col_ptr: &self.col_ptr,
            row_idx: self.pattern.row_idx(),
            parent: &self.parent,
            supernode_end: &self.supernode_end,
        }
    }
}

/// What rank-1 updating needs besides the factor.
struct UpdateState {
    /// A numeric factorisation's cost in the unit of [`Self::refactoring_is_cheaper`]:
    /// one factor entry one rank-1 change streams.
    refactor_cost: f64,
    structure: FactorStructure,
    /// Permuted position of each original dof.
    position: Vec<usize>,
    work: Workspace,
    since_refactor: usize,
    /// The last unit-load solution in the factor's (permuted) order, when it belongs
    /// to the matrix the factor had before the pending changes.
    last: Option<Vec<f64>>,
    /// `(K_before − K_now) x_last` of the pending changes: (permuted row, value).
    correction: Vec<(usize, f64)>,
    /// Corrections since the last full solve.
    corrections: usize,
    /// `L⁻¹ r` of the pending correction along its elimination-tree path, when it
    /// comes from one change: the update computes it (see [`rank_one`]), so the
    /// correction skips its forward solve.
    forward: Vec<(usize, f64)>,
    forward_ready: bool,
    /// The search's forward solution `y = L⁻¹ b`, lent for a change: a fused change
    /// keeps it current (see [`rank_one`]).
    search_forward: Option<Vec<f64>>,
    /// Scratch: the elimination-tree reach of the correction, its marks, a dense vector
    /// (zero between corrections).
    reach: Vec<usize>,
    marked: Vec<bool>,
    dense: Vec<f64>,
    /// Scratch of [`solve_transposed`].
    gathered: Vec<f64>,
    /// Scratch of [`rank_many`]: a work vector per change of a block (made on the first
    /// batch of changes) and the columns' marks (zero between calls).
    works: Vec<Workspace>,
    marks: Vec<u8>,
}

/// A faer error (or a broken expectation) as the [`SolverError`] of `backend`.
fn faer_error(backend: &'static str, reason: impl std::fmt::Debug) -> SolverError {
    SolverError::Factorisation {
        backend,
        reason: format!("{reason:?}"),
    }
}

/// An error of the updating backend's own steps (only it takes them).
fn updating_error(reason: impl std::fmt::Debug) -> SolverError {
    faer_error(BackendKind::Cholesky.name(), reason)
}

impl Factor {
    /// The analysis of `pattern` in `layout`, for the backend `name`, timed.
    fn analyse(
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
    fn analysed(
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
    fn factorise(&mut self, network: &Network) -> Result<(), SolverError> {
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

    /// Factors a network about to be loaded, or copies its factor when it is the
    /// network loaded last time.
    fn factorise_loaded(&mut self, network: &Network) -> Result<(), SolverError> {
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
    fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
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
    fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        self.pattern
            .write_unit_load(network.lattice(), displacement);
        self.solve_in_place(displacement)
    }
}

/// The lower triangle of the pattern's symmetric matrix, and for each of its entries
/// the position of the full matrix's entry it copies.
fn lower_triangle(pattern: &SparsityPattern) -> (SymbolicSparseColMat<usize>, Vec<usize>) {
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
fn symbolic_analyses(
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
        Layout::Simplicial { through_blocks } => {
            // The search needs every subtree of the elimination tree to be a range
            // of columns: AMD, then postordered (the same fill).
            let amd = analyse(
                SymmetricOrdering::Amd,
                SupernodalThreshold::FORCE_SIMPLICIAL,
            )?;
            let postordered = postorder(&amd)?;
            let symbolic = analyse(
                SymmetricOrdering::Custom(postordered.as_ref()),
                SupernodalThreshold::FORCE_SIMPLICIAL,
            )?;
            let supernodal = if through_blocks {
                let perm = symbolic
                    .perm()
                    .ok_or_else(|| faer_error(name, "expected an AMD permutation"))?;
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
        self.factor.report = self.factor.report.restarted();
        self.factor.ready = false;
        if network.is_spanning() {
            self.factor.factorise_loaded(network)?;
        }
        Ok(())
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

impl SparseCholesky {
    /// The updating backend (`cholesky`) with the default settings: a simplicial factor
    /// modified by rank-1 updates and downdates as springs break.
    pub fn new(pattern: Arc<SparsityPattern>) -> Result<Self, SolverError> {
        Self::with_settings(pattern, &CholeskySettings::DEFAULT)
    }

    /// The updating backend with these settings (unchecked:
    /// [`BackendKind::create_with`] validates them first).
    pub fn with_settings(
        pattern: Arc<SparsityPattern>,
        settings: &CholeskySettings,
    ) -> Result<Self, SolverError> {
        let (built, took) = timed(|| {
            let n = pattern.dofs();
            let through_blocks = n >= settings.supernodal_factor_from;
            let factor = Factor::analyse(
                pattern,
                BackendKind::Cholesky.name(),
                Layout::Simplicial { through_blocks },
            )?;
            let updates = UpdateState::new(&factor.symbolic, n, through_blocks)?;
            let search = Search::new(&factor.pattern, &updates.factor(), &updates.position);
            Ok::<_, SolverError>((factor, updates, search))
        });
        let (mut factor, updates, search) = built?;
        factor.report.factor_time = took;
        Ok(Self {
            factor,
            settings: *settings,
            updates,
            search,
        })
    }

    /// Overwrites `rhs` with `K⁻¹ rhs`: one forward and one backward triangular solve.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        self.factor.solve_in_place(rhs)
    }

    /// Factors the network's matrix afresh: no modifications since.
    fn factorise(&mut self, network: &Network) -> Result<(), SolverError> {
        self.factor.factorise(network)?;
        self.restart_updates();
        Ok(())
    }

    /// A fresh factor: no modifications since, no solution to correct.
    fn restart_updates(&mut self) {
        self.search.deactivate();
        self.updates.since_refactor = 0;
        self.updates.last = None;
        self.updates.clear_pending();
    }
}

/// Copies a supernodal factor's values into the simplicial layout of the same
/// ordering. The supernodal pattern contains the simplicial one (relaxed supernodes
/// add explicit zeros); column `j` of supernode `s` is column `j − begin` of its dense
/// block, whose rows are the supernode's own columns, then its pattern.
fn copy_into_simplicial(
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

/// The ordering of a simplicial analysis followed by a postorder of its elimination
/// tree (children in increasing order), so that every subtree is a range of columns.
fn postorder(symbolic: &SymbolicCholesky<usize>) -> Result<Perm<usize>, SolverError> {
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
    let amd = perm.arrays().0;
    let forward: Box<[usize]> = order.iter().map(|&k| amd[k]).collect();
    let mut inverse = vec![0; n].into_boxed_slice();
    for (k, &d) in forward.iter().enumerate() {
        inverse[d] = k;
    }
    Ok(Perm::new_checked(forward, inverse, n))
}

impl LinearBackend for SparseCholesky {
    fn name(&self) -> &'static str {
        self.factor.name
    }

    fn load(&mut self, network: &Network) -> Result<(), SolverError> {
        self.factor.report = self.factor.report.restarted();
        self.factor.ready = false;
        self.search.deactivate();
        self.updates.last = None;
        self.updates.clear_pending();
        if network.is_spanning() {
            self.factor.factorise_loaded(network)?;
            self.restart_updates();
        }
        Ok(())
    }

    fn remove(&mut self, network: &Network, removal: &Removal) -> Result<(), SolverError> {
        let Self {
            factor,
            settings,
            updates: state,
            search,
        } = self;
        let modifications = removal.detached_nodes.len() + removal.deactivated_springs.len();
        if !factor.ready
            || state.since_refactor + modifications > settings.refresh_after_updates
            || (modifications > 1 && state.refactoring_is_cheaper(&factor.pattern, removal))
        {
            return self.factorise(network);
        }
        let searching = search.is_active();
        if searching {
            let ((), took) = timed(|| {
                if let Some(first) = removal_start(&factor.pattern, &state.position, removal) {
                    search.solve_path(&state.factor(), &factor.values, first);
                }
            });
            factor.report.solve_time += took;
            state.last = Some(search.lend_solution());
            state.search_forward = Some(search.lend_forward());
        }
        let (applied, took) =
            timed(|| state.apply(&factor.pattern, network, &mut factor.values, removal));
        if applied {
            factor.report.updates += modifications;
            factor.report.update_time += took;
        }
        if searching {
            if let Some(y) = state.search_forward.take() {
                search.take_forward_back(y);
            }
            search.give_back(state.last.take());
            if applied {
                let ((), took) = timed(|| {
                    if state.forward_ready && search.sweeps < settings.full_solve_every {
                        let path = state.forward.iter().map(|&(j, _)| j);
                        search.after_change(&state.factor(), &factor.values, path, network);
                    } else {
                        search.solve_fully(&state.factor(), &factor.values, network);
                    }
                    state.clear_pending();
                });
                factor.report.solves += 1;
                factor.report.solve_time += took;
            }
        }
        if applied {
            Ok(())
        } else {
            // Rounding made a downdate indefinite: start again from the matrix.
            self.factorise(network)
        }
    }

    fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        let state = &mut self.updates;
        if self.search.is_active() {
            // The search's solution is exact only in part: solve afresh.
            self.search.deactivate();
            state.last = None;
            state.clear_pending();
        }
        if self.factor.ready
            && state.corrections < self.settings.full_solve_every
            && state.last.is_some()
        {
            let ((), took) = timed(|| state.correct(&self.factor.values, displacement));
            self.factor.report.solves += 1;
            self.factor.report.solve_time += took;
            return Ok(());
        }
        self.factor.solve_unit_load(network, displacement)?;
        let mut last = state
            .last
            .take()
            .unwrap_or_else(|| vec![0.0; displacement.len()]);
        for (&u, &p) in displacement.iter().zip(&state.position) {
            last[p] = u;
        }
        state.last = Some(last);
        state.clear_pending();
        state.corrections = 0;
        Ok(())
    }

    fn report(&self) -> BackendReport {
        self.factor.report.clone()
    }

    fn most_loaded_search(&mut self) -> Option<&mut dyn MostLoadedSearch> {
        if self.factor.pattern.dofs() >= self.settings.search_from {
            Some(self)
        } else {
            None
        }
    }
}

impl MostLoadedSearch for SparseCholesky {
    fn most_loaded_spring(
        &mut self,
        network: &Network,
    ) -> Result<Option<(SpringId, f64)>, SolverError> {
        let Self {
            factor,
            updates: state,
            search,
            ..
        } = self;
        if !factor.ready {
            return Err(updating_error("no factor: the network was not loaded"));
        }
        let (found, took) = timed(|| {
            if !search.is_active() {
                state.last = None;
                state.clear_pending();
                search.solve_fully(&state.factor(), &factor.values, network);
                factor.report.solves += 1;
            }
            search.most_loaded(&state.factor(), &factor.values, network)
        });
        factor.report.solve_time += took;
        Ok(found)
    }
}

/// Where each of a removal's rank-1 changes starts its elimination-tree path: the
/// first of its columns in the factor's order (a detached node's own, a spring's lower
/// end of the two).
fn change_starts<'a>(
    pattern: &'a SparsityPattern,
    position: &'a [usize],
    removal: &'a Removal,
) -> impl Iterator<Item = usize> + 'a {
    let grounds = removal.detached_nodes.iter().map(|&d| Some(position[d]));
    let cuts = removal.deactivated_springs.iter().map(|&s| {
        let (a, b) = pattern.spring_dofs(s);
        [a, b].into_iter().flatten().map(|d| position[d]).min()
    });
    grounds.chain(cuts).flatten()
}

/// The first column (in the factor's order) that a removal's rank-1 changes touch:
/// where their elimination-tree path starts.
fn removal_start(
    pattern: &SparsityPattern,
    position: &[usize],
    removal: &Removal,
) -> Option<usize> {
    change_starts(pattern, position, removal).min()
}

impl UpdateState {
    /// The factor's structure, for the kernels.
    fn factor(&self) -> SimplicialFactor<'_> {
        self.structure.factor()
    }

    fn new(
        symbolic: &SymbolicCholesky<usize>,
        n: usize,
        supernodal: bool,
    ) -> Result<Self, SolverError> {
        let SymbolicCholeskyRaw::Simplicial(simplicial) = symbolic.raw() else {
            return Err(updating_error("expected a simplicial factor"));
        };
        let col_ptr = simplicial.col_ptr().to_vec();
        let row_idx = simplicial.row_idx();
        let parent = elimination_tree(&col_ptr, row_idx);
        let position = match symbolic.perm() {
            Some(perm) => perm.arrays().1.to_vec(),
            None => (0..n).collect(),
        };
        let narrow = |v: &[usize]| -> Result<Vec<u32>, SolverError> {
            v.iter()
                .map(|&x| {
                    u32::try_from(x)
                        .map_err(|_| updating_error("factor too large for 32-bit indices"))
                })
                .collect()
        };
        let factor_pattern =
            SymbolicSparseColMat::new_checked(n, n, narrow(&col_ptr)?, None, narrow(row_idx)?);
        let squares: f64 = (0..n)
            .map(|j| ((col_ptr[j + 1] - col_ptr[j]) as f64).powi(2))
            .sum();
        let refactor_cost = if supernodal {
            SUPERNODAL_COST_PER_SQUARE * squares + COPY_COST_PER_ENTRY * col_ptr[n] as f64
        } else {
            SIMPLICIAL_COST_PER_SQUARE * squares
        };
        Ok(Self {
            refactor_cost,
            structure: FactorStructure {
                supernode_end: supernode_ends(&col_ptr, &parent),
                parent,
                col_ptr,
                pattern: factor_pattern,
            },
            position,
            work: Workspace::new(n),
            since_refactor: 0,
            last: None,
            correction: Vec::new(),
            corrections: 0,
            forward: Vec::new(),
            forward_ready: false,
            search_forward: None,
            reach: Vec::new(),
            marked: vec![false; n],
            dense: vec![0.0; n],
            gathered: Vec::new(),
            works: Vec::new(),
            marks: vec![0; n],
        })
    }

    /// Whether factoring the matrix afresh costs less than the removal's rank-1
    /// changes, by the operation counts of both (deterministic: the choice, and with it
    /// the rounding of the result, depends only on the network).
    fn refactoring_is_cheaper(&self, pattern: &SparsityPattern, removal: &Removal) -> bool {
        let (col_ptr, parent) = (&self.structure.col_ptr, &self.structure.parent);
        let mut entries = 0.0;
        for first in change_starts(pattern, &self.position, removal) {
            let mut j = first;
            while j != ROOT {
                entries += (col_ptr[j + 1] - col_ptr[j]) as f64;
                j = parent[j];
            }
            if entries > self.refactor_cost {
                return true;
            }
        }
        false
    }

    /// Drops the pending correction (a fresh solution or factor makes it moot).
    fn clear_pending(&mut self) {
        self.correction.clear();
        self.forward_ready = false;
    }

    /// Turns the last solution `x` into the one for the current factor, written to
    /// `displacement` (original order): `x + K⁻¹ r` with `r = (K_before − K_now) x`
    /// (`K_before x = b`), which is nonzero only on the dofs the changes touched. The
    /// forward solve visits only their elimination-tree reach (a few columns); the
    /// backward solve is the full one. The scratch vector is zero between calls.
    fn correct(&mut self, values: &[f64], displacement: &mut [f64]) {
        self.corrections += 1;
        let mut last = self.last.take().expect("corrections start from a solution");
        if self.forward_ready {
            for &(j, v) in &self.forward {
                self.dense[j] = v;
            }
            self.backward_into(values, &mut last);
        } else if !self.correction.is_empty() {
            self.forward_over_reach(values);
            self.backward_into(values, &mut last);
        }
        self.clear_pending();
        for (u, &p) in displacement.iter_mut().zip(&self.position) {
            *u = last[p];
        }
        self.last = Some(last);
    }

    /// Forward-solves the pending correction into the scratch vector, visiting only
    /// its elimination-tree reach.
    fn forward_over_reach(&mut self, values: &[f64]) {
        let y = &mut self.dense;
        self.reach.clear();
        for &(row, v) in &self.correction {
            y[row] += v;
            let mut j = row;
            while j != ROOT && !self.marked[j] {
                self.marked[j] = true;
                self.reach.push(j);
                j = self.structure.parent[j];
            }
        }
        // Parents come after children, so ascending order is a topological order.
        self.reach.sort_unstable();
        let rows = self.structure.pattern.row_idx();
        for &j in &self.reach {
            self.marked[j] = false;
            let (start, end) = (self.structure.col_ptr[j], self.structure.col_ptr[j + 1]);
            let yj = y[j] / values[start];
            y[j] = yj;
            for (&row, &l) in rows[start + 1..end].iter().zip(&values[start + 1..end]) {
                y[row as usize] -= l * yj;
            }
        }
    }

    /// Backward-solves the scratch vector (`L⁻¹ r`, zero off its path) and adds the
    /// result to `last`, leaving the scratch zero.
    fn backward_into(&mut self, values: &[f64], last: &mut [f64]) {
        let factor = self.structure.factor();
        solve_transposed(&factor, values, &mut self.dense, &mut self.gathered);
        for (x, y) in last.iter_mut().zip(self.dense.iter_mut()) {
            *x += *y;
            *y = 0.0;
        }
    }

    /// Records one change, alone in its removal, for the next correction and applies it
    /// to the factor; false (and no solution to correct) when a downdate turns indefinite.
    fn apply_change(&mut self, c: &Change, values: &mut [f64]) -> bool {
        let w = &c.w[..c.len];
        // A change alone in its correction (r = −σ (wᵀx) w) gets its forward solve
        // from the update: L⁻¹ r = −σ (wᵀx) L_new⁻¹ w.
        let fused = self.correction.is_empty();
        let scale = self.record(c.sigma, w);
        self.forward.clear();
        self.forward_ready = false;
        let factor = self.structure.factor();
        let solved = match scale {
            Some(_) if fused => Some(&mut self.forward),
            _ => None,
        };
        let forward = match &mut self.search_forward {
            Some(y) if fused => Some(y.as_mut_slice()),
            _ => None,
        };
        if !rank_one(&factor, values, c.sigma, w, &mut self.work, solved, forward) {
            self.last = None;
            return false;
        }
        if let (Some(scale), true) = (scale, fused) {
            for (_, v) in &mut self.forward {
                *v *= scale;
            }
            self.forward_ready = true;
        }
        true
    }

    /// Records `(K_before − K_now) x_last` of one rank-1 change `σ w wᵀ`: `−σ w (wᵀ x)`;
    /// returns `−σ wᵀx` (none without a solution to correct).
    fn record(&mut self, sigma: f64, w: &[(usize, f64)]) -> Option<f64> {
        let last = self.last.as_ref()?;
        let wx: f64 = w.iter().map(|&(row, v)| v * last[row]).sum();
        for &(row, v) in w {
            self.correction.push((row, -sigma * v * wx));
        }
        Some(-sigma * wx)
    }

    /// Grounds the detached nodes (+e_d e_dᵀ) first, then removes every deactivated
    /// spring (−k_s w wᵀ, w = e_a − e_b): every intermediate matrix stays positive
    /// definite, because each cluster keeps a grounded node. One change goes through
    /// [`rank_one`] (which also gives its forward solve); several, in blocks of
    /// [`RANK_BLOCK`] through [`rank_many`] — the same factor, one sweep per block.
    fn apply(
        &mut self,
        pattern: &SparsityPattern,
        network: &Network,
        values: &mut [f64],
        removal: &Removal,
    ) -> bool {
        let grounds = removal.detached_nodes.iter().map(|&d| Change {
            sigma: 1.0,
            w: [(self.position[d], 1.0), (0, 0.0)],
            len: 1,
        });
        let cuts = removal.deactivated_springs.iter().map(|&s| {
            let (a, b) = pattern.spring_dofs(s);
            let mut cut = Change {
                sigma: -network.stiffness(s),
                w: [(0, 0.0); 2],
                len: 0,
            };
            for (dof, sign) in [(a, 1.0), (b, -1.0)] {
                if let Some(d) = dof {
                    cut.w[cut.len] = (self.position[d], sign);
                    cut.len += 1;
                }
            }
            cut
        });
        let changes: Vec<Change> = grounds.chain(cuts).collect();
        let applied = match changes.as_slice() {
            [one] => self.apply_change(one, values),
            several => self.apply_block(several, values),
        };
        if applied {
            self.since_refactor += changes.len();
        }
        applied
    }

    /// Records several changes for the next correction and applies them to the
    /// factor, [`RANK_BLOCK`] per sweep; false (and no solution to correct) when a
    /// downdate turns indefinite.
    fn apply_block(&mut self, changes: &[Change], values: &mut [f64]) -> bool {
        self.forward.clear();
        self.forward_ready = false;
        for c in changes {
            self.record(c.sigma, &c.w[..c.len]);
        }
        if self.works.is_empty() {
            self.works = (0..RANK_BLOCK)
                .map(|_| Workspace::new(self.marks.len()))
                .collect();
        }
        let factor = self.structure.factor();
        for block in changes.chunks(RANK_BLOCK) {
            let block: Vec<(f64, &[(usize, f64)])> =
                block.iter().map(|c| (c.sigma, &c.w[..c.len])).collect();
            if !rank_many(&factor, values, &block, &mut self.works, &mut self.marks) {
                self.last = None;
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use thermofrac_model::{
        Ensemble, LateralBoundary, Lattice, PorosityEnsemble, StiffnessLaw, ThresholdLaw,
    };

    #[test]
    fn supernodal_route_gives_the_simplicial_factor() {
        // 96 × 96 + the bar: above the default supernodal_factor_from, so `new` factors through the
        // supernodal blocks; the same backend without them factors directly.
        let lattice = Arc::new(Lattice::square(96, 96, LateralBoundary::Periodic).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.2, 5, PorosityEnsemble::Redrawn).unwrap();
        let network = (0..)
            .map(|i| ensemble.network(ensemble.sample_seed(i)).unwrap())
            .find(|n| n.is_spanning())
            .unwrap();
        let mut via_blocks = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        assert!(ensemble.system().dofs() >= CholeskySettings::DEFAULT.supernodal_factor_from);
        assert!(via_blocks.factor.supernodal.is_some());
        let mut direct = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        direct.factor.supernodal = None;
        via_blocks.load(&network).unwrap();
        direct.load(&network).unwrap();
        // Both are the Cholesky factor of the same matrix in the same ordering: equal
        // up to rounding (entries are O(1); the diagonal is at least the grounding's).
        let scale = direct
            .factor
            .values
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = via_blocks
            .factor
            .values
            .iter()
            .zip(&direct.factor.values)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(worst <= 1e-12 * scale, "factors differ by {worst:.2e}");
        assert!(direct.factor.values.iter().any(|&v| v != 0.0));
    }

    #[test]
    fn the_search_leaves_most_of_the_field_unsolved() {
        // A whole quasi-static run at L = 64 through the search gives the critical
        // force of the refactoring backend's full solves, while solving on average
        // under a third of the factor's columns per break (a search that solved
        // everything would give the same answer: this shows that it searches).
        let lattice = Arc::new(Lattice::square(64, 64, LateralBoundary::Periodic).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.1, 3, PorosityEnsemble::Redrawn).unwrap();
        let seed = ensemble.sample_seed(0);
        let mut network = ensemble.network(seed).unwrap();
        assert!(network.is_spanning());
        let mut reference = ensemble
            .equilibrium(
                seed,
                Box::new(RefactoringCholesky::new(Arc::clone(ensemble.system())).unwrap()),
            )
            .unwrap();
        let expected = thermofrac_model::critical_force(&mut reference).unwrap();
        let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        backend.load(&network).unwrap();
        let (mut critical_force, mut breaks) = (0.0f64, 0);
        while let Some((spring, ratio)) = backend.most_loaded_spring(&network).unwrap() {
            critical_force = critical_force.max(1.0 / ratio);
            let removal = network.break_springs(&[spring]);
            breaks += 1;
            if !network.is_spanning() {
                break;
            }
            if !removal.leaves_system_unchanged() {
                backend.remove(&network, &removal).unwrap();
            }
        }
        assert_eq!(breaks, expected.breaks_to_rupture);
        let relative = (critical_force - expected.critical_force).abs() / expected.critical_force;
        assert!(
            relative < 1e-12,
            "{critical_force} vs {}",
            expected.critical_force
        );
        let search = &backend.search;
        let share = search.columns_solved as f64 / (breaks * ensemble.system().dofs()) as f64;
        assert!(
            share < 1.0 / 3.0,
            "{share:.3} of the columns solved per break"
        );
    }

    #[test]
    fn the_search_picks_the_break_of_a_full_backward_solve_under_every_law() {
        // Whole quasi-static runs under every threshold law (at the ends of their
        // ranges where they have them) and every stiffness law at the ends of its
        // range: at each break the search's spring and ratio are, to the bit, those of
        // a full backward solve from the same forward solution and a scan of every
        // spring with the same tie rule; and the search leaves columns unsolved.
        let uniform = ThresholdLaw::Uniform(0.9);
        let mut cases: Vec<(ThresholdLaw, StiffnessLaw)> = [
            ThresholdLaw::Homogeneous,
            uniform,
            ThresholdLaw::Uniform(0.02),
            ThresholdLaw::Gaussian(0.3),
            ThresholdLaw::Gaussian(2.0),
            ThresholdLaw::Weibull(0.1),
            ThresholdLaw::Weibull(1000.0),
            ThresholdLaw::LogNormal(0.5),
            ThresholdLaw::LogNormal(3.0),
        ]
        .into_iter()
        .map(|t| (t, StiffnessLaw::Homogeneous))
        .collect();
        for stiffness in [
            StiffnessLaw::TwoPhase {
                hard: 1e6,
                fraction: 0.5,
            },
            StiffnessLaw::TwoPhase {
                hard: 1e-6,
                fraction: 0.5,
            },
            StiffnessLaw::LogUniform(10.0),
        ] {
            cases.push((uniform, stiffness));
            cases.push((ThresholdLaw::Homogeneous, stiffness));
        }
        cases.push((ThresholdLaw::Weibull(0.1), StiffnessLaw::LogUniform(10.0)));
        let mut breaks = 0;
        for (k, &(thresholds, stiffness)) in cases.iter().enumerate() {
            let lateral = [LateralBoundary::Periodic, LateralBoundary::Free][k % 2];
            let lattice = Arc::new(Lattice::square(40, 40, lateral).unwrap());
            let ensemble = Ensemble::homogeneous(lattice, 0.1, 13, PorosityEnsemble::Redrawn)
                .and_then(|e| e.with_threshold_law(thresholds))
                .and_then(|e| e.with_stiffness_law(stiffness))
                .unwrap();
            let mut network = (0..)
                .map(|i| ensemble.network(ensemble.sample_seed(i)).unwrap())
                .find(Network::is_spanning)
                .unwrap();
            let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
            backend.load(&network).unwrap();
            let mut run = 0;
            while let Some((spring, ratio)) = backend.most_loaded_spring(&network).unwrap() {
                let factor = backend.updates.factor();
                let scanned = backend
                    .search
                    .scanned(&factor, &backend.factor.values, &network);
                assert_eq!(
                    scanned,
                    Some((spring, ratio)),
                    "{thresholds} {stiffness}, break {run}"
                );
                let removal = network.break_springs(&[spring]);
                run += 1;
                if !network.is_spanning() {
                    break;
                }
                if !removal.leaves_system_unchanged() {
                    backend.remove(&network, &removal).unwrap();
                }
            }
            assert!(run >= 10, "{thresholds} {stiffness}: {run} breaks");
            let columns = (run * ensemble.system().dofs()) as u64;
            assert!(
                backend.search.columns_solved < columns,
                "{thresholds} {stiffness}: every column solved"
            );
            breaks += run;
        }
        assert!(breaks >= 2000, "{breaks} breaks");
    }

    #[test]
    fn every_unsolved_subtree_is_bounded() {
        // The search's invariant, checked directly: after every break of whole
        // quasi-static runs, each spring owned by a node the search left unsolved has
        // a ratio (from a full solve with a separate backend) at most the node's own
        // maximum-principle bound, which is at most its subtree's bound, below the
        // largest ratio; and the maximum principle behind it. Free lateral edges and high
        // porosity give subtrees on the grounded bottom row and detached clusters; the
        // third case has disordered thresholds (f_c = 0.5 or 1.5 at random, so that each
        // subtree's largest 1/f_c, 2 or 2/3, enters its bound); the last two have
        // disordered stiffnesses (the maximum principle holds for any positive k_s, each
        // subtree's bound scales with its largest k_s/f_c,s).
        let (mut checked, mut hull_checks) = (0, 0);
        for (lateral, porosity, disordered, stiffness) in [
            (
                LateralBoundary::Periodic,
                0.1,
                false,
                StiffnessLaw::Homogeneous,
            ),
            (LateralBoundary::Free, 0.3, false, StiffnessLaw::Homogeneous),
            (
                LateralBoundary::Periodic,
                0.1,
                true,
                StiffnessLaw::Homogeneous,
            ),
            (
                LateralBoundary::Periodic,
                0.1,
                true,
                StiffnessLaw::LogUniform(2.0),
            ),
            (
                LateralBoundary::Free,
                0.2,
                false,
                StiffnessLaw::TwoPhase {
                    hard: 0.01,
                    fraction: 0.5,
                },
            ),
        ] {
            let lattice = Arc::new(Lattice::square(48, 48, lateral).unwrap());
            let thresholds = (0..lattice.spring_count())
                .map(|s| match (disordered, s % 3) {
                    (false, _) => 1.0,
                    (true, 0) => 0.5,
                    (true, _) => 1.5,
                })
                .collect();
            let thresholds =
                Arc::new(thermofrac_model::Thresholds::from_values(thresholds).unwrap());
            let ensemble =
                Ensemble::new(lattice, thresholds, porosity, 11, PorosityEnsemble::Redrawn)
                    .and_then(|e| e.with_stiffness_law(stiffness))
                    .unwrap();
            let system = ensemble.system();
            let (seed, mut reference) = (0..)
                .map(|i| ensemble.sample_seed(i))
                .map(|seed| {
                    let backend = Box::new(RefactoringCholesky::new(Arc::clone(system)).unwrap());
                    (seed, ensemble.equilibrium(seed, backend).unwrap())
                })
                .find(|(_, eq)| eq.network().is_spanning())
                .unwrap();
            let mut network = ensemble.network(seed).unwrap();
            let mut backend = SparseCholesky::new(Arc::clone(system)).unwrap();
            backend.load(&network).unwrap();
            let position = backend.updates.position.clone();
            let owner = |s: usize| {
                let (a, b) = system.spring_dofs(s);
                [a, b]
                    .into_iter()
                    .flatten()
                    .map(|d| position[d])
                    .min()
                    .unwrap()
            };
            let mut owned = vec![Vec::new(); system.dofs()];
            for s in 0..system.spring_count() {
                owned[owner(s)].push(s);
            }
            let mut before = reference.unit_displacement().to_vec();
            let mut forces_in_state = std::collections::HashMap::new();
            while let Some((spring, largest)) = backend.most_loaded_spring(&network).unwrap() {
                // The maximum principle itself: the change of the solution over a
                // subtree skipped after a break lies within the hull of its change over
                // the subtree's pattern (and 0 where the subtree is grounded).
                let mut change = vec![0.0; system.dofs()];
                let now = reference.unit_displacement();
                for (d, (&now, &was)) in now.iter().zip(&before).enumerate() {
                    change[position[d]] = now - was;
                }
                let scale = change.iter().fold(0.0f64, |m, c| m.max(c.abs()));
                // (Dofs without an active spring are decoupled, held at 0: no force.)
                let mut coupled = vec![false; system.dofs()];
                for s in (0..system.spring_count()).filter(|&s| network.is_active_spring(s)) {
                    let (a, b) = system.spring_dofs(s);
                    for d in [a, b].into_iter().flatten() {
                        coupled[position[d]] = true;
                    }
                }
                let factor = backend.updates.factor();
                let search = &backend.search;
                for (columns, grounded) in search.skipped_roots() {
                    let root = columns.end - 1;
                    let rows = &factor.row_idx[factor.col_ptr[root] + 1..factor.col_ptr[root + 1]];
                    let first = if grounded {
                        0.0
                    } else {
                        change[rows[0] as usize]
                    };
                    let (lo, hi) = rows.iter().fold((first, first), |(lo, hi), &r| {
                        (lo.min(change[r as usize]), hi.max(change[r as usize]))
                    });
                    let tolerance = 1e-9 * scale;
                    let width = search.hull_width(&factor, root);
                    assert!(
                        (width - (hi - lo)).abs() <= tolerance,
                        "{width} against {}",
                        hi - lo
                    );
                    for u in columns.filter(|&u| coupled[u]) {
                        let c = change[u];
                        assert!(
                            c >= lo - tolerance && c <= hi + tolerance,
                            "{c} outside [{lo}, {hi}]"
                        );
                        hull_checks += 1;
                    }
                }
                let forces = reference.unit_forces();
                let thresholds = network.thresholds();
                forces_in_state.insert(search.state(), forces.to_vec());
                let tolerance = 1e-9 * forces.iter().fold(0.0f64, |m, f| m.max(f.abs()));
                for (columns, bound) in search.unsolved_subtrees() {
                    assert!(bound < largest);
                    for j in columns {
                        let node_bound = search.node_bound(j);
                        assert!(node_bound <= bound * (1.0 + 1e-12));
                        // Each owned force has changed since the node was last solved
                        // by at most its summed widening (the per-spring claim).
                        let (solved_in, widening) = search.unsolved_node(j);
                        let then = &forces_in_state[&solved_in];
                        for &s in &owned[j] {
                            let ratio = forces[s].abs() / thresholds.get(s);
                            let margin = 1e-9 * largest;
                            assert!(ratio <= node_bound + margin, "{ratio} > {node_bound}");
                            // A force moves by k_s × its elongation's change.
                            let moved = (forces[s] - then[s]).abs() / network.stiffness(s);
                            assert!(moved <= widening + tolerance, "{moved} > {widening}");
                            checked += 1;
                        }
                    }
                }
                before = reference.unit_displacement().to_vec();
                reference.break_springs(&[spring]).unwrap();
                let removal = network.break_springs(&[spring]);
                if !network.is_spanning() {
                    break;
                }
                if !removal.leaves_system_unchanged() {
                    backend.remove(&network, &removal).unwrap();
                }
            }
        }
        assert!(
            hull_checks > 50_000,
            "{hull_checks} changes checked against hulls"
        );
        assert!(
            checked > 100_000,
            "{checked} springs checked against bounds"
        );
    }

    #[test]
    fn a_network_loaded_again_gets_its_factor_back() {
        let lattice = Arc::new(Lattice::square(20, 20, LateralBoundary::Periodic).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.1, 9, PorosityEnsemble::Redrawn).unwrap();
        let mut spanning = (0..)
            .map(|i| ensemble.network(ensemble.sample_seed(i)).unwrap())
            .filter(|n| n.is_spanning());
        let (first, second) = (spanning.next().unwrap(), spanning.next().unwrap());
        let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        backend.load(&first).unwrap();
        let fresh = backend.factor.values.clone();
        // Modify the factor, as breaks do; loading the network again starts afresh
        // (factorised the second time, copied from then on: counted as one each time,
        // so that a sample's counters do not depend on what ran before it).
        let spring = (0..first.lattice().spring_count())
            .find(|&s| first.is_active_spring(s))
            .unwrap();
        let mut broken = first.clone();
        let removal = broken.break_springs(&[spring]);
        backend.remove(&broken, &removal).unwrap();
        assert_ne!(backend.factor.values, fresh);
        assert!(backend.factor.loaded.factor.is_none());
        for _ in 0..3 {
            backend.load(&first).unwrap();
            assert_eq!(backend.factor.values, fresh);
            assert_eq!(backend.report().factorisations, 1);
            assert!(backend.factor.loaded.factor.is_some());
        }
        let mut x = vec![0.0; ensemble.system().dofs()];
        backend.solve_unit_load(&first, &mut x).unwrap();
        assert!(x.iter().all(|v| v.is_finite()) && x[ensemble.system().top_dof()] > 0.0);
        backend.load(&second).unwrap();
        assert_eq!(backend.report().factorisations, 1);
        assert_ne!(backend.factor.values, fresh);
    }

    #[test]
    fn the_same_springs_with_other_stiffnesses_are_factorised_afresh() {
        // Intact networks all share one mask; their stiffnesses differ per sample.
        let lattice = Arc::new(Lattice::square(12, 12, LateralBoundary::Periodic).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.0, 2, PorosityEnsemble::Redrawn)
            .and_then(|e| e.with_stiffness_law(StiffnessLaw::LogUniform(1.0)))
            .unwrap();
        let (first, second) = (
            ensemble.network(ensemble.sample_seed(0)).unwrap(),
            ensemble.network(ensemble.sample_seed(1)).unwrap(),
        );
        assert_eq!(first.active_mask(), second.active_mask());
        let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        let mut factor_of = |net: &Network| {
            backend.load(net).unwrap();
            backend.load(net).unwrap();
            backend.factor.values.clone()
        };
        let (a, b) = (factor_of(&first), factor_of(&second));
        assert_ne!(a, b);
        let mut fresh = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        fresh.load(&second).unwrap();
        assert_eq!(fresh.factor.values, b);
    }

    #[test]
    fn a_large_removal_refactors_and_a_small_one_updates() {
        // 10³ cubic (simplicial route): one removal of every active spring of a middle
        // layer but a few (an overload cascade's worth: more rank-1 work than a
        // factorisation), and one removal of a single spring.
        let lattice = Arc::new(Lattice::cubic(10, 10, 10, LateralBoundary::Periodic).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.1, 3, PorosityEnsemble::Redrawn).unwrap();
        let network = (0..)
            .map(|i| ensemble.network(ensemble.sample_seed(i)).unwrap())
            .find(|n| n.is_spanning())
            .unwrap();
        let system = Arc::clone(ensemble.system());
        let mut backend = SparseCholesky::new(Arc::clone(&system)).unwrap();
        backend.load(&network).unwrap();
        let mut x = vec![0.0; system.dofs()];
        backend.solve_unit_load(&network, &mut x).unwrap();
        let mut broken = network.clone();
        let single = (0..broken.lattice().spring_count())
            .find(|&s| broken.is_active_spring(s))
            .unwrap();
        let removal = broken.break_springs(&[single]);
        backend.remove(&broken, &removal).unwrap();
        assert_eq!(
            backend.report().factorisations,
            1,
            "one spring: a rank-1 update"
        );
        assert_eq!(backend.report().updates, removal.deactivated_springs.len());
        // Vertical springs between layers 2 and 3, 4 and 5, 6 and 7: all but the first
        // three active ones of each.
        let pattern = system.as_ref();
        let cascade: Vec<SpringId> = [2, 4, 6]
            .into_iter()
            .flat_map(|k| {
                (0..broken.lattice().spring_count())
                    .filter(|&s| broken.is_active_spring(s))
                    .filter(move |&s| {
                        let (a, b) = pattern.spring_dofs(s);
                        let layers = [a, b].map(|d| d.map(|d| d / 100));
                        layers == [Some(k), Some(k + 1)] || layers == [Some(k + 1), Some(k)]
                    })
                    .skip(3)
            })
            .collect();
        assert!(cascade.len() > 200, "{} springs", cascade.len());
        let removal = broken.break_springs(&cascade);
        let state = &backend.updates;
        assert!(state.refactoring_is_cheaper(&system, &removal));
        backend.remove(&broken, &removal).unwrap();
        assert_eq!(
            backend.report().factorisations,
            2,
            "the cascade: refactored"
        );
        backend.solve_unit_load(&broken, &mut x).unwrap();
        // The same field as a backend that updates every change (to rounding).
        let mut updating = SparseCholesky::new(Arc::clone(&system)).unwrap();
        updating.load(&network).unwrap();
        let mut y = vec![0.0; system.dofs()];
        updating.solve_unit_load(&network, &mut y).unwrap();
        let mut by_updates = network.clone();
        let removal = by_updates.break_springs(&[single]);
        updating.remove(&by_updates, &removal).unwrap();
        let removal = by_updates.break_springs(&cascade);
        let state = &mut updating.updates;
        assert!(state.apply(&system, &by_updates, &mut updating.factor.values, &removal));
        updating.solve_unit_load(&by_updates, &mut y).unwrap();
        assert_eq!(updating.report().factorisations, 1);
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b}");
        }
    }

    #[test]
    fn the_transposed_solve_is_faers_bit_for_bit() {
        // Porous 12³ and 40² factors (supernodes of every size, the 3D one's dense top).
        use faer::sparse::linalg::triangular_solve::solve_lower_triangular_transpose_in_place;
        let lattices = [
            Lattice::cubic(12, 12, 12, LateralBoundary::Periodic).unwrap(),
            Lattice::square(40, 40, LateralBoundary::Free).unwrap(),
        ];
        for lattice in lattices {
            let ensemble =
                Ensemble::homogeneous(Arc::new(lattice), 0.2, 4, PorosityEnsemble::Redrawn)
                    .unwrap();
            let network = (0..)
                .map(|i| ensemble.network(ensemble.sample_seed(i)).unwrap())
                .find(|n| n.is_spanning())
                .unwrap();
            let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
            backend.load(&network).unwrap();
            let state = &backend.updates;
            let n = ensemble.system().dofs();
            assert!(
                state
                    .structure
                    .supernode_end
                    .iter()
                    .enumerate()
                    .any(|(j, &e)| e as usize > j + 8)
            );
            let rhs: Vec<f64> = (0..n)
                .map(|i| ((i * 7919) % 1009) as f64 / 1009.0 - 0.5)
                .collect();
            let mut ours = rhs.clone();
            solve_transposed(
                &state.factor(),
                &backend.factor.values,
                &mut ours,
                &mut Vec::new(),
            );
            let mut faers = rhs.clone();
            solve_lower_triangular_transpose_in_place(
                SparseColMatRef::new(state.structure.pattern.as_ref(), &backend.factor.values),
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut faers, n, 1),
                Par::Seq,
            );
            assert_eq!(ours, faers);
            assert_ne!(ours, rhs);
        }
    }
}
