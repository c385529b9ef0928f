//! Rank-1 update and downdate of a simplicial Cholesky factor on its fixed pattern
//! (Davis & Hager's method, in the column-oriented form of CSparse's `cs_updown`), and
//! the factor's transposed triangular solve, both by fundamental supernode.

/// A simplicial lower factor `L` in compressed columns, diagonal first in each column
/// (faer's layout); `parent[j]` is column `j`'s parent in the elimination tree.
pub struct SimplicialFactor<'a> {
    /// Column pointers.
    pub col_ptr: &'a [usize],
    /// Row indices (the diagonal first, then increasing), 32-bit: the factor is large
    /// and its passes are memory bound.
    pub row_idx: &'a [u32],
    /// Elimination-tree parents (`usize::MAX` at a root).
    pub parent: &'a [usize],
    /// The last column of each column's fundamental supernode (see [`supernode_ends`]).
    pub supernode_end: &'a [u32],
}

impl SimplicialFactor<'_> {
    /// Rows of column `j` below its diagonal.
    fn rows_below(&self, j: usize) -> &[u32] {
        &self.row_idx[self.col_ptr[j] + 1..self.col_ptr[j + 1]]
    }
}

/// For each column, the last column of its fundamental supernode: columns `j, j + 1`
/// share one when `j + 1` is `j`'s parent and column `j` has one entry more. Column `c`
/// of a supernode ending at `e` then holds the rows `c + 1 ..= e` (one run) and below
/// them the rows of column `e` (the supernode's pattern, shared by its columns) — the
/// split the update kernels use to work on contiguous slices only.
pub fn supernode_ends(col_ptr: &[usize], parent: &[usize]) -> Vec<u32> {
    let n = parent.len();
    let mut end = vec![0u32; n];
    for j in (0..n).rev() {
        let joins = j + 1 < n
            && parent[j] == j + 1
            && col_ptr[j + 1] - col_ptr[j] == col_ptr[j + 2] - col_ptr[j + 1] + 1;
        end[j] = if joins { end[j + 1] } else { j as u32 };
    }
    end
}

/// Scratch of one rank-1 change: a dense work vector of the factor's dimension, and its
/// rows of the current supernode's pattern gathered into one run.
pub struct Workspace {
    dense: Vec<f64>,
    gathered: Vec<f64>,
}

impl Workspace {
    /// Scratch for a factor of dimension `n`.
    pub fn new(n: usize) -> Self {
        Self {
            dense: vec![0.0; n],
            gathered: Vec::new(),
        }
    }

    /// Starts a change `w` whose path starts at `first`: zero on the path, then `w`.
    fn start(&mut self, factor: &SimplicialFactor<'_>, w: &[(usize, f64)], first: usize) {
        let mut j = first;
        while j != ROOT {
            self.dense[j] = 0.0;
            j = factor.parent[j];
        }
        for &(r, v) in w {
            self.dense[r] += v;
        }
    }

    /// Gathers the work at a supernode's pattern.
    fn gather(&mut self, pattern: &[u32]) {
        self.gathered.clear();
        self.gathered
            .extend(pattern.iter().map(|&r| self.dense[r as usize]));
    }

    /// Writes the gathered work back.
    fn scatter(&mut self, pattern: &[u32]) {
        for (&r, &g) in pattern.iter().zip(&self.gathered) {
            self.dense[r as usize] = g;
        }
    }
}

/// No parent: a root of the elimination tree.
pub const ROOT: usize = usize::MAX;

/// Elimination-tree parents of a simplicial pattern (diagonal first in each column):
/// the parent of column `j` is its first off-diagonal row.
pub fn elimination_tree(col_ptr: &[usize], row_idx: &[usize]) -> Vec<usize> {
    (0..col_ptr.len() - 1)
        .map(|j| {
            if col_ptr[j + 1] > col_ptr[j] + 1 {
                row_idx[col_ptr[j] + 1]
            } else {
                ROOT
            }
        })
        .collect()
}

/// Running sums in place: counts per slot (shifted by one) become compressed-list
/// pointers.
pub fn prefix_sums(mut counts: Vec<u32>) -> Vec<u32> {
    for k in 1..counts.len() {
        counts[k] += counts[k - 1];
    }
    counts
}

/// The children of every elimination-tree node, in increasing order, as compressed
/// lists: node `j`'s are `children[ptr[j]..ptr[j + 1]]`. Returns `(ptr, children)`.
pub fn children(parent: &[usize]) -> (Vec<u32>, Vec<u32>) {
    let n = parent.len();
    let mut counts = vec![0u32; n + 1];
    for &p in parent.iter().filter(|&&p| p != ROOT) {
        counts[p + 1] += 1;
    }
    let ptr = prefix_sums(counts);
    let mut fill = ptr.clone();
    let mut children = vec![0u32; ptr[n] as usize];
    for (j, &p) in parent.iter().enumerate().filter(|&(_, &p)| p != ROOT) {
        children[fill[p] as usize] = j as u32;
        fill[p] += 1;
    }
    (ptr, children)
}

/// Replaces `L` by the factor of `L Lᵀ + σ w wᵀ` (any real `σ`; a spring of stiffness
/// `k` leaves with `σ = −k`) in place. `w` is given by
/// its nonzeros `(row, value)`, whose rows must lie on the elimination-tree path from
/// the smallest one (true when `w wᵀ` fits in the pattern of `L Lᵀ`). `work` is a
/// dense scratch vector of the factor's dimension. With `solved`, also gives
/// `L_new⁻¹ w` (nonzero only on the path): the sweep computes `p = L_old⁻¹ w` and
/// `β_j² = β_{j−1}² + σ p_j²`, and `(L_new⁻¹ w)_j = p_j / (β_{j−1} β_j)`. Returns false,
/// leaving `values` unusable, when a downdate would make the matrix indefinite. With
/// `forward`, a forward solution `y = L_old⁻¹ b` becomes `L_new⁻¹ b` (it changes only on
/// the path): `L_new = L_old L̄` with `L̄` the factor of `I + σ p pᵀ`, whose entries are
/// `L̄_jj = β_j/β_{j−1}` and `L̄_ij = σ p_i p_j/(β_{j−1} β_j)`, so `L̄⁻¹ y` takes one
/// running sum along the path.
pub fn rank_one(
    factor: &SimplicialFactor<'_>,
    values: &mut [f64],
    sigma: f64,
    w: &[(usize, f64)],
    work: &mut Workspace,
    mut solved: Option<&mut Vec<(usize, f64)>>,
    mut forward: Option<&mut [f64]>,
) -> bool {
    let Some(first) = w.iter().map(|&(r, _)| r).min() else {
        return true;
    };
    work.start(factor, w, first);
    let mut beta = 1.0f64;
    // Σ_k p_k ỹ_k / (β_{k−1} β_k) over the path so far (for `forward`).
    let mut running = 0.0f64;
    let mut j = first;
    while j != ROOT {
        let last = factor.supernode_end[j] as usize;
        let pattern = factor.rows_below(last);
        work.gather(pattern);
        for c in j..=last {
            let (start, end) = (factor.col_ptr[c], factor.col_ptr[c + 1]);
            let before = beta;
            let Some(step) =
                ColumnStep::at_diagonal(&mut values[start], work.dense[c], sigma, &mut beta)
            else {
                return false;
            };
            let (own, shared) = values[start + 1..end].split_at_mut(last - c);
            step.apply(&mut work.dense[c + 1..=last], own);
            step.apply(&mut work.gathered, shared);
            let alpha = step.alpha;
            if let Some(solved) = solved.as_deref_mut() {
                solved.push((c, alpha / (before * beta)));
            }
            if let Some(y) = forward.as_deref_mut() {
                let yc = (y[c] - sigma * alpha * running) * (before / beta);
                y[c] = yc;
                running += alpha / (before * beta) * yc;
            }
        }
        work.scatter(pattern);
        j = factor.parent[last];
    }
    true
}

/// Most changes [`rank_many`] applies in one sweep.
pub const RANK_BLOCK: usize = 8;

/// Rows of a column that [`rank_many`] takes through every change of a block before
/// moving on (the tile and the changes' work rows for it stay in the first-level cache).
const TILE: usize = 256;

/// Applies the changes `σ_i w_i w_iᵀ` in order, as [`rank_one`] one after the other
/// would (without its `solved` and `forward` outputs), but in one sweep over the union
/// of their elimination-tree paths: each column, loaded once, takes every change whose
/// path holds it, in order. A change's step at column `j` reads only column `j` (as
/// the earlier changes left it) and its own work vector (as its own steps at earlier
/// columns left it), so the arithmetic and its order are those of the sequence — the
/// factor is bit for bit the same — while a batch of removals (an overload cascade)
/// streams the dense top of the factor once instead of once per change. Within a
/// column the diagonal takes the changes first (each needs only the diagonal the one
/// before left), then the entries below it take them tile by tile ([`TILE`] rows, every
/// entry still seeing the changes in order). At most [`RANK_BLOCK`] changes, one
/// `works` vector each; `marks` is a zero scratch vector of the factor's dimension
/// (left zero). False, leaving `values` unusable, when a downdate would make the
/// matrix indefinite.
// One function: the blocked kernel's loops share one column's state (diagonal, tiles,
// marks); split, every part would take all of it.
pub fn rank_many(
    factor: &SimplicialFactor<'_>,
    values: &mut [f64],
    changes: &[(f64, &[(usize, f64)])],
    works: &mut [Workspace],
    marks: &mut [u8],
) -> bool {
    assert!(changes.len() <= RANK_BLOCK.min(works.len()));
    let mut columns = Vec::new();
    for (i, ((_, w), work)) in changes.iter().zip(works.iter_mut()).enumerate() {
        let Some(first) = w.iter().map(|&(r, _)| r).min() else {
            continue;
        };
        work.start(factor, w, first);
        let mut j = first;
        while j != ROOT {
            if marks[j] == 0 {
                columns.push(j);
            }
            marks[j] |= 1 << i;
            j = factor.parent[j];
        }
    }
    // A parent's index exceeds its children's: ascending is a topological order, and
    // a supernode's columns on the paths are a run ending at its last column.
    columns.sort_unstable();
    let mut betas = [1.0f64; RANK_BLOCK];
    let mut steps = [(0usize, ColumnStep::default()); RANK_BLOCK];
    let mut next = 0;
    while next < columns.len() {
        let first = columns[next];
        let last = factor.supernode_end[first] as usize;
        next += last - first + 1;
        // Every change that enters the supernode passes its last column.
        let entering = marks[last];
        let pattern = factor.rows_below(last);
        for (i, work) in works.iter_mut().enumerate().take(changes.len()) {
            if entering & (1 << i) != 0 {
                work.gather(pattern);
            }
        }
        for c in first..=last {
            let mask = std::mem::take(&mut marks[c]);
            let start = factor.col_ptr[c];
            let mut taken = 0;
            for (i, (&(sigma, _), work)) in changes.iter().zip(works.iter()).enumerate() {
                if mask & (1 << i) == 0 {
                    continue;
                }
                let diagonal = &mut values[start];
                let Some(step) =
                    ColumnStep::at_diagonal(diagonal, work.dense[c], sigma, &mut betas[i])
                else {
                    // Leave the marks zero, the factor unusable.
                    for &j in &columns[next..] {
                        marks[j] = 0;
                    }
                    for c in c + 1..=last {
                        marks[c] = 0;
                    }
                    return false;
                };
                steps[taken] = (i, step);
                taken += 1;
            }
            let (own, shared) = values[start + 1..factor.col_ptr[c + 1]].split_at_mut(last - c);
            for (k, own) in own.chunks_mut(TILE).enumerate() {
                let first_row = c + 1 + k * TILE;
                for &(i, step) in &steps[..taken] {
                    step.apply(&mut works[i].dense[first_row..][..own.len()], own);
                }
            }
            for (k, shared) in shared.chunks_mut(TILE).enumerate() {
                for &(i, step) in &steps[..taken] {
                    step.apply(&mut works[i].gathered[k * TILE..][..shared.len()], shared);
                }
            }
        }
        for (i, work) in works.iter_mut().enumerate().take(changes.len()) {
            if entering & (1 << i) != 0 {
                work.scatter(pattern);
            }
        }
    }
    true
}

/// One change's step at one column of the sweep, from its diagonal: `L_jj` and `β`
/// are updated, and the coefficients that update the entries below follow.
#[derive(Clone, Copy, Default)]
struct ColumnStep {
    /// `α = w_j / L_jj` (before the step).
    alpha: f64,
    delta: f64,
    gamma: f64,
    /// An update (`σ > 0`) rather than a downdate.
    update: bool,
}

impl ColumnStep {
    /// The step at a column whose diagonal is `diagonal`, for a change whose work
    /// holds `w_j` there and whose running `β` is `beta` (`β_{j−1}` → `β_j`); `None`
    /// when the downdate turns indefinite there.
    fn at_diagonal(diagonal: &mut f64, w_j: f64, sigma: f64, beta: &mut f64) -> Option<Self> {
        let alpha = w_j / *diagonal;
        let before = *beta;
        let beta2_sq = before * before + sigma * alpha * alpha;
        if beta2_sq <= 0.0 || !beta2_sq.is_finite() {
            return None;
        }
        let beta2 = beta2_sq.sqrt();
        let update = sigma > 0.0;
        let (delta, gamma) = if update {
            (before / beta2, sigma * alpha / (beta2 * before))
        } else {
            (beta2 / before, sigma * alpha / (beta2 * before))
        };
        *diagonal = delta * *diagonal + if update { gamma * w_j } else { 0.0 };
        *beta = beta2;
        Some(Self {
            alpha,
            delta,
            gamma,
            update,
        })
    }

    /// Updates a run of entries of the column below its diagonal, `column`, and the
    /// change's work at their rows, `work` (as long).
    fn apply(&self, work: &mut [f64], column: &mut [f64]) {
        let Self {
            alpha,
            delta,
            gamma,
            ..
        } = *self;
        if self.update {
            for (w, l) in work.iter_mut().zip(column) {
                let w1 = *w;
                *w = w1 - alpha * *l;
                *l = delta * *l + gamma * w1;
            }
        } else {
            for (w, l) in work.iter_mut().zip(column) {
                let w2 = *w - alpha * *l;
                *w = w2;
                *l = delta * *l + gamma * w2;
            }
        }
    }
}

/// Columns whose sums [`solve_transposed`] runs side by side.
const SOLVE_GROUP: usize = 4;

/// Overwrites `x` with `L⁻ᵀ x`, with the arithmetic of faer's simplicial transposed
/// solve — `x_j ← (x_j − Σ L_ij x_i) · (1/L_jj)`, the sum taken from the last row up —
/// so the result is bit for bit faer's. Faster: a supernode's pattern is gathered once,
/// and the sums of [`SOLVE_GROUP`] neighbouring columns advance together over the rows
/// already solved (each sum is one dependent chain of additions), each finishing alone
/// over the rows the group solves. `gathered` is scratch.
pub fn solve_transposed(
    factor: &SimplicialFactor<'_>,
    values: &[f64],
    x: &mut [f64],
    gathered: &mut Vec<f64>,
) {
    let mut end = factor.parent.len();
    while end > 0 {
        let last = end - 1;
        let mut first = last;
        while first > 0 && factor.supernode_end[first - 1] as usize == last {
            first -= 1;
        }
        let pattern = factor.rows_below(last);
        gathered.clear();
        gathered.extend(pattern.iter().map(|&r| x[r as usize]));
        // Column c's entries: the diagonal, rows c + 1 ..= last, then the pattern.
        let own = |c: usize, r: usize| values[factor.col_ptr[c] + r - c];
        let shared = |c: usize| &values[factor.col_ptr[c] + 1 + last - c..factor.col_ptr[c + 1]];
        let mut top = last + 1;
        while top > first {
            let group = SOLVE_GROUP.min(top - first);
            let low = top - group;
            let mut sums = [0.0f64; SOLVE_GROUP];
            if group == SOLVE_GROUP {
                let columns: [&[f64]; SOLVE_GROUP] = std::array::from_fn(|t| shared(top - 1 - t));
                for k in (0..gathered.len()).rev() {
                    for t in 0..SOLVE_GROUP {
                        sums[t] += columns[t][k] * gathered[k];
                    }
                }
                for r in (top..=last).rev() {
                    for (t, sum) in sums.iter_mut().enumerate() {
                        *sum += own(top - 1 - t, r) * x[r];
                    }
                }
            } else {
                for (t, sum) in sums.iter_mut().enumerate().take(group) {
                    let c = top - 1 - t;
                    for (&l, &g) in shared(c).iter().zip(gathered.iter()).rev() {
                        *sum += l * g;
                    }
                    for r in (top..=last).rev() {
                        *sum += own(c, r) * x[r];
                    }
                }
            }
            for (t, mut sum) in sums.into_iter().enumerate().take(group) {
                let c = top - 1 - t;
                for r in (c + 1..top).rev() {
                    sum += own(c, r) * x[r];
                }
                x[c] = (x[c] - sum) * values[factor.col_ptr[c]].recip();
            }
            top = low;
        }
        end = first;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Applies `changes` to the factor values `start` one [`rank_one`] after another and
    /// in one [`rank_many`] sweep: the same values bit for bit, changed, marks left zero.
    fn sweep_equals_sequence(
        factor: &SimplicialFactor<'_>,
        start: &[f64],
        changes: &[(f64, &[(usize, f64)])],
    ) {
        let n = factor.parent.len();
        let mut sequential = start.to_vec();
        let mut work = Workspace::new(n);
        for &(sigma, w) in changes {
            assert!(rank_one(
                factor,
                &mut sequential,
                sigma,
                w,
                &mut work,
                None,
                None
            ));
        }
        let mut swept = start.to_vec();
        let mut works: Vec<Workspace> = (0..RANK_BLOCK).map(|_| Workspace::new(n)).collect();
        let mut marks = vec![0u8; n];
        assert!(rank_many(
            factor, &mut swept, changes, &mut works, &mut marks
        ));
        assert_eq!(swept, sequential);
        assert!(marks.iter().all(|&m| m == 0), "the marks are left zero");
        assert_ne!(swept, start);
    }

    /// Dense lower Cholesky of a small SPD matrix (test oracle).
    fn dense_cholesky(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = a.len();
        let mut l = vec![vec![0.0; n]; n];
        for j in 0..n {
            let d = a[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
            l[j][j] = d.sqrt();
            for i in j + 1..n {
                l[i][j] = (a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
            }
        }
        l
    }

    #[test]
    fn one_sweep_of_several_changes_is_the_sequence_bit_for_bit() {
        // Nodes 0–3 hang on 4, and 4 on 5: the elimination tree branches, so the
        // changes' paths share only their top (4 → 5).
        let n = 6;
        let mut a = vec![vec![0.0; n]; n];
        for (i, j) in [(0, 4), (1, 4), (2, 4), (3, 4), (4, 5)] {
            a[i][j] = -1.0;
            a[j][i] = -1.0;
        }
        for (i, row) in a.iter_mut().enumerate() {
            row[i] = 4.0 + i as f64 * 0.25;
        }
        let col_ptr = [0, 2, 4, 6, 8, 10, 11];
        let row_idx: [u32; 11] = [0, 4, 1, 4, 2, 4, 3, 4, 4, 5, 5];
        let parent = [4, 4, 4, 4, 5, ROOT];
        let factor = SimplicialFactor {
            col_ptr: &col_ptr,
            row_idx: &row_idx,
            parent: &parent,
            supernode_end: &supernode_ends(&col_ptr, &parent),
        };
        let l = dense_cholesky(&a);
        let start: Vec<f64> = (0..n)
            .flat_map(|j| (col_ptr[j]..col_ptr[j + 1]).map(move |p| (row_idx[p] as usize, j)))
            .map(|(i, j)| l[i][j])
            .collect();
        // Springs out (σ < 0), groundings in (σ > 0), in an order whose paths overlap.
        let w: [&[(usize, f64)]; 7] = [
            &[(0, 1.0), (4, -1.0)],
            &[(3, 1.0)],
            &[(2, 1.0), (4, -1.0)],
            &[(4, 1.0), (5, -1.0)],
            &[(1, 1.0)],
            &[(1, 1.0), (4, -1.0)],
            &[(5, 1.0)],
        ];
        let sigma = [-0.5, 1.0, -0.25, -0.5, 2.0, -0.75, 0.5];
        let changes: Vec<(f64, &[(usize, f64)])> = sigma.iter().copied().zip(w).collect();
        sweep_equals_sequence(&factor, &start, &changes);
        // A downdate past positive definiteness is refused, as one at a time.
        let mut works: Vec<Workspace> = (0..RANK_BLOCK).map(|_| Workspace::new(n)).collect();
        let mut marks = vec![0u8; n];
        let mut broken = start.clone();
        let too_much: [(f64, &[(usize, f64)]); 2] = [(-0.5, w[0]), (-100.0, w[3])];
        assert!(!rank_many(
            &factor,
            &mut broken,
            &too_much,
            &mut works,
            &mut marks
        ));
        assert!(marks.iter().all(|&m| m == 0));
    }

    #[test]
    fn columns_longer_than_a_tile_sweep_as_the_sequence() {
        // A dense 300 × 300 SPD matrix (full lower pattern, the chain as its tree):
        // its first columns span two tiles of rows.
        let n = 300;
        assert!(n > TILE + 1);
        let a: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        if i == j {
                            n as f64
                        } else {
                            1.0 / (1 + i + j) as f64
                        }
                    })
                    .collect()
            })
            .collect();
        let l = dense_cholesky(&a);
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        let mut start = Vec::new();
        for j in 0..n {
            for (i, row) in l.iter().enumerate().skip(j) {
                row_idx.push(i as u32);
                start.push(row[j]);
            }
            col_ptr.push(row_idx.len());
        }
        let parent: Vec<usize> = (0..n)
            .map(|j| if j + 1 < n { j + 1 } else { ROOT })
            .collect();
        let factor = SimplicialFactor {
            col_ptr: &col_ptr,
            row_idx: &row_idx,
            parent: &parent,
            supernode_end: &supernode_ends(&col_ptr, &parent),
        };
        let pairs: Vec<[(usize, f64); 2]> = (0..RANK_BLOCK)
            .map(|i| [(i * 7, 1.0), (i * 7 + 150, -1.0)])
            .collect();
        let changes: Vec<(f64, &[(usize, f64)])> = pairs
            .iter()
            .enumerate()
            .map(|(i, w)| (if i % 3 == 0 { 0.5 } else { -0.25 }, &w[..]))
            .collect();
        sweep_equals_sequence(&factor, &start, &changes);
    }

    #[test]
    fn update_and_downdate_match_a_fresh_factor() {
        // A path graph's tridiagonal matrix: full lower pattern = bidiagonal, the
        // elimination tree is the chain 0 → 1 → 2 → 3.
        let n = 4;
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            a[i][i] = 3.0;
            if i + 1 < n {
                a[i][i + 1] = -1.0;
                a[i + 1][i] = -1.0;
            }
        }
        let col_ptr = [0, 2, 4, 6, 7];
        let row_idx: [u32; 7] = [0, 1, 1, 2, 2, 3, 3];
        let parent = [1, 2, 3, ROOT];
        let factor = SimplicialFactor {
            col_ptr: &col_ptr,
            row_idx: &row_idx,
            parent: &parent,
            supernode_end: &supernode_ends(&col_ptr, &parent),
        };
        let pack = |l: &Vec<Vec<f64>>| -> Vec<f64> {
            (0..n)
                .flat_map(|j| (col_ptr[j]..col_ptr[j + 1]).map(move |p| (row_idx[p] as usize, j)))
                .map(|(i, j)| l[i][j])
                .collect()
        };
        let mut values = pack(&dense_cholesky(&a));
        let mut work = Workspace::new(n);
        // L⁻¹ w by forward substitution with the dense factor (the test's oracle).
        let forward = |l: &Vec<Vec<f64>>, w: &[f64]| {
            let mut y = vec![0.0; n];
            for i in 0..n {
                y[i] = (w[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
            }
            y
        };
        let dense = |solved: &[(usize, f64)]| {
            let mut y = vec![0.0; n];
            for &(j, v) in solved {
                y[j] = v;
            }
            y
        };
        // Downdate by w = e1 − e2 (remove the spring between 1 and 2).
        let mut solved = Vec::new();
        let b = [1.0, 2.0, -1.0, 0.5];
        let mut y = forward(&dense_cholesky(&a), &b);
        assert!(rank_one(
            &factor,
            &mut values,
            -1.0,
            &[(1, 1.0), (2, -1.0)],
            &mut work,
            Some(&mut solved),
            Some(&mut y),
        ));
        a[1][1] -= 1.0;
        a[2][2] -= 1.0;
        a[1][2] += 1.0;
        a[2][1] += 1.0;
        let l = dense_cholesky(&a);
        let fresh = pack(&l);
        for (x, y) in values.iter().zip(&fresh) {
            assert!((x - y).abs() < 1e-14, "{values:?} vs {fresh:?}");
        }
        let expected = forward(&l, &[0.0, 1.0, -1.0, 0.0]);
        for (x, y) in dense(&solved).iter().zip(&expected) {
            assert!((x - y).abs() < 1e-14, "{solved:?} vs {expected:?}");
        }
        // The forward solution follows the factor: L_new⁻¹ b (row 0, off the path
        // 1 → 2 → 3, unchanged).
        let path: Vec<usize> = solved.iter().map(|&(j, _)| j).collect();
        assert_eq!(path, [1, 2, 3]);
        let expected = forward(&l, &b);
        for (u, v) in y.iter().zip(&expected) {
            assert!((u - v).abs() < 1e-14, "{y:?} vs {expected:?}");
        }
        // Update by e3 (ground node 3 more).
        solved.clear();
        assert!(rank_one(
            &factor,
            &mut values,
            1.0,
            &[(3, 1.0)],
            &mut work,
            Some(&mut solved),
            None,
        ));
        a[3][3] += 1.0;
        let l = dense_cholesky(&a);
        let fresh = pack(&l);
        for (x, y) in values.iter().zip(&fresh) {
            assert!((x - y).abs() < 1e-14);
        }
        let expected = forward(&l, &[0.0, 0.0, 0.0, 1.0]);
        for (x, y) in dense(&solved).iter().zip(&expected) {
            assert!((x - y).abs() < 1e-14, "{solved:?} vs {expected:?}");
        }
        // Removing more than node 0's stiffness would make the matrix indefinite.
        let mut v = values.clone();
        assert!(!rank_one(
            &factor,
            &mut v,
            -1.0,
            &[(0, 2.0)],
            &mut work,
            None,
            None,
        ));
    }
}
