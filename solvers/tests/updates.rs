//! The updated Cholesky factor stays as accurate as a fresh factorisation.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use thermofrac_model::{Ensemble, LateralBoundary, Lattice, Pattern};
use thermofrac_solvers::BackendKind;

#[test]
fn updated_factor_matches_a_fresh_one_after_thousands_of_removals() {
    let lattice = Arc::new(Lattice::square(64, 64, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(Arc::clone(&lattice), 0.05, 3, Pattern::Redrawn).unwrap();
    let seed = ensemble.sample_seed(0);
    let mut updated = ensemble
        .equilibrium(
            seed,
            BackendKind::Cholesky.create(ensemble.system()).unwrap(),
        )
        .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut removals = 0;
    let mut worst = 0.0f64;
    while removals < 3000 && updated.network().is_spanning() {
        let intact: Vec<usize> = (0..lattice.spring_count())
            .filter(|&s| updated.network().is_intact(s))
            .collect();
        // Mostly single breaks, sometimes several in one step, as in the dynamics.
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
        if removals % 250 < batch.len() && updated.network().is_spanning() {
            // A fresh factorisation of the same network.
            let fresh = thermofrac_model::Equilibrium::new(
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
        "{removals} removals, {} rank-1 updates, {} factorisations, worst relative force error {worst:.2e}",
        report.updates, report.factorisations
    );
    assert!(
        removals >= 2000,
        "the network ruptured too early ({removals} removals)"
    );
    assert!(
        report.updates >= removals,
        "removals must be applied as updates: {report:?}"
    );
    assert!(worst < 1e-10, "updated factor drifted: {worst:.2e}");
}
