//! Fixed-seed inputs shared by the benchmarks — the same networks and breaking
//! sequences for every backend — and the self-timed backend report: its measurements
//! ([`report`]), their page ([`page`]) and the speed targets judged from them
//! ([`targets`]).

pub mod disorder;
pub mod page;
pub mod report;
pub mod targets;
pub mod timing;

use std::sync::Arc;
use thermofrac_model::{
    Ensemble, Equilibrium, Geometry, LateralBoundary, Lattice, PorosityEnsemble, ThresholdLaw,
    most_loaded_spring,
};
use thermofrac_solvers::BackendKind;

/// Porosity of every benchmark network (the paper's Fig. 2 value).
pub const POROSITY: f64 = 0.1;

/// The load of the bundle's lifetime benchmark: F0 = 0.3 per fibre at k_BT = 0.01
/// (⟨τ⟩ of about 10¹⁰ steps, every fibre broken one break step at a time at first).
pub const BUNDLE_LOAD: thermofrac_model::ThermalLoad = thermofrac_model::ThermalLoad {
    force: 0.3,
    kt: 0.01,
    max_steps: None,
    criterion: thermofrac_model::BreakingCriterion::TwoSided,
};

/// The benchmark ensemble at side `side` (periodic, Φ = 0.1, master seed 2026).
pub fn ensemble(side: usize) -> Ensemble {
    ensemble_of(Geometry::Square, side)
}

/// The benchmark ensemble of a geometry at side `side`: the periodic `L × L` square
/// or `L³` cubic lattice, Φ = 0.1, master seed 2026.
pub fn ensemble_of(geometry: Geometry, side: usize) -> Ensemble {
    let periodic = LateralBoundary::Periodic;
    let lattice = match geometry {
        Geometry::Cubic => Lattice::cubic(side, side, side, periodic),
        _ => Lattice::square(side, side, periodic),
    };
    let lattice = Arc::new(lattice.expect("benchmark sizes are valid"));
    Ensemble::homogeneous(lattice, POROSITY, 2026, PorosityEnsemble::Redrawn)
        .expect("valid porosity")
}

/// The benchmark bundle of `fibres` fibres (intact, master seed 2026), with thresholds
/// drawn from `law`.
pub fn bundle(fibres: usize, law: ThresholdLaw) -> Ensemble {
    let lattice = Arc::new(Lattice::bundle(fibres).expect("benchmark sizes are valid"));
    Ensemble::homogeneous(lattice, 0.0, 2026, PorosityEnsemble::Redrawn)
        .and_then(|e| e.with_threshold_law(law))
        .expect("valid law")
}

/// The first spanning sample's seed.
pub fn spanning_seed(ensemble: &Ensemble) -> u64 {
    (0..)
        .map(|i| ensemble.sample_seed(i))
        .find(|&seed| ensemble.network(seed).is_ok_and(|n| n.is_spanning()))
        .expect("some sample spans at Φ = 0.1")
}

/// The sample in equilibrium with a backend of this kind.
pub fn equilibrium(ensemble: &Ensemble, seed: u64, kind: BackendKind) -> Equilibrium {
    let backend = kind
        .create(ensemble.system())
        .expect("backend accepts the size");
    ensemble.equilibrium(seed, backend).expect("solvable")
}

/// The quasi-static breaking sequence of the sample (springs in breaking order, up
/// to rupture), from the `cholesky` backend.
pub fn breaking_sequence(ensemble: &Ensemble, seed: u64) -> Vec<usize> {
    let mut eq = equilibrium(ensemble, seed, BackendKind::Cholesky);
    let mut sequence = Vec::new();
    while let Some((worst, _)) = most_loaded_spring(&eq) {
        eq.break_springs(&[worst]).expect("solvable");
        sequence.push(worst);
    }
    sequence
}

/// How far one backend is benchmarked on one lattice: the largest side of each kind of
/// measurement (`usize::MAX`: every size asked for).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// The report measures the backend at all (its per-break cost) up to this side.
    pub measured: usize,
    /// The report also times a whole `F_c` run (the median of up to five) up to here.
    pub strength: usize,
    /// The criterion benchmarks, which repeat every run tens of times, include the
    /// backend up to this side (they run the square lattice only: on the cubic one this
    /// is the `strength` limit).
    pub criterion: usize,
}

/// The benchmarks' one feasibility table: how far each backend is measured, by
/// lattice — the dense reference only where it is reasonable, the CG variants, multigrid
/// and the refactoring baseline below the sizes where they take minutes, `cholesky`
/// everywhere.
pub fn limits(kind: BackendKind, geometry: Geometry) -> Limits {
    const EVERY: usize = usize::MAX;
    let (measured, strength, criterion) = match (geometry, kind) {
        (Geometry::Cubic, BackendKind::DenseLu) => (15, 12, 12),
        (Geometry::Cubic, BackendKind::Cholesky) => (EVERY, EVERY, EVERY),
        (Geometry::Cubic, BackendKind::Multigrid) => (32, 32, 16),
        (Geometry::Cubic, _) => (24, 16, 16),
        (_, BackendKind::DenseLu) => (48, 32, 32),
        (_, BackendKind::Cg | BackendKind::CgCholesky) => (256, 128, 128),
        (_, BackendKind::Multigrid) => (512, 128, 128),
        (_, BackendKind::CholeskyRefactor) => (EVERY, 256, 128),
        _ => (EVERY, EVERY, EVERY),
    };
    Limits {
        measured,
        strength,
        criterion,
    }
}

/// Backends the criterion benchmarks run at side `side` of the square lattice (see
/// [`limits`]), `cholesky` first.
pub fn backends_for(side: usize) -> Vec<BackendKind> {
    [
        BackendKind::Cholesky,
        BackendKind::CholeskyRefactor,
        BackendKind::Cg,
        BackendKind::CgCholesky,
        BackendKind::Multigrid,
        BackendKind::DenseLu,
    ]
    .into_iter()
    .filter(|&kind| side <= limits(kind, Geometry::Square).criterion)
    .collect()
}
