//! Check 7 (Fig. 7): the number of springs broken by thermal activation before rupture
//! depends strongly on the temperature; beside it, the cascades those breaks set off
//! (measured and drawn, no claim of the paper).

use super::baseline::Baseline;
use super::context::{Check, Checked, Context, result};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::stats::{Summary, spearman};
use thermofrac_model::Dynamics;

/// Master seed (curve `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 7_001;
/// The paper's `(Φ, F0)` curves.
const CURVES: [(f64, f64); 3] = [(0.10, 0.15), (0.07, 0.15), (0.03, 0.7)];
/// Temperatures of each curve.
const TEMPERATURES: [f64; 5] = [0.002, 0.005, 0.01, 0.02, 0.05];

/// Fig. 7: thermally activated breaks before rupture against the temperature.
pub struct Precursors;

impl Check for Precursors {
    fn ids(&self) -> &'static [&'static str] {
        &["fig7"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        fig7(context.profile, context.runner, context.baseline()?)
    }
}

/// Runs Fig. 7.
fn fig7(
    profile: &Profile,
    runner: &Runner,
    baseline: &Baseline,
) -> Result<Checked, ValidationError> {
    let lattice = sampling::square(profile.lifetime_side)?;
    let runs = profile.precursor_runs;
    let ensembles = sampling::ensembles(&lattice, CURVES.iter().map(|c| c.0), SEED)?;
    let (loads, notes) = loads(profile, baseline)?;
    let jobs: Vec<(usize, usize, u64)> = (0..CURVES.len())
        .flat_map(|k| {
            (0..TEMPERATURES.len())
                .flat_map(move |t| (0..runs as u64).map(move |r| (k, t, (t * runs) as u64 + r)))
        })
        .collect();
    let samples = runner.run("fig 7: precursors", &jobs, |&(k, t, i), backends| {
        sampling::lifetime(
            backends,
            &ensembles[k],
            i,
            Load::Absolute(loads[k]),
            TEMPERATURES[t],
            Dynamics::Event,
        )
    })?;
    let mut measurements = Vec::new();
    let mut series = Vec::new();
    let mut cascade_series = Vec::new();
    let mut cascade_words = Vec::new();
    let mut holds = true;
    let mut signs = Vec::new();
    for (k, &(phi, _)) in CURVES.iter().enumerate() {
        let curve = curve(k, phi, loads[k], &samples, runs, &mut measurements);
        holds &= curve.strong;
        series.push(curve.series);
        cascade_series.push(curve.cascade_series);
        cascade_words.push(curve.cascade_words);
        signs.push(curve.sign);
    }
    let figure = figure(series, cascade_series);
    let result = result(
        "fig7",
        "The number of thermally activated breaks before rupture depends strongly on T for \
         (Φ, F0) = (10%, 0.15), (7%, 0.15), (3%, 0.7) (Fig. 7).",
        &format!(
            "Porosity redrawn per run, {side}×{side}, event-driven; {runs} runs per point (the \
             paper: 10); means ± standard errors.",
            side = profile.lifetime_side
        ),
        "Per curve: monotone in T (|Spearman ρ| ≥ 0.9 over the 5 temperatures) and the largest \
         mean at least twice the smallest.",
        measurements,
        Verdict::from(holds, Verdict::DiffersFromPaper),
        format!(
            "{}. {} Cascades (measured, no claim): {}.",
            signs.join("; "),
            notes.join(" "),
            cascade_words.join("; ")
        ),
        &["fig7_precursors"],
    );
    Ok((vec![result], vec![figure]))
}

/// The load of each curve: the paper's `F0`, or, where that is not subcritical for
/// most samples, `⟨F_c⟩ − 2σ(F_c)` rounded down (with a note saying so).
fn loads(
    profile: &Profile,
    baseline: &Baseline,
) -> Result<(Vec<f64>, Vec<String>), ValidationError> {
    let mut loads = Vec::new();
    let mut notes = Vec::new();
    for &(phi, paper_force) in &CURVES {
        let b = baseline.at(phi)?;
        // Subcritical for ~98% of the redrawn samples: ⟨F_c⟩ − 2σ(F_c).
        let limit = b.critical_force.mean - 2.0 * b.critical_force.std;
        let force = if paper_force < limit {
            paper_force
        } else {
            let used = (100.0 * limit).floor() / 100.0;
            notes.push(format!(
                "The paper's F0 = {paper_force} at Φ = {:.0}% is above this model's ⟨F_c⟩ − 2σ = \
                 {limit:.3} (⟨F_c⟩ = {:.3} at L = {}), so most samples would fail at once; \
                 F0 = {used} is used instead.",
                100.0 * phi,
                b.critical_force.mean,
                profile.lifetime_side
            ));
            used
        };
        loads.push(force);
    }
    Ok((loads, notes))
}

/// Fig. 7's thermal breaks and, beside them, the largest precursor cascades.
fn figure(series: Vec<Series>, cascade_series: Vec<Series>) -> Figure {
    Figure {
        name: "fig7_precursors".into(),
        caption: "Fig. 7: springs broken by thermal activation before rupture against \
                  temperature (mean ± standard error); beside it, the largest cascade (a \
                  thermal break and the overload breaks after it) before the one that \
                  ruptures the sample."
            .into(),
        panels: vec![
            Panel {
                title: "Fig. 7 — thermal breaks before rupture".into(),
                x: Axis::log("temperature k_BT (units of f_c²)"),
                y: Axis::log("thermal breaks before rupture"),
                series,
            },
            Panel {
                title: "largest precursor cascade".into(),
                x: Axis::log("temperature k_BT (units of f_c²)"),
                y: Axis::linear("springs"),
                series: cascade_series,
            },
        ],
        columns: 2,
    }
}

/// One `(Φ, F0)` curve of Fig. 7.
struct Curve {
    /// Thermal breaks against `T`.
    series: Series,
    /// The largest precursor cascade against `T`.
    cascade_series: Series,
    /// The cascades' trend in words.
    cascade_words: String,
    /// The breaks depend strongly on `T`.
    strong: bool,
    /// The dependence in words.
    sign: String,
}

/// The summary per temperature of the quantity `q` of curve `k`'s samples (`runs` per
/// temperature, in `samples` after the curves before it).
fn per_temperature(
    k: usize,
    samples: &[sampling::LifetimeSample],
    runs: usize,
    q: &dyn Fn(&sampling::LifetimeSample) -> f64,
) -> Vec<Summary> {
    (0..TEMPERATURES.len())
        .map(|t| {
            let offset = (k * TEMPERATURES.len() + t) * runs;
            Summary::of(
                &samples[offset..offset + runs]
                    .iter()
                    .map(q)
                    .collect::<Vec<_>>(),
            )
        })
        .collect()
}

/// The precursor cascades of curve `k` (porosity `phi`, load `load`) per temperature:
/// their count and largest size pushed onto `measurements`, the largest as a series,
/// and its trend in words.
fn cascade_curve(
    k: usize,
    phi: f64,
    load: f64,
    cascades: &[Summary],
    largest: &[Summary],
    measurements: &mut Vec<Measurement>,
) -> (Series, String) {
    for ((t, c), l) in TEMPERATURES.iter().zip(cascades).zip(largest) {
        measurements.push(Measurement::new(
            format!(
                "precursor cascades, Φ = {:.0}%, F0 = {}, k_BT = {t}",
                100.0 * phi,
                load
            ),
            None,
            c.mean,
            c.stderr,
        ));
        measurements.push(Measurement::new(
            format!(
                "largest precursor cascade, Φ = {:.0}%, F0 = {}, k_BT = {t}",
                100.0 * phi,
                load
            ),
            None,
            l.mean,
            l.stderr,
        ));
    }
    let cascade_words = format!(
        "Φ = {:.0}%: the largest precursor cascade {:.1} → {:.1} springs",
        100.0 * phi,
        largest[0].mean,
        largest[largest.len() - 1].mean
    );
    let cascade_series = Series::points(
        &format!("Φ = {:.0}%, F0 = {}", 100.0 * phi, load),
        TEMPERATURES
            .iter()
            .zip(largest)
            .map(|(&t, l)| (t, l.mean))
            .collect(),
        Some(largest.iter().map(|l| l.stderr).collect()),
        k,
    );
    (cascade_series, cascade_words)
}

/// Curve `k` (porosity `phi`, load `load`) from its samples (`runs` per temperature, in
/// `samples` after the curves before it); its measurements are pushed onto
/// `measurements`.
fn curve(
    k: usize,
    phi: f64,
    load: f64,
    samples: &[sampling::LifetimeSample],
    runs: usize,
    measurements: &mut Vec<Measurement>,
) -> Curve {
    let per_t = |q: &dyn Fn(&sampling::LifetimeSample) -> f64| per_temperature(k, samples, runs, q);
    let means = per_t(&|s| s.thermal_breaks as f64);
    let largest = per_t(&|s| s.largest_cascade as f64);
    let cascades = per_t(&|s| s.cascades as f64);
    let (cascade_series, cascade_words) =
        cascade_curve(k, phi, load, &cascades, &largest, measurements);
    for (t, m) in TEMPERATURES.iter().zip(&means) {
        measurements.push(Measurement::new(
            format!(
                "thermal breaks, Φ = {:.0}%, F0 = {}, k_BT = {t}",
                100.0 * phi,
                load
            ),
            None,
            m.mean,
            m.stderr,
        ));
    }
    let y: Vec<f64> = means.iter().map(|m| m.mean).collect();
    let rho = spearman(&TEMPERATURES, &y);
    let (lo, hi) = y
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let strong = rho.abs() >= 0.9 && hi >= 2.0 * lo.max(1.0);
    measurements.push(Measurement::exact(
        format!("Spearman ρ(T, breaks), Φ = {:.0}%", 100.0 * phi),
        Some("strong dependence"),
        rho,
    ));
    let sign = format!(
        "Φ = {:.0}%, F0 = {}: ρ = {rho:+.2}, {} with T ({lo:.1} … {hi:.1})",
        100.0 * phi,
        load,
        if rho > 0.0 { "rising" } else { "falling" }
    );
    let series = Series::points(
        &format!("Φ = {:.0}%, F0 = {}", 100.0 * phi, load),
        TEMPERATURES
            .iter()
            .copied()
            .zip(y.iter().copied())
            .collect(),
        Some(means.iter().map(|m| m.stderr).collect()),
        k,
    );
    Curve {
        series,
        cascade_series,
        cascade_words,
        strong,
        sign,
    }
}
