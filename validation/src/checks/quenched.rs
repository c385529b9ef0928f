//! The lifetime law as an ensemble property (`fig3-law`, `fig3-ensemble`): `g(Φ)` of
//! many fixed porosity patterns per porosity, each with its own `F_c`, `E` and targets
//! and only the noise redrawn, so that `⟨g⟩(Φ)` has an error from the pattern-to-pattern
//! spread; and the estimate with patterns redrawn per run and `x` from the ensemble's
//! `⟨F_c⟩`, `⟨E⟩`, with `ln⟨τ⟩` and `⟨ln τ⟩` (the typical lifetime) side by side.

use super::arrhenius::{
    FIG3_POROSITY, Law, PAPER_CHI, PAPER_GAMMA, SinglePatternLaw, fit_points, gamma_chi, measure,
    within_reach,
};
use super::baseline::Baseline;
use super::{Checked, result};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use serde_json::json;
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lsq::weighted_least_squares;
use thermofrac_analysis::stats::{Summary, chi_square_p_value, spearman};
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Dynamics, Ensemble, Lattice, PorosityEnsemble, Strength};

/// Master seed of the quenched patterns (pattern `m` at porosity `Φ` uses
/// `sample_seed(SEED, 1000 Φ · 1000 + m)`).
const SEED: u64 = 3_101;
/// Master seed of the redrawn-pattern estimate.
const ENSEMBLE_SEED: u64 = 3_201;
/// The temperature of the quenched study (the paper's Fig. 3a).
const KT: f64 = 0.01;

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
    fn g_strength_correlation(&self) -> f64 {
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
fn targets(profile: &Profile, s: &Strength, kt: f64) -> Vec<f64> {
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

fn measure_quenched(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
) -> Result<Vec<PatternSet>, ValidationError> {
    let m = profile.quenched_patterns;
    let mut specs = Vec::new();
    for &phi in &FIG3_POROSITY {
        for k in 0..m {
            let seed = sample_seed(SEED, (1000.0 * phi).round() as u64 * 1000 + k as u64);
            let ensemble = sampling::ensemble(lattice, phi, seed, PorosityEnsemble::Fixed)?;
            specs.push((phi, KT, ensemble));
        }
    }
    let slopes = pattern_slopes(profile, runner, "fig3-law", &specs, profile.quenched_runs)?;
    Ok(pattern_sets(&slopes, &specs, m))
}

/// Slopes of `ln⟨τ⟩` and `⟨ln τ⟩` against `x` at one porosity, patterns redrawn per run.
#[derive(Debug, Clone, Copy)]
struct EnsembleSlopes {
    porosity: f64,
    mean_tau: (f64, f64),
    typical: (f64, f64),
    /// Runs whose pattern was weaker than `F0` (they fail in the first step).
    overloaded: usize,
    runs: usize,
}

fn measure_ensemble(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
    baseline: &Baseline,
) -> Result<Vec<EnsembleSlopes>, ValidationError> {
    let runs = profile.lifetime_runs as u64;
    let mut lines = Vec::new();
    for (k, &phi) in FIG3_POROSITY.iter().enumerate() {
        let b = baseline.at(phi)?;
        let mean = Strength::reference(b.critical_force.mean, b.modulus.mean);
        let ensemble = sampling::ensemble(
            lattice,
            phi,
            sample_seed(ENSEMBLE_SEED, k as u64),
            PorosityEnsemble::Redrawn,
        )?;
        lines.push((phi, mean, targets(profile, &mean, KT), ensemble));
    }
    let jobs: Vec<(usize, usize, u64)> = lines
        .iter()
        .enumerate()
        .flat_map(|(k, line)| {
            (0..line.2.len()).flat_map(move |t| (0..runs).map(move |i| (k, t, i)))
        })
        .collect();
    let samples = runner.run("fig3-ensemble: lifetimes", &jobs, |&(k, t, i), backends| {
        let (_, mean, targets, ensemble) = &lines[k];
        let load = Load::Target {
            x: targets[t],
            strength: *mean,
        };
        // Index i of target t: every target draws its own patterns.
        let index = t as u64 * (1 << 32) + i;
        sampling::lifetime(backends, ensemble, index, load, KT, Dynamics::Event)
    })?;
    let mut at = 0;
    let mut out = Vec::new();
    for (phi, _, targets, _) in &lines {
        let mut design = Vec::new();
        let (mut y_mean, mut e_mean, mut y_typ, mut e_typ) = (vec![], vec![], vec![], vec![]);
        let mut overloaded = 0;
        for &x in targets {
            let chunk = &samples[at..at + runs as usize];
            at += runs as usize;
            // A sample broken before loading has τ = 0 (ln τ = −∞): it has no lifetime.
            let live: Vec<_> = chunk.iter().filter(|s| s.lifetime > 0.0).collect();
            overloaded += chunk.iter().filter(|s| s.lifetime == 1.0).count();
            let tau = Summary::of(&live.iter().map(|s| s.lifetime).collect::<Vec<_>>());
            let ln = Summary::of(&live.iter().map(|s| s.log_lifetime).collect::<Vec<_>>());
            design.push(vec![1.0, x]);
            y_mean.push(tau.mean.ln());
            e_mean.push(tau.stderr / tau.mean);
            y_typ.push(ln.mean);
            e_typ.push(ln.stderr);
        }
        let slope = |y: &[f64], e: &[f64]| {
            weighted_least_squares(&design, y, e)
                .map_or((f64::NAN, f64::NAN), |f| (f.params[1], f.error(1)))
        };
        out.push(EnsembleSlopes {
            porosity: *phi,
            mean_tau: slope(&y_mean, &e_mean),
            typical: slope(&y_typ, &e_typ),
            overloaded,
            runs: runs as usize * targets.len(),
        });
    }
    Ok(out)
}

/// The law `g = γ(χΦ + 1)` fitted through `(Φ, g, σ)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FittedLaw {
    /// `γ ±` its error from the stated `σ` alone.
    pub(crate) gamma: (f64, f64),
    /// `χ ±` its error from the stated `σ` alone.
    pub(crate) chi: (f64, f64),
    /// `χ²/dof` of the straight line.
    pub(crate) reduced_chi2: f64,
    /// The probability of a `χ²` at least this large were the law linear.
    pub(crate) p_linear: f64,
    pub(crate) law: Law,
}

impl FittedLaw {
    /// The criterion of both checks: the law is linear (`p ≥ 0.01`) and γ and χ are
    /// each within 3 standard errors of the paper's.
    pub(crate) fn agrees(&self) -> bool {
        self.p_linear >= 0.01
            && (self.gamma.0 - PAPER_GAMMA).abs() <= 3.0 * self.gamma.1
            && (self.chi.0 - PAPER_CHI).abs() <= 3.0 * self.chi.1
    }

    /// The verdict's reasons in words.
    fn verdict_text(&self) -> String {
        if self.agrees() {
            return "consistent with the paper's γ = 0.75, χ = 27.6.".into();
        }
        format!(
            "γ is {:.1} and χ {:.1} standard errors from the paper's values, and a straight \
             line {} (p = {:.2e}).",
            (self.gamma.0 - PAPER_GAMMA).abs() / self.gamma.1,
            (self.chi.0 - PAPER_CHI).abs() / self.chi.1,
            if self.p_linear >= 0.01 {
                "describes the means"
            } else {
                "does not describe the means within their errors"
            },
            self.p_linear
        )
    }
}

/// `g = a + bΦ` fitted to `(Φ, g, σ)`, with errors from the `σ` alone (not widened by
/// the fit's `χ²/dof`: curvature is tested, not absorbed); `None` with fewer than
/// three points.
pub(crate) fn law_of(points: &[(f64, f64, f64)]) -> Option<FittedLaw> {
    if points.len() < 3 {
        return None;
    }
    let design: Vec<Vec<f64>> = points.iter().map(|p| vec![1.0, p.0]).collect();
    let ys: Vec<f64> = points.iter().map(|p| p.1).collect();
    let es: Vec<f64> = points.iter().map(|p| p.2).collect();
    let mut fit = weighted_least_squares(&design, &ys, &es)?;
    let widened = fit.reduced_chi2().max(1.0);
    for row in &mut fit.covariance {
        for c in row {
            *c /= widened;
        }
    }
    let (gamma, chi) = gamma_chi(&fit);
    Some(FittedLaw {
        gamma,
        chi,
        reduced_chi2: fit.reduced_chi2(),
        p_linear: chi_square_p_value(fit.chi2, fit.dof),
        law: Law {
            a: fit.params[0],
            b: fit.params[1],
        },
    })
}

/// Runs the quenched average (`fig3-law`) and the redrawn-pattern estimate
/// (`fig3-ensemble`), with their figures; `single` is the one-pattern fit of `fig3`.
pub(crate) fn fig3_law(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
    baseline: &Baseline,
    single: Option<&SinglePatternLaw>,
) -> Result<(Checked, Vec<PatternSet>), ValidationError> {
    let quenched = measure_quenched(profile, runner, lattice)?;
    let ensemble_slopes = measure_ensemble(profile, runner, lattice, baseline)?;
    let side = profile.lifetime_side;
    let m = profile.quenched_patterns;
    let averaged: Vec<(f64, f64, f64)> = quenched
        .iter()
        .map(|q| {
            let g = q.g();
            (q.key, g.mean, g.stderr)
        })
        .collect();
    let law = law_of(&averaged);

    let mut measurements = Vec::new();
    let mut per_porosity = Vec::new();
    let mut lines = Vec::new();
    for q in &quenched {
        let g = q.g();
        let rho = q.g_strength_correlation();
        measurements.push(Measurement::new(
            format!("⟨g⟩ at Φ = {:.2} ({} patterns)", q.key, g.n),
            Some(&format!("{:.2}", PAPER_GAMMA * (PAPER_CHI * q.key + 1.0))),
            g.mean,
            g.stderr,
        ));
        measurements.push(Measurement::exact(
            format!("spread σ(g) between patterns at Φ = {:.2}", q.key),
            None,
            g.std,
        ));
        measurements.push(Measurement::exact(
            format!("Spearman ρ(g, F_c) over patterns at Φ = {:.2}", q.key),
            None,
            rho,
        ));
        let mean_fit_error = Summary::of(&q.slopes.iter().map(|s| s.error).collect::<Vec<_>>());
        lines.push(format!(
            "Φ = {:.0}%: ⟨g⟩ = {:.2} ± {:.2}, spread {:.2} ({:.0}% of ⟨g⟩; a pattern's own \
             fit error is {:.2}), ρ(g, F_c) = {rho:+.2}",
            100.0 * q.key,
            g.mean,
            g.stderr,
            g.std,
            100.0 * g.std / g.mean,
            mean_fit_error.mean,
        ));
        per_porosity.push(json!({
            "porosity": q.key,
            "g": q.slopes.iter().map(|s| s.g).collect::<Vec<_>>(),
            "g_fit_error": q.slopes.iter().map(|s| s.error).collect::<Vec<_>>(),
            "critical_force": q.slopes.iter().map(|s| s.critical_force).collect::<Vec<_>>(),
            "modulus": q.slopes.iter().map(|s| s.modulus).collect::<Vec<_>>(),
            "mean_g": g.mean,
            "stderr_g": g.stderr,
            "spread_g": g.std,
            "spearman_g_critical_force": rho,
        }));
    }
    let (verdict, law_text) = match &law {
        Some(f) => {
            measurements.push(Measurement::new("γ", Some("0.75"), f.gamma.0, f.gamma.1));
            measurements.push(Measurement::new("χ", Some("27.6"), f.chi.0, f.chi.1));
            measurements.push(Measurement::exact(
                "χ²/dof of γ(χΦ + 1) through ⟨g⟩",
                None,
                f.reduced_chi2,
            ));
            measurements.push(Measurement::exact(
                "p of that χ² were ⟨g⟩(Φ) linear",
                None,
                f.p_linear,
            ));
            (
                Verdict::from(f.agrees(), Verdict::DiffersFromPaper),
                format!(
                    "⟨g⟩(Φ) = ({:.2} ± {:.2}) ({:.1} ± {:.1} Φ + 1), χ²/dof = {:.1}: {}",
                    f.gamma.0,
                    f.gamma.1,
                    f.chi.0,
                    f.chi.1,
                    f.reduced_chi2,
                    f.verdict_text()
                ),
            )
        }
        None => (
            Verdict::Fail,
            "the linear fit of ⟨g⟩(Φ) could not be made.".into(),
        ),
    };
    if let Some(s) = single {
        measurements.push(Measurement::new(
            "γ from one pattern per porosity (all temperatures)",
            Some("0.75"),
            s.gamma.0,
            s.gamma.1,
        ));
        measurements.push(Measurement::new(
            "χ from one pattern per porosity (all temperatures)",
            Some("27.6"),
            s.chi.0,
            s.chi.1,
        ));
        measurements.push(Measurement::exact(
            "χ²/dof of that one-pattern fit",
            None,
            s.reduced_chi2,
        ));
    }
    let mut law_check = result(
        "fig3-law",
        "g(Φ) = γ(χΦ + 1) with γ = 0.75, χ = 27.6 on 50×50 networks (Fig. 3b).",
        &format!(
            "{m} fixed {side}×{side} periodic porosity patterns per porosity, each with its own \
             F_c, E and targets (F0 = F_c − √(2E k_BT x)), noise redrawn; {} runs per pattern \
             and target at k_BT = {KT}; g per pattern from ln⟨τ⟩ against x; ⟨g⟩ over patterns \
             ± σ(g)/√M.",
            profile.quenched_runs
        ),
        "Stated before measuring: ⟨g⟩(Φ) is linear (the χ² of γ(χΦ + 1) through the means, \
         with the errors σ/√M of the pattern-to-pattern spread, has p ≥ 0.01) and γ and χ are \
         each within 3 standard errors of the paper's values (errors from the spread, not \
         widened by the fit's χ²/dof).",
        measurements,
        verdict,
        format!(
            "{}. {law_text} A single pattern per porosity scatters by the spread above, so the \
             one-pattern fit's χ²/dof measures that spread, not a failure of linearity.",
            lines.join("; ")
        ),
        &["fig3_law_quenched", "fig3_g_against_strength"],
    );
    law_check.data = Some(json!({ "per_porosity": per_porosity }));

    // The redrawn-pattern estimate.
    let mut ens_measurements = Vec::new();
    let mut ens_lines = Vec::new();
    for e in &ensemble_slopes {
        ens_measurements.push(Measurement::new(
            format!("slope of ln⟨τ⟩ at Φ = {:.2}", e.porosity),
            Some(&format!(
                "{:.2}",
                PAPER_GAMMA * (PAPER_CHI * e.porosity + 1.0)
            )),
            e.mean_tau.0,
            e.mean_tau.1,
        ));
        ens_measurements.push(Measurement::new(
            format!("slope of ⟨ln τ⟩ at Φ = {:.2}", e.porosity),
            None,
            e.typical.0,
            e.typical.1,
        ));
        ens_lines.push(format!(
            "Φ = {:.0}%: {:.2} ± {:.2} (ln⟨τ⟩), {:.2} ± {:.2} (⟨ln τ⟩); {} of {} runs weaker \
             than F0",
            100.0 * e.porosity,
            e.mean_tau.0,
            e.mean_tau.1,
            e.typical.0,
            e.typical.1,
            e.overloaded,
            e.runs
        ));
    }
    let fit_of = |pick: fn(&EnsembleSlopes) -> (f64, f64)| {
        let pts: Vec<(f64, f64, f64)> = ensemble_slopes
            .iter()
            .map(|e| (e.porosity, pick(e).0, pick(e).1))
            .filter(|p| p.1.is_finite() && p.2.is_finite() && p.2 > 0.0)
            .collect();
        law_of(&pts)
    };
    let mut ens_holds = false;
    let mut ens_text = Vec::new();
    for (name, fit) in [
        ("ln⟨τ⟩", fit_of(|e| e.mean_tau)),
        ("⟨ln τ⟩", fit_of(|e| e.typical)),
    ] {
        if let Some(f) = fit {
            ens_measurements.push(Measurement::new(
                format!("γ ({name})"),
                Some("0.75"),
                f.gamma.0,
                f.gamma.1,
            ));
            ens_measurements.push(Measurement::new(
                format!("χ ({name})"),
                Some("27.6"),
                f.chi.0,
                f.chi.1,
            ));
            ens_holds |= f.agrees();
            ens_text.push(format!(
                "{name}: γ = {:.2} ± {:.2}, χ = {:.1} ± {:.1} (χ²/dof {:.1}): {}",
                f.gamma.0,
                f.gamma.1,
                f.chi.0,
                f.chi.1,
                f.reduced_chi2,
                f.verdict_text()
            ));
        }
    }
    let ensemble_check = result(
        "fig3-ensemble",
        "The same law read off an ensemble the paper may have used: patterns redrawn per run, \
         x from the ensemble's ⟨F_c⟩ and ⟨E⟩.",
        &format!(
            "Porosity pattern redrawn per run ({side}×{side}, periodic); F0 = ⟨F_c⟩ − \
             √(2⟨E⟩k_BT x) with ⟨F_c⟩, ⟨E⟩ of the baseline ensemble; {} runs per target at \
             k_BT = {KT}; slopes of ln⟨τ⟩ (σ = stderr/⟨τ⟩) and of ⟨ln τ⟩ (σ = its stderr) \
             against x.",
            profile.lifetime_runs
        ),
        "Stated before measuring: for either average, the slopes are linear in Φ (p ≥ 0.01) \
         with γ and χ each within 3 standard errors of the paper's values (errors from the \
         slopes' own errors, not widened by the fit's χ²/dof).",
        ens_measurements,
        Verdict::from(ens_holds, Verdict::DiffersFromPaper),
        format!("{}. Fits: {}", ens_lines.join("; "), ens_text.join(" ")),
        &["fig3_law_quenched"],
    );

    // Figures: ⟨g⟩(Φ) with the patterns behind it, and g against the pattern's F_c.
    let grid = |law: Law| {
        (0..=30)
            .map(|k| k as f64 / 100.0)
            .map(|p| (p, law.g(p)))
            .collect::<Vec<_>>()
    };
    let mut each = Series::points(
        "g of each pattern",
        quenched
            .iter()
            .flat_map(|q| q.slopes.iter().map(move |s| (q.key, s.g)))
            .collect(),
        None,
        0,
    );
    each.colour = None; // grey, behind the means
    let mut series = vec![each];
    series.push(Series::points(
        &format!("⟨g⟩ over {m} patterns (± σ/√M)"),
        averaged.iter().map(|p| (p.0, p.1)).collect(),
        Some(averaged.iter().map(|p| p.2).collect()),
        0,
    ));
    series.push(Series::points(
        "redrawn patterns: slope of ⟨ln τ⟩",
        ensemble_slopes
            .iter()
            .map(|e| (e.porosity, e.typical.0))
            .collect(),
        Some(ensemble_slopes.iter().map(|e| e.typical.1).collect()),
        2,
    ));
    if let Some(f) = &law {
        series.push(Series::line(
            &format!("fit: g = {:.2} + {:.2} Φ", f.law.a, f.law.b),
            grid(f.law),
            0,
        ));
    }
    series.push(Series::line(
        "paper: g = 0.75 (27.6 Φ + 1)",
        grid(Law {
            a: PAPER_GAMMA,
            b: PAPER_GAMMA * PAPER_CHI,
        }),
        6,
    ));
    let law_figure = Figure::single(
        "fig3_law_quenched",
        &format!(
            "g(Φ) as an ensemble property at k_BT = {KT}: the slope g of each of {m} fixed \
             patterns per porosity (grey), their mean ± standard error, the fit γ(χΦ + 1) \
             through the means, the redrawn-pattern estimate (⟨ln τ⟩), and the paper's law."
        ),
        Panel {
            title: "g(Φ) over patterns".into(),
            x: Axis::linear("porosity Φ"),
            y: Axis::linear("g (dimensionless)"),
            series,
        },
    );
    let scatter: Vec<Series> = quenched
        .iter()
        .enumerate()
        .map(|(c, q)| {
            Series::points(
                &format!("Φ = {:.0}%", 100.0 * q.key),
                q.slopes.iter().map(|s| (s.critical_force, s.g)).collect(),
                Some(q.slopes.iter().map(|s| s.error).collect()),
                c,
            )
        })
        .collect();
    let strength_figure = Figure::single(
        "fig3_g_against_strength",
        "The slope g of each fixed pattern against the pattern's own F_c (error bars: the \
         pattern's fit error): within a porosity, weaker patterns have the larger g.",
        Panel {
            title: "g against the pattern's F_c".into(),
            x: Axis::linear("F_c of the pattern"),
            y: Axis::linear("g"),
            series: scatter,
        },
    );
    Ok((
        (
            vec![law_check, ensemble_check],
            vec![law_figure, strength_figure],
        ),
        quenched,
    ))
}
