//! The equal-load-sharing fibre bundle's exact anchors (docs/src/model.md, "Equal-load-sharing
//! fibre bundle"): lifetimes against the Markov chain of the intact count, Daniels'
//! strength of uniform thresholds with its finite-size approach, and the mean-field
//! burst sizes `Δ^{−5/2}` (Hemmer–Hansen), beside the lattice's.

use super::context::{Check, Checked, Context, result};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lsq::weighted_least_squares;
use thermofrac_analysis::stats::{Summary, chi_square_p_value};
use thermofrac_model::exact::{
    bundle_burst_distribution, bundle_lifetime_moments, daniels_strength,
};
use thermofrac_model::{
    BreakingCriterion, Dynamics, Ensemble, Fate, Lattice, PorosityEnsemble, ThermalLoad,
    ThresholdLaw, critical_force, critical_force_with_bursts, run_lifetime,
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

/// Threshold spread of the burst check: uniform on [0.1, 1.9].
const BURST_SPREAD: f64 = 0.9;
/// Smallest burst size of the exponent fits (the verdict compares with the exact
/// distribution at every size).
const FIT_FROM: f64 = 8.0;
/// Bundles and lattices of the burst check.
const BURST_SAMPLES: u64 = 8;

/// The fibre-bundle anchors.
pub struct Bundle;

impl Check for Bundle {
    fn ids(&self) -> &'static [&'static str] {
        &["bundle-exact", "bundle-daniels", "bursts-mean-field"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        bundle(context.profile)
    }
}

/// Runs the three anchors.
fn bundle(profile: &Profile) -> Result<Checked, ValidationError> {
    let exact = chain(profile)?;
    let (daniels, daniels_figure) = daniels(profile)?;
    let (bursts, bursts_figure) = bursts(profile)?;
    Ok((
        vec![exact, daniels, bursts],
        vec![daniels_figure, bursts_figure],
    ))
}

/// Burst sizes (before the rupture burst) of `samples` samples of an ensemble.
fn burst_sizes(ensemble: &Ensemble, samples: u64) -> Result<Vec<usize>, ValidationError> {
    let mut sizes = Vec::new();
    for i in 0..samples {
        let mut eq = equilibrium(ensemble, ensemble.sample_seed(i))?;
        let (_, bursts) = critical_force_with_bursts(&mut eq)?;
        if let Some((_, before)) = bursts.split_last() {
            sizes.extend(before.iter().map(|b| b.size));
        }
    }
    Ok(sizes)
}

/// A log bin `[lo, hi)` of burst sizes and how many bursts fell in it.
struct Bin {
    lo: usize,
    hi: usize,
    count: u64,
}

impl Bin {
    /// Geometric centre of the integer sizes `lo … hi − 1`.
    fn centre(&self) -> f64 {
        (self.lo as f64 * (self.hi - 1) as f64).sqrt()
    }
}

/// Bursts on log bins `[2^k, 2^{k+1})`, those with at least 10 bursts.
fn log_bins(sizes: &[usize]) -> Vec<Bin> {
    let mut counts = vec![0u64; 64];
    for &s in sizes {
        counts[s.ilog2() as usize] += 1;
    }
    counts
        .iter()
        .enumerate()
        .filter(|&(_, &c)| c >= 10)
        .map(|(k, &count)| Bin {
            lo: 1 << k,
            hi: 1 << (k + 1),
            count,
        })
        .collect()
}

/// Per bin from size `from` on: `(centre, density, relative error)`, the density being
/// `share / width` for the bin's share of all bursts.
fn densities(bins: &[Bin], share: impl Fn(&Bin) -> f64, from: f64) -> Vec<(f64, f64, f64)> {
    bins.iter()
        .filter(|b| b.centre() >= from)
        .map(|b| {
            let width = (b.hi - b.lo) as f64;
            (b.centre(), share(b) / width, 1.0 / (b.count as f64).sqrt())
        })
        .collect()
}

/// The exponent of `D(Δ) ∝ Δ^{−a}` fitted to `(centre, density, relative error)`.
fn burst_exponent(points: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    let design: Vec<Vec<f64>> = points.iter().map(|b| vec![1.0, b.0.ln()]).collect();
    let y: Vec<f64> = points.iter().map(|b| b.1.ln()).collect();
    let sigma: Vec<f64> = points.iter().map(|b| b.2).collect();
    let fit = weighted_least_squares(&design, &y, &sigma)?;
    (fit.dof > 0).then(|| (-fit.params[1], fit.error(1)))
}

/// Pearson's χ² of the bins' counts against `total` bursts distributed as `expected`
/// (each bin's share).
fn pearson_chi2(bins: &[Bin], total: f64, expected: impl Fn(&Bin) -> f64) -> f64 {
    bins.iter()
        .map(|b| {
            let e = total * expected(b);
            (b.count as f64 - e).powi(2) / e
        })
        .sum()
}

/// The burst exponents in words: the bundle's `fitted` against the exact distribution's
/// (`exact_fit`), then the `side × side` lattice's (`lattice_exponent`).
fn exponent_words(
    fitted: Option<(f64, f64)>,
    exact_fit: Option<(f64, f64)>,
    lattice_exponent: Option<(f64, f64)>,
    side: usize,
) -> String {
    let exponents = match (fitted, exact_fit) {
        (Some((a, sa)), Some((e, _))) => format!(
            "fitted from Δ = {FIT_FROM} on they fall as Δ^−({a:.3} ± {sa:.3}), the exact \
             distribution as Δ^−{e:.3} on the same bins (it reaches 5/2 only at Δ ~ 10³)"
        ),
        _ => "too few bins to fit an exponent".into(),
    };
    let lattice_words = lattice_exponent.map_or_else(
        || "too few lattice bursts to fit theirs".to_string(),
        |(b, sb)| format!("the {side} × {side} lattice's fall as Δ^−({b:.2} ± {sb:.2})"),
    );
    format!("{exponents}; {lattice_words}")
}

/// The `bursts-mean-field` check: the bundle's burst sizes against Hemmer–Hansen's
/// distribution, with the lattice's beside them.
fn bursts(profile: &Profile) -> Result<(crate::check::CheckResult, Figure), ValidationError> {
    let fibres = *profile.daniels_fibres.last().expect("sizes are given");
    let bundle = bundle_ensemble(fibres, ThresholdLaw::Uniform(BURST_SPREAD))?;
    let bundle_sizes = burst_sizes(&bundle, BURST_SAMPLES)?;
    let total = bundle_sizes.len() as f64;
    // Bursts near F_c are cut off at sizes of order N^{2/3}: compare below √N.
    let cutoff = (fibres as f64).sqrt() as usize;
    let bins: Vec<Bin> = log_bins(&bundle_sizes)
        .into_iter()
        .filter(|b| b.hi <= cutoff)
        .collect();
    let largest = bins.last().map_or(1, |b| b.hi);
    let exact = bundle_burst_distribution(BURST_SPREAD, largest);
    let expected = |b: &Bin| exact[b.lo - 1..b.hi - 1].iter().sum::<f64>();
    let chi2 = pearson_chi2(&bins, total, expected);
    let p = chi_square_p_value(chi2, bins.len());
    let holds = p > 1e-3;
    let measured = densities(&bins, |b| b.count as f64 / total, FIT_FROM);
    let predicted = densities(&bins, expected, FIT_FROM);
    let fitted = burst_exponent(&measured);
    let exact_fit = burst_exponent(&predicted);
    // The lattice with the same disorder, measured and shown.
    let side = profile.lifetime_side;
    let (square_points, square_total, lattice_exponent) = lattice_bursts(side)?;
    let all = densities(&bins, |b| b.count as f64 / total, 1.0);
    let exact_points = densities(&bins, expected, 1.0);
    let figure = bursts_figure(&all, &exact_points, &square_points, fibres, side);
    let mut measurements = vec![
        Measurement::exact(
            format!(
                "χ² against the exact distribution, {} bins (Δ < √N)",
                bins.len()
            ),
            None,
            chi2,
        ),
        Measurement::exact("p-value", None, p),
        Measurement::exact("bundle bursts", None, total),
    ];
    if let (Some((a, sa)), Some((e, _))) = (fitted, exact_fit) {
        measurements.push(Measurement::new(
            format!("bundle exponent, D ∝ Δ^−a fitted from Δ = {FIT_FROM} to √N"),
            Some(&format!("{e:.3} (exact, same bins); 5/2 as Δ → ∞")),
            a,
            sa,
        ));
    }
    measurements.push(Measurement::exact("lattice bursts", None, square_total));
    if let Some((b, sb)) = lattice_exponent {
        measurements.push(Measurement::new("lattice exponent a", None, b, sb));
    }
    let exponents = exponent_words(fitted, exact_fit, lattice_exponent, side);
    let check = result(
        "bursts-mean-field",
        "The bundle's quasi-static burst sizes follow Hemmer–Hansen's distribution, \
         D(Δ) ∝ Δ^(−5/2) for large bursts (docs/src/model.md anchor (c)).",
        &format!(
            "{BURST_SAMPLES} intact bundles of N = {fibres} with uniform:{BURST_SPREAD} \
             thresholds (every burst but the rupturing one); beside them {BURST_SAMPLES} \
             {side} × {side} lattices with the same thresholds."
        ),
        "The log-binned counts below √N (bursts near F_c are cut off at sizes of order \
         N^(2/3)) against the exact distribution's: Pearson χ² with p > 0.001.",
        measurements,
        Verdict::from(holds, Verdict::Fail),
        format!(
            "χ² = {chi2:.1} on {} bins (p = {p:.3}); {exponents}.",
            bins.len()
        ),
        &["bursts"],
    );
    Ok((check, figure))
}
/// Burst sizes on `BURST_SAMPLES` `side × side` lattices with the bundle's thresholds:
/// their densities, how many, and the exponent fitted from Δ = 2.
#[allow(clippy::type_complexity)]
fn lattice_bursts(
    side: usize,
) -> Result<(Vec<(f64, f64, f64)>, f64, Option<(f64, f64)>), ValidationError> {
    let lattice = crate::sampling::square(side)?;
    let square = Ensemble::homogeneous(lattice, 0.0, SEED, PorosityEnsemble::Redrawn)
        .and_then(|e| e.with_threshold_law(ThresholdLaw::Uniform(BURST_SPREAD)))
        .map_err(|e| ValidationError::Setup(e.to_string()))?;
    let square_sizes = burst_sizes(&square, BURST_SAMPLES)?;
    let square_bins = log_bins(&square_sizes);
    let square_total = square_sizes.len() as f64;
    let square_points = densities(&square_bins, |b| b.count as f64 / square_total, 1.0);
    let lattice_exponent = burst_exponent(&densities(
        &square_bins,
        |b| b.count as f64 / square_total,
        2.0,
    ));
    Ok((square_points, square_total, lattice_exponent))
}

/// The bundle's burst densities (`all`) with the exact ones and the lattice's.
fn bursts_figure(
    all: &[(f64, f64, f64)],
    exact_points: &[(f64, f64, f64)],
    square_points: &[(f64, f64, f64)],
    fibres: usize,
    side: usize,
) -> Figure {
    let series = vec![
        Series::points(
            &format!("bundle, N = {fibres}"),
            all.iter().map(|b| (b.0, b.1)).collect(),
            None,
            0,
        ),
        Series::line(
            "Hemmer–Hansen, exact",
            exact_points.iter().map(|b| (b.0, b.1)).collect(),
            2,
        ),
        Series::points(
            &format!("square lattice, {side} × {side}"),
            square_points.iter().map(|b| (b.0, b.1)).collect(),
            None,
            1,
        ),
    ];
    Figure::single(
        "bursts",
        &format!(
            "Quasi-static burst sizes (every burst before the one that ruptures the sample), \
             thresholds uniform:{BURST_SPREAD}: {BURST_SAMPLES} bundles of N = {fibres} with \
             Hemmer–Hansen's exact distribution (it tends to Δ^(−5/2)), and {BURST_SAMPLES} \
             {side} × {side} lattices; log bins."
        ),
        Panel {
            title: "burst-size density D(Δ)".into(),
            x: Axis::log("burst size Δ (springs)"),
            y: Axis::log("D(Δ)"),
            series,
        },
    )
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

fn chain(profile: &Profile) -> Result<crate::check::CheckResult, ValidationError> {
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
         chain of its intact count (docs/src/model.md, anchor (a)), under both dynamics.",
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

fn daniels(profile: &Profile) -> Result<(crate::check::CheckResult, Figure), ValidationError> {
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
         (1 + D)²/(8D) for D ≥ 1/3 and is 1 − D below (Daniels; \
         docs/src/model.md anchor (b)).",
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
