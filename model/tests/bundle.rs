//! The equal-load-sharing fibre bundle against its exact results (docs/src/model.md, anchors
//! (a) and (b)): the Markov chain's mean and variance of the lifetime, for both
//! dynamics and the bundle's own path as well as the general one; the sorted `F_c`
//! against the general quasi-static search; and Daniels' `F_c` for uniform thresholds.

mod common;

use common::{lifetimes, load};
use std::sync::Arc;
use thermofrac_analysis::stats::Summary;
use thermofrac_model::exact::{
    bundle_burst_distribution, bundle_lifetime_moments, daniels_strength,
};
use thermofrac_model::{
    BreakHazard, BreakingCriterion, Burst, Dynamics, Ensemble, Lattice, PorosityEnsemble,
    ThresholdLaw, Thresholds, critical_force, critical_force_with_bursts, quasi_static_search,
};
use thermofrac_solvers::BackendKind;

/// The chain's moments (`model::exact`), two-sided criterion.
fn exact_moments(fibres: usize, force: f64, kt: f64) -> (f64, f64) {
    bundle_lifetime_moments(fibres, force, kt, BreakingCriterion::TwoSided)
}

/// The recursion itself: one fibre dies at its first break, so τ is geometric with
/// mean 1/p and variance (1 − p)/p².
#[test]
fn the_recursion_of_one_fibre_is_geometric() {
    let p = BreakHazard::new(0.6, 1.0, 0.05f64.sqrt(), BreakingCriterion::TwoSided)
        .ln_p
        .exp();
    let (mean, var) = exact_moments(1, 0.6, 0.05);
    assert!((mean - 1.0 / p).abs() < 1e-12 * mean);
    assert!((var - (1.0 - p) / (p * p)).abs() < 1e-9 * var);
}

/// Mean and variance of the lifetime against the chain, for several N, F0 and k_BT and
/// both dynamics. With M = 3000 samples the mean's standard error is √(Var/M); the
/// sample variance's is at most Var √(8/M) (the lifetime is no heavier-tailed than an
/// exponential, kurtosis ≤ 9), 5% here: the tolerances are 5 standard errors.
#[test]
fn lifetimes_follow_the_exact_markov_chain() {
    let m = 3000;
    for (fibres, force, kt) in [
        (1, 0.6, 0.05),
        (5, 0.5, 0.05),
        (20, 0.4, 0.08),
        (12, 0.7, 0.02),
    ] {
        let (mean, var) = exact_moments(fibres, force, kt);
        let lattice = Arc::new(Lattice::bundle(fibres).unwrap());
        let ensemble =
            Ensemble::homogeneous(lattice, 0.0, fibres as u64, PorosityEnsemble::Redrawn).unwrap();
        for dynamics in [Dynamics::Event, Dynamics::Stepped] {
            let taus = lifetimes(&ensemble, m, load(force, kt), dynamics);
            let s = Summary::of(&taus);
            let se = (var / m as f64).sqrt();
            assert!(
                (s.mean - mean).abs() < 5.0 * se,
                "N={fibres} F0={force} kT={kt} {dynamics}: ⟨τ⟩ = {} vs exact {mean} (se {se})",
                s.mean
            );
            let v = s.std * s.std;
            assert!(
                (v - var).abs() < 5.0 * var * (8.0 / m as f64).sqrt(),
                "N={fibres} F0={force} kT={kt} {dynamics}: Var τ = {v} vs exact {var}"
            );
        }
    }
}

/// The general per-fibre dynamics (taken when the thresholds differ, here by 1e-12 on
/// one fibre) gives the same chain: its mean within 5 standard errors of the exact one.
#[test]
fn the_general_path_agrees_with_the_chain() {
    let (fibres, force, kt, m) = (8, 0.5, 0.05, 2000);
    let (mean, var) = exact_moments(fibres, force, kt);
    let mut values = vec![1.0; fibres];
    values[3] = 1.0 - 1e-12;
    let lattice = Arc::new(Lattice::bundle(fibres).unwrap());
    let thresholds = Arc::new(Thresholds::from_values(values).unwrap());
    let ensemble = Ensemble::new(lattice, thresholds, 0.0, 4, PorosityEnsemble::Redrawn).unwrap();
    for dynamics in [Dynamics::Event, Dynamics::Stepped] {
        let s = Summary::of(&lifetimes(&ensemble, m, load(force, kt), dynamics));
        let se = (var / m as f64).sqrt();
        assert!(
            (s.mean - mean).abs() < 5.0 * se,
            "{dynamics}: {} vs {mean}",
            s.mean
        );
    }
}

/// The sorted F_c and bursts equal the general quasi-static search's (largest |f|/f_c
/// first) on bundles with disordered thresholds and porosity, to rounding.
#[test]
fn sorted_strength_equals_the_quasi_static_search() {
    for (fibres, law, porosity) in [
        (30, ThresholdLaw::Uniform(0.5), 0.0),
        (50, ThresholdLaw::Gaussian(0.2), 0.2),
        (17, ThresholdLaw::Weibull(3.0), 0.1),
    ] {
        let lattice = Arc::new(Lattice::bundle(fibres).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, porosity, 9, PorosityEnsemble::Redrawn)
            .unwrap()
            .with_threshold_law(law)
            .unwrap();
        for i in 0..5 {
            let seed = ensemble.sample_seed(i);
            let make = || {
                let backend = BackendKind::Cholesky.create(ensemble.system()).unwrap();
                ensemble.equilibrium(seed, backend).unwrap()
            };
            let (fast, fast_bursts) = critical_force_with_bursts(&mut make()).unwrap();
            let (general, general_bursts) = quasi_static_search(&mut make()).unwrap();
            let fc = general.critical_force;
            assert!(
                (fast.critical_force - fc).abs() < 1e-12,
                "{law}: {} vs {fc}",
                fast.critical_force
            );
            assert_eq!(fast.breaks_to_rupture, general.breaks_to_rupture);
            // The same bursts: sizes equal, loads to rounding.
            let sizes = |b: &[Burst]| b.iter().map(|b| b.size).collect::<Vec<_>>();
            assert_eq!(sizes(&fast_bursts), sizes(&general_bursts), "{law}");
            for (a, b) in fast_bursts.iter().zip(&general_bursts) {
                assert!((a.load - b.load).abs() < 1e-12);
            }
            assert_eq!(fast, critical_force(&mut make()).unwrap());
            let intact = (fibres as f64 - (porosity * fibres as f64).round()) / fibres as f64;
            assert!((fast.modulus - intact).abs() < 1e-15);
        }
    }
}

/// Daniels: with thresholds uniform on [1 − D, 1 + D], F_c per fibre tends to
/// (1 + D)²/(8D) for D ≥ 1/3, and is 1 − D (the first break ruptures) below. The
/// finite-N correction is of order N^{−2/3} (Smith; 0.2% at N = 10⁵, below the
/// 1% allowed) and the sample-to-sample spread of F_c is of order N^{−1/2} (0.3%):
/// 5 samples at N = 10⁵.
#[test]
fn daniels_strength_of_uniform_thresholds() {
    let fibres = 100_000;
    let lattice = Arc::new(Lattice::bundle(fibres).unwrap());
    for d in [0.5, 0.8, 0.2] {
        let limit = daniels_strength(d);
        let ensemble =
            Ensemble::homogeneous(Arc::clone(&lattice), 0.0, 21, PorosityEnsemble::Redrawn)
                .unwrap()
                .with_threshold_law(ThresholdLaw::Uniform(d))
                .unwrap();
        let strengths: Vec<f64> = (0..5)
            .map(|i| {
                let seed = ensemble.sample_seed(i);
                let backend = BackendKind::Cholesky.create(ensemble.system()).unwrap();
                critical_force(&mut ensemble.equilibrium(seed, backend).unwrap())
                    .unwrap()
                    .critical_force
            })
            .collect();
        let mean = Summary::of(&strengths).mean;
        assert!(
            (mean - limit).abs() < 0.01 * limit,
            "D = {d}: ⟨F_c⟩ = {mean}, Daniels {limit}"
        );
    }
}

/// Hemmer–Hansen's exact distribution tends to Δ^{−5/2}: the local exponent between
/// Δ = 1000 and 2000 is within 0.02 of 5/2, and between 8 and 16 it is still steeper.
#[test]
fn the_exact_burst_distribution_tends_to_five_halves() {
    let p = bundle_burst_distribution(0.9, 2000);
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    let local = |a: usize, b: usize| -(p[b - 1] / p[a - 1]).ln() / (b as f64 / a as f64).ln();
    assert!(
        (local(1000, 2000) - 2.5).abs() < 0.02,
        "{}",
        local(1000, 2000)
    );
    assert!(local(8, 16) > 2.5, "{}", local(8, 16));
}
