//! The plastic limit: with every spring perfectly plastic at its threshold `f_c,s`, the
//! largest load a network carries between the bars is its maximum flow (equal to its
//! minimum cut), an upper bound on the brittle `F_c`. Solved as a linear program with
//! clarabel: maximise the flow `t` into the top bar subject to conservation at every
//! free node and `|f_s| ≤ f_c,s` on every intact spring.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};
use thermofrac_model::geometry::Terminal;
use thermofrac_model::{Lattice, Network};
use thiserror::Error;

/// The program could not be solved.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("the plastic-limit linear program did not solve (clarabel: {0})")]
pub struct PlasticError(String);

/// The plastic-limit load per column, `max flow / load columns` (0 when no intact path
/// joins the bars). Equal to 1 for the intact homogeneous network.
pub fn plastic_bound(network: &Network) -> Result<f64, PlasticError> {
    let lattice = network.lattice();
    let springs: Vec<usize> = (0..lattice.spring_count())
        .filter(|&s| network.is_intact(s))
        .collect();
    if !network.is_spanning() || springs.is_empty() {
        return Ok(0.0);
    }
    let (row_of_node, rows) = node_rows(lattice, &springs);
    let equalities = rows + 1;
    let m = springs.len();
    // Variables: f_s (flow from lower to upper end) for each intact spring, then t.
    let n_vars = m + 1;
    let a = constraint_matrix(lattice, &springs, &row_of_node, rows);
    let mut b = vec![0.0; equalities];
    for &s in &springs {
        let c = network.thresholds().get(s);
        b.push(c);
        b.push(c);
    }
    let p = CscMatrix::zeros((n_vars, n_vars));
    let mut q = vec![0.0; n_vars];
    q[m] = -1.0;
    let cones: [SupportedConeT<f64>; 2] = [ZeroConeT(equalities), NonnegativeConeT(2 * m)];
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|e| PlasticError(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Ok(solver.solution.x[m] / lattice.load_columns() as f64)
        }
        other => Err(PlasticError(format!("{other:?}"))),
    }
}

/// The equality row of each free node touched by an intact spring of `springs`
/// (`usize::MAX` for the others), and how many there are; the top bar's row follows.
fn node_rows(lattice: &Lattice, springs: &[usize]) -> (Vec<usize>, usize) {
    let mut row_of_node = vec![usize::MAX; lattice.node_count()];
    let mut rows = 0;
    for &s in springs {
        let spring = lattice.spring(s);
        for t in [spring.lower, spring.upper] {
            if let Terminal::Node(n) = t
                && row_of_node[n] == usize::MAX
            {
                row_of_node[n] = rows;
                rows += 1;
            }
        }
    }
    (row_of_node, rows)
}

/// The program's constraint matrix: conservation at the `rows` node rows
/// (`row_of_node`) and the top bar's, then two capacity rows per intact spring; columns
/// `f_s` per spring of `springs`, then `t`.
fn constraint_matrix(
    lattice: &Lattice,
    springs: &[usize],
    row_of_node: &[usize],
    rows: usize,
) -> CscMatrix<f64> {
    let top_row = rows;
    let equalities = rows + 1;
    let m = springs.len();
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    let row = |t: Terminal| match t {
        Terminal::Node(n) => Some(row_of_node[n]),
        Terminal::Top => Some(top_row),
        Terminal::Bottom => None,
    };
    for (j, &s) in springs.iter().enumerate() {
        let spring = lattice.spring(s);
        // Net inflow at a row: +f into the upper end, −f out of the lower end.
        if let Some(r) = row(spring.upper) {
            ii.push(r);
            jj.push(j);
            vv.push(1.0);
        }
        if let Some(r) = row(spring.lower) {
            ii.push(r);
            jj.push(j);
            vv.push(-1.0);
        }
        // Capacities: f_s + s = c and −f_s + s = c with s ≥ 0.
        ii.push(equalities + 2 * j);
        jj.push(j);
        vv.push(1.0);
        ii.push(equalities + 2 * j + 1);
        jj.push(j);
        vv.push(-1.0);
    }
    // Top bar: inflow − t = 0.
    ii.push(top_row);
    jj.push(m);
    vv.push(-1.0);
    CscMatrix::new_from_triplets(equalities + 2 * m, m + 1, ii, jj, vv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;
    use std::sync::Arc;
    use thermofrac_model::geometry::{LateralBoundary, Lattice};
    use thermofrac_model::porosity::draw_absent;
    use thermofrac_model::rng::{Stream, stream_rng};
    use thermofrac_model::{Thresholds, critical_force};

    fn network(side: usize, lateral: LateralBoundary, absent: &[usize]) -> Network {
        let lattice = Arc::new(Lattice::square(side, side, lateral).unwrap());
        let thresholds = Arc::new(Thresholds::homogeneous(lattice.spring_count(), 1.0).unwrap());
        Network::new(lattice, thresholds, absent).unwrap()
    }

    /// The spring between two terminals.
    fn between(lattice: &Lattice, a: Terminal, b: Terminal) -> usize {
        lattice
            .springs()
            .iter()
            .position(|s| (s.lower, s.upper) == (a, b) || (s.lower, s.upper) == (b, a))
            .unwrap()
    }

    /// Node at (column, row) of a `side`-wide lattice.
    fn node(side: usize, column: usize, row: usize) -> Terminal {
        Terminal::Node(row * side + column)
    }

    #[test]
    fn the_intact_network_carries_one_per_column() {
        for lateral in [LateralBoundary::Periodic, LateralBoundary::Free] {
            let bound = plastic_bound(&network(6, lateral, &[])).unwrap();
            assert!((bound - 1.0).abs() < 1e-8, "{bound}");
        }
    }

    #[test]
    fn small_networks_match_their_hand_counted_min_cut() {
        let lattice = Lattice::square(3, 3, LateralBoundary::Free).unwrap();
        let v = |c, r0, r1| between(&lattice, node(3, c, r0), node(3, c, r1));
        let bottom = |c| between(&lattice, Terminal::Bottom, node(3, c, 0));
        // Rows 1 → 2 joined by column 2 alone: the cut there has one spring.
        let one = [v(0, 1, 2), v(1, 1, 2)];
        // Bottom springs of column 0 and the row 1 → 2 spring of column 2 missing: every
        // horizontal cut has two springs.
        let two = [bottom(0), v(2, 1, 2)];
        for (absent, cut) in [(&one[..], 1.0), (&two[..], 2.0), (&[][..], 3.0)] {
            let bound = plastic_bound(&network(3, LateralBoundary::Free, absent)).unwrap();
            assert!((bound - cut / 3.0).abs() < 1e-8, "{absent:?}: {bound}");
        }
        // Cut off entirely: no flow.
        let all = [v(0, 1, 2), v(1, 1, 2), v(2, 1, 2)];
        assert_eq!(
            plastic_bound(&network(3, LateralBoundary::Free, &all)).unwrap(),
            0.0
        );
    }

    /// Unit-capacity max flow by breadth-first augmenting paths (Edmonds–Karp), an
    /// independent combinatorial check of the LP.
    fn max_flow(net: &Network) -> f64 {
        let lattice = net.lattice();
        let (source, sink) = (lattice.node_count(), lattice.node_count() + 1);
        let index = |t: Terminal| match t {
            Terminal::Node(n) => n,
            Terminal::Bottom => source,
            Terminal::Top => sink,
        };
        let mut adjacency = vec![Vec::new(); lattice.node_count() + 2];
        let mut capacity = Vec::new();
        let mut heads = Vec::new();
        for s in (0..lattice.spring_count()).filter(|&s| net.is_intact(s)) {
            let sp = lattice.spring(s);
            let (a, b) = (index(sp.lower), index(sp.upper));
            // An undirected unit edge: two arcs of capacity 1, each the other's reverse.
            adjacency[a].push(heads.len());
            heads.push(b);
            capacity.push(1.0);
            adjacency[b].push(heads.len());
            heads.push(a);
            capacity.push(1.0);
        }
        let mut flow = 0.0;
        loop {
            let mut via = vec![usize::MAX; adjacency.len()];
            let mut queue = VecDeque::from([source]);
            while let Some(u) = queue.pop_front() {
                for &arc in &adjacency[u] {
                    let w = heads[arc];
                    if capacity[arc] > 0.5 && via[w] == usize::MAX && w != source {
                        via[w] = arc;
                        queue.push_back(w);
                    }
                }
            }
            if via[sink] == usize::MAX {
                return flow / lattice.load_columns() as f64;
            }
            let mut w = sink;
            while w != source {
                let arc = via[w];
                capacity[arc] -= 1.0;
                capacity[arc ^ 1] += 1.0;
                w = heads[arc ^ 1];
            }
            flow += 1.0;
        }
    }

    #[test]
    fn random_porous_networks_bound_their_strength() {
        for (seed, porosity) in [(1, 0.1), (2, 0.2), (3, 0.3), (4, 0.4)] {
            let lattice = Arc::new(Lattice::square(12, 12, LateralBoundary::Periodic).unwrap());
            let absent = draw_absent(
                lattice.spring_count(),
                porosity,
                &mut stream_rng(seed, Stream::Porosity),
            )
            .unwrap();
            let net = network(12, LateralBoundary::Periodic, &absent);
            let bound = plastic_bound(&net).unwrap();
            assert!(
                (bound - max_flow(&net)).abs() < 1e-7,
                "{bound} vs {}",
                max_flow(&net)
            );
            let pattern = Arc::new(thermofrac_model::system::SparsityPattern::new(&lattice));
            let backend = thermofrac_solvers::BackendKind::Cholesky
                .create(&pattern)
                .unwrap();
            let mut eq = thermofrac_model::Equilibrium::new(net, backend, pattern).unwrap();
            let strength = critical_force(&mut eq).unwrap().critical_force;
            assert!(
                strength <= bound * (1.0 + 1e-9),
                "Φ {porosity}: F_c {strength} > {bound}"
            );
        }
    }
}
