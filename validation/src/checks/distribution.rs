//! Check 6 (Fig. 5): the lifetime distribution goes from Gaussian at Φ = 0 toward
//! Poisson-like (exponential) as Φ rises, at one load and `k_BT = 0.01`; shown for both
//! ensembles (porosity redrawn per run, and one fixed pattern with only the noise
//! redrawn).

use super::baseline::Baseline;
use super::context::{Check, Checked, Context, result};
use crate::check::{CheckResult, Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series, Style};
use thermofrac_analysis::stats::{
    Summary, coefficient_of_variation, ks_one_sample, normal_cdf, skewness,
};
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Dynamics, PorosityEnsemble};

/// Master seed (ensemble `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 5_001;
/// Fig. 5's porosities.
const POROSITIES: [f64; 4] = [0.0, 0.14, 0.22, 0.28];
/// Fig. 5's temperature.
const KT: f64 = 0.01;
/// The paper's typical width σ(τ)/⟨τ⟩ = 0.56 ± 0.1.
const PAPER_CV: (f64, f64) = (0.56, 0.1);
/// Histogram bin width in units of σ(τ).
const BIN: f64 = 0.5;

/// Moments and tests of one set of lifetimes.
#[derive(Debug, Clone)]
pub(crate) struct Shape {
    pub(crate) porosity: f64,
    pub(crate) cv: (f64, f64),
    pub(crate) skew: (f64, f64),
    pub(crate) ks_normal: f64,
    ks_exponential: f64,
    normalised: Vec<f64>,
}

/// The shape of the lifetimes `taus` of one porosity.
pub(crate) fn shape(porosity: f64, taus: &[f64]) -> Shape {
    let s = Summary::of(taus);
    let n = taus.len() as f64;
    Shape {
        porosity,
        cv: coefficient_of_variation(taus),
        skew: (skewness(taus), (6.0 / n).sqrt()),
        ks_normal: ks_one_sample(taus, |t| normal_cdf((t - s.mean) / s.std)).p_value,
        ks_exponential: ks_one_sample(taus, |t| 1.0 - (-t.max(0.0) / s.mean).exp()).p_value,
        normalised: taus.iter().map(|t| (t - s.mean) / s.std).collect(),
    }
}

/// Fig. 5: the lifetime distribution against porosity, in both ensembles.
pub struct Distribution;

impl Check for Distribution {
    fn ids(&self) -> &'static [&'static str] {
        &["fig5", "fig5-cv"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        fig5(context.profile, context.runner, context.baseline()?)
    }
}

/// Runs Fig. 5 in both ensembles.
fn fig5(
    profile: &Profile,
    runner: &Runner,
    baseline: &Baseline,
) -> Result<Checked, ValidationError> {
    // One load below every porosity's strength: half the mean F_c at the largest Φ.
    let force = (50.0 * baseline.at(POROSITIES[3])?.critical_force.mean).floor() / 100.0;
    let n = profile.distribution_runs;
    let sets = measure_shapes(profile, runner, force)?;
    let ensemble = format!(
        "k_BT = 0.01, one load F0 = {force} (half the mean F_c at Φ = 28%) for all porosities; \
         {n} runs of {side}×{side} per porosity in each ensemble: porosity redrawn per run, and \
         one fixed pattern per porosity with only the noise redrawn. Moments of τ itself.",
        side = profile.lifetime_side
    );
    let mut figures = Vec::new();
    let mut measurements = Vec::new();
    let mut cv_measurements = Vec::new();
    let mut shape_holds = true;
    let mut cv_holds = true;
    let mut notes = Vec::new();
    for (pattern, shapes) in &sets {
        let name = pattern.name();
        for s in shapes {
            let tag = format!("Φ = {:.0}%, {name}", 100.0 * s.porosity);
            measurements.extend(shape_measurements(&tag, s));
            if s.porosity > 0.0 {
                let paper = format!("{} ± {}", PAPER_CV.0, PAPER_CV.1);
                cv_measurements.push(Measurement::new(
                    format!("CV {tag}"),
                    Some(&paper),
                    s.cv.0,
                    s.cv.1,
                ));
                cv_holds &= (s.cv.0 - PAPER_CV.0).abs() <= PAPER_CV.1;
            }
        }
        let (holds, note) = shape_trend(name, shapes);
        shape_holds &= holds;
        notes.push(note);
        figures.push(histograms(
            &format!("fig5_distribution_{name}"),
            &format!("Fig. 5 ({name} patterns)"),
            shapes,
            &ensemble,
        ));
    }
    let stems: Vec<String> = figures.iter().map(|f| f.name.clone()).collect();
    let stems: Vec<&str> = stems.iter().map(String::as_str).collect();
    let results: Vec<CheckResult> = vec![
        result(
            "fig5",
            "The lifetime distribution is Gaussian at Φ = 0 and grows asymmetric and \
             Poisson-like as Φ rises (14, 22, 28%), k_BT = 0.01 (Fig. 5).",
            &ensemble,
            "In both ensembles: KS p ≥ 0.01 against the normal at Φ = 0 (parameters from the \
             data, so the p-value is conservative), and CV and skewness at 28% exceed those at 0 \
             by more than 2 combined standard errors (SE of CV ≈ CV√((1+2CV²)/2n), of skewness \
             √(6/n)).",
            measurements,
            Verdict::from(shape_holds, Verdict::DiffersFromPaper),
            format!("{}.", notes.join("; ")),
            &stems,
        ),
        result(
            "fig5-cv",
            "The typical width σ(τ)/⟨τ⟩ ≈ 0.56 ± 0.1 for porous networks (Section 4).",
            &ensemble,
            "Every porous CV within the paper's 0.56 ± 0.1.",
            cv_measurements,
            Verdict::from(cv_holds, Verdict::DiffersFromPaper),
            "CV per porosity and ensemble is in the table; the redrawn ensemble adds the \
             sample-to-sample spread of F_c to the thermal spread."
                .into(),
            &stems,
        ),
    ];
    Ok((results, figures))
}

/// The moments and tests of one porosity's lifetimes `s`, labelled by `tag`.
fn shape_measurements(tag: &str, s: &Shape) -> [Measurement; 4] {
    [
        Measurement::new(format!("CV {tag}"), None, s.cv.0, s.cv.1),
        Measurement::new(format!("skewness {tag}"), None, s.skew.0, s.skew.1),
        Measurement::exact(format!("KS p vs normal, {tag}"), None, s.ks_normal),
        Measurement::exact(
            format!("KS p vs exponential, {tag}"),
            None,
            s.ks_exponential,
        ),
    ]
}

/// Whether one ensemble's `shapes` go from Gaussian at Φ = 0 to wider and more skewed
/// at the largest Φ, and the note saying so.
fn shape_trend(name: &str, shapes: &[Shape]) -> (bool, String) {
    let (first, last) = (&shapes[0], &shapes[shapes.len() - 1]);
    let rises = |a: (f64, f64), b: (f64, f64)| b.0 - a.0 > 2.0 * (a.1 * a.1 + b.1 * b.1).sqrt();
    let gaussian = first.ks_normal >= 0.01;
    let cv_rises = rises(first.cv, last.cv);
    let skew_rises = rises(first.skew, last.skew);
    let note = format!(
        "{name}: Φ = 0 KS p vs normal {:.3} ({}), CV {:.2} → {:.2}, skewness {:.2} → {:.2} \
         from Φ = 0 to 28% (exponential: 1 and 2)",
        first.ks_normal,
        if gaussian {
            "Gaussian not rejected"
        } else {
            "Gaussian rejected at 1%"
        },
        first.cv.0,
        last.cv.0,
        first.skew.0,
        last.skew.0
    );
    (gaussian && cv_rises && skew_rises, note)
}

/// The lifetimes of `profile.distribution_runs` runs per porosity at one load `force`, in
/// both ensembles (redrawn, then fixed), as shapes.
fn measure_shapes(
    profile: &Profile,
    runner: &Runner,
    force: f64,
) -> Result<Vec<(PorosityEnsemble, Vec<Shape>)>, ValidationError> {
    let lattice = sampling::square(profile.lifetime_side)?;
    let n = profile.distribution_runs;
    let mut sets = Vec::new();
    for (e, pattern) in [PorosityEnsemble::Redrawn, PorosityEnsemble::Fixed]
        .into_iter()
        .enumerate()
    {
        let ensembles = POROSITIES
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                sampling::ensemble(&lattice, p, sample_seed(SEED, (4 * e + k) as u64), pattern)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let jobs: Vec<(usize, u64)> = (0..POROSITIES.len())
            .flat_map(|k| (0..n as u64).map(move |i| (k, i)))
            .collect();
        let what = format!("fig 5: {pattern} patterns");
        let samples = runner.run(&what, &jobs, |&(k, i), backends| {
            sampling::lifetime(
                backends,
                &ensembles[k],
                i,
                Load::Absolute(force),
                KT,
                Dynamics::Event,
            )
        })?;
        let shapes: Vec<Shape> = POROSITIES
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                shape(
                    p,
                    &samples[k * n..(k + 1) * n]
                        .iter()
                        .map(|s| s.lifetime)
                        .collect::<Vec<_>>(),
                )
            })
            .collect();
        sets.push((pattern, shapes));
    }
    Ok(sets)
}

/// Histograms of the normalised lifetimes, a panel per porosity, as figure `stem`
/// captioned `title`.
pub(crate) fn histograms(stem: &str, title: &str, shapes: &[Shape], ensemble: &str) -> Figure {
    let panels = shapes
        .iter()
        .map(|s| {
            let (lo, hi) = (-3.0, 6.0);
            let bins = ((hi - lo) / BIN) as usize;
            let mut counts = vec![0usize; bins];
            for &z in &s.normalised {
                let b = ((z - lo) / BIN).floor();
                if b >= 0.0 && (b as usize) < bins {
                    counts[b as usize] += 1;
                }
            }
            let n = s.normalised.len() as f64;
            let bars: Vec<(f64, f64)> = counts
                .iter()
                .enumerate()
                .map(|(b, &c)| (lo + (b as f64 + 0.5) * BIN, c as f64 / (n * BIN)))
                .collect();
            let grid: Vec<f64> = (0..=180)
                .map(|k| lo + k as f64 * (hi - lo) / 180.0)
                .collect();
            let gauss = grid
                .iter()
                .map(|&z| {
                    (
                        z,
                        (-z * z / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt(),
                    )
                })
                .collect();
            let expo = grid
                .iter()
                .filter(|&&z| z >= -1.0)
                .map(|&z| (z, (-(1.0 + z)).exp()))
                .collect();
            Panel {
                title: format!(
                    "Φ = {:.0}% (CV {:.2}, skewness {:.2})",
                    100.0 * s.porosity,
                    s.cv.0,
                    s.skew.0
                ),
                x: Axis::linear("(τ − <τ>) / σ(τ)"),
                y: Axis::linear("probability density"),
                series: vec![
                    Series {
                        label: "simulation".into(),
                        points: bars,
                        style: Style::Bars { width: BIN },
                        colour: Some(0),
                    },
                    Series::line("Gaussian", gauss, 1),
                    Series::line("exponential", expo, 2),
                ],
            }
        })
        .collect();
    Figure {
        name: stem.into(),
        caption: format!(
            "{title}: histograms of the normalised lifetime with the Gaussian \
             and the exponential of the same mean and width. {ensemble}"
        ),
        panels,
        columns: 2,
    }
}
