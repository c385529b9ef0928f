//! Lifetime slopes of many fixed patterns per medium (a porosity, a disorder's spread),
//! each with its own `F_c`, `E` and targets and only the noise redrawn, so that `⟨g⟩`
//! has an error from the pattern-to-pattern spread; and fig3-law's patterns, measured
//! once for the checks that compare with them.

use super::lifetimes::{fit_points, measure, within_reach};
use super::paper::FIG3_POROSITY;
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use std::sync::Arc;
use thermofrac_analysis::stats::{Summary, spearman};
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Ensemble, Lattice, PorosityEnsemble, Strength};

/// Master seed of the quenched patterns (pattern `m` at porosity `Φ` uses
/// `sample_seed(QUENCHED_SEED, 1000 Φ · 1000 + m)`).
const QUENCHED_SEED: u64 = 3_101;
/// The temperature of the quenched study (the paper's Fig. 3a).
pub(crate) const QUENCHED_KT: f64 = 0.01;

/// `g` of one fixed pattern.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PatternSlope {
    pub(crate) g: f64,
    pub(crate) error: f64,
    pub(crate) critical_force: f64,
    pub(crate) modulus: f64,
    /// χ² and degrees of freedom of the pattern's line through its `ln⟨τ⟩`.
    pub(crate) chi2: f64,
    pub(crate) dof: usize,
}

/// Fixed patterns of one medium (a porosity, a disorder's spread) at one temperature,
/// with their slopes.
#[derive(Debug, Clone)]
pub(crate) struct PatternSet {
    /// What labels the medium: its porosity, or its disorder's spread.
    pub(crate) key: f64,
    /// The temperature.
    pub(crate) kt: f64,
    pub(crate) slopes: Vec<PatternSlope>,
}

impl PatternSet {
    /// `⟨g⟩` over the patterns, with its standard error and spread.
    pub(crate) fn g(&self) -> Summary {
        self.summary(|s| s.g)
    }

    /// `F_c` over the patterns.
    pub(crate) fn critical_force(&self) -> Summary {
        self.summary(|s| s.critical_force)
    }

    /// `E` over the patterns.
    pub(crate) fn modulus(&self) -> Summary {
        self.summary(|s| s.modulus)
    }

    fn summary(&self, q: impl Fn(&PatternSlope) -> f64) -> Summary {
        Summary::of(&self.slopes.iter().map(q).collect::<Vec<_>>())
    }

    /// The pooled χ² and degrees of freedom of every pattern's line.
    pub(crate) fn chi2(&self) -> (f64, usize) {
        self.slopes
            .iter()
            .fold((0.0, 0), |(c, d), s| (c + s.chi2, d + s.dof))
    }

    /// `g` at `colder` minus `g` here, paired over the same patterns.
    pub(crate) fn paired_change(&self, colder: &PatternSet) -> Summary {
        Summary::of(
            &self
                .slopes
                .iter()
                .zip(&colder.slopes)
                .map(|(h, c)| c.g - h.g)
                .collect::<Vec<_>>(),
        )
    }

    /// Spearman correlation of `g` with the pattern's `F_c`.
    pub(crate) fn g_strength_correlation(&self) -> f64 {
        let g: Vec<f64> = self.slopes.iter().map(|s| s.g).collect();
        let fc: Vec<f64> = self.slopes.iter().map(|s| s.critical_force).collect();
        spearman(&g, &fc)
    }
}

/// The slopes of `specs` (each medium's `patterns` specs in a row, as
/// [`pattern_slopes`] took them) grouped into one set per medium and temperature.
pub(crate) fn pattern_sets(
    slopes: &[PatternSlope],
    specs: &[(f64, f64, Arc<Ensemble>)],
    patterns: usize,
) -> Vec<PatternSet> {
    slopes
        .chunks(patterns)
        .zip(specs.iter().step_by(patterns))
        .map(|(chunk, (key, kt, _))| PatternSet {
            key: *key,
            kt: *kt,
            slopes: chunk.to_vec(),
        })
        .collect()
}

/// Targets of a pattern at `k_BT = kt`: the profile's targets up to half the `x` of
/// `F0 = 0`.
pub(crate) fn targets(profile: &Profile, s: &Strength, kt: f64) -> Vec<f64> {
    within_reach(&profile.targets, s.critical_force, s.modulus, kt)
}

/// `g` of every fixed pattern `(label, k_BT, ensemble)` of `specs`: its own `F_c`, `E`
/// and targets, `runs` runs per target, `ln⟨τ⟩` fitted against `x`. `what` names the
/// runs in the progress lines.
pub(crate) fn pattern_slopes(
    profile: &Profile,
    runner: &Runner,
    what: &str,
    specs: &[(f64, f64, Arc<Ensemble>)],
    runs: usize,
) -> Result<Vec<PatternSlope>, ValidationError> {
    let strengths = runner.run(
        &format!("{what}: pattern F_c"),
        specs,
        |(_, _, e), backends| sampling::strength(backends, e, 0),
    )?;
    let targets: Vec<Vec<f64>> = strengths
        .iter()
        .zip(specs)
        .map(|(s, (_, kt, _))| targets(profile, s, *kt))
        .collect();
    let points = measure(
        runner,
        &format!("{what}: quenched lifetimes"),
        specs,
        &targets,
        runs,
        None,
    )?;
    specs
        .iter()
        .zip(points)
        .zip(&strengths)
        .map(|(((label, kt, _), points), strength)| {
            let fit = fit_points(&points).ok_or_else(|| {
                ValidationError::Unexpected(format!(
                    "{what}: no lifetime fit for a pattern at {label}, k_BT = {kt}"
                ))
            })?;
            Ok(PatternSlope {
                g: fit.params[1],
                error: fit.error(1),
                critical_force: strength.critical_force,
                modulus: strength.modulus,
                chi2: fit.chi2,
                dof: fit.dof,
            })
        })
        .collect()
}

/// fig3-law's patterns: `profile.quenched_patterns` fixed patterns per porosity of
/// Fig. 3 at [`QUENCHED_KT`], with their slopes (also the porous networks that
/// `disorder-vs-porosity` and `cubic-law` compare with).
pub(crate) fn measure_quenched(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
) -> Result<Vec<PatternSet>, ValidationError> {
    let m = profile.quenched_patterns;
    let mut specs = Vec::new();
    for &phi in &FIG3_POROSITY {
        for k in 0..m {
            let seed = sample_seed(
                QUENCHED_SEED,
                (1000.0 * phi).round() as u64 * 1000 + k as u64,
            );
            let ensemble = sampling::ensemble(lattice, phi, seed, PorosityEnsemble::Fixed)?;
            specs.push((phi, QUENCHED_KT, ensemble));
        }
    }
    let slopes = pattern_slopes(profile, runner, "fig3-law", &specs, profile.quenched_runs)?;
    Ok(pattern_sets(&slopes, &specs, m))
}
