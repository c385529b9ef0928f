//! Exact results the model must reproduce beyond the intact network (`E0 = 1`,
//! `F_c = 1`): one missing spring in a large periodic lattice, whose infinite-lattice
//! values come from the lattice Green's function (square and cubic).

use crate::ensemble::{EnsembleError, SampleError};
use crate::equilibrium::Equilibrium;
use crate::geometry::Lattice;
use crate::network::Network;
use crate::normal::{BreakHazard, BreakingCriterion};
use crate::solver::{LinearBackend, SolverError};
use crate::system::SparsityPattern;
use crate::thresholds::Thresholds;
use std::sync::Arc;

/// Infinite lattice: the jump across a missing bond is twice the far-field jump.
pub const GAP_RATIO_INFINITE: f64 = 2.0;

/// Infinite cubic lattice: the jump across a missing bond is 3/2 of the far-field jump
/// (`1/(1 − 1/d)` in `d` dimensions: a bond's share of the lattice's resistance is `1/d`).
pub const GAP_RATIO_CUBIC: f64 = 1.5;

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

/// Solves `lattice` — a periodic `Lattice::square` or `Lattice::cubic` — with the
/// vertical spring below its middle node missing, using the backend `make_backend`
/// builds. On an `L × L` lattice the ratios converge to the infinite-lattice values
/// about as `L⁻³` (bars and periodic images at distance ~`L/2`). The neighbour is the
/// next column along `x`.
pub fn single_missing_spring(
    lattice: Arc<Lattice>,
    make_backend: impl FnOnce(&Arc<SparsityPattern>) -> Result<Box<dyn LinearBackend>, SolverError>,
) -> Result<DefectResponse, SampleError> {
    let (width, depth, height) = (lattice.width(), lattice.depth(), lattice.height());
    // Both lattices number column c (c = j Lx + i; j = 0 in 2D) vertical spring below
    // node (c, layer) c (height + 1) + layer, and that node layer Lx depth + c.
    let columns = width * depth;
    let (i, j) = ((depth / 2) * width + width / 2, height / 2);
    let spring = |col: usize, row: usize| col * (height + 1) + row;
    let node = |col: usize, row: usize| row * columns + col;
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
/// 1 under the stepped dynamics (docs/src/model.md, the bundle's anchor (a)): the intact count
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
/// `[1 − D, 1 + D]` (docs/src/model.md, anchor (b)): `(1 + D)²/(8D)` for `D ≥ 1/3`, else
/// `1 − D` (the first break ruptures the bundle).
pub fn daniels_strength(d: f64) -> f64 {
    if d >= 1.0 / 3.0 {
        (1.0 + d) * (1.0 + d) / (8.0 * d)
    } else {
        1.0 - d
    }
}

/// The exact burst-size distribution of a large equal-load-sharing bundle under
/// quasi-static loading up to `F_c`, for thresholds uniform on `[1 − D, 1 + D]`
/// (Hemmer & Hansen; docs/src/model.md anchor (c)): per fibre,
/// `D(Δ) = Δ^{Δ−1}/Δ! ∫ p(x) r(x)^{Δ−1} (1 − r(x)) e^{−Δ r(x)} dx` over the thresholds
/// `x` from `1 − D` to the critical `x_c`, with `r = x p(x)/(1 − P(x))` — here
/// `r = x/(1 + D − x)` and `x_c = (1 + D)/2`. Returns the probabilities that a burst
/// has `Δ = 1 …= max` springs (normalised over that range: the tail beyond falls as
/// `Δ^{−3/2}` of `max`). Asymptotically `D(Δ) ∝ Δ^{−5/2}`. Needs `D > 1/3` (else there
/// are no bursts before the one that ruptures the bundle).
pub fn bundle_burst_distribution(d: f64, max: usize) -> Vec<f64> {
    let (lo, hi) = (1.0 - d, 1.0 + d);
    let x_c = hi / 2.0;
    let density = 1.0 / (hi - lo);
    // Simpson's rule on a grid fine enough for the peak near x_c of width ~ Δ^{−1/2}.
    let steps = 40_000;
    let h = (x_c - lo) / steps as f64;
    let grid: Vec<(f64, f64)> = (0..=steps)
        .map(|i| {
            let x = lo + i as f64 * h;
            let r = x / (hi - x);
            (r, simpson_weight(i, steps, h) * density)
        })
        .collect();
    let mut ln_factorial = 0.0;
    let mut out = Vec::with_capacity(max);
    for size in 1..=max {
        let n = size as f64;
        ln_factorial += n.ln();
        let ln_prefactor = (n - 1.0) * n.ln() - ln_factorial;
        let integral: f64 = grid
            .iter()
            .filter(|(r, _)| *r < 1.0 && *r > 0.0)
            .map(|&(r, w)| w * (ln_prefactor + (n - 1.0) * r.ln() - n * r + (-r).ln_1p()).exp())
            .sum();
        out.push(integral);
    }
    let total: f64 = out.iter().sum();
    out.iter().map(|p| p / total).collect()
}

/// Simpson's weight of node `i` of `steps` (even) intervals of width `h`.
fn simpson_weight(i: usize, steps: usize, h: f64) -> f64 {
    let weight = if i == 0 || i == steps {
        1.0
    } else if i % 2 == 1 {
        4.0
    } else {
        2.0
    };
    weight * h / 3.0
}

/// The mean-field creep of the equal-load-sharing bundle under `F0` at `k_BT`: each of
/// `n` intact fibres survives a step with probability `e^{−r(f)}`, `f = F0 N/n`, so for
/// many fibres `dn/dt = −n r(F0 N/n)` and the bundle is down to `c N` fibres at step
/// `t(c) = ∫ d ln n / r(F0 N/n)` from `ln cN` to `ln N` (Simpson's rule, 4000 intervals).
pub fn bundle_mean_field_time(
    fraction: f64,
    force: f64,
    kt: f64,
    criterion: BreakingCriterion,
) -> f64 {
    let steps = 4000;
    let h = -fraction.ln() / steps as f64;
    (0..=steps)
        .map(|i| {
            let f = force / (fraction.ln() + i as f64 * h).exp();
            let rate = BreakHazard::new(f, 1.0, kt.sqrt(), criterion).ln_r.exp();
            simpson_weight(i, steps, h) / rate
        })
        .sum()
}
