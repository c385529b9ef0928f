//! Quenched disorder (MODEL.md, "Quenched disorder"): Keller–Dykhne's exact limit of
//! the effective modulus for self-dual stiffness disorder (`keller-dykhne`).

use super::{Checked, result};
use crate::ValidationError;
use crate::check::{Measurement, Verdict};
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::stats::Summary;
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Ensemble, PorosityEnsemble, StiffnessLaw};

/// Master seed of the Keller–Dykhne anchor (law `l`, side `k`: `sample_seed(SEED,
/// 100 l + k)`).
const DUAL_SEED: u64 = 12_001;
/// Allowance for the finite-size offset of `⟨E⟩` at the largest side, relative to the
/// limit: it falls as about `1/L` (2% at L = 32, 0.3% at L = 128 measured for H = 0.1
/// before this check was written).
const DUAL_OFFSET: f64 = 0.01;

/// The self-dual laws and their limit `E∞`.
fn dual_laws() -> [(StiffnessLaw, f64); 3] {
    [
        (
            StiffnessLaw::TwoPhase {
                hard: 0.1,
                fraction: 0.5,
            },
            0.1f64.sqrt(),
        ),
        (
            StiffnessLaw::TwoPhase {
                hard: 0.01,
                fraction: 0.5,
            },
            0.1,
        ),
        (StiffnessLaw::LogUniform(2.0), 1.0),
    ]
}

/// Runs the Keller–Dykhne anchor.
pub fn run(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
    let laws = dual_laws();
    let sides = &profile.dual_sides;
    let runs = profile.dual_runs;
    let mut ensembles = Vec::new();
    for (l, (law, _)) in laws.iter().enumerate() {
        for (k, &side) in sides.iter().enumerate() {
            let lattice = sampling::square(side)?;
            let seed = sample_seed(DUAL_SEED, 100 * l as u64 + k as u64);
            let ensemble = Ensemble::homogeneous(lattice, 0.0, seed, PorosityEnsemble::Redrawn)
                .and_then(|e| e.with_stiffness_law(*law))
                .map_err(|e| ValidationError::Setup(e.to_string()))?;
            ensembles.push(Arc::new(ensemble));
        }
    }
    let jobs: Vec<(usize, u64)> = (0..ensembles.len())
        .flat_map(|e| (0..runs as u64).map(move |i| (e, i)))
        .collect();
    let moduli = runner.run("keller-dykhne: moduli", &jobs, |&(e, i), backends| {
        sampling::modulus(backends, &ensembles[e], i)
    })?;
    let summary = |l: usize, k: usize| {
        let e = l * sides.len() + k;
        Summary::of(&moduli[e * runs..(e + 1) * runs])
    };
    let mut measurements = Vec::new();
    let mut holds = true;
    let mut findings = Vec::new();
    let mut means = Vec::new();
    let mut spreads = Vec::new();
    let last = sides.len() - 1;
    for (l, &(law, limit)) in laws.iter().enumerate() {
        let per_side: Vec<Summary> = (0..sides.len()).map(|k| summary(l, k)).collect();
        for (&side, s) in sides.iter().zip(&per_side) {
            measurements.push(Measurement::new(
                format!("⟨E⟩, {law}, L = {side}"),
                Some(&format!("{limit:.4} as L → ∞")),
                s.mean,
                s.stderr,
            ));
        }
        let big = &per_side[last];
        let offset = big.mean / limit - 1.0;
        let allowed = 3.0 * big.stderr / limit + DUAL_OFFSET;
        let shrinks = per_side[last].std < 0.5 * per_side[0].std;
        holds &= offset.abs() <= allowed && shrinks;
        findings.push(format!(
            "{law}: ⟨E⟩ = {:.4} ± {:.4} at L = {} ({:+.2}% from {limit:.4}), scatter {:.4} \
             → {:.4} from L = {} on",
            big.mean,
            big.stderr,
            sides[last],
            100.0 * offset,
            per_side[0].std,
            big.std,
            sides[0]
        ));
        means.push(Series::points(
            &law.to_string(),
            sides
                .iter()
                .zip(&per_side)
                .map(|(&side, s)| (side as f64, s.mean / limit))
                .collect(),
            Some(per_side.iter().map(|s| s.stderr / limit).collect()),
            l,
        ));
        spreads.push(Series::points(
            &law.to_string(),
            sides
                .iter()
                .zip(&per_side)
                .map(|(&side, s)| (side as f64, s.std / limit))
                .collect(),
            None,
            l,
        ));
    }
    let (small, large) = (sides[0] as f64, sides[last] as f64);
    means.push(Series::line(
        "E∞ (Keller–Dykhne)",
        vec![(small, 1.0), (large, 1.0)],
        6,
    ));
    let first = spreads[0].points[0].1;
    spreads.push(Series::line(
        "∝ 1/L",
        vec![(small, first), (large, first * small / large)],
        6,
    ));
    let figure = Figure {
        name: "keller_dykhne".into(),
        caption: format!(
            "Keller–Dykhne: the effective modulus of intact periodic L × L lattices with \
             self-dual stiffness disorder, over its exact limit E∞ (√H for two-phase:H,0.5; \
             1 for log-uniform:W), and its sample-to-sample scatter; {runs} samples per \
             point."
        ),
        panels: vec![
            Panel {
                title: "⟨E⟩ / E∞".into(),
                x: Axis::log("L"),
                y: Axis::linear("⟨E⟩ / E∞"),
                series: means,
            },
            Panel {
                title: "scatter".into(),
                x: Axis::log("L"),
                y: Axis::log("sd(E) / E∞"),
                series: spreads,
            },
        ],
        columns: 2,
    };
    let check = result(
        "keller-dykhne",
        "On the square lattice with stiffness H or 1 at equal odds the effective modulus \
         tends to √H (Keller–Dykhne self-duality), and with ln k symmetric about 0 to 1, \
         with a sample-to-sample scatter that shrinks with L.",
        &format!(
            "Intact periodic L × L lattices, L ∈ {sides:?}, stiffnesses redrawn per sample; \
             {runs} samples per law and side; means ± standard errors."
        ),
        &format!(
            "At the largest L, |⟨E⟩/E∞ − 1| ≤ 3 standard errors + {:.0}% (the finite-size \
             offset, which falls as about 1/L); the scatter at the largest L below half \
             that at the smallest.",
            100.0 * DUAL_OFFSET
        ),
        measurements,
        Verdict::from(holds, Verdict::Fail),
        format!("{}.", findings.join("; ")),
        &["keller_dykhne"],
    );
    Ok((vec![check], vec![figure]))
}
