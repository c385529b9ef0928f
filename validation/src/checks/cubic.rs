//! The 3D cubic lattice's exact anchors (docs/src/model.md, "3D cubic lattice"), as one check
//! `cubic-anchors`: the intact network on every backend, one missing spring against the
//! infinite lattice's 3/2, the backends agreeing on porous 3D networks, the
//! effective-medium slope `dE/dΦ → −3/2` with `E(Φ)` up to Φ = 0.5, and the approach to
//! the bond-percolation threshold `Φ_c ≈ 0.7512`.

use super::anchors::{exact_backend, intact_deviations};
use super::context::{Check, Checked, Context, result};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::stats::Summary;
use thermofrac_model::exact::{GAP_RATIO_CUBIC, single_missing_spring};
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Ensemble, Equilibrium, PorosityEnsemble};
use thermofrac_solvers::BackendKind;

/// Master seed (porosity `k` of the elastic curve: `sample_seed(SEED, k)`).
const SEED: u64 = 13_001;
/// Bond percolation on the simple cubic lattice: `p_c ≈ 0.2488`, so `Φ_c = 1 − p_c`.
const PERCOLATION: f64 = 0.7512;
/// Porosities of `E(Φ)`.
const POROSITIES: [f64; 7] = [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5];
/// Porosities of the percolation curve, around `Φ_c`.
const NEAR_THRESHOLD: [f64; 7] = [0.65, 0.7, 0.73, 0.7512, 0.77, 0.8, 0.85];
/// Networks per porosity and size on the percolation curve (connectivity only).
const PERCOLATION_SAMPLES: u64 = 200;
/// Allowance for the second-order term of `E(Φ)` in the slope at Φ = 0.05.
const SECOND_ORDER: f64 = 0.05;

/// The anchors of the cubic lattice.
pub struct Cubic;

impl Check for Cubic {
    fn ids(&self) -> &'static [&'static str] {
        &["cubic-anchors"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        cubic(context.profile, context.runner)
    }
}

/// Runs the anchors.
fn cubic(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
    let mut measurements = Vec::new();
    let mut findings = Vec::new();
    let intact = intact(profile, &mut measurements)?;
    let defect = defect(profile, &mut measurements, &mut findings)?;
    // The backends on one porous network.
    let agreement = backends_agree()?;
    measurements.push(Measurement::exact(
        "largest force difference between backends, porous 8³ (relative)",
        Some("≤ 1e-9"),
        agreement,
    ));
    let runs = profile.cubic_runs;
    let (modulus, emt) = modulus(profile, runner, &mut measurements, &mut findings)?;
    // Percolation: the fraction broken at start around Φ_c at two sizes.
    let sizes = [profile.cubic_side / 2, profile.cubic_side];
    let curves = percolation_curves(&sizes)?;
    let percolation = percolation(&curves, &sizes, &mut measurements, &mut findings);
    let holds = intact && defect && agreement <= 1e-9 && emt && percolation;
    let figure = figure(&modulus, &curves, &sizes, profile.cubic_side, runs);
    let check = result(
        "cubic-anchors",
        "The 3D cubic lattice (the paper's stated future work) has its exact anchors: intact \
         E0 = F_c = 1, a missing spring's gap jump → 3/2 of the far field, E ≈ 1 − 3Φ/2 at \
         small Φ, and bond percolation at Φ_c ≈ 0.7512.",
        &format!(
            "Periodic L³ lattices: intact at L = 6 and {side} on every backend; one missing \
             spring at L ∈ {:?}; {runs} redrawn patterns per porosity at L = {side} for E(Φ); \
             {PERCOLATION_SAMPLES} patterns per porosity at L = {} and {side} near Φ_c.",
            profile.cubic_defect_sides,
            sizes[0],
            side = profile.cubic_side
        ),
        &format!(
            "Intact |E − 1|, |F_c − 1| ≤ 1e-12; the gap error falling with L and below 1e-3 at \
             the largest; the backends within 1e-9 of each other's forces on a porous network; \
             −dE/dΦ at Φ = 0.05 within 3 standard errors + {SECOND_ORDER} of 3/2; at Φ_c \
             between 20% and 80% of networks broken at start at both sizes, at most 10% at \
             Φ = 0.65 and at least 90% at 0.85 at the larger."
        ),
        measurements,
        Verdict::from(holds, Verdict::Fail),
        format!("{}.", findings.join("; ")),
        &["cubic_anchors"],
    );
    Ok((vec![check], vec![figure]))
}
/// The intact network on every backend: `E` and `F_c` exactly 1 (pushed onto
/// `measurements`).
fn intact(profile: &Profile, measurements: &mut Vec<Measurement>) -> Result<bool, ValidationError> {
    // The intact network, every backend.
    let lattices = [sampling::cube(6)?, sampling::cube(profile.cubic_side)?];
    let (worst_e, worst_f, _) = intact_deviations(&lattices)?;
    measurements.push(Measurement::exact(
        "max |E − 1|, intact",
        Some("0"),
        worst_e,
    ));
    measurements.push(Measurement::exact(
        "max |F_c − 1|, intact",
        Some("0"),
        worst_f,
    ));
    Ok(worst_e <= 1e-12 && worst_f <= 1e-12)
}

/// One missing spring: the gap's jump tends to 3/2 of the far field as `L` grows.
fn defect(
    profile: &Profile,
    measurements: &mut Vec<Measurement>,
    findings: &mut Vec<String>,
) -> Result<bool, ValidationError> {
    // One missing spring.
    let mut gap_errors = Vec::new();
    for &side in &profile.cubic_defect_sides {
        let r = single_missing_spring(sampling::cube(side)?, |p| BackendKind::Cholesky.create(p))?;
        let error = (r.gap_ratio - GAP_RATIO_CUBIC).abs();
        measurements.push(Measurement::exact(
            format!("|gap/far − 3/2| at L = {side}"),
            Some("→ 0"),
            error,
        ));
        gap_errors.push(error);
    }
    let last = gap_errors.len() - 1;
    findings.push(format!(
        "the gap's jump is 3/2 of the far field to {:.1e} at L = {}",
        gap_errors[last], profile.cubic_defect_sides[last]
    ));
    Ok(gap_errors.windows(2).all(|w| w[1] < w[0]) && gap_errors[last] < 1e-3)
}

/// `E(Φ)` and its slope at small Φ, against `1 − 3Φ/2`; the moduli and whether the
/// slope holds.
fn modulus(
    profile: &Profile,
    runner: &Runner,
    measurements: &mut Vec<Measurement>,
    findings: &mut Vec<String>,
) -> Result<(Vec<Summary>, bool), ValidationError> {
    // E(Φ) and the slope at small Φ.
    let lattice = sampling::cube(profile.cubic_side)?;
    let ensembles = sampling::ensembles(&lattice, POROSITIES, SEED)?;
    let runs = profile.cubic_runs;
    let jobs: Vec<(usize, u64)> = (0..POROSITIES.len())
        .flat_map(|k| (0..runs as u64).map(move |i| (k, i)))
        .collect();
    let moduli = runner.run("cubic-anchors: E(Φ)", &jobs, |&(k, i), backends| {
        sampling::modulus(backends, &ensembles[k], i)
    })?;
    let modulus: Vec<Summary> = (0..POROSITIES.len())
        .map(|k| Summary::of(&moduli[k * runs..(k + 1) * runs]))
        .collect();
    for (&phi, e) in POROSITIES.iter().zip(&modulus) {
        measurements.push(Measurement::new(
            format!("E at Φ = {phi}"),
            Some(&format!("{:.3} (first order)", 1.0 - 1.5 * phi)),
            e.mean,
            e.stderr,
        ));
    }
    let (slope, slope_error) = ((1.0 - modulus[1].mean) / 0.05, modulus[1].stderr / 0.05);
    let emt = (slope - 1.5).abs() <= 3.0 * slope_error + SECOND_ORDER;
    measurements.push(Measurement::new(
        "−dE/dΦ from Φ = 0.05",
        Some("3/2"),
        slope,
        slope_error,
    ));
    findings.push(format!(
        "−dE/dΦ = {slope:.3} ± {slope_error:.3} at Φ = 0.05 (3/2 to first order; 2 in 2D), \
         E(0.5) = {:.3}",
        modulus[POROSITIES.len() - 1].mean
    ));
    Ok((modulus, emt))
}

/// The fraction of networks broken at start around `Φ_c`, at each of `sizes`.
fn percolation_curves(sizes: &[usize]) -> Result<Vec<Vec<(f64, f64)>>, ValidationError> {
    let mut curves = Vec::new();
    for (s, &side) in sizes.iter().enumerate() {
        let lattice = sampling::cube(side)?;
        let mut curve = Vec::new();
        for (k, &phi) in NEAR_THRESHOLD.iter().enumerate() {
            let seed = sample_seed(SEED, 1000 + 100 * s as u64 + k as u64);
            let ensemble =
                Ensemble::homogeneous(Arc::clone(&lattice), phi, seed, PorosityEnsemble::Redrawn)
                    .map_err(|e| ValidationError::Setup(e.to_string()))?;
            let broken = (0..PERCOLATION_SAMPLES)
                .map(|i| ensemble.network(ensemble.sample_seed(i)))
                .filter(|n| n.as_ref().is_ok_and(|n| !n.is_spanning()))
                .count();
            curve.push((phi, broken as f64 / PERCOLATION_SAMPLES as f64));
        }
        curves.push(curve);
    }
    Ok(curves)
}

/// Whether the percolation curves cross near 1/2 at `Φ_c` and sharpen with size.
fn percolation(
    curves: &[Vec<(f64, f64)>],
    sizes: &[usize],
    measurements: &mut Vec<Measurement>,
    findings: &mut Vec<String>,
) -> bool {
    let at = |curve: &[(f64, f64)], phi: f64| {
        curve
            .iter()
            .find(|p| (p.0 - phi).abs() < 1e-9)
            .map_or(f64::NAN, |p| p.1)
    };
    let mut percolation = true;
    for (curve, &side) in curves.iter().zip(sizes) {
        let near = at(curve, PERCOLATION);
        measurements.push(Measurement::exact(
            format!("fraction broken at start at Φ = Φ_c, L = {side}"),
            Some("between 0 and 1, near 1/2"),
            near,
        ));
        percolation &= (0.2..=0.8).contains(&near);
    }
    let large = &curves[1];
    percolation &= at(large, 0.65) <= 0.1 && at(large, 0.85) >= 0.9;
    let small = &curves[0];
    let sharper = at(large, 0.7) <= at(small, 0.7) && at(large, 0.8) >= at(small, 0.8);
    findings.push(format!(
        "at Φ_c = {PERCOLATION} a fraction {:.2} (L = {}) and {:.2} (L = {}) of networks is \
         broken at start; from Φ = 0.7 to 0.8 it rises {:.2} → {:.2} and {:.2} → {:.2}{}",
        at(small, PERCOLATION),
        sizes[0],
        at(large, PERCOLATION),
        sizes[1],
        at(small, 0.7),
        at(small, 0.8),
        at(large, 0.7),
        at(large, 0.8),
        if sharper {
            ", sharper at the larger size"
        } else {
            ""
        }
    ));
    percolation
}

/// The largest force difference, relative to the largest force, between every
/// backend's solution of one porous 8³ network.
fn backends_agree() -> Result<f64, ValidationError> {
    let ensemble = sampling::ensemble(&sampling::cube(8)?, 0.2, SEED, PorosityEnsemble::Fixed)?;
    let forces = BackendKind::CONCRETE
        .iter()
        .map(|&kind| {
            let eq: Equilibrium =
                ensemble.equilibrium(SEED, exact_backend(kind, ensemble.system())?)?;
            Ok(eq.unit_forces().to_vec())
        })
        .collect::<Result<Vec<_>, ValidationError>>()?;
    let scale = forces[0].iter().fold(0.0f64, |m, f| m.max(f.abs()));
    Ok(forces[1..]
        .iter()
        .flat_map(|other| other.iter().zip(&forces[0]).map(|(a, b)| (a - b).abs()))
        .fold(0.0f64, f64::max)
        / scale)
}

fn figure(
    modulus: &[Summary],
    curves: &[Vec<(f64, f64)>],
    sizes: &[usize; 2],
    side: usize,
    runs: usize,
) -> Figure {
    let elastic = vec![
        Series::points(
            &format!("cubic {side}³"),
            POROSITIES
                .iter()
                .zip(modulus)
                .map(|(&p, e)| (p, e.mean))
                .collect(),
            Some(modulus.iter().map(|e| e.stderr).collect()),
            0,
        ),
        Series::line("1 − 3Φ/2 (first order)", vec![(0.0, 1.0), (0.5, 0.25)], 6),
        Series::line("1 − 2Φ (2D)", vec![(0.0, 1.0), (0.5, 0.0)], 2),
    ];
    let mut percolation: Vec<Series> = curves
        .iter()
        .zip(sizes)
        .enumerate()
        .map(|(c, (curve, &l))| Series::points(&format!("L = {l}"), curve.clone(), None, c))
        .collect();
    percolation.push(Series::line(
        "Φ_c = 0.7512",
        vec![(PERCOLATION, 0.0), (PERCOLATION, 1.0)],
        6,
    ));
    Figure {
        name: "cubic_anchors".into(),
        caption: format!(
            "The 3D cubic lattice: Young modulus against porosity ({runs} redrawn patterns \
             per point, periodic {side}³) with the first-order effective medium 1 − 3Φ/2; and \
             the fraction of networks broken at start near the bond-percolation threshold."
        ),
        panels: vec![
            Panel {
                title: "E(Φ), 3D".into(),
                x: Axis::linear("porosity Φ"),
                y: Axis::linear("E"),
                series: elastic,
            },
            Panel {
                title: "percolation".into(),
                x: Axis::linear("porosity Φ"),
                y: Axis::linear("fraction broken at start"),
                series: percolation,
            },
        ],
        columns: 2,
    }
}
