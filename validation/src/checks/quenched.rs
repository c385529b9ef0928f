//! The lifetime law as an ensemble property (`fig3-law`, `fig3-ensemble`): `g(Φ)` of
//! many fixed porosity patterns per porosity, each with its own `F_c`, `E` and targets
//! and only the noise redrawn, so that `⟨g⟩(Φ)` has an error from the pattern-to-pattern
//! spread; and the estimate with patterns redrawn per run and `x` from the ensemble's
//! `⟨F_c⟩`, `⟨E⟩`, with `ln⟨τ⟩` and `⟨ln τ⟩` (the typical lifetime) side by side.

use super::baseline::Baseline;
use super::context::{Check, Checked, Context, result};
use super::laws::{FittedLaw, Law, SinglePatternLaw, law_of};
use super::paper::{FIG3_POROSITY, PAPER_CHI, PAPER_GAMMA};
use super::patterns::{PatternSet, QUENCHED_KT as KT, targets};
use crate::check::{CheckResult, Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use serde_json::json;
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lsq::weighted_least_squares;
use thermofrac_analysis::stats::Summary;
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Dynamics, Lattice, PorosityEnsemble, Strength};

/// Master seed of the redrawn-pattern estimate.
const ENSEMBLE_SEED: u64 = 3_201;

/// The quenched average (`fig3-law`, on the context's quenched patterns) and the
/// redrawn-pattern estimate (`fig3-ensemble`), with their figures; beside them the
/// one-pattern fit of `fig3`.
pub struct Fig3Law;

impl Check for Fig3Law {
    fn ids(&self) -> &'static [&'static str] {
        &["fig3-law", "fig3-ensemble"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        let (profile, runner) = (context.profile, context.runner);
        let single = context.lifetimes()?.single;
        let quenched = context.quenched()?;
        let lattice = context.lifetime_lattice()?;
        let ensemble_slopes = measure_ensemble(profile, runner, lattice, context.baseline()?)?;
        let averaged: Vec<(f64, f64, f64)> = quenched
            .iter()
            .map(|q| {
                let g = q.g();
                (q.key, g.mean, g.stderr)
            })
            .collect();
        let law = law_of(&averaged);
        let law_check = law_check(profile, quenched, law.as_ref(), single.as_ref());
        let ensemble_check = ensemble_check(profile, &ensemble_slopes);
        let figures = figures(profile, quenched, &averaged, &ensemble_slopes, law.as_ref());
        Ok((vec![law_check, ensemble_check], figures))
    }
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

/// `fig3-law`: `⟨g⟩(Φ)` over the patterns and the law fitted through it (`law`),
/// beside the one-pattern fit `single`.
fn law_check(
    profile: &Profile,
    quenched: &[PatternSet],
    law: Option<&FittedLaw>,
    single: Option<&SinglePatternLaw>,
) -> CheckResult {
    let side = profile.lifetime_side;
    let m = profile.quenched_patterns;
    let (mut measurements, lines, per_porosity) = per_porosity(quenched);
    let (verdict, law_text) = law_words(law, &mut measurements);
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
    law_check
}

/// Per porosity: `⟨g⟩`, the spread between patterns and `ρ(g, F_c)` (measurements), the
/// same in words, and each pattern's values (the check's data).
fn per_porosity(
    quenched: &[PatternSet],
) -> (Vec<Measurement>, Vec<String>, Vec<serde_json::Value>) {
    let mut measurements = Vec::new();
    let mut per_porosity = Vec::new();
    let mut lines = Vec::new();
    for q in quenched {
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
    (measurements, lines, per_porosity)
}

/// The verdict of the fitted law (`Fail` when it could not be fitted) and the law in
/// words; its γ, χ and linearity are pushed onto `measurements`.
fn law_words(law: Option<&FittedLaw>, measurements: &mut Vec<Measurement>) -> (Verdict, String) {
    match law {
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
    }
}

/// `fig3-ensemble`: the law read off slopes with patterns redrawn per run.
fn ensemble_check(profile: &Profile, ensemble_slopes: &[EnsembleSlopes]) -> CheckResult {
    let side = profile.lifetime_side;
    let mut ens_measurements = Vec::new();
    let mut ens_lines = Vec::new();
    for e in ensemble_slopes {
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
    let (ens_holds, ens_text) = ensemble_fits(ensemble_slopes, &mut ens_measurements);
    result(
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
    )
}

/// The law fitted through the slopes of `ln⟨τ⟩` and of `⟨ln τ⟩`: whether either agrees
/// with the paper's, and each fit in words; their γ and χ are pushed onto
/// `ens_measurements`.
fn ensemble_fits(
    ensemble_slopes: &[EnsembleSlopes],
    ens_measurements: &mut Vec<Measurement>,
) -> (bool, Vec<String>) {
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
    (ens_holds, ens_text)
}

/// ⟨g⟩(Φ) with the patterns behind it, and g against the pattern's F_c.
fn figures(
    profile: &Profile,
    quenched: &[PatternSet],
    averaged: &[(f64, f64, f64)],
    ensemble_slopes: &[EnsembleSlopes],
    law: Option<&FittedLaw>,
) -> Vec<Figure> {
    vec![
        law_figure(profile, quenched, averaged, ensemble_slopes, law),
        strength_figure(quenched),
    ]
}

/// `⟨g⟩(Φ)` with the patterns behind it, the redrawn-pattern estimate and both laws.
fn law_figure(
    profile: &Profile,
    quenched: &[PatternSet],
    averaged: &[(f64, f64, f64)],
    ensemble_slopes: &[EnsembleSlopes],
    law: Option<&FittedLaw>,
) -> Figure {
    let m = profile.quenched_patterns;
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
    if let Some(f) = law {
        series.push(Series::line(
            &format!("fit: g = {:.2} + {:.2} Φ", f.law.a, f.law.b),
            f.law.grid(),
            0,
        ));
    }
    series.push(Series::line(
        "paper: g = 0.75 (27.6 Φ + 1)",
        Law {
            a: PAPER_GAMMA,
            b: PAPER_GAMMA * PAPER_CHI,
        }
        .grid(),
        6,
    ));
    Figure::single(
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
    )
}

/// `g` of each pattern against the pattern's own `F_c`.
fn strength_figure(quenched: &[PatternSet]) -> Figure {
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
    Figure::single(
        "fig3_g_against_strength",
        "The slope g of each fixed pattern against the pattern's own F_c (error bars: the \
         pattern's fit error): within a porosity, weaker patterns have the larger g.",
        Panel {
            title: "g against the pattern's F_c".into(),
            x: Axis::linear("F_c of the pattern"),
            y: Axis::linear("g"),
            series: scatter,
        },
    )
}
