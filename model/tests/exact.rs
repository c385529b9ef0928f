//! Exact results of the model: the intact network, and one missing spring in a large
//! periodic lattice (the lattice Green's function values).

mod common;

use common::{equilibrium, exact_equilibrium, network, square};
use thermofrac_model::exact::{
    GAP_RATIO_INFINITE, NEIGHBOUR_RATIO_INFINITE, single_missing_spring,
};
use thermofrac_model::{LateralBoundary, critical_force, young_modulus};
use thermofrac_solvers::BackendKind;

#[test]
fn intact_network_has_unit_modulus_and_strength() {
    for lateral in [LateralBoundary::Periodic, LateralBoundary::Free] {
        for (w, h) in [(8, 8), (12, 5), (3, 17), (20, 20)] {
            let lattice = square(w, h, lateral);
            for kind in BackendKind::CONCRETE {
                let mut eq = exact_equilibrium(network(&lattice, &[]), kind);
                let e = young_modulus(&eq);
                assert!(
                    (e - 1.0).abs() < 1e-12,
                    "{kind:?} {w}x{h} {lateral:?}: E = {e}"
                );
                let strength = critical_force(&mut eq).unwrap();
                assert!(
                    (strength.critical_force - 1.0).abs() < 1e-12,
                    "{kind:?} {w}x{h} {lateral:?}: F_c = {}",
                    strength.critical_force
                );
                assert!(!eq.network().is_spanning());
            }
        }
    }
}

#[test]
fn every_vertical_spring_of_the_intact_network_carries_f0() {
    let lattice = square(9, 6, LateralBoundary::Periodic);
    let eq = equilibrium(network(&lattice, &[]), BackendKind::Cholesky);
    for (s, spring) in lattice.springs().iter().enumerate() {
        let expected = match spring.orientation {
            thermofrac_model::Orientation::Vertical => 1.0,
            thermofrac_model::Orientation::Horizontal => 0.0,
        };
        assert!((eq.unit_forces()[s] - expected).abs() < 1e-12);
    }
}

#[test]
fn single_missing_spring_approaches_the_infinite_lattice() {
    // Infinite square lattice: the jump across a missing bond is twice the far-field
    // jump, and each nearest parallel bond carries 4/π of the far-field force. The
    // finite lattice converges to both as L grows (bars and images at distance ~L/2).
    let sides = [8, 16, 32, 64, 128];
    let errors: Vec<(f64, f64)> = sides
        .iter()
        .map(|&l| {
            let lattice = square(l, l, LateralBoundary::Periodic);
            let r = single_missing_spring(lattice, |p| BackendKind::Cholesky.create(p)).unwrap();
            (
                (r.gap_ratio - GAP_RATIO_INFINITE).abs(),
                (r.neighbour_ratio - NEIGHBOUR_RATIO_INFINITE).abs(),
            )
        })
        .collect();
    for (l, (e_gap, e_nb)) in sides.iter().zip(&errors) {
        eprintln!("L = {l:4}: |gap/far − 2| = {e_gap:.2e}, |neighbour/far − 4/π| = {e_nb:.2e}");
    }
    // Measured: both errors fall about 8× per doubling of L (≈ L⁻³); demand at least 4×.
    for w in errors.windows(2) {
        assert!(
            w[1].0 < w[0].0 / 4.0 && w[1].1 < w[0].1 / 4.0,
            "errors must shrink with L: {errors:?}"
        );
    }
    let (e_gap, e_nb) = errors[errors.len() - 1];
    assert!(
        e_gap < 1e-5 && e_nb < 1e-5,
        "L = 128 errors {e_gap:.2e}, {e_nb:.2e}"
    );
}

/// The first spring with the largest `|f| / f_c` by a plain scan (the definition).
fn first_most_loaded(eq: &thermofrac_model::Equilibrium) -> Option<(usize, f64)> {
    let thresholds = eq.network().thresholds();
    let mut best: Option<(usize, f64)> = None;
    for (s, &f) in eq.unit_forces().iter().enumerate() {
        let ratio = f.abs() / thresholds.get(s);
        if ratio > best.map_or(0.0, |b| b.1) {
            best = Some((s, ratio));
        }
    }
    best
}

#[test]
fn most_loaded_spring_is_the_first_with_the_largest_ratio() {
    // The intact 11 × 7 lattice ties every vertical spring exactly in some columns;
    // 11 × 8 + 11 × 7 = 165 springs is not a multiple of the scan's lanes. Along the
    // whole breaking sequence (ties, then a growing crack) the choice is the scan's.
    let lattice = square(11, 7, LateralBoundary::Periodic);
    let mut eq = equilibrium(network(&lattice, &[]), BackendKind::Cholesky);
    let mut breaks = 0;
    loop {
        let expected = first_most_loaded(&eq);
        assert_eq!(thermofrac_model::most_loaded_spring(&eq), expected);
        let Some((spring, _)) = expected else { break };
        eq.break_springs(&[spring]).unwrap();
        breaks += 1;
    }
    assert!(
        breaks >= 11,
        "the sequence ends at rupture ({breaks} breaks)"
    );
    assert!(!eq.network().is_spanning());
}
