//! The fill-reducing orderings of the updating backend: faer's AMD, or nested
//! dissection by breadth-first level sets, whose elimination subtrees are compact
//! regions of the lattice (a region, then its separator), so that the search's bounds
//! hold for more of them and each spring's path to the root is shorter.

use faer::perm::Perm;
use faer::sparse::SymbolicSparseColMat;

/// How the updating backend orders the unknowns before factoring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FillOrdering {
    /// faer's approximate minimum degree (`cholesky`).
    #[default]
    Amd,
    /// Nested dissection by breadth-first level sets (`cholesky-nd`).
    NestedDissection,
}

/// Parts of at most this many unknowns are not dissected further.
const LEAF: usize = 16;

/// The separator is the smallest level set that leaves between `1/2 − BALANCE` and
/// `1/2 + BALANCE` of the part before it (the middle level when none does).
const BALANCE: f64 = 0.25;

/// Nested dissection of the symmetric pattern whose lower triangle is `lower`, with
/// the unknown `dense` (the top bar, coupled to a whole row of the lattice) left out of
/// the graph and ordered last: each connected part is split by a level set of a
/// breadth-first search from a pseudo-peripheral unknown, the two sides ordered
/// first (recursively), the separator after them. Deterministic: the same pattern
/// gives the same ordering.
pub(super) fn nested_dissection(lower: &SymbolicSparseColMat<usize>, dense: usize) -> Perm<usize> {
    let n = lower.nrows();
    let graph = Graph::new(lower, dense);
    let mut dissection = Dissection {
        graph: &graph,
        level: vec![usize::MAX; n],
        in_part: vec![false; n],
        last_reached: Vec::new(),
        order: Vec::with_capacity(n),
    };
    dissection.order_part((0..n).filter(|&v| v != dense).collect());
    let mut forward = dissection.order;
    if dense < n {
        forward.push(dense);
    }
    let mut inverse = vec![0; n];
    for (k, &v) in forward.iter().enumerate() {
        inverse[v] = k;
    }
    Perm::new_checked(forward.into_boxed_slice(), inverse.into_boxed_slice(), n)
}

/// The pattern's graph in compressed rows, without self-loops and without the dense
/// unknown.
struct Graph {
    ptr: Vec<usize>,
    adjacent: Vec<usize>,
}

impl Graph {
    fn new(lower: &SymbolicSparseColMat<usize>, dense: usize) -> Self {
        let n = lower.nrows();
        let edges = |j: usize| {
            lower
                .row_idx_of_col(j)
                .filter(move |&i| i != j && i != dense && j != dense)
        };
        let mut degree = vec![0usize; n + 1];
        for j in 0..n {
            for i in edges(j) {
                degree[i + 1] += 1;
                degree[j + 1] += 1;
            }
        }
        for v in 0..n {
            degree[v + 1] += degree[v];
        }
        let ptr = degree;
        let mut fill = ptr.clone();
        let mut adjacent = vec![0; ptr[n]];
        for j in 0..n {
            for i in edges(j) {
                adjacent[fill[i]] = j;
                fill[i] += 1;
                adjacent[fill[j]] = i;
                fill[j] += 1;
            }
        }
        Self { ptr, adjacent }
    }

    fn neighbours(&self, v: usize) -> &[usize] {
        &self.adjacent[self.ptr[v]..self.ptr[v + 1]]
    }
}

/// The state of one dissection: the breadth-first levels of the part being split, and
/// which unknowns belong to it.
struct Dissection<'a> {
    graph: &'a Graph,
    level: Vec<usize>,
    in_part: Vec<bool>,
    /// The unknowns of the last search (their levels are reset before the next).
    last_reached: Vec<usize>,
    order: Vec<usize>,
}

impl Dissection<'_> {
    /// Appends `part` to the order: its sides first, then its separator.
    fn order_part(&mut self, part: Vec<usize>) {
        if part.len() <= LEAF {
            self.order.extend(part);
            return;
        }
        for &v in &part {
            self.in_part[v] = true;
        }
        let reached = self.levels_from(part[0]);
        if reached.len() < part.len() {
            // Several components: each is dissected on its own (the first is the one
            // just reached).
            for &u in &reached {
                self.in_part[u] = false;
            }
            let mut components = vec![reached];
            for &v in &part {
                if self.in_part[v] {
                    let component = self.levels_from(v);
                    for &u in &component {
                        self.in_part[u] = false;
                    }
                    components.push(component);
                }
            }
            for component in components {
                self.order_part(component);
            }
            return;
        }
        // A pseudo-peripheral start: the last unknown reached, twice.
        let far = *reached.last().expect("a part has unknowns");
        let far = *self.levels_from(far).last().expect("a part has unknowns");
        let reached = self.levels_from(far);
        let separator_level = self.separator_level(&reached);
        let (mut low, mut high, mut separator) = (Vec::new(), Vec::new(), Vec::new());
        for &v in &reached {
            self.in_part[v] = false;
            match self.level[v].cmp(&separator_level) {
                std::cmp::Ordering::Less => low.push(v),
                std::cmp::Ordering::Equal => separator.push(v),
                std::cmp::Ordering::Greater => high.push(v),
            }
        }
        self.order_part(low);
        self.order_part(high);
        self.order.extend(separator);
    }

    /// Breadth-first levels within the part from `start`: the unknowns reached, in
    /// the order reached, their levels in `self.level` until the next search.
    fn levels_from(&mut self, start: usize) -> Vec<usize> {
        for &v in &self.last_reached {
            self.level[v] = usize::MAX;
        }
        let mut reached = vec![start];
        self.level[start] = 0;
        let mut k = 0;
        while k < reached.len() {
            let v = reached[k];
            k += 1;
            for &w in self.graph.neighbours(v) {
                if self.in_part[w] && self.level[w] == usize::MAX {
                    self.level[w] = self.level[v] + 1;
                    reached.push(w);
                }
            }
        }
        self.last_reached.clone_from(&reached);
        reached
    }

    /// The level that splits the part `reached` (all of it, in breadth-first order):
    /// the smallest level set with between `1/2 − BALANCE` and `1/2 + BALANCE` of the
    /// part before it and some of it after, else the level that holds the middle
    /// unknown.
    fn separator_level(&self, reached: &[usize]) -> usize {
        let last = self.level[*reached.last().expect("a part has unknowns")];
        let mut count = vec![0usize; last + 1];
        for &v in reached {
            count[self.level[v]] += 1;
        }
        let total = reached.len() as f64;
        let (low, high) = (total * (0.5 - BALANCE), total * (0.5 + BALANCE));
        let mut before = 0;
        let mut best: Option<(usize, usize)> = None;
        for (level, &size) in count.iter().enumerate() {
            let fits = before > 0 && before as f64 >= low && before as f64 <= high;
            if fits && before + size < reached.len() && best.is_none_or(|(_, s)| size < s) {
                best = Some((level, size));
            }
            before += size;
        }
        best.map_or(self.level[reached[reached.len() / 2]], |(level, _)| level)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cholesky::analysis::lower_triangle;
    use faer::Side;
    use faer::sparse::linalg::cholesky::{
        CholeskySymbolicParams, SymmetricOrdering, factorize_symbolic_cholesky,
    };
    use thermofrac_model::{LateralBoundary, Lattice, SparsityPattern};

    /// Factor entries of the pattern's Cholesky factor in `ordering`.
    fn fill(lower: &SymbolicSparseColMat<usize>, ordering: SymmetricOrdering<'_, usize>) -> usize {
        factorize_symbolic_cholesky(
            lower.as_ref(),
            Side::Lower,
            ordering,
            CholeskySymbolicParams::default(),
        )
        .unwrap()
        .len_val()
    }

    #[test]
    fn nested_dissection_orders_every_unknown_once_and_fills_less_than_amd() {
        // Square lattices, periodic and free, and a cubic one: a permutation (checked
        // by `Perm::new_checked`), the top bar last, the same on a second call, and
        // fewer factor entries than AMD on the periodic 64² and 10³ lattices (80 169
        // against 85 525, 62 880 against 64 816; on the small free 48 × 32 AMD fills
        // less, 19 720 against 22 785).
        for (lattice, fewer) in [
            (Lattice::square(64, 64, LateralBoundary::Periodic), true),
            (Lattice::square(48, 32, LateralBoundary::Free), false),
            (Lattice::cubic(10, 10, 10, LateralBoundary::Periodic), true),
            (Lattice::square(3, 3, LateralBoundary::Periodic), false),
        ] {
            let pattern = SparsityPattern::new(&lattice.unwrap());
            let (lower, _) = lower_triangle(&pattern);
            let top = pattern.top_dof();
            let perm = nested_dissection(&lower, top);
            let (forward, _) = perm.arrays();
            assert_eq!(forward.len(), pattern.dofs());
            assert_eq!(forward[forward.len() - 1], top);
            assert_eq!(nested_dissection(&lower, top).arrays().0, forward);
            let dissected = fill(&lower, SymmetricOrdering::Custom(perm.as_ref()));
            let amd = fill(&lower, SymmetricOrdering::Amd);
            if fewer {
                assert!(dissected < amd, "{dissected} entries against AMD's {amd}");
            }
        }
    }
}
