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
