//! An ensemble of samples of one lattice, porosity, threshold and stiffness law: builds the
//! network and the noise stream of sample `i`.

use crate::equilibrium::Equilibrium;
use crate::geometry::Lattice;
use crate::geometry::SpringId;
use crate::network::{Network, NetworkError};
use crate::porosity::{
    PoreSites, PorosityError, check_porosity, draw_absent_among, pore_candidates,
};
use crate::rng::{Stream, sample_seed, stream_rng};
use crate::solver::{LinearBackend, SolverError};
use crate::stiffness::StiffnessLaw;
use crate::system::SparsityPattern;
use crate::thresholds::{ThresholdLaw, Thresholds};
use rand_chacha::ChaCha8Rng;
use std::sync::{Arc, OnceLock};
use thiserror::Error;

/// An ensemble that cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EnsembleError {
    /// Bad porosity.
    #[error(transparent)]
    Porosity(#[from] PorosityError),
    /// Bad network.
    #[error(transparent)]
    Network(#[from] NetworkError),
}

/// A sample that could not be set up or solved.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SampleError {
    /// The ensemble could not give the network.
    #[error(transparent)]
    Ensemble(#[from] EnsembleError),
    /// The backend failed.
    #[error(transparent)]
    Solver(#[from] SolverError),
}

/// Which porosity patterns an ensemble uses (docs/src/model.md, "Two ensembles"): the
/// porosity ensemble, not to be confused with the linear system's [`SparsityPattern`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PorosityEnsemble {
    /// Every sample draws its own porosity pattern from its sample seed.
    Redrawn,
    /// All samples share the pattern drawn from the master seed; only the noise
    /// differs.
    Fixed,
}

crate::named_enum!(PorosityEnsemble {
    Redrawn => "redrawn",
    Fixed => "fixed",
});

/// Samples of one lattice, porosity and threshold law.
#[derive(Debug, Clone)]
pub struct Ensemble {
    lattice: Arc<Lattice>,
    pattern: Arc<SparsityPattern>,
    thresholds: Arc<Thresholds>,
    /// Thresholds drawn per sample (`Homogeneous`: the shared `thresholds`).
    threshold_law: ThresholdLaw,
    /// Stiffnesses drawn per sample (`Homogeneous`: all 1).
    stiffness_law: StiffnessLaw,
    porosity: f64,
    master_seed: u64,
    pore_sites: PoreSites,
    /// The springs porosity may remove (`None`: all).
    candidates: Option<Arc<Vec<SpringId>>>,
    /// A fixed-pattern ensemble's one network, drawn from the master seed when first
    /// asked for (`None`: patterns redrawn per sample), so that configuring the ensemble
    /// (`with_pore_sites`, `with_threshold_law`, …) draws nothing.
    fixed: Option<OnceLock<Network>>,
}

impl Ensemble {
    /// An ensemble; with [`PorosityEnsemble::Fixed`] the shared network is drawn here.
    pub fn new(
        lattice: Arc<Lattice>,
        thresholds: Arc<Thresholds>,
        porosity: f64,
        master_seed: u64,
        pattern: PorosityEnsemble,
    ) -> Result<Self, EnsembleError> {
        check_porosity(porosity)?;
        let system = Arc::new(SparsityPattern::new(&lattice));
        let mut ensemble = Self {
            lattice,
            pattern: system,
            thresholds,
            threshold_law: ThresholdLaw::Homogeneous,
            stiffness_law: StiffnessLaw::Homogeneous,
            porosity,
            master_seed,
            pore_sites: PoreSites::All,
            candidates: None,
            fixed: None,
        };
        if pattern == PorosityEnsemble::Fixed {
            ensemble.fixed = Some(OnceLock::new());
        }
        Ok(ensemble)
    }

    /// The homogeneous ensemble (`f_c = 1`) of docs/src/model.md.
    pub fn homogeneous(
        lattice: Arc<Lattice>,
        porosity: f64,
        master_seed: u64,
        pattern: PorosityEnsemble,
    ) -> Result<Self, EnsembleError> {
        let thresholds =
            Thresholds::homogeneous(lattice.spring_count(), 1.0).expect("1 is a valid threshold");
        Self::new(
            lattice,
            Arc::new(thresholds),
            porosity,
            master_seed,
            pattern,
        )
    }

    /// A fixed pattern not drawn yet (it depends on what was just configured).
    fn forget_fixed(&mut self) {
        if let Some(cell) = &mut self.fixed {
            *cell = OnceLock::new();
        }
    }

    /// The same ensemble with porosity drawn from `sites` (the fixed pattern, if any,
    /// drawn from them).
    pub fn with_pore_sites(mut self, sites: PoreSites) -> Result<Self, EnsembleError> {
        self.pore_sites = sites;
        self.candidates = pore_candidates(&self.lattice, sites).map(Arc::new);
        self.forget_fixed();
        Ok(self)
    }

    /// Which springs porosity may remove.
    pub fn pore_sites(&self) -> PoreSites {
        self.pore_sites
    }

    /// The same ensemble with thresholds drawn from `law` for every sample, from the
    /// sample's own stream (the fixed pattern, if any, with its thresholds from the
    /// master seed). A homogeneous law keeps the ensemble's thresholds.
    pub fn with_threshold_law(mut self, law: ThresholdLaw) -> Result<Self, EnsembleError> {
        self.threshold_law = law;
        self.forget_fixed();
        Ok(self)
    }

    /// How the thresholds are drawn.
    pub fn threshold_law(&self) -> ThresholdLaw {
        self.threshold_law
    }

    /// The same ensemble with stiffnesses drawn from `law` for every sample, from the
    /// sample's own stream (the fixed pattern's from the master seed).
    pub fn with_stiffness_law(mut self, law: StiffnessLaw) -> Result<Self, EnsembleError> {
        self.stiffness_law = law;
        self.forget_fixed();
        Ok(self)
    }

    /// How the stiffnesses are drawn.
    pub fn stiffness_law(&self) -> StiffnessLaw {
        self.stiffness_law
    }

    fn draw_network(&self, seed: u64) -> Result<Network, EnsembleError> {
        let mut rng = stream_rng(seed, Stream::Porosity);
        let absent = draw_absent_among(
            self.lattice.spring_count(),
            self.candidates.as_deref().map(Vec::as_slice),
            self.porosity,
            &mut rng,
        )?;
        let thresholds = if self.threshold_law.is_homogeneous() {
            Arc::clone(&self.thresholds)
        } else {
            let mut rng = stream_rng(seed, Stream::Thresholds);
            Arc::new(
                self.threshold_law
                    .draw(self.lattice.spring_count(), &mut rng),
            )
        };
        let network = Network::new(Arc::clone(&self.lattice), thresholds, &absent)?;
        if self.stiffness_law.is_homogeneous() {
            return Ok(network);
        }
        let mut rng = stream_rng(seed, Stream::Stiffness);
        let stiffnesses = self
            .stiffness_law
            .draw(self.lattice.spring_count(), &mut rng);
        Ok(network.with_stiffnesses(Arc::new(stiffnesses))?)
    }

    /// The same redrawn ensemble (lattice, porosity, sites, threshold and stiffness laws) under
    /// another master seed: samples of their own, e.g. to calibrate on.
    pub fn reseeded(&self, master_seed: u64) -> Self {
        Self {
            master_seed,
            fixed: None,
            ..self.clone()
        }
    }

    /// The lattice.
    pub fn lattice(&self) -> &Arc<Lattice> {
        &self.lattice
    }

    /// The system pattern shared by all samples.
    pub fn system(&self) -> &Arc<SparsityPattern> {
        &self.pattern
    }

    /// Which pattern ensemble this is.
    pub fn pattern(&self) -> PorosityEnsemble {
        if self.fixed.is_some() {
            PorosityEnsemble::Fixed
        } else {
            PorosityEnsemble::Redrawn
        }
    }

    /// The sample seed of sample `index`.
    pub fn sample_seed(&self, index: u64) -> u64 {
        sample_seed(self.master_seed, index)
    }

    /// The network of the sample with this sample seed.
    pub fn network(&self, sample_seed: u64) -> Result<Network, EnsembleError> {
        let Some(cell) = &self.fixed else {
            return self.draw_network(sample_seed);
        };
        if let Some(network) = cell.get() {
            return Ok(network.clone());
        }
        // Drawn once, on first use; two threads asking at once draw the same network.
        let network = self.draw_network(self.master_seed)?;
        Ok(cell.get_or_init(|| network).clone())
    }

    /// The sample's network in equilibrium, solved by `backend`.
    pub fn equilibrium(
        &self,
        sample_seed: u64,
        backend: Box<dyn LinearBackend>,
    ) -> Result<Equilibrium, SampleError> {
        let network = self.network(sample_seed)?;
        Ok(Equilibrium::new(
            network,
            backend,
            Arc::clone(&self.pattern),
        )?)
    }

    /// The noise stream of the sample with this sample seed.
    pub fn noise(&self, sample_seed: u64) -> ChaCha8Rng {
        stream_rng(sample_seed, Stream::Noise)
    }
}
