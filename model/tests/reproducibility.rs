//! Porosity draws exactly round(ΦN) springs, reproducibly from the seed.

use std::sync::Arc;
use thermofrac_model::{Ensemble, LateralBoundary, Lattice, PorosityEnsemble};

#[test]
fn porosity_removes_exactly_round_phi_n_springs_reproducibly() {
    for (w, h, lateral) in [
        (50, 50, LateralBoundary::Periodic),
        (17, 9, LateralBoundary::Free),
    ] {
        let lattice = Arc::new(Lattice::square(w, h, lateral).unwrap());
        let n = lattice.spring_count();
        for porosity in [0.0, 0.05, 0.1, 0.28, 0.45, 0.9] {
            let ensemble =
                Ensemble::homogeneous(Arc::clone(&lattice), porosity, 7, PorosityEnsemble::Redrawn)
                    .unwrap();
            let expected = (porosity * n as f64).round() as usize;
            let seed = ensemble.sample_seed(3);
            let a = ensemble.network(seed).unwrap();
            let b = ensemble.network(seed).unwrap();
            assert_eq!(a.absent_at_start(), expected, "{w}x{h} Φ = {porosity}");
            assert_eq!(a.intact_mask(), b.intact_mask(), "same seed, same network");
            if expected > 0 && expected < n {
                let other = ensemble.network(ensemble.sample_seed(4)).unwrap();
                assert_ne!(
                    a.intact_mask(),
                    other.intact_mask(),
                    "another sample, another network"
                );
            }
        }
    }
    // docs/src/model.md's worked value: L = 50, Φ = 0.05 → 253 absent springs.
    let lattice = Arc::new(Lattice::square(50, 50, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.05, 0, PorosityEnsemble::Redrawn).unwrap();
    assert_eq!(ensemble.network(1).unwrap().absent_at_start(), 253);
}

#[test]
fn fixed_pattern_ensemble_shares_one_network() {
    let lattice = Arc::new(Lattice::square(20, 20, LateralBoundary::Periodic).unwrap());
    let fixed =
        Ensemble::homogeneous(Arc::clone(&lattice), 0.2, 5, PorosityEnsemble::Fixed).unwrap();
    let a = fixed.network(fixed.sample_seed(0)).unwrap();
    let b = fixed.network(fixed.sample_seed(1)).unwrap();
    assert_eq!(a.intact_mask(), b.intact_mask());
    let noise_a: u64 = rand::Rng::random(&mut fixed.noise(fixed.sample_seed(0)));
    let noise_b: u64 = rand::Rng::random(&mut fixed.noise(fixed.sample_seed(1)));
    assert_ne!(noise_a, noise_b, "only the noise differs");
}
