//! The noise-variance reading: the paper writes the noise's variance as `k_BT`, where
//! some authors mean `⟨δ²⟩ = 2k_BT`. At a given `x = (F_c − F0)²/(2E k_BT)` a variance
//! of `2k_BT` is the default reading at twice the temperature, so if `g` does not depend
//! on `T` the measured `g` halves: `γ` halves with it and `χ` (a ratio of `g`s) stays.
//! Measured here on the default reading's own fixed patterns, the same runs' random
//! streams at both variances (common random numbers: the ratio is paired).

use super::{
    Average, KT, LawRow, Lifetimes, PAPER_CHI, PAPER_GAMMA, POROSITIES, READINGS, Slope,
    StudyProfile, fixed_patterns, law_row, lifetimes, stage,
};
use crate::error::ValidationError;
use crate::sampling::Runner;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;
use thermofrac_analysis::stats::Summary;
use thermofrac_model::{Geometry, NoiseVariance, Strength};

/// `g` at both variances at one porosity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseRow {
    /// Porosity.
    pub porosity: f64,
    /// `⟨g⟩ ± σ` with `⟨δ²⟩ = k_BT` (the default).
    pub g: (f64, f64),
    /// `⟨g⟩ ± σ` with `⟨δ²⟩ = 2k_BT`.
    pub g_twice: (f64, f64),
    /// `⟨g(2k_BT)/g(k_BT)⟩` pattern by pattern ± its standard error (predicted: 1/2).
    pub ratio: (f64, f64),
}

/// The reading: `g` per porosity at both variances and the law at each.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NoiseReading {
    /// Per porosity.
    pub rows: Vec<NoiseRow>,
    /// `γ`, `χ` with `⟨δ²⟩ = k_BT` (own `F_c`, `E`, `ln⟨τ⟩`).
    pub law: Option<LawRow>,
    /// `γ`, `χ` with `⟨δ²⟩ = 2k_BT`.
    pub law_twice: Option<LawRow>,
}

/// The default reading's fixed patterns (`quenched`, as the readings measured them)
/// run again with `⟨δ²⟩ = 2k_BT`, a stage of its own.
pub(super) fn noise_reading(
    stages: &Path,
    runner: &Runner,
    profile: &StudyProfile,
    quenched: &[Vec<Lifetimes>],
) -> Result<NoiseReading, ValidationError> {
    let default = &READINGS[0];
    let twice: Vec<Lifetimes> = stage(stages, &format!("{}-noise-2kt", profile.name), || {
        let ensembles = fixed_patterns(
            Geometry::Square,
            profile.reading_side,
            default,
            &POROSITIES,
            profile.reading_patterns,
        )?;
        let patterns: Vec<&Lifetimes> = quenched.iter().flatten().collect();
        let loads: Vec<Strength> = patterns
            .iter()
            .map(|l| Strength::reference(l.critical_force, l.modulus))
            .collect();
        let targets: Vec<Vec<f64>> = patterns
            .iter()
            .map(|l| l.targets.iter().map(|t| t.0).collect())
            .collect();
        lifetimes(
            runner,
            "study: noise variance 2k_BT",
            &ensembles,
            &loads,
            &targets,
            profile.reading_runs,
            default.criterion,
            NoiseVariance::TwoKt,
        )
    })?;
    let slope = |l: &Lifetimes| l.slope(Average::MeanTau);
    let mut rows = Vec::new();
    let (mut plain, mut doubled) = (Vec::new(), Vec::new());
    for ((&porosity, patterns), again) in POROSITIES
        .iter()
        .zip(quenched)
        .zip(twice.chunks(profile.reading_patterns))
    {
        let pairs: Vec<(Slope, Slope)> = patterns
            .iter()
            .zip(again)
            .filter_map(|(a, b)| Some((slope(a)?, slope(b)?)))
            .collect();
        let g = Summary::of(&pairs.iter().map(|p| p.0.0).collect::<Vec<_>>());
        let g2 = Summary::of(&pairs.iter().map(|p| p.1.0).collect::<Vec<_>>());
        let ratio = Summary::of(&pairs.iter().map(|p| p.1.0 / p.0.0).collect::<Vec<_>>());
        rows.push(NoiseRow {
            porosity,
            g: (g.mean, g.stderr),
            g_twice: (g2.mean, g2.stderr),
            ratio: (ratio.mean, ratio.stderr),
        });
        plain.push(pairs.iter().map(|p| p.0).collect::<Vec<_>>());
        doubled.push(pairs.iter().map(|p| p.1).collect::<Vec<_>>());
    }
    let own = "own F_c, E (fixed patterns)";
    Ok(NoiseReading {
        rows,
        law: law_row("⟨δ²⟩ = k_BT", own, Average::MeanTau, &plain, true),
        law_twice: law_row("⟨δ²⟩ = 2k_BT", own, Average::MeanTau, &doubled, true),
    })
}

impl NoiseReading {
    /// The reading's finding for the conclusion (its patterns at side `side`).
    pub(super) fn finding(&self, side: usize) -> String {
        let (lo, hi) = super::extent(self.rows.iter().map(|r| r.ratio.0));
        match (&self.law, &self.law_twice) {
            (Some(a), Some(b)) if lo.is_finite() => format!(
                " Reading the noise's variance as 2k_BT scales g by {lo:.2} … {hi:.2} \
                 (predicted 0.5): γ {:.2} → {:.2}, χ {:.1} → {:.1} (predicted unchanged). {}",
                a.gamma.0,
                b.gamma.0,
                a.chi.0,
                b.chi.0,
                explains(b, side)
            ),
            _ => String::new(),
        }
    }

    /// The section of the report.
    pub(super) fn write(&self, s: &mut String, profile: &StudyProfile) {
        let _ = writeln!(
            s,
            "## The noise variance\n\n\
             The paper writes the noise's variance as k_BT; some authors mean ⟨δ²⟩ = 2k_BT \
             (`--noise-variance 2kt`). At the paper's x = (F_c − F0)²/(2E k_BT) that is the \
             default reading at twice the temperature, so with g independent of T the \
             measured g halves (γ with it) and χ stays. The default reading's {} fixed \
             patterns per porosity at L = {}, {} runs per pattern and target, k_BT = {KT}, \
             the same random streams at both variances:\n\n\
             | Φ | ⟨g⟩, ⟨δ²⟩ = k_BT | ⟨g⟩, ⟨δ²⟩ = 2k_BT | ⟨g(2k_BT)/g(k_BT)⟩ (predicted 0.5) |\n\
             |---|---|---|---|",
            profile.reading_patterns, profile.reading_side, profile.reading_runs
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "| {:.0}% | {:.2} ± {:.2} | {:.2} ± {:.2} | {:.3} ± {:.3} |",
                100.0 * r.porosity,
                r.g.0,
                r.g.1,
                r.g_twice.0,
                r.g_twice.1,
                r.ratio.0,
                r.ratio.1
            );
        }
        let _ = writeln!(s);
        for law in [&self.law, &self.law_twice].into_iter().flatten() {
            let _ = writeln!(
                s,
                "- {}: γ = {:.2} ± {:.2}, χ = {:.1} ± {:.1} (paper 0.75 and 27.6)",
                law.reading, law.gamma.0, law.gamma.1, law.chi.0, law.chi.1
            );
        }
        if let (Some(a), Some(b)) = (&self.law, &self.law_twice) {
            let _ = writeln!(
                s,
                "\nA variance of 2k_BT divides γ by {:.2} ({:.2} → {:.2}; the paper's is 0.75) \
                 and takes χ from {:.1} to {:.1} (predicted unchanged; the paper's is 27.6).\n",
                a.gamma.0 / b.gamma.0,
                a.gamma.0,
                b.gamma.0,
                a.chi.0,
                b.chi.0
            );
            let _ = writeln!(s, "{}\n", explains(b, profile.reading_side));
        }
    }
}

/// Which of the paper's γ and χ the law at `2k_BT` (at side `side`) meets within two of
/// its standard errors, in one sentence.
fn explains(law: &LawRow, side: usize) -> String {
    let distance = |(v, e): (f64, f64), paper: f64| (v - paper).abs() / e;
    let verdict = |d: f64| if d < 2.0 { "meets" } else { "does not meet" };
    let (dg, dc) = (
        distance(law.gamma, PAPER_GAMMA),
        distance(law.chi, PAPER_CHI),
    );
    format!(
        "So at L = {side} the reading {} the paper's γ = {PAPER_GAMMA} ({dg:.1} σ from it) and {} \
         its χ = {PAPER_CHI} ({dc:.1} σ): a factor on the variance moves γ, not χ, and leaves \
         the size dependence of g and the CV of τ as they are.",
        verdict(dg),
        verdict(dc)
    )
}
