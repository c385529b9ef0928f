//! Checks 3–5 (Figs. 2, 3 and 4) and Section 5's comparison of the laws on the
//! simulations: the lifetime law `τ = τ0 exp(g(Φ)(F_c − F0)²/(2E k_BT))`, all read off
//! one set of lifetime runs (`lifetimes::Lifetimes`, measured once through the context; its
//! module says how the ensemble and loads are chosen).

use super::context::{Check, Checked, Context, result};
use super::laws::{Law, consistent};
use super::lifetimes::{Lifetimes, Line, g_of_porosity, line_at};
use super::paper::{FIG2_KT, FIG3_KT, FIG3_POROSITY, PAPER_CHI, PAPER_GAMMA};
use crate::check::{CheckResult, Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use thermofrac_analysis::creep_figure::lifetime_figure;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lifetime::{Observation, Units, fit_lifetimes};
use thermofrac_analysis::lsq::weighted_least_squares;

/// Fig. 2 (`fig2`): at Φ = 10%, `ln τ` is linear in `(F_c − F0)²/E` at every
/// temperature, with slope `α = g/(2k_BT)`.
pub struct Fig2;

impl Check for Fig2 {
    fn ids(&self) -> &'static [&'static str] {
        &["fig2"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        let lifetimes = context.lifetimes()?;
        let (check, figures) = fig2(&lifetimes.lines, &lifetimes.ensemble);
        Ok((vec![check], figures))
    }
}

/// Fig. 3 (`fig3`): `g(Φ)` at Fig. 3's porosities, independent of the temperature.
pub struct Fig3;

impl Check for Fig3 {
    fn ids(&self) -> &'static [&'static str] {
        &["fig3"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        let lifetimes = context.lifetimes()?;
        let (check, figures) = fig3(lifetimes);
        Ok((vec![check], figures))
    }
}

/// Fig. 4 (`fig4`): every line collapses on eq. (1) with the fitted `g(Φ)` law.
pub struct Fig4;

impl Check for Fig4 {
    fn ids(&self) -> &'static [&'static str] {
        &["fig4"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        let lifetimes = context.lifetimes()?;
        let law = lifetimes.single.map(|s| s.law);
        let (check, figure) = fig4(context.profile, &lifetimes.lines, law, &lifetimes.ensemble);
        Ok((vec![check], vec![figure]))
    }
}

/// Section 5 on the simulations (`sec5-laws`): eq. (3) against Pomeau's eq. (2).
pub struct Sec5Laws;

impl Check for Sec5Laws {
    fn ids(&self) -> &'static [&'static str] {
        &["sec5-laws"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        let lifetimes = context.lifetimes()?;
        let (check, figure) = simulated_laws(&lifetimes.lines, &lifetimes.ensemble)?;
        Ok((vec![check], vec![figure]))
    }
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

fn fig2(lines: &[Line], ensemble: &str) -> (CheckResult, Vec<Figure>) {
    let fig2: Vec<&Line> = lines
        .iter()
        .filter(|l| l.porosity == 0.10 && FIG2_KT.contains(&l.kt))
        .collect();
    let mut measurements = Vec::new();
    let (gs, series_a, alpha_points) = fig2a(&fig2, &mut measurements);
    let (g_mean, g_err, same) = consistent(&gs);
    let series_b = fig2b(&alpha_points, &mut measurements);
    measurements.push(Measurement::new("weighted mean g", None, g_mean, g_err));
    let min_decades = fig2.iter().map(|l| l.decades()).fold(f64::MAX, f64::min);
    let figures = fig2_figures(series_a, series_b);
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

/// Fig. 2a: per temperature, `α`, `g = 2k_BT α` and the span of `⟨τ⟩` (pushed onto
/// `measurements`); returns the `(g, σ)`, the series and the points `(1/(2k_BT), α, σ)`.
#[allow(clippy::type_complexity)]
fn fig2a(
    fig2: &[&Line],
    measurements: &mut Vec<Measurement>,
) -> (Vec<(f64, f64)>, Vec<Series>, Vec<(f64, f64, f64)>) {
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
    (gs, series_a, alpha_points)
}

/// Fig. 2b: `α = g · (1/(2k_BT))`, a line through the origin; its slope `g` is pushed
/// onto `measurements` when the fit can be made.
fn fig2b(alpha_points: &[(f64, f64, f64)], measurements: &mut Vec<Measurement>) -> Vec<Series> {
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
    series_b
}

fn fig2_figures(series_a: Vec<Series>, series_b: Vec<Series>) -> Vec<Figure> {
    vec![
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
    ]
}

fn fig3(lifetimes: &Lifetimes) -> (CheckResult, Vec<Figure>) {
    let lines = &lifetimes.lines;
    let mut measurements = Vec::new();
    let series_a = fig3a(lines, &mut measurements);
    let (independent, spread) = temperature_independence(lines);
    let series_b = fig3b(lines, lifetimes.single.map(|s| s.law));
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
        &lifetimes.ensemble,
        "At every porosity, each temperature's g lies within 3σ or 10% of their weighted mean.",
        measurements,
        Verdict::from(independent, Verdict::DiffersFromPaper),
        format!(
            "Range of g over k_BT ∈ {{0.001, 0.005, 0.01, 0.02}}: {}.",
            spread.join("; ")
        ),
        &["fig3a_lifetime_vs_porosity", "fig3b_g_of_porosity"],
    );
    (t_check, figures)
}

/// Fig. 3a: `g` at each porosity at `k_BT = 0.01` beside the paper's (pushed onto
/// `measurements`), and the lines' series.
fn fig3a(lines: &[Line], measurements: &mut Vec<Measurement>) -> Vec<Series> {
    let mut series_a = Vec::new();
    for (c, &phi) in FIG3_POROSITY.iter().enumerate() {
        let Some(line) = line_at(lines, phi, 0.01) else {
            continue;
        };
        let (g, ge) = line.g();
        measurements.push(Measurement::new(
            format!("g at Φ = {phi:.2}, k_BT = 0.01"),
            Some(&format!("{:.2}", PAPER_GAMMA * (PAPER_CHI * phi + 1.0))),
            g,
            ge,
        ));
        series_a.extend(line.series(&format!("Φ = {:.0}%", 100.0 * phi), c, |x| x));
    }
    series_a
}

/// Whether, at every porosity, each temperature's `g` is consistent with their mean,
/// and the range of `g` per porosity in words.
fn temperature_independence(lines: &[Line]) -> (bool, Vec<String>) {
    let mut independent = true;
    let mut spread = Vec::new();
    for &phi in &FIG3_POROSITY {
        let gs: Vec<(f64, f64)> = FIG3_KT
            .iter()
            .filter_map(|&kt| line_at(lines, phi, kt))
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
    (independent, spread)
}

/// Fig. 3b: `g(Φ)` at each temperature, the fitted law `law` and the paper's.
fn fig3b(lines: &[Line], law: Option<Law>) -> Vec<Series> {
    let mut series_b = Vec::new();
    for (c, &kt) in FIG3_KT.iter().enumerate() {
        let pts = g_of_porosity(lines, kt);
        series_b.push(Series::points(
            &format!("k_BT = {kt}"),
            pts.iter().map(|p| (p.0, p.1)).collect(),
            Some(pts.iter().map(|p| p.2).collect()),
            c,
        ));
    }
    if let Some(law) = law {
        series_b.push(Series::line(
            &format!("fit: g = {:.2} + {:.2} Φ", law.a, law.b),
            law.grid(),
            5,
        ));
    }
    series_b.push(Series::line(
        "paper: g = 0.75 (27.6 Φ + 1)",
        Law {
            a: PAPER_GAMMA,
            b: PAPER_GAMMA * PAPER_CHI,
        }
        .grid(),
        6,
    ));
    series_b
}

/// Every lifetime point as `(g(Φ) x, ⟨τ⟩/τ0)`, one `τ0` per line, and how well the
/// points lie on `τ/τ0 = exp(x)`.
struct Collapse {
    /// One series per line (unlabelled), then the line `exp(x)`.
    series: Vec<Series>,
    /// `R²` of `ln(⟨τ⟩/τ0)` about `y = x`.
    r2: f64,
    /// rms deviation in `ln τ`.
    rms: f64,
    /// Points.
    count: usize,
    /// Largest `stderr/⟨τ⟩` of a point.
    worst_stderr: f64,
    /// Runs with `F0` clamped at 0.
    clamped: usize,
}

fn collapse(lines: &[Line], law: Law) -> Collapse {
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
    Collapse {
        series,
        r2,
        rms,
        count,
        worst_stderr,
        clamped,
    }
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
    let Collapse {
        series,
        r2,
        rms,
        count,
        worst_stderr,
        clamped,
    } = collapse(lines, law);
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
