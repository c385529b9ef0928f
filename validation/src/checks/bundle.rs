//! The equal-load-sharing fibre bundle's exact anchors (MODEL.md, "Equal-load-sharing
//! fibre bundle"): lifetimes against the Markov chain of the intact count, and
//! Daniels' strength of uniform thresholds with its finite-size approach.

use super::{Checked, result};
use crate::ValidationError;
use crate::check::{Measurement, Verdict};
use crate::profile::Profile;
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::stats::Summary;
use thermofrac_model::exact::{bundle_lifetime_moments, daniels_strength};
use thermofrac_model::{
    BreakingCriterion, Dynamics, Ensemble, Fate, Lattice, PorosityEnsemble, ThermalLoad,
    ThresholdLaw, critical_force, run_lifetime,
};
use thermofrac_solvers::BackendKind;

/// Master seed of the bundle checks.
const SEED: u64 = 31_337;
/// `(N, F0, k_BT)` of the chain anchor.
const CHAIN_CASES: [(usize, f64, f64); 3] = [(5, 0.5, 0.05), (20, 0.4, 0.08), (100, 0.5, 0.03)];
/// Threshold spreads `D` of Daniels' anchor: above and below 1/3.
const DANIELS_SPREADS: [f64; 3] = [0.2, 0.5, 0.8];
/// Strength samples per size in Daniels' anchor.
const DANIELS_SAMPLES: u64 = 5;

/// Runs both anchors.
pub fn run(profile: &Profile) -> Result<Checked, ValidationError> {
    let exact = chain(profile)?;
    let (daniels, figure) = daniels(profile)?;
    Ok((vec![exact, daniels], vec![figure]))
}

fn bundle_ensemble(fibres: usize, law: ThresholdLaw) -> Result<Ensemble, ValidationError> {
    let lattice = Lattice::bundle(fibres).map_err(|e| ValidationError::Setup(e.to_string()))?;
    Ensemble::homogeneous(Arc::new(lattice), 0.0, SEED, PorosityEnsemble::Redrawn)
        .and_then(|e| e.with_threshold_law(law))
        .map_err(|e| ValidationError::Setup(e.to_string()))
}

fn equilibrium(
    ensemble: &Ensemble,
    seed: u64,
) -> Result<thermofrac_model::Equilibrium, ValidationError> {
    let backend = BackendKind::Cholesky.create(ensemble.system())?;
    Ok(ensemble.equilibrium(seed, backend)?)
}

fn chain(profile: &Profile) -> Result<crate::CheckResult, ValidationError> {
    let m = profile.bundle_runs;
    let mut measurements = Vec::new();
    let mut holds = true;
    let mut worst = 0.0f64;
    for (fibres, force, kt) in CHAIN_CASES {
        let (mean, var) = bundle_lifetime_moments(fibres, force, kt, BreakingCriterion::TwoSided);
        let ensemble = bundle_ensemble(fibres, ThresholdLaw::Homogeneous)?;
        let load = ThermalLoad {
            force,
            kt,
            max_steps: None,
            criterion: BreakingCriterion::TwoSided,
        };
        for dynamics in [Dynamics::Event, Dynamics::Stepped] {
            let mut taus = Vec::with_capacity(m);
            for i in 0..m as u64 {
                let seed = ensemble.sample_seed(i);
                let mut eq = equilibrium(&ensemble, seed)?;
                match run_lifetime(&mut eq, load, dynamics, &mut ensemble.noise(seed))?.fate {
                    Fate::Ruptured { lifetime, .. } => taus.push(lifetime),
                    other => {
                        return Err(ValidationError::Unexpected(format!(
                            "a bundle lifetime ended {other:?}"
                        )));
                    }
                }
            }
            let s = Summary::of(&taus);
            let se = (var / m as f64).sqrt();
            let z = (s.mean - mean) / se;
            worst = worst.max(z.abs());
            holds &= z.abs() < 5.0;
            measurements.push(Measurement::new(
                format!("⟨τ⟩, N = {fibres}, F0 = {force}, k_BT = {kt}, {dynamics}"),
                Some(&format!("{mean:.4} (exact)")),
                s.mean,
                s.stderr,
            ));
        }
        measurements.push(Measurement::exact(
            format!("Var τ exact, N = {fibres}, F0 = {force}, k_BT = {kt}"),
            None,
            var,
        ));
    }
    Ok(result(
        "bundle-exact",
        "An equal-load-sharing bundle of homogeneous fibres has the lifetime of the Markov \
         chain of its intact count (MODEL.md, anchor (a)), under both dynamics.",
        &format!(
            "Intact bundles, N ∈ {{5, 20, 100}}, {m} lifetimes per case and dynamics (the \
             bundle's own path: binomial steps, or geometric waits and conditioned \
             binomials)."
        ),
        "Every sample mean within 5 standard errors (√(Var τ / M), Var from the chain) of \
         the chain's exact ⟨τ⟩.",
        measurements,
        Verdict::from(holds, Verdict::Fail),
        format!(
            "The largest deviation is {worst:.2} standard errors: both dynamics draw the \
             chain's lifetimes."
        ),
        &[],
    ))
}

fn daniels(profile: &Profile) -> Result<(crate::CheckResult, Figure), ValidationError> {
    let mut measurements = Vec::new();
    let mut series = Vec::new();
    let mut holds = true;
    let largest = *profile.daniels_fibres.last().expect("sizes are given");
    for (colour, d) in DANIELS_SPREADS.into_iter().enumerate() {
        let limit = daniels_strength(d);
        let mut points = Vec::new();
        for &fibres in &profile.daniels_fibres {
            let ensemble = bundle_ensemble(fibres, ThresholdLaw::Uniform(d))?;
            let strengths = (0..DANIELS_SAMPLES)
                .map(|i| {
                    let mut eq = equilibrium(&ensemble, ensemble.sample_seed(i))?;
                    Ok(critical_force(&mut eq)?.critical_force)
                })
                .collect::<Result<Vec<f64>, ValidationError>>()?;
            let s = Summary::of(&strengths);
            points.push((fibres as f64, (s.mean - limit).abs() / limit));
            measurements.push(Measurement::new(
                format!("⟨F_c⟩, uniform:{d}, N = {fibres}"),
                Some(&format!("{limit:.4} (N → ∞)")),
                s.mean,
                s.stderr,
            ));
            if fibres == largest {
                holds &= (s.mean - limit).abs() < 0.01 * limit;
            }
        }
        series.push(Series::points(&format!("D = {d}"), points, None, colour));
    }
    let figure = Figure::single(
        "bundle_daniels",
        "Fibre bundle with thresholds uniform on [1 − D, 1 + D]: relative distance of the mean \
         F_c from Daniels' limit against N.",
        Panel {
            title: "Daniels' limit (1 + D)²/(8D), D ≥ 1/3; 1 − D below".into(),
            x: Axis::log("fibres N"),
            y: Axis::log("|⟨F_c⟩ − F_∞| / F_∞"),
            series,
        },
    );
    let check = result(
        "bundle-daniels",
        "With thresholds uniform on [1 − D, 1 + D] the bundle's strength per fibre tends to \
         (1 + D)²/(8D) for D ≥ 1/3 and is 1 − D below (Daniels; MODEL.md anchor (b)).",
        &format!(
            "{DANIELS_SAMPLES} intact bundles per size and spread, N up to {largest}; F_c by \
             the bundle's sorted search."
        ),
        "At the largest N the mean F_c within 1% of the limit (the finite-size shift is of \
         order N^(−2/3), the sample spread of order N^(−1/2)).",
        measurements,
        Verdict::from(holds, Verdict::Fail),
        "The distance from the limit shrinks with N for D above 1/3, where the maximum of \
         f (1 − P(f)) is interior; below 1/3 the first break ruptures the bundle and F_c is \
         the weakest threshold, 1 − D up to 2D/N."
            .into(),
        &["bundle_daniels"],
    );
    Ok((check, figure))
}
