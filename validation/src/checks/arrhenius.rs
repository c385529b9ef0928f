//! Checks 3–5 and 8 (Figs. 2, 3, 4 and Section 5's homogenisation): the lifetime law
//! `τ = τ0 exp(g(Φ)(F_c − F0)²/(2E k_BT))`, from one set of lifetime runs.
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
use super::{Checked, result};
use super::{cubic_law, disorder, quenched};
use crate::check::{CheckResult, Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use thermofrac_analysis::creep_figure::lifetime_figure;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lifetime::{Observation, Units, fit_lifetimes};
use thermofrac_analysis::lsq::{LinearFit, weighted_least_squares};
use thermofrac_analysis::stats::Summary;
use thermofrac_model::parameters::reduced_load;
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Dynamics, PorosityEnsemble};
use thermofrac_sweep::Backends;

/// Master seed of the lifetime runs (porosity Φ uses `sample_seed(SEED, round(1000 Φ))`,
/// so every temperature sees the same pattern).
const SEED: u64 = 3_001;
/// Master seed of the homogenised networks.
const HOMOGENEOUS_SEED: u64 = 8_001;
/// Targets of the homogenised network's own law, as fractions of the `x` of `F0 = 0`:
/// its lifetimes exceed a step only from x ≈ ln L² (about 7 at L = 50, where the `x` of
/// `F0 = 0` is about 15).
const HOMOGENISED_OWN_TARGETS: [f64; 5] = [0.5, 0.6, 0.7, 0.8, 0.9];
/// Fig. 2: Φ = 10% at these temperatures.
const FIG2_KT: [f64; 5] = [0.001, 0.002, 0.005, 0.01, 0.02];
/// Fig. 3: these porosities…
pub(crate) const FIG3_POROSITY: [f64; 4] = [0.05, 0.10, 0.20, 0.28];
/// … at these temperatures (Fig. 3b).
const FIG3_KT: [f64; 4] = [0.001, 0.005, 0.01, 0.02];
/// The paper's law `g = γ(χΦ + 1)`.
pub(crate) const PAPER_GAMMA: f64 = 0.75;
pub(crate) const PAPER_CHI: f64 = 27.6;
/// Homogenisation is checked at these porosities, at `k_BT = 0.01`.
const HOMOGENISED_POROSITY: [f64; 2] = [0.10, 0.20];
/// Relative tolerance for "the same g": L = 50 networks and the finite set of targets
/// leave prefactor effects of this order in a slope (stated before measuring).
pub(crate) const SAME_G: f64 = 0.10;

/// One lifetime point: a target `x` and its runs.
#[derive(Debug, Clone)]
pub(crate) struct Point {
    pub(crate) target: f64,
    pub(crate) tau: Summary,
    clamped: usize,
    /// `F_c` of the line's fixed pattern.
    pub(crate) critical_force: f64,
    /// `E` of the line's fixed pattern.
    pub(crate) modulus: f64,
}

impl Point {
    fn ln_tau(&self) -> f64 {
        self.tau.mean.ln()
    }

    /// `σ(ln⟨τ⟩) ≈ stderr/⟨τ⟩`.
    fn ln_err(&self) -> f64 {
        self.tau.stderr / self.tau.mean
    }
}

/// The points of one `(Φ, k_BT)` and the fit `ln⟨τ⟩ = ln τ0 + g x`.
#[derive(Debug, Clone)]
struct Line {
    porosity: f64,
    kt: f64,
    points: Vec<Point>,
    fit: LinearFit,
}

impl Line {
    fn g(&self) -> (f64, f64) {
        (self.fit.params[1], self.fit.error(1))
    }

    /// Markers with error bars and the fitted line, against `x_axis(target)`.
    fn series(&self, label: &str, colour: usize, x_axis: impl Fn(f64) -> f64) -> [Series; 2] {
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

    fn decades(&self) -> f64 {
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
    specs: &[(f64, f64, std::sync::Arc<thermofrac_model::Ensemble>)],
    targets: &[Vec<f64>],
    runs: usize,
    stderr_goal: Option<f64>,
) -> Result<Vec<Vec<Point>>, ValidationError> {
    // Every spec is one fixed pattern: its strength is measured once, not per run.
    let mut backends = Backends::default();
    let strengths = specs
        .iter()
        .map(|(_, _, ensemble)| {
            if ensemble.pattern() != PorosityEnsemble::Fixed {
                return Err(ValidationError::Unexpected(
                    "lifetime lines need a fixed-pattern ensemble".into(),
                ));
            }
            sampling::strength(&mut backends, ensemble, 0)
        })
        .collect::<Result<Vec<_>, _>>()?;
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
    let mut points = per_point.iter();
    Ok(targets
        .iter()
        .zip(&strengths)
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
        .collect())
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

/// Runs Figs. 2, 3, 4 and the homogenisation check.
pub fn run(
    profile: &Profile,
    runner: &Runner,
    baseline: &Baseline,
) -> Result<Checked, ValidationError> {
    let lattice = sampling::square(profile.lifetime_side)?;
    let mut pairs: Vec<(f64, f64)> = FIG2_KT.iter().map(|&kt| (0.10, kt)).collect();
    for &phi in &FIG3_POROSITY {
        for &kt in &FIG3_KT {
            if !pairs.contains(&(phi, kt)) {
                pairs.push((phi, kt));
            }
        }
    }
    let mut specs = Vec::new();
    let mut targets = Vec::new();
    for &(phi, kt) in &pairs {
        let ts = usable_targets(profile, baseline, phi, kt)?;
        specs.push((
            phi,
            kt,
            sampling::ensemble(
                &lattice,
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
            ValidationError::Unexpected(format!("no lifetime fit at Φ = {porosity}, k_BT = {kt}"))
        })?;
        lines.push(Line {
            porosity: *porosity,
            kt: *kt,
            points,
            fit,
        });
    }
    let ensemble = format!(
        "One fixed {side}×{side} periodic porosity pattern per porosity (the same at every \
         temperature), noise redrawn; event-driven dynamics; F0 from the pattern's own F_c \
         and E so that (F_c − F0)²/(2E k_BT) equals the point's target; {runs} runs per \
         point; ⟨τ⟩ ± standard error, fitted as ln⟨τ⟩ (σ = stderr/⟨τ⟩). (With patterns \
         redrawn per run ⟨τ⟩ is dominated by rare long-lived samples and does not converge \
         at this sample size; Fig. 5 shows both ensembles.)",
        side = profile.lifetime_side,
        runs = profile.lifetime_runs
    );
    let mut results = Vec::new();
    let mut figures = Vec::new();
    let (r, f) = fig2(&lines, &ensemble);
    results.push(r);
    figures.extend(f);
    let (r, f, single) = fig3(&lines, &ensemble);
    results.push(r);
    figures.extend(f);
    let ((r, f), porous) =
        quenched::fig3_law(profile, runner, &lattice, baseline, single.as_ref())?;
    results.extend(r);
    figures.extend(f);
    let (r, f) = disorder::versus_porosity(profile, runner, &lattice, &porous)?;
    results.extend(r);
    figures.extend(f);
    let (r, f) = cubic_law::run(profile, runner, &porous)?;
    results.extend(r);
    figures.extend(f);
    let law = single.map(|s| s.law);
    let (r, f) = fig4(profile, &lines, law, &ensemble);
    results.push(r);
    figures.push(f);
    let (r, f) = simulated_laws(&lines, &ensemble)?;
    results.push(r);
    figures.push(f);
    let (r, f) = homogenisation(profile, runner, &lattice, &lines)?;
    results.push(r);
    figures.push(f);
    Ok((results, figures))
}

/// Section 5's comparison on the simulations: eq. (3) against Pomeau's eq. (2), fitted
/// by the same code (`thermofrac fit`) to `ln⟨τ⟩` of the Fig. 3 points at `k_BT = 0.01`.
fn simulated_laws(
    lines: &[Line],
    ensemble: &str,
) -> Result<(CheckResult, Figure), ValidationError> {
    let kt = 0.01;
    let observations: Vec<Observation> = lines
        .iter()
        .filter(|l| l.kt == kt && FIG3_POROSITY.contains(&l.porosity))
        .flat_map(|l| {
            l.points
                .iter()
                .filter(|p| p.clamped == 0)
                .map(|p| Observation {
                    porosity: l.porosity,
                    stress: p.critical_force - (2.0 * p.modulus * kt * p.target).sqrt(),
                    kt,
                    lifetime: p.tau.mean,
                    log_lifetime: p.tau.mean.ln(),
                    strength: p.critical_force,
                    modulus: p.modulus,
                })
        })
        .collect();
    let fits = fit_lifetimes(&observations, Units::Model)
        .map_err(|e| ValidationError::Unexpected(format!("section 5 fits: {e}")))?;
    let parameter = |m: &thermofrac_analysis::lifetime::ModelFit, name: &str| {
        m.parameter(name)
            .map_or((f64::NAN, f64::NAN), |p| (p.value, p.stderr))
    };
    let (gamma, gamma_err) = parameter(&fits.activated, "gamma");
    let (chi, chi_err) = parameter(&fits.activated, "chi");
    let (big_gamma, big_gamma_err) = parameter(&fits.pomeau, "Gamma");
    let preferred = fits.delta_aic > 2.0;
    let measurements = vec![
        Measurement::new("γ (eq. 3, joint fit)", Some("0.75"), gamma, gamma_err),
        Measurement::new("χ (eq. 3, joint fit)", Some("27.6"), chi, chi_err),
        Measurement::new("Γ (eq. 2)", None, big_gamma, big_gamma_err),
        Measurement::exact("AIC(eq. 2) − AIC(eq. 3)", Some("> 2"), fits.delta_aic),
    ];
    let finding = format!(
        "On {} points, eq. (3) fits ln⟨τ⟩ with residual rms {:.2} and Pomeau's eq. (2) with \
         {:.2}; ΔAIC = {:.1}: {}. The joint fit gives γ = {gamma:.2} ± {gamma_err:.2}, \
         χ = {chi:.1} ± {chi_err:.1} (per-porosity slopes: fig3-law).",
        observations.len(),
        (fits.activated.rss / fits.activated.n as f64).sqrt(),
        (fits.pomeau.rss / fits.pomeau.n as f64).sqrt(),
        fits.delta_aic,
        if preferred {
            "eq. (3) is preferred, as the paper concludes"
        } else {
            "eq. (3) is not preferred"
        }
    );
    let figure = lifetime_figure("sec5_laws_simulated", &observations, &fits);
    Ok((
        result(
            "sec5-laws",
            "Section 5, applied to the simulations: the activated law eq. (1)/(3) describes \
             the lifetimes better than Pomeau's τ ≈ exp(Γ³E²/(k_BT F0⁴)), eq. (2).",
            ensemble,
            "both laws fitted (constrained least squares, clarabel) to ln⟨τ⟩ of the Fig. 3 \
             points at k_BT = 0.01; eq. (3) preferred when AIC(eq. 2) − AIC(eq. 3) > 2",
            measurements,
            Verdict::from(preferred, Verdict::DiffersFromPaper),
            finding,
            &["sec5_laws_simulated"],
        ),
        figure,
    ))
}

/// Weighted mean of values with errors and whether each lies within 3σ or `SAME_G` of it.
fn consistent(values: &[(f64, f64)]) -> (f64, f64, bool) {
    let w: f64 = values.iter().map(|(_, e)| 1.0 / (e * e)).sum();
    let mean = values.iter().map(|(v, e)| v / (e * e)).sum::<f64>() / w;
    let ok = values
        .iter()
        .all(|(v, e)| (v - mean).abs() <= (3.0 * e).max(SAME_G * mean.abs()));
    (mean, w.sqrt().recip(), ok)
}

fn fig2(lines: &[Line], ensemble: &str) -> (CheckResult, Vec<Figure>) {
    let fig2: Vec<&Line> = lines
        .iter()
        .filter(|l| l.porosity == 0.10 && FIG2_KT.contains(&l.kt))
        .collect();
    let mut measurements = Vec::new();
    let mut gs = Vec::new();
    let mut series_a = Vec::new();
    let mut alpha_points = Vec::new();
    for (c, line) in fig2.iter().enumerate() {
        let (g, ge) = line.g();
        let (alpha, alpha_err) = (g / (2.0 * line.kt), ge / (2.0 * line.kt));
        gs.push((g, ge));
        alpha_points.push((1.0 / (2.0 * line.kt), alpha, alpha_err));
        measurements.push(Measurement::new(
            format!("α at k_BT = {}", line.kt),
            None,
            alpha,
            alpha_err,
        ));
        measurements.push(Measurement::new(
            format!("g = 2k_BT α at k_BT = {}", line.kt),
            Some("T-independent"),
            g,
            ge,
        ));
        measurements.push(Measurement::exact(
            format!("decades of ⟨τ⟩ spanned at k_BT = {}", line.kt),
            Some("≥ 2"),
            line.decades(),
        ));
        series_a.extend(line.series(&format!("k_BT = {}", line.kt), c, |x| 2.0 * line.kt * x));
    }
    let (g_mean, g_err, same) = consistent(&gs);
    // Fig. 2b: α = g · (1/(2k_BT)), a line through the origin.
    let design: Vec<Vec<f64>> = alpha_points.iter().map(|p| vec![p.0]).collect();
    let ys: Vec<f64> = alpha_points.iter().map(|p| p.1).collect();
    let es: Vec<f64> = alpha_points.iter().map(|p| p.2).collect();
    let slope = weighted_least_squares(&design, &ys, &es);
    let mut series_b = vec![Series::points(
        "α per temperature",
        alpha_points.iter().map(|p| (p.0, p.1)).collect(),
        Some(es.clone()),
        0,
    )];
    if let Some(fit) = &slope {
        let x_max = alpha_points.iter().map(|p| p.0).fold(0.0, f64::max);
        series_b.push(Series::line(
            &format!("α = g/(2k_BT), g = {:.2}", fit.params[0]),
            vec![(0.0, 0.0), (x_max, fit.params[0] * x_max)],
            1,
        ));
        measurements.push(Measurement::new(
            "g from the slope of Fig. 2b",
            None,
            fit.params[0],
            fit.error(0),
        ));
    }
    measurements.push(Measurement::new("weighted mean g", None, g_mean, g_err));
    let min_decades = fig2.iter().map(|l| l.decades()).fold(f64::MAX, f64::min);
    let figures = vec![
        Figure::single(
            "fig2a_lifetime_vs_load",
            "Fig. 2a: mean lifetime against (F_c − F0)²/E at Φ = 10% for each temperature, with \
             the weighted fits ln⟨τ⟩ = ln τ0 + α (F_c − F0)²/E.",
            Panel {
                title: "Fig. 2a — Φ = 10%".into(),
                x: Axis::linear("(F_c − F0)² / E (units of f_c²/k)"),
                y: Axis::log("mean lifetime <τ> (steps)"),
                series: series_a,
            },
        ),
        Figure::single(
            "fig2b_alpha",
            "Fig. 2b: fitted slope α against 1/(2k_BT); a line through the origin has slope g.",
            Panel {
                title: "Fig. 2b — α = g / (2 k_BT)".into(),
                x: Axis::linear("1 / (2 k_BT) (units of 1/f_c²)"),
                y: Axis::linear("α (units of k/f_c²)"),
                series: series_b,
            },
        ),
    ];
    let finding = format!(
        "g per temperature: {}; weighted mean {g_mean:.3} ± {g_err:.3}. {}. Smallest span: \
         {min_decades:.1} decades of ⟨τ⟩.",
        gs.iter()
            .zip(&fig2)
            .map(|((g, e), l)| format!("{g:.2} ± {e:.2} (k_BT = {})", l.kt))
            .collect::<Vec<_>>()
            .join(", "),
        if same {
            "All agree within 3σ or 10%: ln τ is linear in (F_c − F0)²/E with α ∝ 1/k_BT"
                .to_string()
        } else {
            format!(
                "They do not all agree within 3σ or 10%: g goes from {:.2} at k_BT = {} to \
                 {:.2} at k_BT = {}",
                gs[0].0,
                fig2[0].kt,
                gs[gs.len() - 1].0,
                fig2[fig2.len() - 1].kt
            )
        }
    );
    (
        result(
            "fig2",
            "At Φ = 10%, ln τ is linear in (F_c − F0)²/E for every k_BT ∈ {0.001 … 0.02}, with \
             slope α = g/(2k_BT) (Fig. 2).",
            ensemble,
            "Each temperature's g = 2k_BT α lies within 3σ (its own fit error) or 10% of the \
             weighted mean (10%: finite L = 50 and the prefactor's load dependence bend the \
             lines at that level).",
            measurements,
            Verdict::from(same, Verdict::DiffersFromPaper),
            finding,
            &["fig2a_lifetime_vs_load", "fig2b_alpha"],
        ),
        figures,
    )
}

/// `γ = a` and `χ = b/a` of a fit `g = a + bΦ`, each with its standard error (χ's
/// by the delta method, with the covariance of `a` and `b`).
pub(crate) fn gamma_chi(f: &LinearFit) -> ((f64, f64), (f64, f64)) {
    let (a, b) = (f.params[0], f.params[1]);
    let (sa, sb, cab) = (f.error(0), f.error(1), f.covariance[0][1]);
    let chi = b / a;
    let chi_err = ((sb / a).powi(2) + (b * sa / (a * a)).powi(2) - 2.0 * b * cab / a.powi(3))
        .max(0.0)
        .sqrt();
    ((a, sa), (chi, chi_err))
}

/// The fitted law `g = a + bΦ` (`γ = a`, `χ = b/a`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Law {
    pub(crate) a: f64,
    pub(crate) b: f64,
}

impl Law {
    pub(crate) fn g(&self, porosity: f64) -> f64 {
        self.a + self.b * porosity
    }
}

/// The one-pattern-per-porosity fit of `g(Φ) = a + bΦ` over every temperature (the
/// law `fig3-law` measured before its quenched average; kept beside it).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SinglePatternLaw {
    /// The fitted law.
    pub(crate) law: Law,
    /// `γ ± σ`.
    pub(crate) gamma: (f64, f64),
    /// `χ ± σ`.
    pub(crate) chi: (f64, f64),
    /// `χ²/dof`.
    pub(crate) reduced_chi2: f64,
}

fn fig3(lines: &[Line], ensemble: &str) -> (CheckResult, Vec<Figure>, Option<SinglePatternLaw>) {
    let at = |phi: f64, kt: f64| lines.iter().find(|l| l.porosity == phi && l.kt == kt);
    // Fig. 3a: k_BT = 0.01.
    let mut series_a = Vec::new();
    let mut measurements = Vec::new();
    for (c, &phi) in FIG3_POROSITY.iter().enumerate() {
        let Some(line) = at(phi, 0.01) else { continue };
        let (g, ge) = line.g();
        measurements.push(Measurement::new(
            format!("g at Φ = {phi:.2}, k_BT = 0.01"),
            Some(&format!("{:.2}", PAPER_GAMMA * (PAPER_CHI * phi + 1.0))),
            g,
            ge,
        ));
        series_a.extend(line.series(&format!("Φ = {:.0}%", 100.0 * phi), c, |x| x));
    }
    // Fig. 3b: g(Φ) at each temperature; T-independence per porosity.
    let mut series_b = Vec::new();
    let mut all = Vec::new();
    let mut independent = true;
    let mut spread = Vec::new();
    for (c, &kt) in FIG3_KT.iter().enumerate() {
        let pts: Vec<(f64, f64, f64)> = FIG3_POROSITY
            .iter()
            .filter_map(|&phi| at(phi, kt).map(|l| (phi, l.g().0, l.g().1)))
            .collect();
        series_b.push(Series::points(
            &format!("k_BT = {kt}"),
            pts.iter().map(|p| (p.0, p.1)).collect(),
            Some(pts.iter().map(|p| p.2).collect()),
            c,
        ));
        all.extend(pts);
    }
    for &phi in &FIG3_POROSITY {
        let gs: Vec<(f64, f64)> = FIG3_KT
            .iter()
            .filter_map(|&kt| at(phi, kt))
            .map(Line::g)
            .collect();
        let (mean, _, ok) = consistent(&gs);
        independent &= ok;
        let (lo, hi) = gs.iter().fold((f64::MAX, f64::MIN), |(a, b), (g, _)| {
            (a.min(*g), b.max(*g))
        });
        spread.push(format!(
            "Φ = {:.0}%: {lo:.2}…{hi:.2} (mean {mean:.2})",
            100.0 * phi
        ));
    }
    let design: Vec<Vec<f64>> = all.iter().map(|p| vec![1.0, p.0]).collect();
    let ys: Vec<f64> = all.iter().map(|p| p.1).collect();
    let es: Vec<f64> = all.iter().map(|p| p.2).collect();
    let fit = weighted_least_squares(&design, &ys, &es);
    let law = fit.as_ref().map(|f| Law {
        a: f.params[0],
        b: f.params[1],
    });
    let grid = |law: Law| {
        (0..=30)
            .map(|k| k as f64 / 100.0)
            .map(|p| (p, law.g(p)))
            .collect::<Vec<_>>()
    };
    if let Some(law) = law {
        series_b.push(Series::line(
            &format!("fit: g = {:.2} + {:.2} Φ", law.a, law.b),
            grid(law),
            5,
        ));
    }
    series_b.push(Series::line(
        "paper: g = 0.75 (27.6 Φ + 1)",
        grid(Law {
            a: PAPER_GAMMA,
            b: PAPER_GAMMA * PAPER_CHI,
        }),
        6,
    ));
    let figures = vec![
        Figure::single(
            "fig3a_lifetime_vs_porosity",
            "Fig. 3a: mean lifetime against (F_c − F0)²/(2E k_BT) at k_BT = 0.01 for each \
             porosity, with weighted fits; the slope is g(Φ).",
            Panel {
                title: "Fig. 3a — k_BT = 0.01".into(),
                x: Axis::linear("(F_c − F0)² / (2 E k_BT)"),
                y: Axis::log("mean lifetime <τ> (steps)"),
                series: series_a,
            },
        ),
        Figure::single(
            "fig3b_g_of_porosity",
            "Fig. 3b: g(Φ) at four temperatures, the weighted linear fit g = γ(χΦ + 1) and the \
             paper's law.",
            Panel {
                title: "Fig. 3b — g(Φ)".into(),
                x: Axis::linear("porosity Φ"),
                y: Axis::linear("g (dimensionless)"),
                series: series_b,
            },
        ),
    ];
    let t_check = result(
        "fig3",
        "τ ≈ exp(g(Φ)(F_c − F0)²/(2E k_BT)) at k_BT = 0.01 for Φ ∈ {5, 10, 20, 28}%, and g(Φ) \
         does not depend on k_BT (Fig. 3).",
        ensemble,
        "At every porosity, each temperature's g lies within 3σ or 10% of their weighted mean.",
        measurements,
        Verdict::from(independent, Verdict::DiffersFromPaper),
        format!(
            "Range of g over k_BT ∈ {{0.001, 0.005, 0.01, 0.02}}: {}.",
            spread.join("; ")
        ),
        &["fig3a_lifetime_vs_porosity", "fig3b_g_of_porosity"],
    );
    let single = fit.as_ref().zip(law).map(|(f, law)| {
        let (gamma, chi) = gamma_chi(f);
        SinglePatternLaw {
            law,
            gamma,
            chi,
            reduced_chi2: f.reduced_chi2(),
        }
    });
    (t_check, figures, single)
}

fn fig4(
    profile: &Profile,
    lines: &[Line],
    law: Option<Law>,
    ensemble: &str,
) -> (CheckResult, Figure) {
    let law = law.unwrap_or(Law {
        a: PAPER_GAMMA,
        b: PAPER_GAMMA * PAPER_CHI,
    });
    let mut series = Vec::new();
    let (mut ss_res, mut ss_tot, mut count) = (0.0, 0.0, 0usize);
    let mut all_y = Vec::new();
    let mut worst_stderr = 0.0f64;
    let mut clamped = 0;
    for (c, line) in lines.iter().enumerate() {
        let g = law.g(line.porosity);
        // ln τ0 of the line given g(Φ): weighted mean of ln⟨τ⟩ − g x.
        let w: f64 = line.points.iter().map(|p| p.ln_err().powi(-2)).sum();
        let ln_tau0 = line
            .points
            .iter()
            .map(|p| (p.ln_tau() - g * p.target) * p.ln_err().powi(-2))
            .sum::<f64>()
            / w;
        let pts: Vec<(f64, f64)> = line
            .points
            .iter()
            .map(|p| (g * p.target, (p.ln_tau() - ln_tau0).exp()))
            .collect();
        for (p, &(x, y)) in line.points.iter().zip(&pts) {
            ss_res += (y.ln() - x).powi(2);
            all_y.push(y.ln());
            count += 1;
            worst_stderr = worst_stderr.max(p.tau.stderr / p.tau.mean);
            clamped += p.clamped;
        }
        series.push(Series::points(
            &format!("Φ = {:.0}%, k_BT = {}", 100.0 * line.porosity, line.kt),
            pts,
            None,
            c,
        ));
    }
    let mean_y = all_y.iter().sum::<f64>() / all_y.len() as f64;
    for y in &all_y {
        ss_tot += (y - mean_y).powi(2);
    }
    let r2 = 1.0 - ss_res / ss_tot;
    let rms = (ss_res / count as f64).sqrt();
    let x_max = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold(0.0, f64::max);
    series.push(Series::line(
        "τ/τ0 = exp(x)",
        (0..=20)
            .map(|k| x_max * k as f64 / 20.0)
            .map(|x| (x, x.exp()))
            .collect(),
        6,
    ));
    // Legends of 17 series would hide the data: keep the line's only.
    for s in series.iter_mut().take(lines.len()) {
        s.label.clear();
    }
    let holds = r2 >= 0.95;
    let figure = Figure::single(
        "fig4_collapse",
        "Fig. 4: every lifetime point (all porosities and temperatures) as τ/τ0 against \
         g(Φ)(F_c − F0)²/(2E k_BT) with the fitted g(Φ) law and each line's τ0.",
        Panel {
            title: "Fig. 4 — collapse on eq. (1)".into(),
            x: Axis::linear("g(Φ) (F_c − F0)² / (2 E k_BT)"),
            y: Axis::log("<τ> / τ0"),
            series,
        },
    );
    (
        result(
            "fig4",
            "All runs collapse on τ/τ0 = exp(g(Φ)(F_c − F0)²/(2E k_BT)) (eq. 1, Fig. 4).",
            ensemble,
            "R² ≥ 0.95 of ln(⟨τ⟩/τ0) about the line y = x, using the fitted linear g(Φ) and one \
             τ0 per (Φ, k_BT).",
            vec![
                Measurement::exact("R² about eq. (1)", Some("collapse"), r2),
                Measurement::exact("rms deviation in ln τ", None, rms),
                Measurement::exact("points", None, count as f64),
                Measurement::exact(
                    "largest stderr/⟨τ⟩ of a point",
                    Some(if profile.name == "full" {
                        "< 0.05"
                    } else {
                        "—"
                    }),
                    worst_stderr,
                ),
                Measurement::exact("runs with F0 clamped at 0", None, clamped as f64),
            ],
            Verdict::from(holds, Verdict::DiffersFromPaper),
            format!(
                "R² = {r2:.3}, rms deviation {rms:.2} in ln τ over {count} points; largest \
                 relative standard error of ⟨τ⟩ {:.1}%.",
                100.0 * worst_stderr
            ),
            &["fig4_collapse"],
        ),
        figure,
    )
}

fn homogenisation(
    profile: &Profile,
    runner: &Runner,
    lattice: &std::sync::Arc<thermofrac_model::Lattice>,
    lines: &[Line],
) -> Result<(CheckResult, Figure), ValidationError> {
    let kt = 0.01;
    let mut specs = Vec::new();
    let mut targets = Vec::new();
    let mut porous = Vec::new();
    for (k, &phi) in HOMOGENISED_POROSITY.iter().enumerate() {
        let line = lines
            .iter()
            .find(|l| l.porosity == phi && l.kt == kt)
            .ok_or_else(|| ValidationError::Unexpected(format!("no lifetime line at Φ = {phi}")))?;
        let threshold = line.points[0].critical_force;
        specs.push((
            phi,
            kt,
            sampling::uniform_threshold_ensemble(
                lattice,
                threshold,
                sample_seed(HOMOGENEOUS_SEED, k as u64),
            )?,
        ));
        targets.push(line.points.iter().map(|p| p.target).collect::<Vec<_>>());
        porous.push(line);
    }
    let homogeneous = measure(
        runner,
        "homogenised networks",
        &specs,
        &targets,
        profile.lifetime_runs,
        profile.lifetime_stderr,
    )?;
    // The homogenised network's own law ln τ = ln τ0 + a x, on the targets where its
    // lifetimes are longer than a step: with E = 1 and f_c = F_c, x = ((F_c − F0)/σ)²/2,
    // and the hazard of its ~L² loaded springs makes ln τ ≈ x − ln L² + O(ln x).
    let own_targets: Vec<Vec<f64>> = specs
        .iter()
        .zip(&porous)
        .map(|(_, line)| {
            let threshold = line.points[0].critical_force;
            let x_max = reduced_load(threshold, 1.0, kt, 0.0);
            HOMOGENISED_OWN_TARGETS
                .iter()
                .map(|f| (100.0 * f * x_max).round() / 100.0)
                .collect()
        })
        .collect();
    let own = measure(
        runner,
        "homogenised networks (own x)",
        &specs,
        &own_targets,
        profile.lifetime_runs,
        profile.lifetime_stderr,
    )?;
    let mut measurements = Vec::new();
    let mut series = Vec::new();
    let mut holds = true;
    let mut notes = Vec::new();
    for (k, ((p, h), o)) in porous.iter().zip(&homogeneous).zip(&own).enumerate() {
        let (gp, gpe) = p.g();
        let (gh, ghe) = fit_points(h).map_or((f64::NAN, f64::NAN), |f| (f.params[1], f.error(1)));
        let (a, ae) = fit_points(o).map_or((f64::NAN, f64::NAN), |f| (f.params[1], f.error(1)));
        let d: Vec<f64> = p
            .points
            .iter()
            .zip(h)
            .map(|(a, b)| a.ln_tau() - b.ln_tau())
            .collect();
        let rms = (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt();
        let mean_ratio = (d.iter().sum::<f64>() / d.len() as f64).exp();
        // A NaN slope (homogenised lifetimes without spread) fails the comparison.
        let ok = (gp / a - 1.0).abs() <= 0.2 && rms <= std::f64::consts::LN_2;
        holds &= ok;
        let phi = HOMOGENISED_POROSITY[k];
        measurements.push(Measurement::new(
            format!("g porous, Φ = {phi:.2}"),
            None,
            gp,
            gpe,
        ));
        let threshold = p.points[0].critical_force;
        measurements.push(Measurement::new(
            format!("g homogenised, f_c = F_c = {threshold:.3}"),
            None,
            gh,
            ghe,
        ));
        measurements.push(Measurement::exact(
            format!("rms ln(⟨τ⟩_porous/⟨τ⟩_homogenised), Φ = {phi:.2}"),
            Some("≈ 0"),
            rms,
        ));
        let (x_lo, x_hi) = own_targets[k]
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
        measurements.push(Measurement::new(
            format!("a of the homogenised network on its own x = {x_lo}…{x_hi}, Φ = {phi:.2}"),
            None,
            a,
            ae,
        ));
        // σ(g/a) by the delta method (g and a measured on independent runs).
        let ratio_err = (gp / a) * ((gpe / gp).powi(2) + (ae / a).powi(2)).sqrt();
        measurements.push(Measurement::new(
            format!("g(Φ)/a, Φ = {phi:.2}"),
            Some("1 (same law)"),
            gp / a,
            ratio_err,
        ));
        let (h_lo, h_hi) = h.iter().fold((f64::MAX, f64::MIN), |(a, b), q| {
            (a.min(q.tau.mean), b.max(q.tau.mean))
        });
        notes.push(format!(
            "Φ = {:.0}%: g {gp:.2} (porous) vs {} (homogenised at the same x; its ⟨τ⟩ runs from \
             {h_lo:.3} to {h_hi:.3} steps{}), porous lifetimes {mean_ratio:.3e}× the homogenised \
             ones on average (rms Δln τ {rms:.2}); on its own range x = {x_lo}…{x_hi} the \
             homogenised network has a = {a:.2} ± {ae:.2}, so g/a = {:.2} ± {ratio_err:.2}",
            100.0 * phi,
            if gh.is_finite() {
                format!("{gh:.2}")
            } else {
                "no slope".into()
            },
            if h_hi <= 1.0 {
                ": every run fails in its first step"
            } else {
                ""
            },
            gp / a
        ));
        for (points, (label, c)) in [
            (&p.points, ("porous", 2 * k)),
            (h, ("homogenised", 2 * k + 1)),
        ] {
            series.push(Series::points(
                &format!("Φ = {:.0}% {label}", 100.0 * phi),
                points.iter().map(|q| (q.target, q.tau.mean)).collect(),
                Some(points.iter().map(|q| q.tau.stderr).collect()),
                c,
            ));
        }
    }
    let figure = Figure::single(
        "homogenisation",
        "Section 5: lifetimes of porous networks and of intact networks whose thresholds all \
         equal the porous ⟨F_c⟩, at matched (F_c − F0)²/(2E k_BT), k_BT = 0.01.",
        Panel {
            title: "Homogenisation — porous vs uniform thresholds".into(),
            x: Axis::linear("(F_c − F0)² / (2 E k_BT)"),
            y: Axis::log("mean lifetime <τ> (steps)"),
            series,
        },
    );
    Ok((
        result(
            "homogenisation",
            "A porous network behaves like a homogeneous one whose thresholds all equal its F_c: \
             same lifetime law (Section 5).",
            &format!(
                "Porous: the Fig. 3 runs at k_BT = 0.01. Homogenised: one intact {side}×{side} \
                 network (E = 1) with every threshold equal to the porous pattern's F_c, noise redrawn, \
                 {runs} runs per point at the same targets.",
                side = profile.lifetime_side,
                runs = profile.lifetime_runs
            ),
            "The same law: the porous g(Φ) within 20% of the homogenised network's slope a \
             (each on the x where its lifetimes are measurable), and the lifetimes at matched x \
             within a factor 2 (rms of Δln⟨τ⟩ ≤ ln 2).",
            measurements,
            Verdict::from(holds, Verdict::DiffersFromPaper),
            format!(
                "{}. {}",
                notes.join("; "),
                if holds {
                    "The homogenised network reproduces the porous lifetimes."
                } else {
                    "The homogenised network does not reproduce the porous lifetimes within \
                     the criterion."
                }
            ),
            &["homogenisation"],
        ),
        figure,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consistency_uses_three_sigma_or_ten_percent() {
        // Weighted mean of equal-error values is their mean.
        let (mean, err, ok) = consistent(&[(1.0, 0.1), (1.2, 0.1)]);
        assert!((mean - 1.1).abs() < 1e-12 && (err - 0.1 / 2f64.sqrt()).abs() < 1e-12);
        assert!(ok);
        // 10% apart with tiny errors: within the 10% tolerance of the mean.
        assert!(consistent(&[(1.0, 1e-3), (1.09, 1e-3)]).2);
        // 30% apart with tiny errors: inconsistent.
        assert!(!consistent(&[(1.0, 1e-3), (1.3, 1e-3)]).2);
    }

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
