//! The approach to failure (docs/src/failure.md; no claim of the paper but its
//! question of prediction): thermal runs traced step by step, their creep curves in
//! `t/τ`, the strain rate against the time to failure, the acoustic-emission events'
//! sizes, energies and aftershocks, the energy exponent early and late, and a
//! failure-time prediction from the first half of each run, scored on held-out runs.

use super::context::{Check, Checked, Context, result};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use thermofrac_analysis::failure::{
    Trace, bursts_within, creep_curve, creep_rate, energy_exponent, inverse_rate_prediction, omori,
    size_exponent, strain_rate_exponent,
};
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::stats::Summary;
use thermofrac_model::{BreakingCriterion, Dynamics, RunObserver, SpringId, TraceEvent};

/// Master seed (group `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 31_001;
/// The groups: `(Φ, k_BT)`.
const GROUPS: [(f64, f64); 3] = [(0.05, 0.01), (0.20, 0.01), (0.05, 0.02)];
/// The reduced load of every run.
const TARGET: f64 = 2.0;
/// Bursts of at least this many springs start an aftershock sequence.
const LARGE: u64 = 2;

/// The approach to failure.
pub struct Failure;

impl Check for Failure {
    fn ids(&self) -> &'static [&'static str] {
        &["failure"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        failure(context.profile, context.runner)
    }
}

/// Keeps a run's trace.
#[derive(Default)]
struct Kept(Vec<TraceEvent>);

impl RunObserver for Kept {
    fn event(&mut self, event: &TraceEvent, _broken: &[SpringId]) {
        self.0.push(*event);
    }
}

/// One group's traced runs and what was read from them.
struct Group {
    phi: f64,
    kt: f64,
    traces: Vec<Trace>,
}

fn failure(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
    let lattice = sampling::square(profile.failure_side)?;
    let ensembles = sampling::ensembles(&lattice, GROUPS.iter().map(|g| g.0), SEED)?;
    let runs = profile.failure_runs;
    let jobs: Vec<(usize, u64)> = (0..GROUPS.len())
        .flat_map(|k| (0..runs as u64).map(move |i| (k, i)))
        .collect();
    let traced = runner.run("approach to failure", &jobs, |&(k, i), backends| {
        let strength = sampling::strength(backends, &ensembles[k], i)?;
        let mut kept = Kept::default();
        let (_, eq) = sampling::thermal_run(
            backends,
            &ensembles[k],
            i,
            Load::Target {
                x: TARGET,
                strength,
            },
            GROUPS[k].1,
            (Dynamics::Event, BreakingCriterion::TwoSided),
            &mut kept,
        )?;
        backends.keep(sampling::BACKEND, &ensembles[k], eq.into_backend());
        Ok(Trace { events: kept.0 })
    })?;
    let groups: Vec<Group> = GROUPS
        .iter()
        .zip(traced.chunks(runs))
        .map(|(&(phi, kt), traces)| Group {
            phi,
            kt,
            traces: traces.to_vec(),
        })
        .collect();
    let mut measurements = Vec::new();
    let mut tertiary_everywhere = true;
    let mut words = Vec::new();
    let mut rate_series = Vec::new();
    let mut creep_series = Vec::new();
    let mut size_series = Vec::new();
    let mut omori_series = Vec::new();
    let fractions: Vec<f64> = (0..=50).map(|k| f64::from(k) / 50.0 * 0.99).collect();
    for (c, g) in groups.iter().enumerate() {
        let name = format!("Φ = {:.0}%, k_BT = {}", 100.0 * g.phi, g.kt);
        // Criterion: tertiary creep, run by run — the rate over the last tenth of the
        // life (to 0.99 τ) above the run's own rate over 0.3–0.7 τ in more runs than a
        // fair coin would give (one-sided sign test, p < 0.001). A sign test, not the
        // means: the late rate is heavy-tailed (a few runs jump by a cascade there).
        let late = creep_rate(&g.traces, 0.9, 0.99);
        let middle = creep_rate(&g.traces, 0.3, 0.7);
        let early = creep_rate(&g.traces, 0.0, 0.1);
        let (faster, ruptured) = accelerating(&g.traces);
        let p = sign_test(faster, ruptured);
        tertiary_everywhere &= p < 1e-3;
        measurements.push(Measurement::exact(
            format!("runs faster over 0.9–0.99 τ than over 0.3–0.7 τ, {name}"),
            None,
            faster as f64 / ruptured.max(1) as f64,
        ));
        measurements.push(Measurement::exact(format!("sign test p, {name}"), None, p));
        for (what, v) in [
            ("early (0–0.1 τ)", early),
            ("middle", middle),
            ("late", late),
        ] {
            measurements.push(Measurement::new(
                format!("creep rate d(ε/ε0)/d(t/τ), {what}, {name}"),
                None,
                v.0,
                v.1,
            ));
        }
        let curve = creep_curve(&g.traces, &fractions);
        creep_series.push(Series::points(
            &name,
            curve.iter().map(|&(u, (m, _))| (u, m)).collect(),
            Some(curve.iter().map(|&(_, (_, e))| e).collect()),
            c,
        ));
        if let Some(fit) = strain_rate_exponent(&g.traces, 1e-3, 0.5, 10) {
            measurements.push(Measurement::new(
                format!("p of ε̇ ∝ (τ − t)^−p, {name}"),
                None,
                fit.exponent.0,
                fit.exponent.1,
            ));
            words.push(format!(
                "{name}: p = {:.2} ± {:.2}",
                fit.exponent.0, fit.exponent.1
            ));
            rate_series.push(power_series(&name, &fit.points, c));
        }
        let bursts = bursts_within(&g.traces, 0.0, 1.0);
        let sizes: Vec<u64> = bursts.iter().map(|b| b.size).collect();
        if let Some(alpha) = size_exponent(&sizes, 2) {
            measurements.push(Measurement::new(
                format!("burst-size exponent (s ≥ 2), {name}"),
                None,
                alpha.0,
                alpha.1,
            ));
        }
        size_series.push(Series::points(&name, size_density(&sizes), None, c));
        if let Some(fit) = omori(&g.traces, LARGE, 1e4, 8) {
            measurements.push(Measurement::new(
                format!("Omori p after bursts of ≥ {LARGE} springs, {name}"),
                None,
                fit.exponent.0,
                fit.exponent.1,
            ));
            omori_series.push(power_series(&name, &fit.points, c));
        }
        // The b-value's analogue: the energy exponent of each run's earlier and later
        // half of its bursts (before the rupturing one), above the median energy.
        let (earlier, later) = halves(&g.traces);
        let least = median(&[earlier.clone(), later.clone()].concat());
        if let (Some(first), Some(second)) = (
            energy_exponent(&earlier, least),
            energy_exponent(&later, least),
        ) {
            measurements.push(Measurement::new(
                format!("energy exponent, earlier half of the bursts, {name}"),
                None,
                first.0,
                first.1,
            ));
            measurements.push(Measurement::new(
                format!("energy exponent, later half of the bursts, {name}"),
                None,
                second.0,
                second.1,
            ));
        }
        let (predicted, skill) = prediction(&g.traces);
        measurements.push(Measurement::exact(
            format!("held-out runs given a prediction, {name}"),
            None,
            predicted,
        ));
        if let Some((inverse, mean)) = skill {
            measurements.push(Measurement::exact(
                format!("RMS ln(τ̂/τ), inverse strain rate, {name}"),
                None,
                inverse,
            ));
            measurements.push(Measurement::exact(
                format!("RMS ln(τ̂/τ), training runs' mean τ, {name}"),
                None,
                mean,
            ));
        }
    }
    let figure = Figure {
        name: "failure_approach".into(),
        caption: format!(
            "The approach to failure ({side}×{side}, F0 at x = {TARGET} from each sample's own \
             F_c and E, {runs} traced runs per group): the creep curve ε/ε0 against t/τ; the \
             strain rate against the time to failure with the fitted power laws; the density of \
             burst sizes; and the rate of events after a burst of at least {LARGE} springs.",
            side = profile.failure_side
        ),
        panels: vec![
            Panel {
                title: "creep curve".into(),
                x: Axis::linear("t/τ"),
                y: Axis::linear("ε/ε0"),
                series: creep_series,
            },
            Panel {
                title: "strain rate before failure".into(),
                x: Axis::log("(τ − t)/τ"),
                y: Axis::log("d(ε/ε0)/d(t/τ)"),
                series: rate_series,
            },
            Panel {
                title: "burst sizes".into(),
                x: Axis::log("burst size s (springs)"),
                y: Axis::log("density P(s)"),
                series: size_series,
            },
            Panel {
                title: "aftershocks (Omori)".into(),
                x: Axis::log("steps after a large burst"),
                y: Axis::log("events per step"),
                series: omori_series,
            },
        ],
        columns: 2,
    };
    let check = result(
        "failure",
        "The creep of a porous network under constant load has a tertiary regime: the strain \
         rate rises before failure (measured; the paper notes only that the count of broken \
         springs does not predict failure, Fig. 7).",
        &format!(
            "Porosity redrawn per run, {side}×{side}, event-driven; {runs} runs per group at x = \
             {TARGET} (own F_c, E); each run traced at every step with breaks; means ± standard \
             errors over runs, exponents ± their fit or maximum-likelihood errors.",
            side = profile.failure_side
        ),
        "In every group more runs creep faster over 0.9–0.99 τ than over 0.3–0.7 τ than chance \
         allows (one-sided sign test, p < 0.001). Exponents, the b-value analogue and the \
         prediction's skill are measured without a criterion.",
        measurements,
        Verdict::from(tertiary_everywhere, Verdict::Fail),
        format!(
            "Strain-rate exponents: {}. The prediction from the first half of a run uses only the \
             strain up to τ/2 (held-out runs: the odd ones; the baseline predicts the even runs' \
             mean τ).",
            words.join("; ")
        ),
        &["failure_approach"],
    );
    Ok((vec![check], vec![figure]))
}

/// How many ruptured runs creep faster (in `ε/ε0` per step) over 0.9–0.99 τ than over
/// 0.3–0.7 τ, and how many ruptured.
fn accelerating(traces: &[Trace]) -> (usize, usize) {
    let rates: Vec<(f64, f64)> = traces
        .iter()
        .filter_map(|t| {
            let tau = t.lifetime()?;
            let rate = |a: f64, b: f64| (t.strain_at(b * tau) - t.strain_at(a * tau)) / (b - a);
            Some((rate(0.9, 0.99), rate(0.3, 0.7)))
        })
        .collect();
    let faster = rates.iter().filter(|(late, middle)| late > middle).count();
    (faster, rates.len())
}

/// `P(K ≥ k)` for `K ~ Binomial(n, 1/2)`.
fn sign_test(k: usize, n: usize) -> f64 {
    let mut term = 0.5f64.powi(n as i32);
    let mut tail = 0.0;
    for j in 0..=n {
        if j >= k {
            tail += term;
        }
        term *= (n - j) as f64 / (j + 1) as f64;
    }
    tail
}

/// The energies of each ruptured run's bursts before the rupturing one, split into the
/// earlier and the later half of the run's bursts.
fn halves(traces: &[Trace]) -> (Vec<f64>, Vec<f64>) {
    let (mut earlier, mut later) = (Vec::new(), Vec::new());
    for t in traces.iter().filter(|t| t.lifetime().is_some()) {
        let bursts = t.bursts();
        let before = &bursts[..bursts.len().saturating_sub(1)];
        let (a, b) = before.split_at(before.len() / 2);
        earlier.extend(a.iter().map(|x| x.energy));
        later.extend(b.iter().map(|x| x.energy));
    }
    (earlier, later)
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Log-spaced points of a fitted power law's bins.
fn power_series(name: &str, points: &[(f64, f64, f64)], colour: usize) -> Series {
    let kept: Vec<&(f64, f64, f64)> = points.iter().filter(|p| p.1 > 0.0).collect();
    Series::points(
        name,
        kept.iter().map(|p| (p.0, p.1)).collect(),
        Some(kept.iter().map(|p| p.2).collect()),
        colour,
    )
}

/// The density of burst sizes in bins doubling in width.
fn size_density(sizes: &[u64]) -> Vec<(f64, f64)> {
    let n = sizes.len() as f64;
    let mut points = Vec::new();
    let mut lo = 1u64;
    while sizes.iter().any(|&s| s >= lo) {
        let hi = 2 * lo;
        let count = sizes.iter().filter(|&&s| s >= lo && s < hi).count() as f64;
        if count > 0.0 {
            points.push((
                ((lo * (hi - 1)) as f64).sqrt(),
                count / n / (hi - lo) as f64,
            ));
        }
        lo = hi;
    }
    points
}

/// The held-out (odd) runs given a prediction by the inverse strain rate from their
/// first half, and the RMS of `ln(τ̂/τ)` over them against that of predicting the
/// training (even) runs' mean `τ`.
fn prediction(traces: &[Trace]) -> (f64, Option<(f64, f64)>) {
    let training: Vec<f64> = traces
        .iter()
        .step_by(2)
        .filter_map(Trace::lifetime)
        .collect();
    let mean = Summary::of(&training).mean;
    let mut errors = Vec::new();
    let mut baseline = Vec::new();
    for t in traces.iter().skip(1).step_by(2) {
        let Some(tau) = t.lifetime() else {
            continue;
        };
        if let Some(predicted) = inverse_rate_prediction(t, tau / 2.0) {
            errors.push((predicted / tau).ln().powi(2));
            baseline.push((mean / tau).ln().powi(2));
        }
    }
    let rms = |v: &[f64]| (v.iter().sum::<f64>() / v.len() as f64).sqrt();
    let held_out = traces.len() / 2;
    let share = errors.len() as f64 / held_out.max(1) as f64;
    (
        share,
        (!errors.is_empty()).then(|| (rms(&errors), rms(&baseline))),
    )
}
