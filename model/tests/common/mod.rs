//! Helpers shared by the model's integration tests.
#![allow(dead_code, missing_docs)]

use std::sync::Arc;
use thermofrac_model::{
    BreakingCriterion, Dynamics, Ensemble, Equilibrium, Fate, LateralBoundary, Lattice, Network,
    SparsityPattern, ThermalLoad, Thresholds, run_lifetime,
};
use thermofrac_solvers::BackendKind;

/// A homogeneous (`f_c = 1`) network with the given absent springs.
pub fn network(lattice: &Arc<Lattice>, absent: &[usize]) -> Network {
    let thresholds = Arc::new(Thresholds::homogeneous(lattice.spring_count(), 1.0).unwrap());
    Network::new(Arc::clone(lattice), thresholds, absent).unwrap()
}

/// The equilibrium of `network` with a backend of this kind.
pub fn equilibrium(network: Network, kind: BackendKind) -> Equilibrium {
    let pattern = Arc::new(SparsityPattern::new(network.lattice()));
    let backend = kind.create(&pattern).unwrap();
    Equilibrium::new(network, backend, pattern).unwrap()
}

pub fn square(width: usize, height: usize, lateral: LateralBoundary) -> Arc<Lattice> {
    Arc::new(Lattice::square(width, height, lateral).unwrap())
}

/// The load `force` per column at `kt`: uncapped, two-sided.
pub fn load(force: f64, kt: f64) -> ThermalLoad {
    ThermalLoad {
        force,
        kt,
        max_steps: None,
        criterion: BreakingCriterion::TwoSided,
    }
}

/// Relative-residual tolerance the exact tests ask of CG, so that its forces are exact
/// to ~1e-14 like the direct backends (its default, 1e-10, gives ~1e-12).
pub const EXACT_CG_TOLERANCE: f64 = 1e-14;

/// The equilibrium with a concrete backend; CG and multigrid at [`EXACT_CG_TOLERANCE`].
pub fn exact_equilibrium(network: Network, kind: BackendKind) -> Equilibrium {
    let pattern = Arc::new(SparsityPattern::new(network.lattice()));
    let settings = thermofrac_solvers::BackendSettings {
        cg: thermofrac_solvers::CgSettings {
            tolerance: EXACT_CG_TOLERANCE,
            ..Default::default()
        },
        multigrid: thermofrac_solvers::MultigridSettings {
            tolerance: EXACT_CG_TOLERANCE,
            ..Default::default()
        },
        ..Default::default()
    };
    let backend = kind.create_with(&pattern, &settings).unwrap();
    Equilibrium::new(network, backend, pattern).unwrap()
}

/// Lifetimes of samples `0..count` of an ensemble (each must rupture).
pub fn lifetimes(
    ensemble: &Ensemble,
    count: u64,
    load: ThermalLoad,
    dynamics: Dynamics,
) -> Vec<f64> {
    (0..count)
        .map(|i| {
            let seed = ensemble.sample_seed(i);
            let backend = BackendKind::Cholesky.create(ensemble.system()).unwrap();
            let mut eq = ensemble.equilibrium(seed, backend).unwrap();
            let outcome = run_lifetime(&mut eq, load, dynamics, &mut ensemble.noise(seed)).unwrap();
            match outcome.fate {
                Fate::Ruptured { lifetime, .. } => lifetime,
                other => panic!("sample {i} did not rupture: {other:?}"),
            }
        })
        .collect()
}
