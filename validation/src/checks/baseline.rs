//! Ensemble strength and modulus at the lifetime figures' size, measured once: the
//! lifetime checks derive their loads (and the homogenised thresholds) from it.

use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use thermofrac_analysis::stats::Summary;

/// Master seed of the baseline (porosity `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 2_001;
/// Every porosity a lifetime check uses.
pub const POROSITIES: [f64; 9] = [0.0, 0.03, 0.05, 0.07, 0.10, 0.14, 0.20, 0.22, 0.28];

/// `F_c` and `E` statistics at one porosity.
#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// Porosity.
    pub porosity: f64,
    /// Critical force over the redrawn ensemble.
    pub critical_force: Summary,
    /// Young modulus over the redrawn ensemble.
    pub modulus: Summary,
}

/// The baseline at the lifetime size.
#[derive(Debug, Clone)]
pub struct Baseline {
    entries: Vec<Entry>,
}

impl Baseline {
    /// Measures `F_c` and `E` over `profile.elastic_runs` redrawn patterns per porosity.
    pub fn measure(profile: &Profile, runner: &Runner) -> Result<Self, ValidationError> {
        let lattice = sampling::square(profile.lifetime_side)?;
        let ensembles = sampling::ensembles(&lattice, POROSITIES, SEED)?;
        let runs = profile.elastic_runs;
        let jobs: Vec<(usize, u64)> = (0..POROSITIES.len())
            .flat_map(|k| (0..runs as u64).map(move |i| (k, i)))
            .collect();
        let samples = runner.run("baseline: F_c at lifetime L", &jobs, |&(k, i), backends| {
            sampling::strength(backends, &ensembles[k], i)
        })?;
        let entries = POROSITIES
            .iter()
            .enumerate()
            .map(|(k, &porosity)| {
                let s = &samples[k * runs..(k + 1) * runs];
                Entry {
                    porosity,
                    critical_force: Summary::of(
                        &s.iter().map(|x| x.critical_force).collect::<Vec<_>>(),
                    ),
                    modulus: Summary::of(&s.iter().map(|x| x.modulus).collect::<Vec<_>>()),
                }
            })
            .collect();
        Ok(Self { entries })
    }

    /// The entry of a porosity in [`POROSITIES`].
    pub fn at(&self, porosity: f64) -> Result<&Entry, ValidationError> {
        self.entries
            .iter()
            .find(|e| (e.porosity - porosity).abs() < 1e-12)
            .ok_or_else(|| ValidationError::Unexpected(format!("no baseline at Φ = {porosity}")))
    }
}
