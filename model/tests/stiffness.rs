//! Stiffness disorder's exact anchors: a uniform rescaling of every spring, springs in
//! series, and Keller–Dykhne's self-dual limit `E → √H` (docs/src/model.md, "Quenched
//! disorder"), on every backend.

mod common;

use common::{exact_equilibrium, network, square};
use std::sync::Arc;
use thermofrac_analysis::stats::Summary;
use thermofrac_model::{
    Ensemble, LateralBoundary, PorosityEnsemble, StiffnessLaw, Stiffnesses, critical_force,
    young_modulus,
};
use thermofrac_solvers::BackendKind;

/// Every spring of stiffness `H` (two-phase with `P = 1`): the displacements scale by
/// `1/H` and the forces not at all, so `E = H · E(k = 1)` and the whole quasi-static
/// sequence, hence `F_c`, is the unit network's, on porous networks and every backend.
#[test]
fn a_uniform_stiffness_scales_the_modulus_and_keeps_the_strength() {
    let lattice = square(12, 10, LateralBoundary::Periodic);
    let unit =
        Ensemble::homogeneous(Arc::clone(&lattice), 0.15, 3, PorosityEnsemble::Redrawn).unwrap();
    for hard in [0.01, 7.5] {
        let scaled = unit
            .clone()
            .with_stiffness_law(StiffnessLaw::TwoPhase {
                hard,
                fraction: 1.0,
            })
            .unwrap();
        for index in 0..4 {
            let seed = unit.sample_seed(index);
            for kind in BackendKind::CONCRETE {
                let mut a = exact_equilibrium(unit.network(seed).unwrap(), kind);
                let mut b = exact_equilibrium(scaled.network(seed).unwrap(), kind);
                if !a.network().is_spanning() {
                    continue;
                }
                let (ea, eb) = (young_modulus(&a), young_modulus(&b));
                assert!(
                    (eb / (hard * ea) - 1.0).abs() < 1e-12,
                    "{kind:?}: {eb} vs {hard}·{ea}"
                );
                let (sa, sb) = (
                    critical_force(&mut a).unwrap(),
                    critical_force(&mut b).unwrap(),
                );
                assert!(
                    (sa.critical_force - sb.critical_force).abs() < 1e-12,
                    "{kind:?} H = {hard}: F_c {} vs {}",
                    sa.critical_force,
                    sb.critical_force
                );
                assert_eq!(sa.breaks_to_rupture, sb.breaks_to_rupture, "{kind:?}");
            }
        }
    }
}

/// One free column is `Ly + 1` springs in series: its compliance is `Σ 1/k_s`, so
/// `E = (Ly + 1) / Σ 1/k_s` exactly (the bar separation over the top's displacement at
/// unit force), and every spring carries the unit force: `F_c = 1`.
#[test]
fn springs_in_series_add_their_compliances() {
    let lattice = square(1, 9, LateralBoundary::Free);
    let ensemble = Ensemble::homogeneous(Arc::clone(&lattice), 0.0, 8, PorosityEnsemble::Redrawn)
        .and_then(|e| e.with_stiffness_law(StiffnessLaw::LogUniform(3.0)))
        .unwrap();
    for index in 0..5 {
        let net = ensemble.network(ensemble.sample_seed(index)).unwrap();
        let k = net.stiffnesses().expect("disordered").values().to_vec();
        let vertical: Vec<usize> = (0..lattice.spring_count())
            .filter(|&s| lattice.spring(s).orientation == thermofrac_model::Orientation::Vertical)
            .collect();
        assert_eq!(vertical.len(), 10);
        let compliance: f64 = vertical.iter().map(|&s| 1.0 / k[s]).sum();
        for kind in BackendKind::CONCRETE {
            let mut eq = exact_equilibrium(net.clone(), kind);
            let e = young_modulus(&eq);
            assert!(
                (e * compliance / 10.0 - 1.0).abs() < 1e-12,
                "{kind:?}: E = {e}"
            );
            let fc = critical_force(&mut eq).unwrap().critical_force;
            assert!((fc - 1.0).abs() < 1e-12, "{kind:?}: F_c = {fc}");
        }
    }
}

/// A stiffness list of the wrong length, or with a value that is not positive, is
/// refused with the reason.
#[test]
fn bad_stiffness_lists_are_refused() {
    let lattice = square(4, 4, LateralBoundary::Periodic);
    let short = Stiffnesses::from_values(vec![1.0; 3]).unwrap();
    let e = network(&lattice, &[])
        .with_stiffnesses(Arc::new(short))
        .unwrap_err();
    assert!(e.to_string().contains("3 stiffnesses given for"), "{e}");
    let e = Stiffnesses::from_values(vec![1.0, -2.0]).unwrap_err();
    assert!(e.contains("stiffness of spring 1 is -2"), "{e}");
}

/// Keller–Dykhne: the square bond lattice is self-dual, so with `k = H` or 1 at equal
/// odds (and with `ln k` symmetric about 0) the effective modulus tends to the
/// geometric mean, `√H` (and 1), as `L → ∞`. At L = 48 with 24 samples: the measured
/// standard error is 0.0012 (two-phase, H = 0.1) and 0.0019 (log-uniform, W = 1), and
/// the finite-size offset is below 0.005 (0.0064 at L = 32, 0.0008 at L = 128 measured
/// for two-phase); the tolerance 0.005 + 4 standard errors (0.010 and 0.013) cannot be
/// met by the arithmetic (0.55, 1.18) or harmonic (0.18, 0.85) means.
#[test]
fn self_dual_disorder_gives_the_geometric_mean() {
    let lattice = square(48, 48, LateralBoundary::Periodic);
    for (law, exact, tolerance) in [
        (
            StiffnessLaw::TwoPhase {
                hard: 0.1,
                fraction: 0.5,
            },
            0.1f64.sqrt(),
            0.010,
        ),
        (StiffnessLaw::LogUniform(1.0), 1.0, 0.013),
    ] {
        let ensemble =
            Ensemble::homogeneous(Arc::clone(&lattice), 0.0, 5, PorosityEnsemble::Redrawn)
                .and_then(|e| e.with_stiffness_law(law))
                .unwrap();
        let moduli: Vec<f64> = (0..24)
            .map(|i| {
                let net = ensemble.network(ensemble.sample_seed(i)).unwrap();
                young_modulus(&exact_equilibrium(net, BackendKind::Cholesky))
            })
            .collect();
        let s = Summary::of(&moduli);
        assert!(
            (s.mean - exact).abs() < tolerance,
            "{law}: ⟨E⟩ = {} ± {} against {exact}",
            s.mean,
            s.stderr
        );
    }
}
