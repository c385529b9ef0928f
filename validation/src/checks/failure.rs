//! The approach to failure (docs/src/failure.md; no claim of the paper but its
//! question of prediction): thermal runs traced step by step and five questions the
//! field asks of a creeping sample, one check each — is there a tertiary regime, does
//! the strain rate diverge as a power of the time to failure, does the b-value fall
//! before failure, do events cluster after a large one (Omori), and can the failure
//! time be predicted from the first half of a run?
//!
//! The criteria of the last four were fixed after the readings of an earlier master
//! seed (31 001) had been reported; they are judged on `SEED` (31 002), whose runs had not
//! been looked at when the criteria were written.

use super::context::{Check, Checked, Context, result};
use crate::check::{CheckResult, Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use thermofrac_analysis::failure::{
    PowerLaw, Trace, bursts_within, creep_curve, creep_rate, energy_exponent,
    inverse_rate_prediction, omori, size_exponent, strain_rate_exponent,
};
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::stats::Summary;
use thermofrac_model::{BreakingCriterion, Dynamics, RunObserver, SpringId, TraceEvent};

/// Master seed (group `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 31_002;
/// The groups: `(Φ, k_BT)`.
const GROUPS: [(f64, f64); 3] = [(0.05, 0.01), (0.20, 0.01), (0.05, 0.02)];
/// The reduced load of every run.
const TARGET: f64 = 2.0;
/// Bursts of at least this many springs start an aftershock sequence.
const LARGE: u64 = 2;
/// One-sided significance of the tests on fitted quantities: a reading is taken as
/// shown when it exceeds its bound by this many standard errors (p < 0.001 for a
/// normal estimate).
const Z: f64 = 3.09;
/// The sign tests' level for the tertiary regime.
const TERTIARY_LEVEL: f64 = 1e-3;
/// The prediction is scored only in groups where it gives at least this many
/// held-out runs a prediction, with a sign test at [`PREDICTION_LEVEL`]: below 10
/// runs no outcome of a sign test reaches p < 0.001, and at 10 it takes 9 of 10.
const PREDICTED_RUNS: usize = 10;
/// The prediction's sign-test level (held-out runs are fewer than the runs of the
/// tertiary test, so the level is 0.01 rather than 0.001).
const PREDICTION_LEVEL: f64 = 1e-2;

/// The approach to failure.
pub struct Failure;

impl Check for Failure {
    fn ids(&self) -> &'static [&'static str] {
        &[
            "failure",
            "failure-rate",
            "failure-bursts",
            "failure-omori",
            "failure-prediction",
        ]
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

/// One group's traced runs.
struct Group {
    /// `Φ = …, k_BT = …`, the group's name in tables and legends.
    name: String,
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
            name: format!("Φ = {:.0}%, k_BT = {kt}", 100.0 * phi),
            traces: traces.to_vec(),
        })
        .collect();
    let ensemble = format!(
        "Porosity redrawn per run (master seed {SEED}), {side}×{side}, event-driven; {runs} runs \
         per group at x = {TARGET} (own F_c, E); each run traced at every step with breaks; \
         means ± standard errors over runs, exponents ± their fit or maximum-likelihood errors.",
        side = profile.failure_side
    );
    let scope = format!(
        "{side}×{side}, F0 at x = {TARGET} from each sample's own F_c and E, {runs} traced runs \
         per group",
        side = profile.failure_side
    );
    let parts = [
        tertiary(&groups, &ensemble, &scope),
        strain_rate(&groups, &ensemble, &scope),
        bursts(&groups, &ensemble, &scope),
        aftershocks(&groups, &ensemble, &scope),
        prediction(&groups, &ensemble, &scope),
    ];
    Ok(parts.into_iter().unzip())
}

/// The tertiary regime: a sign test per group on each run's late and middle rates.
fn tertiary(groups: &[Group], ensemble: &str, scope: &str) -> (CheckResult, Figure) {
    let mut measurements = Vec::new();
    let mut holds = true;
    let mut series = Vec::new();
    let fractions: Vec<f64> = (0..=50).map(|k| f64::from(k) / 50.0 * 0.99).collect();
    for (c, g) in groups.iter().enumerate() {
        let name = &g.name;
        let (faster, ruptured) = accelerating(&g.traces);
        let p = sign_test(faster, ruptured);
        holds &= p < TERTIARY_LEVEL;
        measurements.push(Measurement::exact(
            format!("runs faster over 0.9–0.99 τ than over 0.3–0.7 τ, {name}"),
            None,
            faster as f64 / ruptured.max(1) as f64,
        ));
        measurements.push(Measurement::exact(format!("sign test p, {name}"), None, p));
        for (what, (a, b)) in [
            ("early (0–0.1 τ)", (0.0, 0.1)),
            ("middle", (0.3, 0.7)),
            ("late", (0.9, 0.99)),
        ] {
            let v = creep_rate(&g.traces, a, b);
            measurements.push(Measurement::new(
                format!("creep rate d(ε/ε0)/d(t/τ), {what}, {name}"),
                None,
                v.0,
                v.1,
            ));
        }
        let curve = creep_curve(&g.traces, &fractions);
        series.push(Series::points(
            name,
            curve.iter().map(|&(u, (m, _))| (u, m)).collect(),
            Some(curve.iter().map(|&(_, (_, e))| e).collect()),
            c,
        ));
    }
    let figure = Figure::single(
        "failure_creep",
        &format!("The creep curve ε/ε0 against t/τ, mean ± standard error over runs ({scope})."),
        Panel {
            title: "creep curve".into(),
            x: Axis::linear("t/τ"),
            y: Axis::linear("ε/ε0"),
            series,
        },
    );
    let check = result(
        "failure",
        "The creep of a porous network under constant load has a tertiary regime: the strain \
         rate rises before failure (measured; the paper notes only that the count of broken \
         springs does not predict failure, Fig. 7).",
        ensemble,
        "In every group more runs creep faster over 0.9–0.99 τ than over 0.3–0.7 τ than chance \
         allows (one-sided sign test, p < 0.001). A sign test, not the means: the late rate is \
         heavy-tailed (a few runs jump by a cascade there).",
        measurements,
        Verdict::from(holds, Verdict::Fail),
        if holds {
            "Every group creeps faster late than in the middle of its life, run by run.".into()
        } else {
            "A group does not show the tertiary regime: see its sign test.".into()
        },
        &["failure_creep"],
    );
    (check, figure)
}

/// `p` of `ε̇ ∝ (τ − t)^(−p)` per group, tested against 0.
fn strain_rate(groups: &[Group], ensemble: &str, scope: &str) -> (CheckResult, Figure) {
    let mut measurements = Vec::new();
    let mut words = Vec::new();
    let mut series = Vec::new();
    let mut holds = true;
    for (c, g) in groups.iter().enumerate() {
        let name = &g.name;
        match strain_rate_exponent(&g.traces, 1e-3, 0.5, 10) {
            Some(fit) => {
                let label = format!("p of ε̇ ∝ (τ − t)^−p, {name}");
                holds &= above_zero(&fit, label, name, c, &mut measurements, &mut series);
                let (p, e) = fit.exponent;
                words.push(format!(
                    "{name}: p = {p:.2} ± {e:.2} ({:.1} σ above 0)",
                    p / e
                ));
            }
            None => {
                holds = false;
                words.push(format!("{name}: too few windows with a rate to fit"));
            }
        }
    }
    let figure = Figure::single(
        "failure_rate",
        &format!(
            "The strain rate against the time to failure, both in units of τ: window means ± \
             standard errors over runs, with the fitted power laws' exponents in the report \
             ({scope})."
        ),
        Panel {
            title: "strain rate before failure".into(),
            x: Axis::log("(τ − t)/τ"),
            y: Axis::log("d(ε/ε0)/d(t/τ)"),
            series,
        },
    );
    let check = result(
        "failure-rate",
        "Before failure the strain rate diverges as a power of the time to failure, ε̇ ∝ \
         (τ − t)^−p with p > 0 (the creep law asked of experiments).",
        ensemble,
        "In every group p, fitted by weighted least squares to the mean rates over ten \
         log-spaced windows of (τ − t)/τ from 10⁻³ to 0.5, exceeds 0 by more than 3.09 \
         standard errors (one-sided, p < 0.001).",
        measurements,
        Verdict::from(holds, Verdict::Fail),
        format!("{}.", words.join("; ")),
        &["failure_rate"],
    );
    (check, figure)
}

/// The bursts: their size exponent beside the bundle's mean-field value, and the
/// energy exponent of each run's earlier and later half of its bursts.
fn bursts(groups: &[Group], ensemble: &str, scope: &str) -> (CheckResult, Figure) {
    let mut measurements = Vec::new();
    let mut words = Vec::new();
    let (mut sizes_series, mut energy_series) = (Vec::new(), Vec::new());
    let mut holds = true;
    for (c, g) in groups.iter().enumerate() {
        let name = &g.name;
        let sizes: Vec<f64> = bursts_within(&g.traces, 0.0, 1.0)
            .iter()
            .map(|b| b.size as f64)
            .collect();
        let whole: Vec<u64> = sizes.iter().map(|&s| s as u64).collect();
        if let Some(alpha) = size_exponent(&whole, 2) {
            measurements.push(Measurement::new(
                format!("burst-size exponent (s ≥ 2; the bundle's mean field: 5/2), {name}"),
                None,
                alpha.0,
                alpha.1,
            ));
        }
        sizes_series.push(Series::points(name, doubling_density(&sizes, 1.0), None, c));
        // Each run's earlier and later half of its bursts (before the rupturing one),
        // the exponents of both above the median energy of all of them.
        let (earlier, later) = halves(&g.traces);
        let least = median(&[earlier.clone(), later.clone()].concat());
        let exponents = energy_exponent(&earlier, least).zip(energy_exponent(&later, least));
        match exponents {
            Some((first, second)) => {
                let z = (first.0 - second.0) / first.1.hypot(second.1);
                holds &= z > Z;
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
                measurements.push(Measurement::exact(
                    format!("(earlier − later) / its standard error, {name}"),
                    None,
                    z,
                ));
                words.push(format!(
                    "{name}: {:.2} ± {:.2} falls to {:.2} ± {:.2} ({z:.1} σ)",
                    first.0, first.1, second.0, second.1
                ));
            }
            None => {
                holds = false;
                words.push(format!("{name}: too few bursts above the median energy"));
            }
        }
        let start = least.max(f64::MIN_POSITIVE);
        for (half, values, shade) in [("earlier", &earlier, 0), ("later", &later, 3)] {
            let tail: Vec<f64> = values.iter().copied().filter(|&e| e >= start).collect();
            energy_series.push(Series::points(
                &format!("{name}, {half} half"),
                doubling_density(&tail, start),
                None,
                c + shade,
            ));
        }
    }
    let figure = Figure {
        name: "failure_bursts".into(),
        caption: format!(
            "Bursts of breaks (breaks in consecutive steps): the density of burst sizes, and \
             the density of burst energies above the median in each run's earlier and later \
             half of its bursts, in bins doubling in width at their geometric centres \
             ({scope})."
        ),
        panels: vec![
            Panel {
                title: "burst sizes".into(),
                x: Axis::log("burst size s (springs)"),
                y: Axis::log("density P(s)"),
                series: sizes_series,
            },
            Panel {
                title: "burst energies, earlier and later half".into(),
                x: Axis::log("burst energy E (f²/2k summed)"),
                y: Axis::log("density p(E)"),
                series: energy_series,
            },
        ],
        columns: 2,
    };
    let check = result(
        "failure-bursts",
        "The b-value's analogue falls before failure: the energies of the later half of a \
         run's bursts are distributed with a smaller exponent than those of the earlier half, \
         as acoustic emission does before the failure of rocks (and as the bundle's burst \
         exponent crosses over from 5/2 towards 3/2 near its critical load).",
        ensemble,
        "In every group the energy exponent (continuous maximum likelihood above the median \
         burst energy of the group) of the earlier half exceeds that of the later half by more \
         than 3.09 combined standard errors (one-sided, p < 0.001). The burst-size exponent is \
         reported beside the bundle's mean-field 5/2 without a criterion (the network is not \
         mean-field).",
        measurements,
        Verdict::from(holds, Verdict::NotShown),
        format!("Energy exponents: {}.", words.join("; ")),
        &["failure_bursts"],
    );
    (check, figure)
}

/// Omori's `p` after bursts of at least [`LARGE`] springs, tested against 0.
fn aftershocks(groups: &[Group], ensemble: &str, scope: &str) -> (CheckResult, Figure) {
    let mut measurements = Vec::new();
    let mut words = Vec::new();
    let mut series = Vec::new();
    let mut holds = true;
    for (c, g) in groups.iter().enumerate() {
        let name = &g.name;
        let mains = bursts_within(&g.traces, 0.0, 1.0)
            .iter()
            .filter(|b| b.size >= LARGE)
            .count();
        measurements.push(Measurement::exact(
            format!("bursts of ≥ {LARGE} springs (sequences), {name}"),
            None,
            mains as f64,
        ));
        match omori(&g.traces, LARGE, 1e4, 8) {
            Some(fit) => {
                let label = format!("Omori p after bursts of ≥ {LARGE} springs, {name}");
                let decays = above_zero(&fit, label, name, c, &mut measurements, &mut series);
                holds &= decays;
                let (p, e) = fit.exponent;
                let reading = if decays {
                    "decays"
                } else if p < -Z * e {
                    "rises"
                } else {
                    "cannot be told from flat"
                };
                words.push(format!(
                    "{name}: p = {p:.2} ± {e:.2} after {mains} bursts ({reading})"
                ));
            }
            None => {
                holds = false;
                words.push(format!(
                    "{name}: {mains} bursts leave too few windows with events to fit"
                ));
            }
        }
    }
    let figure = Figure::single(
        "failure_omori",
        &format!(
            "The rate of events after a burst of at least {LARGE} springs against the steps \
             since it, in log-spaced windows (Poisson errors), up to the next such burst or the \
             rupture ({scope})."
        ),
        Panel {
            title: "aftershocks (Omori)".into(),
            x: Axis::log("steps after a large burst"),
            y: Axis::log("events per step"),
            series,
        },
    );
    let check = result(
        "failure-omori",
        "Events cluster after a large burst: the rate of events decays with the time since it \
         as Omori's law, rate ∝ t^−p with p > 0.",
        ensemble,
        "In every group Omori's p, fitted by weighted least squares to the event rates in eight \
         log-spaced windows from 1 to 10⁴ steps after each burst of at least 2 springs, \
         exceeds 0 by more than 3.09 standard errors (one-sided, p < 0.001).",
        measurements,
        Verdict::from(holds, Verdict::NotShown),
        format!("Aftershock rates: {}.", words.join("; ")),
        &["failure_omori"],
    );
    (check, figure)
}

/// The inverse-rate prediction from the first half of each held-out (odd) run, scored
/// run by run against predicting the training (even) runs' mean `τ`.
fn prediction(groups: &[Group], ensemble: &str, scope: &str) -> (CheckResult, Figure) {
    let mut measurements = Vec::new();
    let mut words = Vec::new();
    let mut series = Vec::new();
    let (mut scored, mut holds) = (0, true);
    let mut range = (f64::INFINITY, 0.0f64);
    for (c, g) in groups.iter().enumerate() {
        let name = &g.name;
        let score = score_predictions(&g.traces);
        let n = score.pairs.len();
        measurements.push(Measurement::exact(
            format!("held-out runs given a prediction, {name}"),
            None,
            n as f64 / score.held_out.max(1) as f64,
        ));
        if n > 0 {
            let rms = |f: fn(&(f64, f64, f64)) -> f64| {
                (score.pairs.iter().map(|p| f(p).ln().powi(2)).sum::<f64>() / n as f64).sqrt()
            };
            let inverse = rms(|&(tau, predicted, _)| predicted / tau);
            let mean = rms(|&(tau, _, mean)| mean / tau);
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
            for &(tau, predicted, _) in &score.pairs {
                range = (
                    range.0.min(tau.min(predicted)),
                    range.1.max(tau.max(predicted)),
                );
            }
            series.push(Series::points(
                name,
                score.pairs.iter().map(|&(tau, p, _)| (tau, p)).collect(),
                None,
                c,
            ));
        }
        let better = score
            .pairs
            .iter()
            .filter(|&&(tau, predicted, mean)| {
                (predicted / tau).ln().abs() < (mean / tau).ln().abs()
            })
            .count();
        if n >= PREDICTED_RUNS {
            let p = sign_test(better, n);
            scored += 1;
            holds &= p < PREDICTION_LEVEL;
            measurements.push(Measurement::exact(
                format!("predicted runs closer than the mean τ, {name}"),
                None,
                better as f64 / n as f64,
            ));
            measurements.push(Measurement::exact(format!("sign test p, {name}"), None, p));
            words.push(format!(
                "{name}: {n} of {} held-out runs predicted, {better} closer than the mean τ \
                 (p = {p:.2e})",
                score.held_out
            ));
        } else {
            words.push(format!(
                "{name}: {n} of {} held-out runs predicted, too few to score",
                score.held_out
            ));
        }
    }
    if range.1 > range.0 {
        series.push(Series::line(
            "τ̂ = τ",
            vec![(range.0, range.0), (range.1, range.1)],
            6,
        ));
    }
    let figure = Figure::single(
        "failure_prediction",
        &format!(
            "The failure time predicted by the inverse strain rate from the first half of each \
             held-out run that gets a prediction, against its true lifetime ({scope})."
        ),
        Panel {
            title: "prediction from the first half".into(),
            x: Axis::log("true lifetime τ (steps)"),
            y: Axis::log("predicted τ̂ (steps)"),
            series,
        },
    );
    let shown = holds && scored > 0;
    let check = result(
        "failure-prediction",
        "Where the inverse strain rate (Voight's method) gives a prediction from the first half \
         of a run, it predicts the failure time better than the ensemble's mean lifetime.",
        ensemble,
        "Held-out runs are the odd ones; the baseline predicts the even runs' mean τ. In every \
         group where at least 10 held-out runs get a prediction, more of them are closer to \
         their τ in |ln(τ̂/τ)| than the baseline than chance allows (one-sided sign test, \
         p < 0.01), and at least one group has 10.",
        measurements,
        Verdict::from(shown, Verdict::NotShown),
        format!("{}.", words.join("; ")),
        &["failure_prediction"],
    );
    (check, figure)
}

/// The held-out runs' predictions: `(τ, τ̂, training mean τ)` for each that gets one.
struct Scored {
    held_out: usize,
    pairs: Vec<(f64, f64, f64)>,
}

fn score_predictions(traces: &[Trace]) -> Scored {
    let training: Vec<f64> = traces
        .iter()
        .step_by(2)
        .filter_map(Trace::lifetime)
        .collect();
    let mean = Summary::of(&training).mean;
    let pairs = traces
        .iter()
        .skip(1)
        .step_by(2)
        .filter_map(|t| {
            let tau = t.lifetime()?;
            inverse_rate_prediction(t, tau / 2.0).map(|predicted| (tau, predicted, mean))
        })
        .collect();
    Scored {
        held_out: traces.len() / 2,
        pairs,
    }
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

/// One group's fitted power law tested against 0: its exponent's measurement (labelled
/// `label`) and its points' series (named `name`, in `colour`) are added; true when the
/// exponent exceeds 0 by more than [`Z`] standard errors.
fn above_zero(
    fit: &PowerLaw,
    label: String,
    name: &str,
    colour: usize,
    measurements: &mut Vec<Measurement>,
    series: &mut Vec<Series>,
) -> bool {
    let (p, e) = fit.exponent;
    measurements.push(Measurement::new(label, None, p, e));
    series.push(power_series(name, &fit.points, colour));
    p > Z * e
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

/// The density of `values` (all at least `start > 0`) in bins `[start·2^k, start·2^(k+1))`,
/// at the bins' geometric centres; empty bins are left out.
fn doubling_density(values: &[f64], start: f64) -> Vec<(f64, f64)> {
    let n = values.len() as f64;
    let mut points = Vec::new();
    let mut lo = start;
    while lo.is_finite() && values.iter().any(|&v| v.is_finite() && v >= lo) {
        let hi = 2.0 * lo;
        let count = values.iter().filter(|&&v| v >= lo && v < hi).count() as f64;
        if count > 0.0 {
            points.push(((lo * hi).sqrt(), count / n / (hi - lo)));
        }
        lo = hi;
    }
    points
}
