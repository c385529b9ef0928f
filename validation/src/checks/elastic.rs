//! Checks 1 and 2 (Fig. 1): the Young modulus `E(Φ)` against `1 − 2Φ`, and the critical
//! force `F_c(Φ)` with its exponential fit. Both come from one set of quasi-static runs.

use super::context::{Check, Checked, Context, result};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lsq::{LinearFit, weighted_least_squares};
use thermofrac_analysis::stats::Summary;

/// Master seed of Fig. 1 (porosity `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 1_001;
/// Fig. 1's porosities: 0, 0.05, …, 0.35.
const POROSITIES: [f64; 8] = [0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35];
/// Largest porosity where `E = 1 − 2Φ` is held to 2.5%.
const EMT_RANGE: f64 = 0.2;

/// Fig. 1: the modulus and the critical force against porosity.
pub struct Elastic;

impl Check for Elastic {
    fn ids(&self) -> &'static [&'static str] {
        &["fig1a", "fig1b"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        fig1(context.profile, context.runner)
    }
}

/// Runs Fig. 1a and 1b.
fn fig1(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
    let lattice = sampling::square(profile.elastic_side)?;
    let ensembles = sampling::ensembles(&lattice, POROSITIES, SEED)?;
    let jobs: Vec<(usize, u64)> = (0..POROSITIES.len())
        .flat_map(|k| (0..profile.elastic_runs as u64).map(move |i| (k, i)))
        .collect();
    let samples = runner.run("fig 1: strength runs", &jobs, |&(k, i), backends| {
        sampling::strength(backends, &ensembles[k], i)
    })?;
    let per_phi =
        |k: usize| samples[k * profile.elastic_runs..(k + 1) * profile.elastic_runs].iter();
    let modulus: Vec<Summary> = (0..POROSITIES.len())
        .map(|k| Summary::of(&per_phi(k).map(|s| s.modulus).collect::<Vec<_>>()))
        .collect();
    let strength: Vec<Summary> = (0..POROSITIES.len())
        .map(|k| Summary::of(&per_phi(k).map(|s| s.critical_force).collect::<Vec<_>>()))
        .collect();
    let ensemble = format!(
        "Porosity pattern redrawn per run; {} runs of {side}×{side} (periodic) per porosity; \
         ensemble means ± standard errors.",
        profile.elastic_runs,
        side = profile.elastic_side
    );
    let (fig1a, figure_a) = modulus_check(&modulus, &ensemble);
    let (fig1b, figure_b) = strength_check(&strength, &ensemble);
    Ok((vec![fig1a, fig1b], vec![figure_a, figure_b]))
}

fn modulus_check(modulus: &[Summary], ensemble: &str) -> (crate::check::CheckResult, Figure) {
    let mut measurements = Vec::new();
    let mut worst_in_range = 0.0f64;
    let mut beyond = Vec::new();
    for (phi, e) in POROSITIES.iter().zip(modulus) {
        let emt = 1.0 - 2.0 * phi;
        let deviation = e.mean / emt - 1.0;
        if *phi <= EMT_RANGE + 1e-12 {
            worst_in_range = worst_in_range.max(deviation.abs());
        } else {
            beyond.push(format!("{:+.1}% at Φ = {phi:.2}", 100.0 * deviation));
        }
        measurements.push(Measurement::new(
            format!("E at Φ = {phi:.2}"),
            Some(&format!("{emt:.2}")),
            e.mean,
            e.stderr,
        ));
    }
    let holds = worst_in_range <= 0.025;
    let figure = Figure::single(
        "fig1a_modulus",
        "Fig. 1a: Young modulus of the porous network against 1 − 2Φ; the line is E = 1 − 2Φ \
         (effective-medium theory, the paper's bisector).",
        Panel {
            title: "Fig. 1a — Young modulus".into(),
            x: Axis::linear("1 − 2Φ"),
            y: Axis::linear("Young modulus E (units of E0 = k)"),
            series: vec![
                Series::line("E = 1 − 2Φ", vec![(0.25, 0.25), (1.0, 1.0)], 6),
                Series::points(
                    "simulation",
                    POROSITIES
                        .iter()
                        .zip(modulus)
                        .map(|(p, e)| (1.0 - 2.0 * p, e.mean))
                        .collect(),
                    Some(modulus.iter().map(|e| e.stderr).collect()),
                    0,
                ),
            ],
        },
    );
    (
        result(
            "fig1a",
            "E = (1 − 2Φ) E0 (Fig. 1a).",
            ensemble,
            "|E/(1 − 2Φ) − 1| ≤ 2.5% for Φ ≤ 0.2 (the required bound; standard errors are \
             ≤ 0.2%, so this measures the law, not noise). Beyond 0.2 the deviation is \
             reported: effective-medium theory is only approximate there.",
            measurements,
            Verdict::from(holds, Verdict::Fail),
            format!(
                "Largest deviation for Φ ≤ 0.2: {:.2}%. Beyond: {}.",
                100.0 * worst_in_range,
                beyond.join(", ")
            ),
            &["fig1a_modulus"],
        ),
        figure,
    )
}

fn strength_check(strength: &[Summary], ensemble: &str) -> (crate::check::CheckResult, Figure) {
    let f0 = strength[0].mean;
    // Fit ln F_c = ln A − νΦ on Φ ∈ [0.05, 0.35], weights from σ(ln F_c) = stderr/mean.
    let fitted: Vec<(f64, Summary)> = POROSITIES
        .iter()
        .copied()
        .zip(strength.iter().copied())
        .skip(1)
        .collect();
    let design: Vec<Vec<f64>> = fitted.iter().map(|(p, _)| vec![1.0, -p]).collect();
    let y: Vec<f64> = fitted.iter().map(|(_, s)| s.mean.ln()).collect();
    let sigma: Vec<f64> = fitted.iter().map(|(_, s)| s.stderr / s.mean).collect();
    let fit = weighted_least_squares(&design, &y, &sigma);
    let mut measurements = vec![Measurement::exact("F_c at Φ = 0", Some("1"), f0)];
    for (p, s) in POROSITIES.iter().zip(strength) {
        measurements.push(Measurement::new(
            format!("F_c at Φ = {p:.2}"),
            None,
            s.mean,
            s.stderr,
        ));
    }
    let mut series = vec![Series::points(
        "simulation",
        POROSITIES
            .iter()
            .zip(strength)
            .map(|(p, s)| (*p, s.mean))
            .collect(),
        Some(strength.iter().map(|s| s.stderr).collect()),
        0,
    )];
    let (verdict, finding) = match &fit {
        Some(fit) => exponential(fit, strength, &mut measurements, &mut series),
        None => (
            Verdict::Fail,
            "The exponential fit could not be made.".into(),
        ),
    };
    let figure = Figure::single(
        "fig1b_strength",
        "Fig. 1b: critical force against porosity (log scale) with the weighted exponential fit \
         on [0.05, 0.35]; F_c(0) = 1 exactly.",
        Panel {
            title: "Fig. 1b — critical force".into(),
            x: Axis::linear("porosity Φ"),
            y: Axis::log("critical force F_c (units of f_c)"),
            series,
        },
    );
    (
        result(
            "fig1b",
            "F_c(Φ) on [0, 0.35] fits a decreasing exponential F_c ≈ e^{−νΦ} (Fig. 1b).",
            ensemble,
            "F_c(0) = 1 within 1e-12 (else fail); the weighted fit of ln F_c on [0.05, 0.35] \
             has R² ≥ 0.98 (else the exponential claim differs from the model).",
            measurements,
            verdict,
            finding,
            &["fig1b_strength"],
        ),
        figure,
    )
}

/// The verdict and finding of the fit `ln F_c = ln A − νΦ` (`fit`); its parameters are
/// pushed onto `measurements` and its curve onto `series`.
fn exponential(
    fit: &LinearFit,
    strength: &[Summary],
    measurements: &mut Vec<Measurement>,
    series: &mut Vec<Series>,
) -> (Verdict, String) {
    let f0 = strength[0].mean;
    let (a, a_err) = (fit.params[0].exp(), fit.params[0].exp() * fit.error(0));
    let (nu, nu_err) = (fit.params[1], fit.error(1));
    measurements.push(Measurement::new(
        "A (fit on [0.05, 0.35])",
        Some("1 (F_c ≈ e^{−νΦ})"),
        a,
        a_err,
    ));
    measurements.push(Measurement::new("ν", None, nu, nu_err));
    measurements.push(Measurement::exact(
        "χ²/dof of the fit",
        None,
        fit.reduced_chi2(),
    ));
    measurements.push(Measurement::exact(
        "R² of the fit (ln F_c)",
        None,
        fit.r_squared,
    ));
    let grid: Vec<(f64, f64)> = (0..=35)
        .map(|k| k as f64 / 100.0)
        .map(|p| (p, a * (-nu * p).exp()))
        .collect();
    series.push(Series::line(&format!("{a:.2} e^(−{nu:.2} Φ)"), grid, 1));
    let exact_origin = (f0 - 1.0).abs() <= 1e-12;
    let exponential = fit.r_squared >= 0.98;
    let verdict = if !exact_origin {
        Verdict::Fail
    } else {
        Verdict::from(exponential, Verdict::DiffersFromPaper)
    };
    (
        verdict,
        format!(
            "F_c(0) = {f0:.15}. On [0.05, 0.35] F_c = ({a:.3} ± {a_err:.3}) e^(−({nu:.2} ± \
             {nu_err:.2}) Φ), χ²/dof = {:.1}, R² = {:.4}. The prefactor A is below \
             F_c(0) = 1: the first holes already cut the strength ({:.0}% drop from Φ = 0 \
             to 0.05, against e^(−0.05ν) − 1 = {:.0}% for the exponential), so a pure \
             exponential through F_c(0) = 1 does not describe the model; χ²/dof ≫ 1 \
             means the curvature is resolved beyond the statistical errors.",
            fit.reduced_chi2(),
            fit.r_squared,
            100.0 * (1.0 - strength[1].mean),
            100.0 * ((-0.05 * nu).exp() - 1.0),
        ),
    )
}
