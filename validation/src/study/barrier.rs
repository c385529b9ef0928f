//! A weakest-link theory of `g(L)` held against the size study.
//!
//! A fixed pattern under a constant load `F0` breaks, in its quasi-static sequence, at
//! the loads `λ_k`; the critical one, `F_c = max λ_k`, is where the most loaded spring
//! of the damaged network carries its threshold, `f = 1` at `F0 = F_c`: its force per
//! unit load is `1/F_c`. Below `F_c` that spring is the bottleneck of the run, and the
//! noise must carry it over the gap `1 − F0/F_c`, with a per-step probability
//! `≈ exp(−(1 − F0/F_c)²/(2k_BT))` (the Gaussian tail of `δ ~ N(0, k_BT)`). So
//! `ln τ ≈ (F_c − F0)²/(2 k_BT F_c²) + …`, and with `x = (F_c − F0)²/(2E k_BT)`:
//!
//! ```text
//! g ≈ E / F_c²
//! ```
//!
//! — one pattern's activation "volume" is the square of its largest stress
//! concentration `1/F_c`, times its modulus. Two consequences follow without a thermal
//! run: `g` grows with `L` exactly as the largest stress concentration among the
//! sample's `~L²` regions grows (the weakest link: `F_c` falls with `L`, without
//! bound while pore clusters of any size occur somewhere), and across patterns of one
//! size `g` falls as `F_c` rises (`ρ(g, F_c)` near −1). The prediction needs only `F_c`
//! and `E`, so it is computed for the study's own patterns and, from quasi-static runs
//! alone, at sizes beyond the thermal study's.

use super::{
    Average, Lifetimes, POROSITIES, READINGS, SEED, SizeRow, SizeTrend, Study, StudyProfile,
    fixed_patterns, intact_targets, lifetimes, pattern_strengths, stage,
};
use crate::error::ValidationError;
use crate::sampling::{self, Runner};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lsq::weighted_least_squares;
use thermofrac_analysis::stats::{Summary, spearman};
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{BreakingCriterion, Geometry, NoiseVariance, Strength};

/// One pattern's weakest-link prediction `E/F_c²`.
fn barrier(critical_force: f64, modulus: f64) -> f64 {
    modulus / (critical_force * critical_force)
}

/// The prediction beside the measurement, over the fixed patterns of one size and
/// porosity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PatternTheory {
    /// `⟨E/F_c²⟩` ± its standard error.
    pub barrier: (f64, f64),
    /// `⟨g / (E/F_c²)⟩`, pattern by pattern, ± its standard error.
    pub ratio: (f64, f64),
    /// Spearman `ρ(g, F_c)` over the patterns, measured.
    pub rho_measured: f64,
    /// Spearman `ρ(E/F_c², F_c)`: the theory's.
    pub rho_predicted: f64,
}

/// The theory over `patterns`, each with its measured `g` (patterns without a slope
/// are left out of both).
pub(super) fn pattern_theory(patterns: &[Lifetimes], slopes: &[Option<f64>]) -> PatternTheory {
    let rows: Vec<(f64, f64, f64)> = patterns
        .iter()
        .zip(slopes)
        .filter_map(|(l, g)| Some((g.as_ref().copied()?, l)))
        .filter(|(_, l)| l.critical_force > 0.0)
        .map(|(g, l)| (g, barrier(l.critical_force, l.modulus), l.critical_force))
        .collect();
    let b = Summary::of(&rows.iter().map(|r| r.1).collect::<Vec<_>>());
    let ratio = Summary::of(&rows.iter().map(|r| r.0 / r.1).collect::<Vec<_>>());
    let g: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let predicted: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let strength: Vec<f64> = rows.iter().map(|r| r.2).collect();
    PatternTheory {
        barrier: (b.mean, b.stderr),
        ratio: (ratio.mean, ratio.stderr),
        rho_measured: spearman(&g, &strength),
        rho_predicted: spearman(&predicted, &strength),
    }
}

/// The prediction at a size without thermal runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredictedRow {
    /// Lattice side.
    pub side: usize,
    /// Porosity.
    pub porosity: f64,
    /// `⟨E/F_c²⟩`, its standard error, and the pattern count.
    pub barrier: (f64, f64, usize),
}

/// The prediction at each of the profile's `predicted_sizes`, over the patterns the
/// size study would draw there (default reading), each size a stage.
pub(super) fn predicted_rows(
    stages: &Path,
    runner: &Runner,
    profile: &StudyProfile,
) -> Result<Vec<PredictedRow>, ValidationError> {
    let default = &READINGS[0];
    let mut rows = Vec::new();
    for &side in &profile.predicted_sizes {
        let strengths: Vec<(f64, f64)> =
            stage(stages, &format!("{}-strength-{side}", profile.name), || {
                let ensembles = fixed_patterns(
                    Geometry::Square,
                    side,
                    default,
                    &POROSITIES,
                    profile.size_patterns,
                )?;
                Ok(
                    pattern_strengths(runner, Geometry::Square, side, default, &ensembles)?
                        .iter()
                        .map(|s| (s.critical_force, s.modulus))
                        .collect(),
                )
            })?;
        for (&porosity, patterns) in POROSITIES
            .iter()
            .zip(strengths.chunks(profile.size_patterns))
        {
            let values: Vec<f64> = patterns
                .iter()
                .filter(|p| p.0 > 0.0)
                .map(|&(f, e)| barrier(f, e))
                .collect();
            let s = Summary::of(&values);
            rows.push(PredictedRow {
                side,
                porosity,
                barrier: (s.mean, s.stderr, s.n),
            });
        }
    }
    Ok(rows)
}

/// The intact network's own law at one size: `g(0, L)`, which the theory puts at 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IntactRow {
    /// Lattice side.
    pub side: usize,
    /// The slope of `ln⟨τ⟩` in `x` ± its error.
    pub g: (f64, f64),
    /// The targets `x` (50–90% of the `x` of `F0 = 0`: at smaller `x` all `~L²` equally
    /// loaded springs break within a step).
    pub targets: Vec<f64>,
}

/// The strength-only predictions at porosity `phi` where the thermal study did not
/// measure (a side measured there has its prediction in its own row).
pub(super) fn beyond_measured<'a>(
    predicted: &'a [PredictedRow],
    sizes: &'a [SizeRow],
    phi: f64,
) -> impl Iterator<Item = &'a PredictedRow> {
    predicted.iter().filter(move |p| {
        p.porosity == phi && !sizes.iter().any(|r| r.porosity == phi && r.side == p.side)
    })
}

/// `g(0, L)` at each side of the size study's shared-count `sizes`, `2 × reading_runs`
/// runs per target, each size a stage.
pub(super) fn intact_rows(
    stages: &Path,
    runner: &Runner,
    profile: &StudyProfile,
) -> Result<Vec<IntactRow>, ValidationError> {
    let targets = intact_targets(1.0);
    let mut rows = Vec::new();
    for &side in &profile.sizes {
        let intact: Lifetimes = stage(stages, &format!("{}-intact-{side}", profile.name), || {
            let lattice = sampling::square(side)?;
            let ensemble = sampling::uniform_threshold_ensemble(
                &lattice,
                1.0,
                sample_seed(SEED ^ 0x50, side as u64),
            )?;
            let mut all = lifetimes(
                runner,
                &format!("study: intact L = {side}"),
                &[ensemble],
                &[Strength::reference(1.0, 1.0)],
                std::slice::from_ref(&targets),
                2 * profile.reading_runs,
                BreakingCriterion::TwoSided,
                NoiseVariance::Kt,
            )?;
            Ok(all.remove(0))
        })?;
        let (g, e, _) = intact
            .slope(Average::MeanTau)
            .unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        rows.push(IntactRow {
            side,
            g: (g, e),
            targets: targets.clone(),
        });
    }
    Ok(rows)
}

/// The slope of `(L, value, error)` points against `ln L` and its standard error
/// (weighted least squares); `None` below three points.
fn slope_in_log_size(points: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    let usable: Vec<&(f64, f64, f64)> = points
        .iter()
        .filter(|p| p.1.is_finite() && p.2.is_finite() && p.2 > 0.0)
        .collect();
    if usable.len() < 3 {
        return None;
    }
    let design: Vec<Vec<f64>> = usable.iter().map(|p| vec![1.0, p.0.ln()]).collect();
    let y: Vec<f64> = usable.iter().map(|p| p.1).collect();
    let sigma: Vec<f64> = usable.iter().map(|p| p.2).collect();
    let fit = weighted_least_squares(&design, &y, &sigma)?;
    Some((fit.params[1], fit.error(1)))
}

impl Study {
    /// `(L, ⟨g/(E/F_c²)⟩, its error)` of one porosity's measured sizes.
    fn ratios(&self, porosity: f64) -> Vec<(f64, f64, f64)> {
        self.sizes
            .iter()
            .filter(|r| r.porosity == porosity)
            .map(|r| (r.side as f64, r.theory.ratio.0, r.theory.ratio.1))
            .collect()
    }

    /// The theory's finding in one sentence, for the conclusion (empty without sizes).
    pub(super) fn theory_finding(&self) -> String {
        let (lo, hi) = super::extent(self.sizes.iter().map(|r| r.theory.ratio.0));
        if !lo.is_finite() {
            return String::new();
        }
        let largest = self.predicted.iter().map(|r| r.side).max();
        let beyond = match largest {
            Some(side) => {
                let values: Vec<String> = self
                    .predicted
                    .iter()
                    .filter(|r| r.side == side)
                    .map(|r| format!("{:.1}", r.barrier.0))
                    .collect();
                let measured: Vec<String> = self
                    .sizes
                    .iter()
                    .filter(|r| r.side == side)
                    .map(|r| {
                        format!(
                            "at Φ = {:.0}% g = {:.2} ± {:.2} against E/F_c² = {:.2} ± {:.2}",
                            100.0 * r.porosity,
                            r.g.0,
                            r.g.1,
                            r.theory.barrier.0,
                            r.theory.barrier.1
                        )
                    })
                    .collect();
                let check = if measured.is_empty() {
                    String::new()
                } else {
                    format!(
                        ", and the thermal runs there measure {}",
                        measured.join("; ")
                    )
                };
                format!(
                    "; from F_c alone it predicts g = {} at L = {side} (Φ = 5 … 28%){check}",
                    values.join(", ")
                )
            }
            None => String::new(),
        };
        let drifts: Vec<(f64, f64)> = POROSITIES
            .iter()
            .filter_map(|&phi| slope_in_log_size(&self.ratios(phi)))
            .collect();
        let steady = !drifts.is_empty() && drifts.iter().all(|&(v, e)| v.abs() < 3.0 * e);
        let (d_lo, d_hi) = super::extent(drifts.iter().map(|d| d.0));
        let kappa = if steady {
            "κ = g F_c²/E does not change with size within 3 standard errors at any porosity: an experiment that \
             measures its sample's strength F_c and modulus E can compare \
             ln τ ≈ κ (1 − F0/F_c)²/(2k_BT) with the simulation at any size, where comparing \
             g needs the same size."
                .to_string()
        } else {
            format!(
                "κ = g F_c²/E changes with size far less than g (by {d_lo:+.3} … {d_hi:+.3} \
                 per unit of ln L), so an experiment that measures its sample's F_c and E \
                 compares κ, ln τ ≈ κ (1 − F0/F_c)²/(2k_BT), with the simulation nearly \
                 independently of size, where comparing g needs the same size."
            )
        };
        let (i_lo, i_hi) = super::extent(self.intact.iter().map(|r| r.g.0));
        let intact = match (self.intact.first(), self.intact.last()) {
            (Some(a), Some(b)) if i_lo.is_finite() => format!(
                " The intact network's own g(0, L) is {i_lo:.2} … {i_hi:.2} from L = {} to {} \
                 (the theory's 1; the paper's γ = g(0) = 0.75).",
                a.side, b.side
            ),
            _ => String::new(),
        };
        format!(
            " A weakest-link theory explains the growth: a pattern's g is close to E/F_c², \
             the square of its largest stress concentration times its modulus \
             (⟨g/(E/F_c²)⟩ = {lo:.2} … {hi:.2} over every size and porosity measured), so g \
             grows with L as F_c falls{beyond}. The activation volume g is therefore not a \
             material constant; {kappa}{intact}"
        )
    }

    /// The theory's section: the derivation in brief, the prediction beside the
    /// measurement, the prediction beyond, and its trend with size.
    pub(super) fn write_theory(&self, s: &mut String, profile: &StudyProfile) {
        let _ = writeln!(
            s,
            "## A weakest-link theory of g(L)\n\n\
             Below F_c a pattern's run is held up by the spring that breaks at F_c in the \
             quasi-static sequence: it carries 1/F_c per unit load, and the noise must bridge \
             its gap 1 − F0/F_c, with probability ≈ exp(−(1 − F0/F_c)²/(2k_BT)) per step. So \
             ln τ ≈ (F_c − F0)²/(2k_BT F_c²) + const, that is **g ≈ E/F_c²** in \
             x = (F_c − F0)²/(2E k_BT): the square of the pattern's largest stress \
             concentration times its modulus. It predicts, with no thermal run, that g \
             grows with L exactly as the largest stress concentration among the sample's \
             ~L² regions does (F_c falls with L, the weakest link), that g does not depend \
             on T, and that across patterns g falls as F_c rises (ρ(g, F_c) near −1). At \
             Φ = 0 it gives g = 1 at every size (E = F_c = 1). The prediction is computed \
             for the study's own patterns (the same seeds) and, from quasi-static runs \
             alone, at L = {:?}.\n",
            profile.predicted_sizes
        );
        let _ = writeln!(
            s,
            "| Φ | L | ⟨g⟩ measured | ⟨E/F_c²⟩ | ⟨g/(E/F_c²)⟩ | ρ(g, F_c) | ρ(E/F_c², F_c) |\n\
             |---|---|---|---|---|---|---|"
        );
        for &phi in &POROSITIES {
            for r in self.sizes.iter().filter(|r| r.porosity == phi) {
                let t = &r.theory;
                let _ = writeln!(
                    s,
                    "| {:.0}% | {} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:+.2} | {:+.2} |",
                    100.0 * phi,
                    r.side,
                    r.g.0,
                    r.g.1,
                    t.barrier.0,
                    t.barrier.1,
                    t.ratio.0,
                    t.ratio.1,
                    t.rho_measured,
                    t.rho_predicted
                );
            }
        }
        if !self.predicted.is_empty() {
            let _ = write!(
                s,
                "\nThe prediction beyond the thermal study, ⟨E/F_c²⟩ over {} patterns per porosity:\n\n| Φ |",
                profile.size_patterns
            );
            for side in &profile.predicted_sizes {
                let _ = write!(s, " L = {side} |");
            }
            let _ = writeln!(s, "\n|---|{}", "---|".repeat(profile.predicted_sizes.len()));
            for &phi in &POROSITIES {
                let _ = write!(s, "| {:.0}% |", 100.0 * phi);
                for side in &profile.predicted_sizes {
                    if let Some(r) = self
                        .predicted
                        .iter()
                        .find(|r| r.side == *side && r.porosity == phi)
                    {
                        let _ = write!(s, " {:.2} ± {:.2} |", r.barrier.0, r.barrier.1);
                    }
                }
                let _ = writeln!(s);
            }
        }
        let _ = writeln!(
            s,
            "\nThe prediction's trend over every size (measured and predicted), and whether \
             the measured g departs from it with size (the slope of ⟨g/(E/F_c²)⟩ against \
             ln L over the measured sizes; 0 when the theory carries the whole size \
             dependence):\n\n\
             | Φ | {} | d⟨g/(E/F_c²)⟩/d ln L |\n\
             |---|---|---|---|---|---|---|",
            SizeTrend::header("E/F_c²")
        );
        for t in &self.predicted_trends {
            let drift = slope_in_log_size(&self.ratios(t.porosity))
                .map_or("—".into(), |(v, e)| format!("{v:+.3} ± {e:.3}"));
            let _ = writeln!(
                s,
                "| {:.0}% | {} | {drift} |",
                100.0 * t.porosity,
                t.cells()
            );
        }
        if !self.intact.is_empty() {
            let _ = writeln!(
                s,
                "\nAt Φ = 0 (the intact network, E = F_c = 1) the theory gives g = 1 at every \
                 size; the paper's form g = γ(χΦ + 1) puts g(0) = γ = 0.75. Measured on the \
                 intact network at x = {:?} (at smaller x its ~L² equally loaded springs break \
                 within a step), {} runs per target:\n\n| L | g(0, L) |\n|---|---|",
                self.intact
                    .first()
                    .map(|r| r.targets.clone())
                    .unwrap_or_default(),
                2 * profile.reading_runs
            );
            for r in &self.intact {
                let _ = writeln!(s, "| {} | {:.3} ± {:.3} |", r.side, r.g.0, r.g.1);
            }
        }
        let _ = writeln!(
            s,
            "\n![the weakest-link prediction against L](fidelity/fidelity_theory_against_size.png)\n"
        );
    }

    /// The measured `⟨g⟩` and the prediction `⟨E/F_c²⟩` against `L`, per porosity.
    pub(super) fn theory_figure(&self) -> Figure {
        let mut series = Vec::new();
        for (c, &phi) in POROSITIES.iter().enumerate() {
            let rows: Vec<_> = self.sizes.iter().filter(|r| r.porosity == phi).collect();
            series.push(Series::points(
                &format!("Φ = {:.0}%, g measured", 100.0 * phi),
                rows.iter().map(|r| (r.side as f64, r.g.0)).collect(),
                Some(rows.iter().map(|r| r.g.1).collect()),
                c,
            ));
            let mut predicted: Vec<(f64, f64)> = rows
                .iter()
                .map(|r| (r.side as f64, r.theory.barrier.0))
                .chain(
                    beyond_measured(&self.predicted, &self.sizes, phi)
                        .map(|r| (r.side as f64, r.barrier.0)),
                )
                .collect();
            predicted.sort_by(|a, b| a.0.total_cmp(&b.0));
            series.push(Series::line(
                &format!("Φ = {:.0}%, E/F_c²", 100.0 * phi),
                predicted,
                c,
            ));
        }
        Figure::single(
            "fidelity_theory_against_size",
            "The measured ⟨g⟩ over fixed patterns (points, ± standard error) and the \
             weakest-link prediction ⟨E/F_c²⟩ over the same patterns (lines), continued from \
             quasi-static runs alone beyond the thermal study, against the lattice side L \
             (k_BT = 0.01).",
            Panel {
                title: "g and E/F_c² against L".into(),
                x: Axis::log("lattice side L"),
                y: Axis::linear("g"),
                series,
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pattern's strength alone (no lifetimes: the theory reads only `F_c` and `E`).
    fn pattern(critical_force: f64, modulus: f64) -> Lifetimes {
        Lifetimes {
            critical_force,
            modulus,
            targets: Vec::new(),
        }
    }

    #[test]
    fn the_barrier_of_the_intact_network_is_one() {
        // E = F_c = 1: the intact network's own anchor.
        assert_eq!(barrier(1.0, 1.0), 1.0);
    }

    #[test]
    fn a_measurement_equal_to_the_prediction_has_ratio_one_and_the_theorys_correlation() {
        let patterns = [pattern(0.5, 0.8), pattern(0.4, 0.8), pattern(0.6, 0.9)];
        let slopes: Vec<Option<f64>> = patterns
            .iter()
            .map(|p| Some(barrier(p.critical_force, p.modulus)))
            .collect();
        let t = pattern_theory(&patterns, &slopes);
        assert!((t.ratio.0 - 1.0).abs() < 1e-15 && t.ratio.1 < 1e-15);
        // g falls as F_c rises, rank for rank.
        assert_eq!(t.rho_measured, -1.0);
        assert_eq!(t.rho_predicted, -1.0);
        let mean = (3.2 + 5.0 + 2.5) / 3.0;
        assert!((t.barrier.0 - mean).abs() < 1e-12, "{:?}", t.barrier);
    }

    #[test]
    fn patterns_without_a_slope_or_broken_at_start_are_left_out() {
        let patterns = [pattern(0.5, 0.8), pattern(0.0, 0.0), pattern(0.4, 0.8)];
        let slopes = [Some(3.2), Some(1.0), None];
        let t = pattern_theory(&patterns, &slopes);
        // Only the first pattern counts: E/F_c² = 0.8/0.25 = 3.2, equal to its g.
        assert!((t.barrier.0 - 3.2).abs() < 1e-15, "{:?}", t.barrier);
        assert!((t.ratio.0 - 1.0).abs() < 1e-15, "{:?}", t.ratio);
    }
}
