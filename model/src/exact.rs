//! Exact results the model must reproduce beyond the intact network (`E0 = 1`,
//! `F_c = 1`): one missing spring in a large periodic lattice, whose infinite-lattice
//! values come from the square lattice's Green's function.

use crate::ensemble::{EnsembleError, SampleError};
use crate::equilibrium::Equilibrium;
use crate::geometry::Lattice;
use crate::network::Network;
use crate::solver::{LinearBackend, SolverError};
use crate::system::SparsityPattern;
use crate::thresholds::Thresholds;
use std::sync::Arc;

/// Infinite lattice: the jump across a missing bond is twice the far-field jump.
pub const GAP_RATIO_INFINITE: f64 = 2.0;

/// Infinite lattice: each nearest parallel bond of a missing bond carries `4/π` of the
/// far-field force.
pub const NEIGHBOUR_RATIO_INFINITE: f64 = 4.0 / std::f64::consts::PI;

/// Response of an `L × L` periodic lattice to one missing vertical spring in its middle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DefectResponse {
    /// Displacement jump across the missing spring over the far-field jump per spring.
    pub gap_ratio: f64,
    /// Force in the nearest parallel spring over the far-field spring force.
    pub neighbour_ratio: f64,
}

/// Solves `lattice` — a periodic `Lattice::square` — with the vertical spring below its
/// middle node missing, using the backend `make_backend` builds. On an `L × L` lattice
/// the ratios converge to the infinite-lattice values about as `L⁻³` (bars and
/// periodic images at distance ~`L/2`).
pub fn single_missing_spring(
    lattice: Arc<Lattice>,
    make_backend: impl FnOnce(&Arc<SparsityPattern>) -> Result<Box<dyn LinearBackend>, SolverError>,
) -> Result<DefectResponse, SampleError> {
    let (width, height) = (lattice.width(), lattice.height());
    let (i, j) = (width / 2, height / 2);
    // Lattice::square numbers the vertical spring below node (col, row) col (Ly + 1) + row
    // and node (col, row) row Lx + col.
    let spring = |col: usize, row: usize| col * (height + 1) + row;
    let node = |col: usize, row: usize| row * width + col;
    let thresholds = Arc::new(
        Thresholds::homogeneous(lattice.spring_count(), 1.0).expect("1 is a valid threshold"),
    );
    let network = Network::new(Arc::clone(&lattice), thresholds, &[spring(i, j)])
        .map_err(EnsembleError::from)?;
    let pattern = Arc::new(SparsityPattern::new(&lattice));
    let backend = make_backend(&pattern)?;
    let eq = Equilibrium::new(network, backend, pattern)?;
    let u = eq.unit_displacement();
    let far = eq.unit_forces()[spring(0, 0)];
    Ok(DefectResponse {
        gap_ratio: (u[node(i, j)] - u[node(i, j - 1)]) / far,
        neighbour_ratio: eq.unit_forces()[spring(i + 1, j)] / far,
    })
}

/// `(⟨τ⟩, Var τ)` of an equal-load-sharing bundle of `fibres` intact fibres of threshold
/// 1 under the stepped dynamics (MODEL.md, the bundle's anchor (a)): the intact count
/// is a Markov chain — from `n`, `k ~ Binomial(n, p_n)` fibres break in a step,
/// `p_n = p(N F0 / n)` — so with the binomial weights `B_k`, `T(0) = S(0) = 0`,
/// `T(n) = (1 + Σ_{k≥1} B_k T(n−k)) / (1 − B_0)` and
/// `S(n) = (1 + 2 B_0 T(n) + Σ_{k≥1} B_k (2 T(n−k) + S(n−k))) / (1 − B_0)` for
/// `S = E[τ²]`. `O(N²)`: for the small bundles the anchors use.
pub fn bundle_lifetime_moments(
    fibres: usize,
    force: f64,
    kt: f64,
    criterion: crate::BreakingCriterion,
) -> (f64, f64) {
    let (mut t, mut s) = (vec![0.0; fibres + 1], vec![0.0; fibres + 1]);
    for n in 1..=fibres {
        let f = fibres as f64 * force / n as f64;
        let p = crate::BreakHazard::new(f, 1.0, kt.sqrt(), criterion)
            .ln_p
            .exp();
        // B_k = C(n, k) p^k (1 − p)^{n−k} by the ratio recurrence (p = 1: all break).
        let mut b = vec![(1.0 - p).powi(n as i32); n + 1];
        for k in 1..=n {
            b[k] = if p < 1.0 {
                b[k - 1] * (n - k + 1) as f64 / k as f64 * p / (1.0 - p)
            } else {
                f64::from(u8::from(k == n))
            };
        }
        let stay = 1.0 - b[0];
        t[n] = (1.0 + (1..=n).map(|k| b[k] * t[n - k]).sum::<f64>()) / stay;
        s[n] = (1.0
            + 2.0 * b[0] * t[n]
            + (1..=n)
                .map(|k| b[k] * (2.0 * t[n - k] + s[n - k]))
                .sum::<f64>())
            / stay;
    }
    (t[fibres], s[fibres] - t[fibres] * t[fibres])
}

/// Daniels' strength per fibre of a large bundle with thresholds uniform on
/// `[1 − D, 1 + D]` (MODEL.md, anchor (b)): `(1 + D)²/(8D)` for `D ≥ 1/3`, else
/// `1 − D` (the first break ruptures the bundle).
pub fn daniels_strength(d: f64) -> f64 {
    if d >= 1.0 / 3.0 {
        (1.0 + d) * (1.0 + d) / (8.0 * d)
    } else {
        1.0 - d
    }
}
