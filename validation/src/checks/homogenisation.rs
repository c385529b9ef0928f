//! Section 5's homogenisation (`homogenisation`): a porous network against an intact
//! one whose thresholds all equal the porous pattern's `F_c`, at the same targets `x`
//! (the Fig. 3 lines at `k_BT = 0.01`) and on the homogenised network's own range.

use super::context::{Check, Checked, Context, result};
use super::lifetimes::{Line, Point, fit_points, measure};
use crate::check::{CheckResult, Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_model::Lattice;
use thermofrac_model::parameters::reduced_load;
use thermofrac_model::rng::sample_seed;

/// Master seed of the homogenised networks.
const HOMOGENEOUS_SEED: u64 = 8_001;
/// Targets of the homogenised network's own law, as fractions of the `x` of `F0 = 0`:
/// its lifetimes exceed a step only from x ≈ ln L² (about 7 at L = 50, where the `x` of
/// `F0 = 0` is about 15).
const HOMOGENISED_OWN_TARGETS: [f64; 5] = [0.5, 0.6, 0.7, 0.8, 0.9];
/// Homogenisation is checked at these porosities, at `k_BT = 0.01`.
const HOMOGENISED_POROSITY: [f64; 2] = [0.10, 0.20];

/// The homogenisation check, on the lifetime lines of Figs. 2–4.
pub struct Homogenisation;

impl Check for Homogenisation {
    fn ids(&self) -> &'static [&'static str] {
        &["homogenisation"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        let lattice = context.lifetime_lattice()?;
        let lines = &context.lifetimes()?.lines;
        let (check, figure) = homogenisation(context.profile, context.runner, lattice, lines)?;
        Ok((vec![check], vec![figure]))
    }
}

/// The homogenised networks of the porous lines at [`HOMOGENISED_POROSITY`], with their
/// lifetimes at the porous targets and on their own.
struct Homogenised<'a> {
    /// The porous lines, one per porosity.
    porous: Vec<&'a Line>,
    /// The homogenised lifetimes at the porous lines' targets.
    matched: Vec<Vec<Point>>,
    /// The homogenised network's own targets…
    own_targets: Vec<Vec<f64>>,
    /// … and its lifetimes there.
    own: Vec<Vec<Point>>,
}

fn measure_homogenised<'a>(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
    lines: &'a [Line],
) -> Result<Homogenised<'a>, ValidationError> {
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
    Ok(Homogenised {
        porous,
        matched: homogeneous,
        own_targets,
        own,
    })
}

fn homogenisation(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
    lines: &[Line],
) -> Result<(CheckResult, Figure), ValidationError> {
    let Homogenised {
        porous,
        matched,
        own_targets,
        own,
    } = measure_homogenised(profile, runner, lattice, lines)?;
    let mut measurements = Vec::new();
    let mut series = Vec::new();
    let mut holds = true;
    let mut notes = Vec::new();
    for (k, ((p, h), o)) in porous.iter().zip(&matched).zip(&own).enumerate() {
        let (ok, note) = compare(k, p, h, o, &own_targets[k], &mut measurements, &mut series);
        holds &= ok;
        notes.push(note);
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

/// The porous line `p` (the `k`-th porosity) against its homogenised network's lifetimes
/// at the same targets (`h`) and on its own targets (`o` at `own_targets`): whether they
/// follow the same law, and the comparison in words; its measurements and series are
/// pushed onto `measurements` and `series`.
fn compare(
    k: usize,
    p: &Line,
    h: &[Point],
    o: &[Point],
    own_targets: &[f64],
    measurements: &mut Vec<Measurement>,
    series: &mut Vec<Series>,
) -> (bool, String) {
    let (gp, gpe) = p.g();
    let (gh, ghe) = fit_points(h).map_or((f64::NAN, f64::NAN), |f| (f.params[1], f.error(1)));
    let (a, ae) = fit_points(o).map_or((f64::NAN, f64::NAN), |f| (f.params[1], f.error(1)));
    let (rms, mean_ratio) = lifetime_mismatch(&p.points, h);
    // A NaN slope (homogenised lifetimes without spread) fails the comparison.
    let ok = (gp / a - 1.0).abs() <= 0.2 && rms <= std::f64::consts::LN_2;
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
    let (x_lo, x_hi) = own_targets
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
    let note = format!(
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
    );
    push_series(k, phi, &p.points, h, series);
    (ok, note)
}

/// The rms of `ln⟨τ⟩_porous − ln⟨τ⟩_homogenised` over the matched points `porous` and
/// `homogenised`, and the mean ratio of the lifetimes (the exponential of its mean).
fn lifetime_mismatch(porous: &[Point], homogenised: &[Point]) -> (f64, f64) {
    let d: Vec<f64> = porous
        .iter()
        .zip(homogenised)
        .map(|(a, b)| a.ln_tau() - b.ln_tau())
        .collect();
    let rms = (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt();
    let mean_ratio = (d.iter().sum::<f64>() / d.len() as f64).exp();
    (rms, mean_ratio)
}

/// The porous lifetimes and the homogenised ones at the `k`-th porosity `phi`, as two
/// series pushed onto `series`.
fn push_series(
    k: usize,
    phi: f64,
    porous: &[Point],
    homogenised: &[Point],
    series: &mut Vec<Series>,
) {
    for (points, (label, c)) in [
        (porous, ("porous", 2 * k)),
        (homogenised, ("homogenised", 2 * k + 1)),
    ] {
        series.push(Series::points(
            &format!("Φ = {:.0}% {label}", 100.0 * phi),
            points.iter().map(|q| (q.target, q.tau.mean)).collect(),
            Some(points.iter().map(|q| q.tau.stderr).collect()),
            c,
        ));
    }
}
