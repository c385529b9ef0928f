//! The plastic limit: no sample's brittle strength exceeds its plastic-limit load
//! `F_plastic` (the maximum flow between the bars with every spring carrying at most its
//! threshold), and the brittleness ratio `F_c/F_plastic` against porosity.

use super::context::{Check, Checked, Context, result};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::plastic::plastic_bound;
use thermofrac_analysis::stats::Summary;

/// Master seed (porosity `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 9_001;
/// Porosities: 0, 0.05, …, 0.35 (Fig. 1's).
const POROSITIES: [f64; 8] = [0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35];
/// Relative slack for `F_c ≤ F_plastic`: the LP is solved to 1e-10 relative gap.
const SLACK: f64 = 1e-8;

/// The plastic limit of the brittle strength.
pub struct Plastic;

impl Check for Plastic {
    fn ids(&self) -> &'static [&'static str] {
        &["plastic-bound"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        plastic_check(context.profile, context.runner)
    }
}

/// Runs the plastic-bound check.
fn plastic_check(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
    let runs = profile.plastic_runs;
    let samples = strengths_and_bounds(profile, runner)?;
    let mut measurements = Vec::new();
    let mut violations = 0;
    let mut ratio_points = Vec::new();
    let mut means = (Vec::new(), Vec::new());
    for (k, &phi) in POROSITIES.iter().enumerate() {
        let s = &samples[k * runs..(k + 1) * runs];
        violations += s.iter().filter(|(f, b)| *f > b * (1.0 + SLACK)).count();
        let ratios: Vec<f64> = s
            .iter()
            .filter(|(_, b)| *b > 0.0)
            .map(|(f, b)| f / b)
            .collect();
        let ratio = Summary::of(&ratios);
        let bound = Summary::of(&s.iter().map(|x| x.1).collect::<Vec<_>>());
        let strength = Summary::of(&s.iter().map(|x| x.0).collect::<Vec<_>>());
        measurements.push(Measurement::new(
            format!("F_c/F_plastic at Φ = {phi:.2}"),
            None,
            ratio.mean,
            ratio.stderr,
        ));
        if ratio.n > 0 {
            ratio_points.push((phi, ratio.mean, ratio.stderr));
        }
        means.0.push((phi, strength.mean, strength.stderr));
        means.1.push((phi, bound.mean, bound.stderr));
    }
    let intact = samples[..runs]
        .iter()
        .map(|x| (x.1 - 1.0).abs())
        .fold(0.0, f64::max);
    measurements.push(Measurement::exact(
        "largest deviation of F_plastic from 1 at Φ = 0",
        Some("0"),
        intact,
    ));
    measurements.push(Measurement::exact(
        "samples with F_c > F_plastic",
        Some("0"),
        violations as f64,
    ));
    let holds = violations == 0 && intact < 1e-7;
    let figure = figure(&ratio_points, &means);
    let finding = finding(violations, samples.len(), intact, &ratio_points);
    Ok((
        vec![result(
            "plastic-bound",
            "The brittle strength cannot exceed the plastic limit: F_c ≤ F_plastic, the \
             maximum flow (minimum cut) between the bars with every spring at most at its \
             threshold, for every sample; F_plastic = 1 for the intact network.",
            &format!(
                "Porosity pattern redrawn per run; {runs} runs of {side}×{side} (periodic) per \
                 porosity; F_plastic from the max-flow linear program (clarabel), F_c from the \
                 quasi-static run on the same network.",
                side = profile.lifetime_side
            ),
            "every sample F_c ≤ F_plastic (1 + 1e-8); |F_plastic − 1| < 1e-7 at Φ = 0",
            measurements,
            Verdict::from(holds, Verdict::Fail),
            finding,
            &["plastic_bound"],
        )],
        vec![figure],
    ))
}

/// `(F_c, F_plastic)` of `profile.plastic_runs` samples per porosity, porosity by
/// porosity.
fn strengths_and_bounds(
    profile: &Profile,
    runner: &Runner,
) -> Result<Vec<(f64, f64)>, ValidationError> {
    let lattice = sampling::square(profile.lifetime_side)?;
    let ensembles = sampling::ensembles(&lattice, POROSITIES, SEED)?;
    let runs = profile.plastic_runs;
    let jobs: Vec<(usize, u64)> = (0..POROSITIES.len())
        .flat_map(|k| (0..runs as u64).map(move |i| (k, i)))
        .collect();
    runner.run("plastic bound", &jobs, |&(k, i), backends| {
        let network = ensembles[k]
            .network(ensembles[k].sample_seed(i))
            .map_err(|e| ValidationError::Setup(e.to_string()))?;
        let bound =
            plastic_bound(&network).map_err(|e| ValidationError::Unexpected(e.to_string()))?;
        let strength = sampling::strength(backends, &ensembles[k], i)?.critical_force;
        Ok((strength, bound))
    })
}

/// The finding: `violations` of `total` samples above their plastic limit, the intact
/// network's deviation `intact` from 1, and the range of the porous brittleness ratios
/// (`ratio_points`, `(Φ, mean, stderr)`).
fn finding(
    violations: usize,
    total: usize,
    intact: f64,
    ratio_points: &[(f64, f64, f64)],
) -> String {
    let porous: Vec<&(f64, f64, f64)> = ratio_points.iter().filter(|p| p.0 > 0.0).collect();
    let (lo, hi) = porous
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    format!(
        "{violations} of {total} samples exceed their plastic limit; F_plastic = 1 at Φ = 0 to \
         {intact:.1e}. The brittleness ratio F_c/F_plastic is {:.3} at Φ = 0 and between \
         {lo:.3} and {hi:.3} for Φ = 5–35%: a porous network breaks at well under its \
         plastic limit (stress concentrates at the holes).",
        ratio_points.first().map_or(f64::NAN, |p| p.1),
    )
}

/// Mean `F_c` and `F_plastic` against porosity (`means`), and the brittleness ratio
/// (`ratio_points`), each `(Φ, mean, stderr)`.
#[allow(clippy::type_complexity)]
fn figure(
    ratio_points: &[(f64, f64, f64)],
    means: &(Vec<(f64, f64, f64)>, Vec<(f64, f64, f64)>),
) -> Figure {
    let points = |v: &[(f64, f64, f64)]| {
        (
            v.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>(),
            Some(v.iter().map(|p| p.2).collect::<Vec<_>>()),
        )
    };
    let (r, re) = points(ratio_points);
    let (fc, fce) = points(&means.0);
    let (fp, fpe) = points(&means.1);
    Figure {
        name: "plastic_bound".into(),
        caption: "Plastic limit: mean F_c and F_plastic (max flow between the bars) against \
                  porosity, and the brittleness ratio F_c/F_plastic."
            .into(),
        panels: vec![
            Panel {
                title: "strength and plastic limit".into(),
                x: Axis::linear("porosity Φ"),
                y: Axis::linear("force per column"),
                series: vec![
                    Series::points("F_plastic", fp, fpe, 1),
                    Series::points("F_c", fc, fce, 0),
                ],
            },
            Panel {
                title: "brittleness ratio".into(),
                x: Axis::linear("porosity Φ"),
                y: Axis::linear("F_c / F_plastic"),
                series: vec![Series::points("F_c/F_plastic", r, re, 2)],
            },
        ],
        columns: 2,
    }
}
