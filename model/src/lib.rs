//! The porous spring-network model of thermally activated fracture (Guarino &
//! Ciliberto): lattice geometry, porosity, network connectivity, the linear-solver
//! seam, static observables, the thermal dynamics, and the validated parameter layer
//! ([`parameters`]) and choice names ([`names`]) every front end shares.
//!
//! The physics is pinned down in docs/src/model.md, which also says where the project's choices
//! differ. A typical run: check a [`ScenarioSpec`] into a [`Scenario`], take its
//! [`Ensemble`] and a sample's [`Network`], wrap it in an [`Equilibrium`] with a
//! [`LinearBackend`], and measure [`young_modulus`], [`critical_force`] or
//! [`run_lifetime`].
//!
//! The modulus and strength of one sample of a small porous lattice:
//!
//! ```
//! use std::sync::Arc;
//! use thermofrac_model::{
//!     Ensemble, LateralBoundary, Lattice, PorosityEnsemble, critical_force, young_modulus,
//! };
//! use thermofrac_solvers::BackendKind;
//!
//! let lattice = Arc::new(Lattice::square(8, 8, LateralBoundary::Periodic)?);
//! let ensemble = Ensemble::homogeneous(lattice, 0.1, 7, PorosityEnsemble::Redrawn)?;
//! let backend = BackendKind::Cholesky.create(ensemble.system())?;
//! let mut eq = ensemble.equilibrium(ensemble.sample_seed(0), backend)?;
//! let modulus = young_modulus(&eq);
//! assert!(modulus > 0.0 && modulus < 1.0, "pores soften the intact E0 = 1");
//! let strength = critical_force(&mut eq)?;
//! assert!(strength.critical_force > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bundle;
pub mod dynamics;
pub mod ensemble;
pub mod equilibrium;
pub mod exact;
pub mod geometry;
mod laws;
pub mod names;
pub mod network;
pub mod normal;
pub mod observables;
pub mod parameters;
pub mod porosity;
pub mod rng;
pub mod runs;
pub mod solver;
pub mod stiffness;
pub mod system;
pub mod thermal;
pub mod thresholds;

pub use dynamics::EventCandidates;
pub use ensemble::{Ensemble, EnsembleError, PorosityEnsemble, SampleError};
pub use equilibrium::{Equilibrium, largest_ratio, most_loaded_spring};
pub use geometry::{Geometry, LateralBoundary, Lattice, Orientation, Spring, SpringId, Terminal};
pub use names::{Named, UnknownName};
pub use network::{Network, Removal};
pub use normal::{BreakHazard, BreakingCriterion, NoiseVariance};
pub use observables::{Burst, Strength, bursts, quasi_static_search, young_modulus};
pub use parameters::{
    Field, ParameterError, Scenario, ScenarioSpec, ThermalParameters, force_at_reduced_load,
    reduced_load,
};
pub use porosity::PoreSites;
pub use runs::{
    critical_force, critical_force_with_bursts, run_lifetime, run_lifetime_observed,
    run_lifetime_or_stop,
};
pub use solver::{BackendReport, LinearBackend, MostLoadedSearch, SolverError, timed};
pub use stiffness::{StiffnessLaw, Stiffnesses};
pub use system::SparsityPattern;
pub use thermal::{
    Cascade, Dynamics, Fate, Lifetime, RunObserver, StopRequest, ThermalLoad, TraceEvent,
    TracedStep,
};
pub use thresholds::{ThresholdLaw, Thresholds};
