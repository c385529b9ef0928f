//! The 3D cubic lattice's exact anchors (docs/src/model.md, "3D cubic lattice"): the intact
//! network on every backend, one missing spring against the infinite lattice's 3/2,
//! the effective-medium slope −3/2 and the bond-percolation threshold.

mod common;

use common::{exact_equilibrium, network};
use std::sync::Arc;
use thermofrac_analysis::stats::Summary;
use thermofrac_model::exact::{GAP_RATIO_CUBIC, single_missing_spring};
use thermofrac_model::{
    Ensemble, LateralBoundary, Lattice, PorosityEnsemble, critical_force, young_modulus,
};
use thermofrac_solvers::BackendKind;

fn cubic(w: usize, d: usize, h: usize, lateral: LateralBoundary) -> Arc<Lattice> {
    Arc::new(Lattice::cubic(w, d, h, lateral).unwrap())
}

#[test]
fn intact_cubic_network_has_unit_modulus_and_strength() {
    for lateral in [LateralBoundary::Periodic, LateralBoundary::Free] {
        for (w, d, h) in [(4, 4, 4), (3, 5, 4), (6, 6, 6)] {
            let lattice = cubic(w, d, h, lateral);
            for kind in BackendKind::CONCRETE {
                let mut eq = exact_equilibrium(network(&lattice, &[]), kind);
                let e = young_modulus(&eq);
                assert!(
                    (e - 1.0).abs() < 1e-12,
                    "{kind:?} {w}x{d}x{h} {lateral:?}: E = {e}"
                );
                let fc = critical_force(&mut eq).unwrap().critical_force;
                assert!((fc - 1.0).abs() < 1e-12, "{kind:?} {w}x{d}x{h}: F_c = {fc}");
            }
        }
    }
}

/// The gap's jump tends to 3/2 of the far field: the error falls with L (measured:
/// 1.1e-2, 8.2e-4, 1.8e-4, 5.8e-5 at L = 4, 8, 12, 16, about L^−3.7).
#[test]
fn a_missing_spring_approaches_three_halves() {
    let mut errors = Vec::new();
    for side in [4, 8, 12, 16] {
        let r = single_missing_spring(cubic(side, side, side, LateralBoundary::Periodic), |p| {
            BackendKind::Cholesky.create(p)
        })
        .unwrap();
        errors.push((r.gap_ratio - GAP_RATIO_CUBIC).abs());
    }
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(errors[3] < 1e-4, "{errors:?}");
}

/// `E ≈ 1 − 3Φ/2` to first order: on 12³ lattices, 8 samples per porosity, the slope
/// `(1 − ⟨E⟩)/Φ` has a standard error of about 0.05 (measured); it must be within 3 of
/// them plus 0.05 (the second-order term at Φ ≤ 0.05) of 3/2 — 2D's slope 2 is
/// excluded. Bond percolation (`Φ_c ≈ 0.7512`): of 100 samples of 8³, almost none is
/// broken at start well below `Φ_c`, almost all well above, and about half near it.
#[test]
fn effective_medium_slope_and_percolation() {
    let lattice = cubic(12, 12, 12, LateralBoundary::Periodic);
    for phi in [0.02, 0.05] {
        let ensemble =
            Ensemble::homogeneous(Arc::clone(&lattice), phi, 3, PorosityEnsemble::Redrawn).unwrap();
        let e: Vec<f64> = (0..8)
            .map(|i| {
                let net = ensemble.network(ensemble.sample_seed(i)).unwrap();
                young_modulus(&exact_equilibrium(net, BackendKind::Cholesky))
            })
            .collect();
        let s = Summary::of(&e);
        let (slope, error) = ((1.0 - s.mean) / phi, s.stderr / phi);
        assert!(
            (slope - 1.5).abs() < 3.0 * error + 0.05,
            "Φ = {phi}: slope {slope} ± {error}"
        );
    }
    let small = cubic(8, 8, 8, LateralBoundary::Periodic);
    for (phi, least, most) in [(0.6, 0, 5), (0.75, 20, 80), (0.85, 95, 100)] {
        let ensemble =
            Ensemble::homogeneous(Arc::clone(&small), phi, 4, PorosityEnsemble::Redrawn).unwrap();
        let broken = (0..100)
            .filter(|&i| {
                !ensemble
                    .network(ensemble.sample_seed(i))
                    .unwrap()
                    .is_spanning()
            })
            .count();
        assert!(
            (least..=most).contains(&broken),
            "Φ = {phi}: {broken} of 100 broken"
        );
    }
}
