//! The updating Cholesky backend's search for the next quasi-static break: the unit-load
//! solution is kept exact only where it can matter for the largest `|f_s| / f_c,s`,
//! and bounded everywhere else.
//!
//! With the factor in postorder, the subtree of elimination-tree node `j` is the range
//! `j + 1 − size(j) ..= j`, and its rows couple to the rest only through `pat(j)` (the
//! off-diagonal rows of column `j`, all ancestors). The stiffness matrix is an
//! M-matrix (springs of any positive stiffness, grounded by the bottom bar; inactive dofs have a unit
//! diagonal and no coupling, and stay at 0), so after a change elsewhere the change `δ`
//! of the solution on a subtree `D` solves `K_DD δ_D = −K_D,pat δ_pat`: by the discrete
//! maximum principle it lies within the hull of `δ` over `pat(j)`, and of 0 too when
//! the subtree has a spring to the bottom bar. Every node carries a widening
//! `w`: the accumulated width of those hulls since it was last solved, so that every
//! force of a spring it owns (the spring's end eliminated first) has changed by at
//! most the sum of `w` over its chain of unsolved ancestors. Per subtree, `bound`
//! keeps an upper bound of every owned spring's ratio, which a widening `w` raises by
//! `slope × w`, `slope` the largest `k_s / f_c,s` of the subtree's active springs
//! (recomputed wherever the subtree's root is solved, as every node on a broken
//! spring's path to the root is).
//!
//! After each break the backward solve sweeps down from the root and skips every
//! subtree whose bound stays below the largest ratio of the last state; then any
//! skipped subtree whose bound reaches the largest exact ratio (less a margin for
//! rounding) is solved after all, so the spring found is the one a full solve and a
//! scan give. The forward solution `y = L⁻¹ b` changes only on the changed path, where
//! the rank-1 update itself keeps it current (see [`crate::updown::rank_one`]).

use crate::updown::{ROOT, SimplicialFactor, children, prefix_sums};
use thermofrac_model::{Network, SparsityPattern, SpringId};

/// Relative margin, below the largest exact ratio, from which a bounded subtree is
/// solved after all: far above the rounding of the solves (about `1e-13` of the
/// largest force here), far below any physical difference of ratios.
const BOUND_MARGIN: f64 = 1e-8;

/// Subtrees of at most this many nodes are always solved: bounding one reads about as
/// much of the factor as solving it.
const ALWAYS_SOLVED_UP_TO: u32 = 8;

/// One spring as the search sees it: its id and its ends in the factor's order, the
/// owner (eliminated first) and the other end (`n`, the fixed bottom bar, where the
/// displacement is the zero kept after the last dof).
#[derive(Clone, Copy)]
struct OwnedSpring {
    id: u32,
    owner: u32,
    other: u32,
}

/// A subtree skipped by a sweep, with its widening and bound from before (restored
/// when a later sweep reaches it after all).
#[derive(Clone, Copy)]
struct Skipped {
    node: u32,
    widening: f64,
    bound: f64,
}

/// The search state of one lattice pattern (see the module documentation).
pub struct Search {
    parent: Vec<usize>,
    /// The top bar's column (where the unit load acts).
    top: usize,
    /// Subtree sizes (postorder: node `j`'s subtree ends at `j`).
    size: Vec<u32>,
    /// Whether the subtree holds a spring to the bottom bar (where the solution is
    /// held at 0: the maximum principle then includes 0).
    grounded: Vec<bool>,
    child_ptr: Vec<u32>,
    children: Vec<u32>,
    owned_ptr: Vec<u32>,
    owned: Vec<OwnedSpring>,
    /// Whether the state below belongs to the network last loaded or modified.
    active: bool,
    /// `k_s / f_c,s` of each owned spring, in the order of `owned`: an elongation change
    /// of `Δ` changes its ratio by at most this × `Δ`.
    owned_slope: Vec<f64>,
    /// `L⁻¹ b` in the factor's order.
    y: Vec<f64>,
    /// The solution in the factor's order, exact where `solved_at` is the current
    /// state; one more entry, the bottom bar's zero.
    x: Vec<f64>,
    /// During a sweep: each solved node's value in the state before, and its change.
    previous: Vec<f64>,
    change: Vec<f64>,
    widening: Vec<f64>,
    bound: Vec<f64>,
    /// The largest `k_s / f_c,s` of the active springs the subtree owns, when its root
    /// was last solved (springs only break, so it stays an upper bound): how fast a
    /// widening raises the subtree's ratios.
    slope: Vec<f64>,
    /// The largest ratio of the springs each node owns, when it was last solved.
    ratio: Vec<f64>,
    solved_at: Vec<u32>,
    on_path: Vec<u32>,
    /// The current state (each sweep starts a new one).
    state: u32,
    /// Nodes solved in the current state, and the unsolved subtrees hanging off them.
    solved: Vec<u32>,
    skipped: Vec<Skipped>,
    largest: f64,
    /// Sweeps since the last full solve.
    pub sweeps: usize,
    /// Factor columns solved since the backend was built.
    pub columns_solved: u64,
    /// Factor entries the backward solves read since the backend was built (with the
    /// columns solved twice, for their value in the state before, counted twice).
    pub entries_read: u64,
}

impl Search {
    /// The static part for a factor in postorder; `position[d]` is dof `d`'s column.
    pub fn new(
        pattern: &SparsityPattern,
        factor: &SimplicialFactor<'_>,
        position: &[usize],
    ) -> Self {
        let n = factor.parent.len();
        let mut size = vec![1u32; n];
        for j in 0..n {
            let p = factor.parent[j];
            if p != ROOT {
                debug_assert!(p > j && j + 1 >= size[j] as usize);
                size[p] += size[j];
            }
        }
        let (child_ptr, children) = children(factor.parent);
        let column = |d: Option<usize>| d.map_or(n, |d| position[d]);
        let springs: Vec<OwnedSpring> = (0..pattern.spring_count())
            .map(|s| {
                let (a, b) = pattern.spring_dofs(s);
                let (a, b) = (column(a), column(b));
                OwnedSpring {
                    id: s as u32,
                    owner: a.min(b) as u32,
                    other: a.max(b) as u32,
                }
            })
            .collect();
        let mut owned_count = vec![0u32; n + 1];
        for s in &springs {
            owned_count[s.owner as usize + 1] += 1;
        }
        let owned_ptr = prefix_sums(owned_count);
        let mut fill = owned_ptr.clone();
        let mut owned = springs.clone();
        for s in springs {
            owned[fill[s.owner as usize] as usize] = s;
            fill[s.owner as usize] += 1;
        }
        let mut grounded = vec![false; n];
        for s in &owned {
            grounded[s.owner as usize] |= s.other as usize == n;
        }
        for j in 0..n {
            let p = factor.parent[j];
            if p != ROOT && grounded[j] {
                grounded[p] = true;
            }
        }
        Self {
            parent: factor.parent.to_vec(),
            grounded,
            top: position[pattern.top_dof()],
            size,
            child_ptr,
            children,
            owned_ptr,
            owned,
            active: false,
            owned_slope: Vec::new(),
            y: vec![0.0; n],
            x: vec![0.0; n + 1],
            previous: vec![0.0; n],
            change: vec![0.0; n],
            widening: vec![0.0; n],
            bound: vec![0.0; n],
            slope: vec![0.0; n],
            ratio: vec![0.0; n],
            solved_at: vec![0; n],
            on_path: vec![0; n],
            state: 0,
            solved: Vec::new(),
            skipped: Vec::new(),
            largest: 0.0,
            sweeps: 0,
            columns_solved: 0,
            entries_read: 0,
        }
    }

    /// Whether the state belongs to the network last loaded or modified.
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// Forgets the state (a new network, a fresh factor, a full solve elsewhere).
    pub fn deactivate(&mut self) {
        self.active = false;
    }

    /// Lends the solution in the factor's order (exact on the path of a change about
    /// to be made, after [`Self::solve_path`]); [`Self::give_back`] returns it.
    pub fn lend_solution(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.x)
    }

    /// Lends the forward solution `y = L⁻¹ b` in the factor's order, for the rank-1
    /// update to keep current; [`Self::take_forward_back`] returns it.
    pub fn lend_forward(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.y)
    }

    /// Takes the lent forward solution back.
    pub fn take_forward_back(&mut self, y: Vec<f64>) {
        self.y = y;
    }

    /// Takes the lent solution back (`None`: it was lost with a failed update, and the
    /// state is void).
    pub fn give_back(&mut self, solution: Option<Vec<f64>>) {
        match solution {
            Some(x) => self.x = x,
            None => {
                self.x = vec![0.0; self.y.len() + 1];
                self.active = false;
            }
        }
    }

    /// Solves everything from scratch: `y = L⁻¹ b` with `b` the unit load (on the top
    /// bar), then every column.
    pub fn solve_fully(
        &mut self,
        factor: &SimplicialFactor<'_>,
        values: &[f64],
        network: &Network,
    ) {
        let n = self.y.len();
        let thresholds = network.thresholds().values();
        let stiffnesses = network.stiffnesses().map(|k| k.values());
        self.owned_slope.clear();
        self.owned_slope.extend(self.owned.iter().map(|s| {
            let id = s.id as usize;
            stiffnesses.map_or(1.0, |k| k[id]) / thresholds[id]
        }));
        self.y.fill(0.0);
        self.y[self.top] = network.lattice().load_columns() as f64;
        for j in 0..n {
            let (start, end) = (factor.col_ptr[j], factor.col_ptr[j + 1]);
            let yj = self.y[j] / values[start];
            self.y[j] = yj;
            for (&row, &l) in factor.row_idx[start + 1..end]
                .iter()
                .zip(&values[start + 1..end])
            {
                self.y[row as usize] -= l * yj;
            }
        }
        self.state += 1;
        self.solved.clear();
        self.skipped.clear();
        self.entries_read += factor.col_ptr[n] as u64;
        for j in (0..n).rev() {
            self.x[j] = backward_column(factor, values, &self.y, &self.x, j);
            self.widening[j] = 0.0;
            self.solved_at[j] = self.state;
            self.solved.push(j as u32);
        }
        self.x[n] = 0.0;
        self.largest = 0.0;
        self.finish_solved(0, network);
        self.sweeps = 0;
        self.active = true;
    }

    /// Solves the unsolved nodes of the path from `start` to the root, so that the
    /// solution is exact there before a change on that path.
    pub fn solve_path(&mut self, factor: &SimplicialFactor<'_>, values: &[f64], start: usize) {
        let mut path = Vec::new();
        let mut j = start;
        while j != ROOT && self.solved_at[j] != self.state {
            path.push(j);
            j = self.parent[j];
        }
        for &j in path.iter().rev() {
            self.entries_read += column_length(factor, j);
            self.x[j] = backward_column(factor, values, &self.y, &self.x, j);
            self.solved_at[j] = self.state;
            self.push_widening(j);
        }
        self.columns_solved += path.len() as u64;
    }

    /// After one rank-1 change on the path `path` (the update has kept `y` current, see
    /// [`Self::lend_forward`]): sweeps the backward solve down from the root, skipping the
    /// subtrees that cannot hold the next break (see the module documentation).
    pub fn after_change(
        &mut self,
        factor: &SimplicialFactor<'_>,
        values: &[f64],
        path: impl Iterator<Item = usize>,
        network: &Network,
    ) {
        let next = self.state + 1;
        for j in path {
            self.on_path[j] = next;
        }
        self.solved.clear();
        self.skipped.clear();
        self.sweep(factor, values, self.y.len(), self.largest, next);
        self.state = next;
        self.sweeps += 1;
        self.largest = 0.0;
        self.finish_solved(0, network);
    }

    /// The backward solve of the subtree ending at `top − 1` (the whole tree from
    /// `top = n`) in state `next`, from the top down: a subtree off the changed path
    /// whose bound stays below `threshold` is skipped (its widening grows by the hull
    /// width of its pattern, see [`Self::hull_within`]); every other node is solved,
    /// together with its value in the state before when it had none (its change feeds
    /// the hulls of its children). The top node itself is always solved.
    fn sweep(
        &mut self,
        factor: &SimplicialFactor<'_>,
        values: &[f64],
        top: usize,
        threshold: f64,
        next: u32,
    ) {
        let bottom = top - self.size[top - 1] as usize;
        let mut above = top;
        while above > bottom {
            let j = above - 1;
            if j + 1 != top && self.on_path[j] != next && self.size[j] > ALWAYS_SOLVED_UP_TO {
                let slack = (threshold - self.bound[j]) / self.slope[j];
                let widen = if slack > 0.0 {
                    self.hull_within(factor, j, slack)
                } else {
                    None
                };
                if let Some(widen) = widen {
                    let bound = self.bound[j] + self.slope[j] * widen;
                    if bound < threshold {
                        self.skipped.push(Skipped {
                            node: j as u32,
                            widening: self.widening[j],
                            bound: self.bound[j],
                        });
                        self.widening[j] += widen;
                        self.bound[j] = bound;
                        above = j + 1 - self.size[j] as usize;
                        continue;
                    }
                }
            }
            let old = if self.solved_at[j] == next - 1 {
                self.x[j]
            } else {
                self.entries_read += column_length(factor, j);
                backward_column(factor, values, &self.y, &self.previous, j)
            };
            self.entries_read += column_length(factor, j);
            let new = backward_column(factor, values, &self.y, &self.x, j);
            self.previous[j] = old;
            self.change[j] = new - old;
            self.x[j] = new;
            self.solved_at[j] = next;
            self.push_widening(j);
            self.solved.push(j as u32);
            above = j;
        }
    }

    /// The next quasi-static break of the current state: sweeps again, with the
    /// largest exact ratio (less [`BOUND_MARGIN`]) as threshold, every skipped subtree
    /// whose bound reaches it, then picks the lowest id among the springs with that
    /// ratio.
    pub fn most_loaded(
        &mut self,
        factor: &SimplicialFactor<'_>,
        values: &[f64],
        network: &Network,
    ) -> Option<(SpringId, f64)> {
        let mut k = 0;
        let mut swept = false;
        while k < self.skipped.len() {
            let skipped = self.skipped[k];
            k += 1;
            let r = skipped.node as usize;
            let threshold = self.largest * (1.0 - BOUND_MARGIN);
            if self.bound[r] < threshold {
                continue;
            }
            // Undo the skip: the subtree is swept as if it had been reached.
            self.widening[r] = skipped.widening;
            self.bound[r] = skipped.bound;
            let first = self.solved.len();
            self.sweep(factor, values, r + 1, threshold, self.state);
            self.finish_solved(first, network);
            swept = true;
        }
        if swept {
            // Tighten the bounds of every solved node: the solved list runs parents
            // before children, so backwards it meets children first.
            for k in (0..self.solved.len()).rev() {
                self.update_bound(self.solved[k] as usize);
            }
        }
        if self.largest <= 0.0 {
            return None;
        }
        let thresholds = network.thresholds().values();
        let stiffnesses = network.stiffnesses().map(|k| k.values());
        let active = network.active_mask();
        let mut best: Option<SpringId> = None;
        for &j in &self.solved {
            let j = j as usize;
            if self.ratio[j] != self.largest {
                continue;
            }
            for s in self.owned_springs(j) {
                let id = s.id as usize;
                if active[id]
                    && self.spring_ratio(s, stiffnesses, thresholds[id]) == self.largest
                    && best.is_none_or(|b| id < b)
                {
                    best = Some(id);
                }
            }
        }
        best.map(|s| (s, self.largest))
    }

    /// The subtrees left unsolved in the current state: their columns and bound.
    #[cfg(test)]
    pub fn unsolved_subtrees(&self) -> Vec<(std::ops::Range<usize>, f64)> {
        self.skipped
            .iter()
            .map(|s| s.node as usize)
            .filter(|&r| self.solved_at[r] != self.state)
            .map(|r| (r + 1 - self.size[r] as usize..r + 1, self.bound[r]))
            .collect()
    }

    /// The subtrees skipped by the sweeps of the current state (some then swept after
    /// all): their columns (the root last) and whether they hold a spring to the
    /// bottom bar.
    #[cfg(test)]
    pub fn skipped_roots(&self) -> Vec<(std::ops::Range<usize>, bool)> {
        self.skipped
            .iter()
            .map(|s| s.node as usize)
            .map(|r| (r + 1 - self.size[r] as usize..r + 1, self.grounded[r]))
            .collect()
    }

    /// The width the sweep gives the hull of a node's pattern (see [`Self::hull_within`]).
    #[cfg(test)]
    pub fn hull_width(&self, factor: &SimplicialFactor<'_>, j: usize) -> f64 {
        self.hull_within(factor, j, f64::INFINITY).unwrap()
    }

    /// For an unsolved node: the state in which it was last solved, and the widening
    /// summed over it and its unsolved ancestors — by the maximum principle, the most
    /// the force of a spring it owns has changed since.
    #[cfg(test)]
    pub fn unsolved_node(&self, j: usize) -> (u32, f64) {
        let mut widening = 0.0;
        let mut u = j;
        while u != ROOT && self.solved_at[u] != self.state {
            widening += self.widening[u];
            u = self.parent[u];
        }
        (self.solved_at[j], widening)
    }

    /// For an unsolved node, the bound the maximum principle gives its own springs:
    /// their largest ratio when it was last solved, plus the widening of it and of each
    /// unsolved ancestor (see [`Self::unsolved_node`]) times that subtree's slope.
    #[cfg(test)]
    pub fn node_bound(&self, j: usize) -> f64 {
        let mut bound = self.ratio[j];
        let mut u = j;
        while u != ROOT && self.solved_at[u] != self.state {
            bound += self.slope[u] * self.widening[u];
            u = self.parent[u];
        }
        bound
    }

    /// The next break as a full backward solve from the same `y` and a scan of every
    /// active spring give (the same tie rule, the lowest id): what
    /// [`Self::most_loaded`] must find, to the bit.
    #[cfg(test)]
    pub fn scanned(
        &self,
        factor: &SimplicialFactor<'_>,
        values: &[f64],
        network: &Network,
    ) -> Option<(SpringId, f64)> {
        let n = self.y.len();
        let mut x = vec![0.0; n + 1];
        for j in (0..n).rev() {
            x[j] = backward_column(factor, values, &self.y, &x, j);
        }
        let thresholds = network.thresholds().values();
        let stiffnesses = network.stiffnesses().map(|k| k.values());
        let mut best: Option<(SpringId, f64)> = None;
        for s in self
            .owned
            .iter()
            .filter(|s| network.active_mask()[s.id as usize])
        {
            let (id, r) = (
                s.id as usize,
                ratio_in(&x, s, stiffnesses, thresholds[s.id as usize]),
            );
            if best.is_none_or(|(b, q)| r > q || (r == q && id < b)) {
                best = Some((id, r));
            }
        }
        best.filter(|&(_, r)| r > 0.0)
    }

    /// The current state.
    #[cfg(test)]
    pub fn state(&self) -> u32 {
        self.state
    }

    /// Ratios and bounds of the nodes solved from `solved[first]` on (children before
    /// parents), and the largest exact ratio.
    fn finish_solved(&mut self, first: usize, network: &Network) {
        for k in (first..self.solved.len()).rev() {
            let j = self.solved[k] as usize;
            let (ratio, own_slope) = self.owned_ratio(j, network);
            self.ratio[j] = ratio;
            let (first, last) = (self.child_ptr[j] as usize, self.child_ptr[j + 1] as usize);
            self.slope[j] = self.children[first..last]
                .iter()
                .fold(own_slope, |m, &c| m.max(self.slope[c as usize]));
            self.update_bound(j);
            self.largest = self.largest.max(self.ratio[j]);
        }
        self.columns_solved += (self.solved.len() - first) as u64;
    }

    /// A solved node's bound: its own largest ratio or its children's bounds.
    fn update_bound(&mut self, j: usize) {
        let (first, last) = (self.child_ptr[j] as usize, self.child_ptr[j + 1] as usize);
        self.bound[j] = self.children[first..last]
            .iter()
            .fold(self.ratio[j], |m, &c| m.max(self.bound[c as usize]));
    }

    /// Hands node `j`'s widening (it was just solved) down to its children.
    fn push_widening(&mut self, j: usize) {
        let w = std::mem::take(&mut self.widening[j]);
        if w == 0.0 {
            return;
        }
        let (first, last) = (self.child_ptr[j] as usize, self.child_ptr[j + 1] as usize);
        for &c in &self.children[first..last] {
            self.widening[c as usize] += w;
            self.bound[c as usize] += self.slope[c as usize] * w;
        }
    }

    /// Whether the hull of `δ` over `pat(j)` (and 0 when the subtree of `j` holds a
    /// spring to the bottom bar), which contains `δ` on the subtree, is narrower than
    /// `slack`; its width if so. Stops reading the pattern once it is not.
    fn hull_within(&self, factor: &SimplicialFactor<'_>, j: usize, slack: f64) -> Option<f64> {
        let rows = &factor.row_idx[factor.col_ptr[j] + 1..factor.col_ptr[j + 1]];
        let first = if self.grounded[j] {
            0.0
        } else {
            rows.first().map_or(0.0, |&r| self.change[r as usize])
        };
        let (mut lo, mut hi) = (first, first);
        for chunk in rows.chunks(8) {
            for &r in chunk {
                let d = self.change[r as usize];
                lo = if d < lo { d } else { lo };
                hi = if d > hi { d } else { hi };
            }
            if hi - lo >= slack {
                return None;
            }
        }
        Some(hi - lo)
    }

    fn owned_springs(&self, j: usize) -> &[OwnedSpring] {
        &self.owned[self.owned_ptr[j] as usize..self.owned_ptr[j + 1] as usize]
    }

    /// `|f_s| / f_c,s` from the current solution (see [`ratio_in`]).
    fn spring_ratio(&self, s: &OwnedSpring, stiffnesses: Option<&[f64]>, threshold: f64) -> f64 {
        ratio_in(&self.x, s, stiffnesses, threshold)
    }

    /// The largest ratio and the largest `k_s / f_c,s` of the active springs node `j`
    /// owns.
    fn owned_ratio(&self, j: usize, network: &Network) -> (f64, f64) {
        let thresholds = network.thresholds().values();
        let stiffnesses = network.stiffnesses().map(|k| k.values());
        let active = network.active_mask();
        let range = self.owned_ptr[j] as usize..self.owned_ptr[j + 1] as usize;
        self.owned[range.clone()]
            .iter()
            .zip(&self.owned_slope[range])
            .filter(|(s, _)| active[s.id as usize])
            .fold((0.0, 0.0), |(ratio, slope), (s, &k)| {
                let r = self.spring_ratio(s, stiffnesses, thresholds[s.id as usize]);
                (ratio.max(r), slope.max(k))
            })
    }
}

/// `|f_s| / f_c,s` from the solution `x`, `f_s = k_s` × the elongation (`stiffnesses`
/// `None`: all 1), rounded as the full solve's forces are.
fn ratio_in(x: &[f64], s: &OwnedSpring, stiffnesses: Option<&[f64]>, threshold: f64) -> f64 {
    let elongation = x[s.other as usize] - x[s.owner as usize];
    match stiffnesses {
        None => elongation.abs() / threshold,
        Some(k) => (k[s.id as usize] * elongation).abs() / threshold,
    }
}

/// The entries of factor column `j`, its diagonal included.
fn column_length(factor: &SimplicialFactor<'_>, j: usize) -> u64 {
    (factor.col_ptr[j + 1] - factor.col_ptr[j]) as u64
}

/// `x_j = (y_j − Σ_{i ∈ pat(j)} L_ij x_i) / L_jj`: one column of the backward solve,
/// from the values `x` of the ancestors.
fn backward_column(
    factor: &SimplicialFactor<'_>,
    values: &[f64],
    y: &[f64],
    x: &[f64],
    j: usize,
) -> f64 {
    let (start, end) = (factor.col_ptr[j], factor.col_ptr[j + 1]);
    let sum = gathered_dot(&factor.row_idx[start + 1..end], &values[start + 1..end], x);
    (y[j] - sum) / values[start]
}

/// `Σ_k values[k] x[rows[k]]` with four independent partial sums (a single running
/// sum would wait on each addition), combined in a fixed order.
fn gathered_dot(rows: &[u32], values: &[f64], x: &[f64]) -> f64 {
    let mut sums = [0.0f64; 4];
    let mut row_chunks = rows.chunks_exact(4);
    let mut value_chunks = values.chunks_exact(4);
    for (r, l) in (&mut row_chunks).zip(&mut value_chunks) {
        for k in 0..4 {
            sums[k] += l[k] * x[r[k] as usize];
        }
    }
    let rest = row_chunks
        .remainder()
        .iter()
        .zip(value_chunks.remainder())
        .fold(0.0, |m, (&r, &l)| m + l * x[r as usize]);
    (sums[0] + sums[1]) + (sums[2] + sums[3]) + rest
}
