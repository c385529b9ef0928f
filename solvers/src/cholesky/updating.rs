//! `cholesky`: the factor modified by rank-1 updates and downdates as springs break,
//! when refactoring would cost more, the corrections of the last solution, and the
//! search for the next quasi-static break.

use super::analysis::*;
use super::factor::*;
use super::ordering::FillOrdering;
use crate::BackendKind;
use crate::search::Search;
use crate::setting_rules::{SettingsError, positive};
use crate::updown::{
    RANK_BLOCK, ROOT, SimplicialFactor, Workspace, elimination_tree, rank_many, rank_one,
    solve_transposed, supernode_ends,
};
use faer::sparse::SymbolicSparseColMat;
use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};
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
    /// The fill-reducing ordering (default AMD, `cholesky`; nested dissection is
    /// `cholesky-nd`). Measured on one core (the bench report): nested dissection
    /// stores 18–25% fewer factor entries at L = 128–256, its search reads 33–40% fewer
    /// per break under `uniform:0.99` thresholds, and whole `F_c` runs at Φ = 0.1 are
    /// 1.5–1.6× faster at L = 128–512. The two give the same breaks; their sums round
    /// differently, so the default stays AMD.
    pub ordering: FillOrdering,
}

impl CholeskySettings {
    /// Today's values (see the fields).
    pub const DEFAULT: Self = Self {
        refresh_after_updates: 4000,
        full_solve_every: 64,
        supernodal_factor_from: 8192,
        search_from: 1024,
        ordering: FillOrdering::Amd,
    };

    /// These settings as the backend `kind` uses them: `cholesky-nd` orders by nested
    /// dissection; every other kind keeps them as they are.
    pub fn for_backend(self, kind: BackendKind) -> Self {
        match kind {
            BackendKind::CholeskyNd => Self {
                ordering: FillOrdering::NestedDissection,
                ..self
            },
            _ => self,
        }
    }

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
pub(super) const SUPERNODAL_COST_PER_SQUARE: f64 = 0.1;

/// See [`SUPERNODAL_COST_PER_SQUARE`].
pub(super) const SIMPLICIAL_COST_PER_SQUARE: f64 = 1.0;

/// See [`SUPERNODAL_COST_PER_SQUARE`].
pub(super) const COPY_COST_PER_ENTRY: f64 = 3.0;

/// Sparse `L Lᵀ` modified by rank-1 updates and downdates as springs break
/// (`cholesky`), on a simplicial factor in postorder, with its own search for the next
/// quasi-static break.
pub struct SparseCholesky {
    pub(super) factor: Factor,
    pub(super) settings: CholeskySettings,
    /// Elimination-tree parents, the inverse permutation and the update scratch.
    pub(super) updates: UpdateState,
    /// The search for the next quasi-static break.
    pub(super) search: Search,
}

/// One rank-1 change `σ w wᵀ` of the matrix: `w` in permuted rows.
pub(super) struct Change {
    pub(super) sigma: f64,
    pub(super) w: [(usize, f64); 2],
    pub(super) len: usize,
}

/// The simplicial factor's structure, as the kernels of [`crate::updown`] take it.
pub(super) struct FactorStructure {
    pub(super) parent: Vec<usize>,
    /// The last column of each column's fundamental supernode.
    pub(super) supernode_end: Vec<u32>,
    pub(super) col_ptr: Vec<usize>,
    /// The factor's pattern with 32-bit indices (the passes over the factor are memory
    /// bound: narrower indices move less); its row indices serve every kernel here.
    pub(super) pattern: SymbolicSparseColMat<u32>,
}

impl FactorStructure {
    /// The entries of the columns on the elimination-tree path from `first` to the root.
    pub(super) fn path_entries(&self, first: usize) -> u64 {
        let mut entries = 0;
        let mut j = first;
        while j != ROOT {
            entries += (self.col_ptr[j + 1] - self.col_ptr[j]) as u64;
            j = self.parent[j];
        }
        entries
    }

    /// The structure, for the kernels.
    pub(super) fn factor(&self) -> SimplicialFactor<'_> {
        SimplicialFactor {
            col_ptr: &self.col_ptr,
            row_idx: self.pattern.row_idx(),
            parent: &self.parent,
            supernode_end: &self.supernode_end,
        }
    }
}

/// What rank-1 updating needs besides the factor.
pub(super) struct UpdateState {
    /// A numeric factorisation's cost in the unit of [`Self::refactoring_is_cheaper`]:
    /// one factor entry one rank-1 change streams.
    pub(super) refactor_cost: f64,
    pub(super) structure: FactorStructure,
    /// Permuted position of each original dof.
    pub(super) position: Vec<usize>,
    pub(super) work: Workspace,
    pub(super) since_refactor: usize,
    /// The last unit-load solution in the factor's (permuted) order, when it belongs
    /// to the matrix the factor had before the pending changes.
    pub(super) last: Option<Vec<f64>>,
    /// `(K_before − K_now) x_last` of the pending changes: (permuted row, value).
    pub(super) correction: Vec<(usize, f64)>,
    /// Corrections since the last full solve.
    pub(super) corrections: usize,
    /// `L⁻¹ r` of the pending correction along its elimination-tree path, when it
    /// comes from one change: the update computes it (see [`rank_one`]), so the
    /// correction skips its forward solve.
    pub(super) forward: Vec<(usize, f64)>,
    pub(super) forward_ready: bool,
    /// The search's forward solution `y = L⁻¹ b`, lent for a change: a fused change
    /// keeps it current (see [`rank_one`]).
    pub(super) search_forward: Option<Vec<f64>>,
    /// Scratch: the elimination-tree reach of the correction, its marks, a dense vector
    /// (zero between corrections).
    pub(super) reach: Vec<usize>,
    pub(super) marked: Vec<bool>,
    pub(super) dense: Vec<f64>,
    /// Scratch of [`solve_transposed`].
    pub(super) gathered: Vec<f64>,
    /// Scratch of [`rank_many`]: a work vector per change of a block (made on the first
    /// batch of changes) and the columns' marks (zero between calls).
    pub(super) works: Vec<Workspace>,
    pub(super) marks: Vec<u8>,
}

/// What the search for the next quasi-static break has done since the backend was built
/// (see [`SparseCholesky::search_counts`]): the profile of a run's breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SearchCounts {
    /// Factor columns solved (a full solve counts every column).
    pub columns_solved: u64,
    /// Factor entries the backward solves read.
    pub entries_read: u64,
    /// The factor's columns and stored entries: one full backward solve reads these.
    pub columns: u64,
    /// The factor's stored entries.
    pub factor_entries: u64,
}

impl SparseCholesky {
    /// The search's counters since the backend was built.
    pub fn search_counts(&self) -> SearchCounts {
        let factor = self.updates.factor();
        SearchCounts {
            columns_solved: self.search.columns_solved,
            entries_read: self.search.entries_read,
            columns: factor.parent.len() as u64,
            factor_entries: factor.col_ptr[factor.parent.len()] as u64,
        }
    }

    /// The factor entries on the elimination-tree path from `spring`'s first column to
    /// the root: what any backward solve must read to know the spring's elongation
    /// (each column's value needs every column above it), so the least an exact search
    /// for the next break can read when that spring is the one it finds.
    pub fn path_entries(&self, spring: SpringId) -> u64 {
        spring_start(&self.factor.pattern, &self.updates.position, spring)
            .map_or(0, |first| self.updates.structure.path_entries(first))
    }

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
            let name = match settings.ordering {
                FillOrdering::Amd => BackendKind::Cholesky,
                FillOrdering::NestedDissection => BackendKind::CholeskyNd,
            }
            .name();
            let factor = Factor::analyse(
                pattern,
                name,
                Layout::Simplicial {
                    through_blocks,
                    ordering: settings.ordering,
                },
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
    pub(super) fn factorise(&mut self, network: &Network) -> Result<(), SolverError> {
        self.factor.factorise(network)?;
        self.restart_updates();
        Ok(())
    }

    /// A fresh factor: no modifications since, no solution to correct.
    pub(super) fn restart_updates(&mut self) {
        self.search.deactivate();
        self.updates.since_refactor = 0;
        self.updates.last = None;
        self.updates.clear_pending();
    }
}

impl LinearBackend for SparseCholesky {
    fn name(&self) -> &'static str {
        self.factor.name
    }

    fn load(&mut self, network: &Network) -> Result<(), SolverError> {
        self.search.deactivate();
        self.updates.last = None;
        self.updates.clear_pending();
        if self.factor.load(network)? {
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

/// Exact whatever the record: `record` is not read.
impl MostLoadedSearch for SparseCholesky {
    fn most_loaded_spring(
        &mut self,
        network: &Network,
        _record: f64,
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
pub(super) fn change_starts<'a>(
    pattern: &'a SparsityPattern,
    position: &'a [usize],
    removal: &'a Removal,
) -> impl Iterator<Item = usize> + 'a {
    let grounds = removal.detached_nodes.iter().map(|&d| Some(position[d]));
    let cuts = removal
        .deactivated_springs
        .iter()
        .map(|&s| spring_start(pattern, position, s));
    grounds.chain(cuts).flatten()
}

/// A spring's first column in the factor's order (the lower of its ends' columns; none
/// for a spring between the two bars).
fn spring_start(pattern: &SparsityPattern, position: &[usize], spring: SpringId) -> Option<usize> {
    let (a, b) = pattern.spring_dofs(spring);
    [a, b].into_iter().flatten().map(|d| position[d]).min()
}

/// The first column (in the factor's order) that a removal's rank-1 changes touch:
/// where their elimination-tree path starts.
pub(super) fn removal_start(
    pattern: &SparsityPattern,
    position: &[usize],
    removal: &Removal,
) -> Option<usize> {
    change_starts(pattern, position, removal).min()
}

impl UpdateState {
    /// The factor's structure, for the kernels.
    pub(super) fn factor(&self) -> SimplicialFactor<'_> {
        self.structure.factor()
    }

    pub(super) fn new(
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
    pub(super) fn refactoring_is_cheaper(
        &self,
        pattern: &SparsityPattern,
        removal: &Removal,
    ) -> bool {
        let mut entries = 0.0;
        for first in change_starts(pattern, &self.position, removal) {
            // Exact: entry counts are far below 2⁵³.
            entries += self.structure.path_entries(first) as f64;
            if entries > self.refactor_cost {
                return true;
            }
        }
        false
    }

    /// Drops the pending correction (a fresh solution or factor makes it moot).
    pub(super) fn clear_pending(&mut self) {
        self.correction.clear();
        self.forward_ready = false;
    }

    /// Turns the last solution `x` into the one for the current factor, written to
    /// `displacement` (original order): `x + K⁻¹ r` with `r = (K_before − K_now) x`
    /// (`K_before x = b`), which is nonzero only on the dofs the changes touched. The
    /// forward solve visits only their elimination-tree reach (a few columns); the
    /// backward solve is the full one. The scratch vector is zero between calls.
    pub(super) fn correct(&mut self, values: &[f64], displacement: &mut [f64]) {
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
    pub(super) fn forward_over_reach(&mut self, values: &[f64]) {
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
    pub(super) fn backward_into(&mut self, values: &[f64], last: &mut [f64]) {
        let factor = self.structure.factor();
        solve_transposed(&factor, values, &mut self.dense, &mut self.gathered);
        for (x, y) in last.iter_mut().zip(self.dense.iter_mut()) {
            *x += *y;
            *y = 0.0;
        }
    }

    /// Records one change, alone in its removal, for the next correction and applies it
    /// to the factor; false (and no solution to correct) when a downdate turns indefinite.
    pub(super) fn apply_change(&mut self, c: &Change, values: &mut [f64]) -> bool {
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
    pub(super) fn record(&mut self, sigma: f64, w: &[(usize, f64)]) -> Option<f64> {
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
    pub(super) fn apply(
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
    pub(super) fn apply_block(&mut self, changes: &[Change], values: &mut [f64]) -> bool {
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
