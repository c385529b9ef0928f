//! The linear system `K u = b` of a network, on a pattern fixed for the whole run.
//!
//! Unknowns ("dofs") are the free nodes `0..n` and the top bar `n`. The bottom bar is
//! the fixed reference and is eliminated. The pattern holds every spring of the
//! lattice, intact or not, so a backend can analyse it once; values come only from
//! active springs, and every inactive dof gets a unit diagonal (it is grounded), so
//! the matrix is symmetric positive definite on every network that spans.

use crate::geometry::{Lattice, Terminal};
use crate::network::Network;

/// Symmetric sparsity pattern (both triangles, compressed columns with sorted rows)
/// of the stiffness matrix, and where each spring's entries live in it.
#[derive(Debug, Clone)]
pub struct SparsityPattern {
    dofs: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    diagonal: Vec<usize>,
    /// Per spring: value slots of `(a,a)`, `(b,b)`, `(a,b)`, `(b,a)`; bar springs to
    /// the bottom have only `(a,a)` (the others are `usize::MAX`).
    spring_slots: Vec<[usize; 4]>,
    /// Per spring: the dofs `[lower, upper]`, [`BOTTOM_BAR`] for the bottom bar (a flat
    /// array: the force pass after every break reads it whole).
    spring_ends: Vec<[usize; 2]>,
    /// Whether the lattice extends in three directions (a cubic lattice deeper than one
    /// node).
    three_dimensional: bool,
}

/// Marks a missing slot in [`SparsityPattern`] spring entries.
const NO_SLOT: usize = usize::MAX;

/// The bottom bar in [`SparsityPattern`] spring ends: not a dof (its displacement is 0).
const BOTTOM_BAR: usize = usize::MAX;

impl SparsityPattern {
    /// The pattern of a lattice.
    pub fn new(lattice: &Lattice) -> Self {
        let n = lattice.node_count();
        let dofs = n + 1;
        let dof = |t: Terminal| match t {
            Terminal::Node(i) => i,
            Terminal::Top => n,
            Terminal::Bottom => BOTTOM_BAR,
        };
        let spring_ends: Vec<_> = lattice
            .springs()
            .iter()
            .map(|s| [dof(s.lower), dof(s.upper)])
            .collect();
        let mut columns: Vec<Vec<usize>> = (0..dofs).map(|d| vec![d]).collect();
        for &[a, b] in &spring_ends {
            if a != BOTTOM_BAR && b != BOTTOM_BAR {
                columns[a].push(b);
                columns[b].push(a);
            }
        }
        let mut col_ptr = Vec::with_capacity(dofs + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for col in &mut columns {
            col.sort_unstable();
            col.dedup();
            row_idx.extend_from_slice(col);
            col_ptr.push(row_idx.len());
        }
        let mut pattern = Self {
            dofs,
            col_ptr,
            row_idx,
            diagonal: Vec::new(),
            spring_slots: Vec::new(),
            spring_ends,
            three_dimensional: lattice.depth() > 1,
        };
        pattern.diagonal = (0..dofs).map(|d| pattern.slot(d, d)).collect();
        pattern.spring_slots = (0..pattern.spring_ends.len())
            .map(|s| match pattern.spring_dofs(s) {
                (Some(a), Some(b)) => [
                    pattern.slot(a, a),
                    pattern.slot(b, b),
                    pattern.slot(a, b),
                    pattern.slot(b, a),
                ],
                (Some(d), None) | (None, Some(d)) => {
                    [pattern.slot(d, d), NO_SLOT, NO_SLOT, NO_SLOT]
                }
                (None, None) => [NO_SLOT; 4],
            })
            .collect();
        pattern
    }

    /// Position of entry `(row, col)` in the value array.
    fn slot(&self, row: usize, col: usize) -> usize {
        let rows = &self.row_idx[self.col_ptr[col]..self.col_ptr[col + 1]];
        self.col_ptr[col]
            + rows
                .binary_search(&row)
                .expect("entry is in the pattern by construction")
    }

    /// Number of unknowns (free nodes + top bar).
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// Whether the lattice extends in three directions (a cubic lattice deeper than one
    /// node): its factor fills as `n^{4/3}`, a plane's as `n ln n`.
    pub fn is_three_dimensional(&self) -> bool {
        self.three_dimensional
    }

    /// The top bar's dof.
    pub fn top_dof(&self) -> usize {
        self.dofs - 1
    }

    /// Stored entries (both triangles).
    pub fn nonzeros(&self) -> usize {
        self.row_idx.len()
    }

    /// Column pointers (length `dofs + 1`).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices, sorted within each column.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// Number of springs (every spring of the lattice, intact or not).
    pub fn spring_count(&self) -> usize {
        self.spring_ends.len()
    }

    /// The dofs `(lower, upper)` of a spring; `None` is the bottom bar.
    pub fn spring_dofs(&self, spring: usize) -> (Option<usize>, Option<usize>) {
        let dof = |d: usize| (d != BOTTOM_BAR).then_some(d);
        let [a, b] = self.spring_ends[spring];
        (dof(a), dof(b))
    }

    /// Fills `forces` with each spring's force `k_s (u_upper − u_lower)` at
    /// displacement `displacement` (the bottom bar does not move), zero for the springs
    /// of `network` that carry no force.
    pub fn spring_forces(&self, network: &Network, displacement: &[f64], forces: &mut [f64]) {
        let u = |d: usize| displacement.get(d).copied().unwrap_or(0.0);
        let springs = forces
            .iter_mut()
            .zip(&self.spring_ends)
            .zip(network.active_mask());
        match network.stiffnesses() {
            None => {
                for ((f, &[a, b]), &active) in springs {
                    *f = if active { u(b) - u(a) } else { 0.0 };
                }
            }
            Some(k) => {
                for (((f, &[a, b]), &active), &k) in springs.zip(k.values()) {
                    *f = if active { k * (u(b) - u(a)) } else { 0.0 };
                }
            }
        }
    }

    /// Fills `values` (length [`nonzeros`](Self::nonzeros)) with the stiffness matrix
    /// of `network`: `k_s` for every active spring, unit diagonal for every inactive
    /// dof.
    pub fn assemble(&self, network: &Network, values: &mut [f64]) {
        values.fill(0.0);
        for (s, slots) in self.spring_slots.iter().enumerate() {
            if !network.is_active_spring(s) {
                continue;
            }
            let k = network.stiffness(s);
            values[slots[0]] += k;
            if slots[1] != NO_SLOT {
                values[slots[1]] += k;
                values[slots[2]] -= k;
                values[slots[3]] -= k;
            }
        }
        for &slot in &self.diagonal {
            if values[slot] == 0.0 {
                values[slot] = 1.0;
            }
        }
    }

    /// The right-hand side for a per-column force of 1: the total load
    /// `load_columns` on the top bar, zero elsewhere.
    pub fn unit_load(&self, lattice: &Lattice) -> Vec<f64> {
        let mut b = vec![0.0; self.dofs];
        self.write_unit_load(lattice, &mut b);
        b
    }

    /// [`unit_load`](Self::unit_load) into `b` (length [`dofs`](Self::dofs)), without
    /// allocating.
    pub fn write_unit_load(&self, lattice: &Lattice, b: &mut [f64]) {
        b.fill(0.0);
        b[self.top_dof()] = lattice.load_columns() as f64;
    }
}
