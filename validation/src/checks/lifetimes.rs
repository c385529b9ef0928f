//! The lifetime runs of Figs. 2–4, Section 5's comparisons and the homogenisation
//! check, measured once for all of them (`Lifetimes`), and the machinery every lifetime
//! measurement shares: points, lines and their fits, the loads within reach, top-ups.
//!
//! Ensemble: one fixed porosity pattern per porosity (the same at every temperature),
//! only the noise redrawn. With redrawn patterns `⟨τ⟩` is dominated by rare long-lived
//! samples (a relative standard error near 100% at 160 runs was measured), so the
//! thermal law is measured where `⟨τ⟩` converges; Fig. 5 shows both ensembles.
//!
//! Loads: each run's `F0` is set from its network's `F_c` and `E` so that its
//! `x = (F_c − F0)²/(2E k_BT)` hits a target (`Load::Target`). The targets per
//! temperature are the profile's `x` values up to half of `⟨F_c⟩²/(2⟨E⟩k_BT)` (so
//! `F0 ≳ 0.3 F_c`; see `usable_targets`); the points then span ≥ 2 decades of `⟨τ⟩`
//! when `g ≳ 2`.

use super::baseline::Baseline;
use super::laws::{Law, SinglePatternLaw, gamma_chi};
use super::paper::{FIG2_KT, FIG3_KT, FIG3_POROSITY};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use std::sync::Arc;
use thermofrac_analysis::figure::Series;
use thermofrac_analysis::lsq::{LinearFit, weighted_least_squares};
use thermofrac_analysis::stats::Summary;
use thermofrac_model::parameters::reduced_load;
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Dynamics, Lattice, PorosityEnsemble};
use thermofrac_sweep::Backends;

/// Master seed of the lifetime runs (porosity Φ uses `sample_seed(SEED, round(1000 Φ))`,
/// so every temperature sees the same pattern).
const SEED: u64 = 3_001;

/// One lifetime point: a target `x` and its runs.
#[derive(Debug, Clone)]
pub(crate) struct Point {
    pub(crate) target: f64,
    pub(crate) tau: Summary,
    /// Runs whose `F0` was clamped at 0.
    pub(crate) clamped: usize,
    /// `F_c` of the line's fixed pattern.
    pub(crate) critical_force: f64,
    /// `E` of the line's fixed pattern.
    pub(crate) modulus: f64,
}

impl Point {
    pub(crate) fn ln_tau(&self) -> f64 {
        self.tau.mean.ln()
    }

    /// `σ(ln⟨τ⟩) ≈ stderr/⟨τ⟩`.
    pub(crate) fn ln_err(&self) -> f64 {
        self.tau.stderr / self.tau.mean
    }
}

/// The points of one `(Φ, k_BT)` and the fit `ln⟨τ⟩ = ln τ0 + g x`.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    pub(crate) porosity: f64,
    pub(crate) kt: f64,
    pub(crate) points: Vec<Point>,
    pub(crate) fit: LinearFit,
}

impl Line {
    pub(crate) fn g(&self) -> (f64, f64) {
        (self.fit.params[1], self.fit.error(1))
    }

    /// Markers with error bars and the fitted line, against `x_axis(target)`.
    pub(crate) fn series(
        &self,
        label: &str,
        colour: usize,
        x_axis: impl Fn(f64) -> f64,
    ) -> [Series; 2] {
        let (x0, x1) = (
            self.points[0].target,
            self.points[self.points.len() - 1].target,
        );
        let fitted = |x: f64| (x_axis(x), self.fit.predict(&[1.0, x]).exp());
        [
            Series::points(
                label,
                self.points
                    .iter()
                    .map(|p| (x_axis(p.target), p.tau.mean))
                    .collect(),
                Some(self.points.iter().map(|p| p.tau.stderr).collect()),
                colour,
            ),
            Series::line("", vec![fitted(x0), fitted(x1)], colour),
        ]
    }

    pub(crate) fn decades(&self) -> f64 {
        let ln: Vec<f64> = self.points.iter().map(Point::ln_tau).collect();
        let (lo, hi) = ln
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        (hi - lo) / std::f64::consts::LN_10
    }
}

/// The weighted fit `ln⟨τ⟩ = ln τ0 + g x`; `None` when a point has no spread (every
/// run failed in the same step) or there are too few points.
pub(crate) fn fit_points(points: &[Point]) -> Option<LinearFit> {
    let design: Vec<Vec<f64>> = points.iter().map(|p| vec![1.0, p.target]).collect();
    let y: Vec<f64> = points.iter().map(Point::ln_tau).collect();
    let s: Vec<f64> = points.iter().map(Point::ln_err).collect();
    weighted_least_squares(&design, &y, &s)
}

/// Sample indices of target `t` start at `t · INDEX_STRIDE`, so top-up runs never
/// reuse another target's samples.
const INDEX_STRIDE: u64 = 1 << 32;
/// A point is topped up to at most this many times the profile's runs…
const MAX_TOP_UP: usize = 8;
/// … in at most this many rounds.
const TOP_UP_ROUNDS: usize = 3;

/// Runs lifetimes at each `(Φ, k_BT, ensemble)` and target: `profile.lifetime_runs`
/// per point, then, when the profile asks for a relative standard error of `⟨τ⟩`, more
/// runs for the points that miss it (the count from their measured CV, capped at
/// `MAX_TOP_UP` times). Deterministic: each round depends only on the runs before it.
pub(crate) fn measure(
    runner: &Runner,
    what: &str,
    specs: &[(f64, f64, Arc<thermofrac_model::Ensemble>)],
    targets: &[Vec<f64>],
    runs: usize,
    stderr_goal: Option<f64>,
) -> Result<Vec<Vec<Point>>, ValidationError> {
    let strengths = pattern_strengths(specs)?;
    let keys: Vec<(usize, usize)> = targets
        .iter()
        .enumerate()
        .flat_map(|(k, ts)| (0..ts.len()).map(move |t| (k, t)))
        .collect();
    let run_jobs = |label: &str, jobs: &[(usize, usize, u64)]| {
        runner.run(label, jobs, |&(k, t, i), backends| {
            let (_, kt, ensemble) = &specs[k];
            let load = Load::Target {
                x: targets[k][t],
                strength: strengths[k],
            };
            sampling::lifetime(backends, ensemble, i, load, *kt, Dynamics::Event)
        })
    };
    let index = |t: usize, r: usize| t as u64 * INDEX_STRIDE + r as u64;
    let jobs: Vec<(usize, usize, u64)> = keys
        .iter()
        .flat_map(|&(k, t)| (0..runs).map(move |r| (k, t, index(t, r))))
        .collect();
    let first = run_jobs(what, &jobs)?;
    let mut per_point: Vec<Vec<sampling::LifetimeSample>> =
        first.chunks(runs).map(<[_]>::to_vec).collect();
    if let Some(goal) = stderr_goal {
        // The CV estimate moves as runs are added, so top up in rounds.
        for round in 1..=TOP_UP_ROUNDS {
            let mut extra = Vec::new();
            for (p, &(k, t)) in keys.iter().enumerate() {
                let have = per_point[p].len();
                let s = Summary::of(&per_point[p].iter().map(|s| s.lifetime).collect::<Vec<_>>());
                let needed =
                    ((s.std / s.mean / goal).powi(2).ceil() as usize).min(MAX_TOP_UP * runs);
                extra.extend((have..needed).map(|r| (p, (k, t, index(t, r)))));
            }
            if extra.is_empty() {
                break;
            }
            let jobs: Vec<(usize, usize, u64)> = extra.iter().map(|e| e.1).collect();
            let more = run_jobs(&format!("{what} (top-up {round})"), &jobs)?;
            for ((p, _), sample) in extra.iter().zip(more) {
                per_point[*p].push(sample);
            }
        }
    }
    Ok(lines(targets, &strengths, &per_point))
}

/// The strength of each spec's pattern, measured once (every spec must be one fixed
/// pattern).
fn pattern_strengths(
    specs: &[(f64, f64, Arc<thermofrac_model::Ensemble>)],
) -> Result<Vec<thermofrac_model::Strength>, ValidationError> {
    let mut backends = Backends::default();
    specs
        .iter()
        .map(|(_, _, ensemble)| {
            if ensemble.pattern() != PorosityEnsemble::Fixed {
                return Err(ValidationError::Unexpected(
                    "lifetime lines need a fixed-pattern ensemble".into(),
                ));
            }
            sampling::strength(&mut backends, ensemble, 0)
        })
        .collect()
}

/// The points of each spec's line from the runs `per_point` of its targets (spec by
/// spec, target by target), with the pattern's strength.
fn lines(
    targets: &[Vec<f64>],
    strengths: &[thermofrac_model::Strength],
    per_point: &[Vec<sampling::LifetimeSample>],
) -> Vec<Vec<Point>> {
    let mut points = per_point.iter();
    targets
        .iter()
        .zip(strengths)
        .map(|(ts, strength)| {
            ts.iter()
                .zip(points.by_ref())
                .map(|(&target, chunk)| Point {
                    target,
                    tau: Summary::of(&chunk.iter().map(|s| s.lifetime).collect::<Vec<_>>()),
                    clamped: chunk.iter().filter(|s| s.force == 0.0).count(),
                    critical_force: strength.critical_force,
                    modulus: strength.modulus,
                })
                .collect()
        })
        .collect()
}

/// The profile's targets usable at `(Φ, k_BT)`: `x ≤ ⟨F_c⟩²/(4⟨E⟩k_BT)`.
fn usable_targets(
    profile: &Profile,
    baseline: &Baseline,
    porosity: f64,
    kt: f64,
) -> Result<Vec<f64>, ValidationError> {
    let b = baseline.at(porosity)?;
    Ok(within_reach(
        &profile.targets,
        b.critical_force.mean,
        b.modulus.mean,
        kt,
    ))
}

/// The targets `x` up to half the `x` of `F0 = 0` (the largest a load can reach) for a
/// network of strength `critical_force` and modulus `modulus` at `k_BT = kt`.
pub(crate) fn within_reach(
    targets: &[f64],
    critical_force: f64,
    modulus: f64,
    kt: f64,
) -> Vec<f64> {
    let x_max = reduced_load(critical_force, modulus, kt, 0.0);
    targets
        .iter()
        .copied()
        .filter(|&x| x <= 0.5 * x_max)
        .collect()
}

/// The lifetime lines of Figs. 2–4, Section 5's comparison and the homogenisation
/// check: one fixed pattern per `(Φ, k_BT)` of Figs. 2 and 3, measured once.
#[derive(Debug, Clone)]
pub(crate) struct Lifetimes {
    /// One line per `(Φ, k_BT)`: Fig. 2's temperatures at Φ = 10%, then Fig. 3's pairs.
    pub(crate) lines: Vec<Line>,
    /// The ensemble in words, as every check on these lines states it.
    pub(crate) ensemble: String,
    /// Fig. 3b's fit of `g(Φ) = a + bΦ` through every temperature's slopes (`None`:
    /// the fit could not be made).
    pub(crate) single: Option<SinglePatternLaw>,
}

impl Lifetimes {
    /// Runs the lines on `lattice`, their targets from `baseline`.
    pub(crate) fn measure(
        profile: &Profile,
        runner: &Runner,
        baseline: &Baseline,
        lattice: &Arc<Lattice>,
    ) -> Result<Self, ValidationError> {
        let mut specs = Vec::new();
        let mut targets = Vec::new();
        for (phi, kt) in pairs() {
            let ts = usable_targets(profile, baseline, phi, kt)?;
            specs.push((
                phi,
                kt,
                sampling::ensemble(
                    lattice,
                    phi,
                    sample_seed(SEED, (1000.0 * phi).round() as u64),
                    PorosityEnsemble::Fixed,
                )?,
            ));
            targets.push(ts);
        }
        let points = measure(
            runner,
            "figs 2-4: lifetimes",
            &specs,
            &targets,
            profile.lifetime_runs,
            profile.lifetime_stderr,
        )?;
        let mut lines = Vec::new();
        for ((porosity, kt, _), points) in specs.iter().zip(points) {
            let fit = fit_points(&points).ok_or_else(|| {
                ValidationError::Unexpected(format!(
                    "no lifetime fit at Φ = {porosity}, k_BT = {kt}"
                ))
            })?;
            lines.push(Line {
                porosity: *porosity,
                kt: *kt,
                points,
                fit,
            });
        }
        let single = single_pattern_law(&lines);
        Ok(Self {
            lines,
            ensemble: ensemble_words(profile),
            single,
        })
    }
}

/// The `(Φ, k_BT)` of the lines: Fig. 2's, then Fig. 3's not already among them.
fn pairs() -> Vec<(f64, f64)> {
    let mut pairs: Vec<(f64, f64)> = FIG2_KT.iter().map(|&kt| (0.10, kt)).collect();
    for &phi in &FIG3_POROSITY {
        for &kt in &FIG3_KT {
            if !pairs.contains(&(phi, kt)) {
                pairs.push((phi, kt));
            }
        }
    }
    pairs
}

fn ensemble_words(profile: &Profile) -> String {
    format!(
        "One fixed {side}×{side} periodic porosity pattern per porosity (the same at every \
         temperature), noise redrawn; event-driven dynamics; F0 from the pattern's own F_c \
         and E so that (F_c − F0)²/(2E k_BT) equals the point's target; {runs} runs per \
         point; ⟨τ⟩ ± standard error, fitted as ln⟨τ⟩ (σ = stderr/⟨τ⟩). (With patterns \
         redrawn per run ⟨τ⟩ is dominated by rare long-lived samples and does not converge \
         at this sample size; Fig. 5 shows both ensembles.)",
        side = profile.lifetime_side,
        runs = profile.lifetime_runs
    )
}

/// The line at `(Φ, k_BT)`, if one was run.
pub(crate) fn line_at(lines: &[Line], porosity: f64, kt: f64) -> Option<&Line> {
    lines.iter().find(|l| l.porosity == porosity && l.kt == kt)
}

/// `(Φ, g, σ(g))` of Fig. 3's porosities at `k_BT = kt` (Fig. 3b's points of one
/// temperature).
pub(crate) fn g_of_porosity(lines: &[Line], kt: f64) -> Vec<(f64, f64, f64)> {
    FIG3_POROSITY
        .iter()
        .filter_map(|&phi| line_at(lines, phi, kt).map(|l| (phi, l.g().0, l.g().1)))
        .collect()
}

/// The weighted fit `g = a + bΦ` through Fig. 3b's points of every temperature.
fn single_pattern_law(lines: &[Line]) -> Option<SinglePatternLaw> {
    let all: Vec<(f64, f64, f64)> = FIG3_KT
        .iter()
        .flat_map(|&kt| g_of_porosity(lines, kt))
        .collect();
    let design: Vec<Vec<f64>> = all.iter().map(|p| vec![1.0, p.0]).collect();
    let ys: Vec<f64> = all.iter().map(|p| p.1).collect();
    let es: Vec<f64> = all.iter().map(|p| p.2).collect();
    let fit = weighted_least_squares(&design, &ys, &es);
    fit.as_ref().map(|f| {
        let (gamma, chi) = gamma_chi(f);
        SinglePatternLaw {
            law: Law {
                a: f.params[0],
                b: f.params[1],
            },
            gamma,
            chi,
            reduced_chi2: f.reduced_chi2(),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_report_slope_and_span() {
        let point = |target: f64, ln_tau: f64| Point {
            target,
            tau: Summary {
                mean: ln_tau.exp(),
                std: 0.0,
                stderr: 0.05 * ln_tau.exp(),
                n: 100,
            },
            clamped: 0,
            critical_force: 0.4,
            modulus: 0.8,
        };
        // ln⟨τ⟩ = 1 + 3x exactly.
        let points: Vec<Point> = [0.5, 1.0, 2.0]
            .iter()
            .map(|&x| point(x, 1.0 + 3.0 * x))
            .collect();
        let fit = fit_points(&points).unwrap();
        let line = Line {
            porosity: 0.1,
            kt: 0.01,
            points,
            fit,
        };
        assert!((line.g().0 - 3.0).abs() < 1e-12);
        assert!((line.decades() - 4.5 / std::f64::consts::LN_10).abs() < 1e-12);
    }
}
