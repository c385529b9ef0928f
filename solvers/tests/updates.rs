//! The incremental backends (Cholesky rank-1 updates, dense Sherman–Morrison, CG with
//! the last factor as preconditioner) stay as accurate as a fresh factorisation over
//! many removals.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use thermofrac_model::{
    BackendReport, Ensemble, Equilibrium, LateralBoundary, Lattice, PorosityEnsemble,
};
use thermofrac_solvers::BackendKind;

/// Removes up to `limit` random intact springs (mostly one at a time, sometimes three
/// in a step, as in the dynamics) from a Φ = 5% `side × side` network solved by `kind`,
/// comparing with a fresh factorisation every 50 removals. Returns the removals made,
/// the worst relative force error and the backend's report.
fn drift(kind: BackendKind, side: usize, limit: usize) -> (usize, f64, BackendReport) {
    let lattice = Arc::new(Lattice::square(side, side, LateralBoundary::Periodic).unwrap());
    let ensemble =
        Ensemble::homogeneous(Arc::clone(&lattice), 0.05, 3, PorosityEnsemble::Redrawn).unwrap();
    let seed = ensemble.sample_seed(0);
    let mut updated = ensemble
        .equilibrium(seed, kind.create(ensemble.system()).unwrap())
        .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut removals = 0;
    let mut worst = 0.0f64;
    while removals < limit && updated.network().is_spanning() {
        let intact: Vec<usize> = (0..lattice.spring_count())
            .filter(|&s| updated.network().is_intact(s))
            .collect();
        let batch: Vec<usize> = if removals % 7 == 0 {
            let mut b: Vec<usize> = (0..3)
                .map(|_| intact[rng.random_range(0..intact.len())])
                .collect();
            b.sort_unstable();
            b.dedup();
            b
        } else {
            vec![intact[rng.random_range(0..intact.len())]]
        };
        removals += batch.len();
        updated.break_springs(&batch).unwrap();
        if removals % 50 < batch.len() && updated.network().is_spanning() {
            let fresh = Equilibrium::new(
                updated.network().clone(),
                BackendKind::CholeskyRefactor
                    .create(ensemble.system())
                    .unwrap(),
                Arc::clone(ensemble.system()),
            )
            .unwrap();
            let scale = fresh
                .unit_forces()
                .iter()
                .fold(0.0f64, |m, f| m.max(f.abs()));
            let diff = fresh
                .unit_forces()
                .iter()
                .zip(updated.unit_forces())
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            worst = worst.max(diff / scale);
        }
    }
    let report = updated.backend_report();
    eprintln!(
        "{}: {removals} removals, {} updates, {} factorisations, {} iterations, worst relative force error {worst:.2e}",
        kind.name(),
        report.updates,
        report.factorisations,
        report.iterations
    );
    (removals, worst, report)
}

#[test]
fn updated_factor_matches_a_fresh_one_after_thousands_of_removals() {
    let (removals, worst, report) = drift(BackendKind::Cholesky, 64, 3000);
    assert!(
        removals >= 2000,
        "the network ruptured too early ({removals} removals)"
    );
    assert!(
        report.updates >= removals && report.factorisations == 1,
        "removals must be applied as updates: {report:?}"
    );
    assert!(worst < 1e-10, "updated factor drifted: {worst:.2e}");
}

#[test]
fn sherman_morrison_inverse_matches_a_fresh_one_across_refreshes() {
    // Hundreds of removals at L = 24 (577 unknowns) pass at least two refreshes of the
    // inverse (every 256 modifications).
    let (removals, worst, report) = drift(BackendKind::DenseLu, 24, 800);
    assert!(
        removals >= 400,
        "the network ruptured too early ({removals} removals)"
    );
    assert!(
        report.updates >= removals,
        "removals must be applied as updates: {report:?}"
    );
    assert!(
        (3..removals / 100).contains(&report.factorisations),
        "refreshed every 256 modifications: {report:?}"
    );
    assert!(worst < 1e-9, "updated inverse drifted: {worst:.2e}");
}

#[test]
fn cg_with_the_last_factor_converges_in_few_iterations() {
    let (removals, worst, report) = drift(BackendKind::CgCholesky, 32, 400);
    assert!(
        removals >= 300,
        "the network ruptured too early ({removals} removals)"
    );
    // CG stops at residual 1e-10: forces within 1e-9 of the fresh factor's.
    assert!(worst < 1e-9, "cg-cholesky forces off by {worst:.2e}");
    // The factor is refreshed when a solve passes 16 iterations: far fewer
    // factorisations than solves, and few iterations per solve.
    let per_solve = report.iterations as f64 / report.solves as f64;
    assert!(
        report.factorisations * 5 < report.solves && per_solve <= 17.0,
        "{report:?}: {per_solve:.1} iterations per solve"
    );
}
