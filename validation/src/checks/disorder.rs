//! Quenched disorder (docs/src/model.md, "Quenched disorder"): Keller–Dykhne's exact limit of
//! the effective modulus for self-dual stiffness disorder (`keller-dykhne`), and the
//! paper's question — does porosity act on thermally activated rupture as threshold
//! disorder does? — measured as the lifetime law of disordered networks beside the
//! porous ones' at the same strength (`disorder-vs-porosity`).

use super::context::{Check, Checked, Context, result};
use super::laws::SAME_G;
use super::patterns::{PatternSet, pattern_sets, pattern_slopes};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lsq::{LinearFit, weighted_least_squares};
use thermofrac_analysis::stats::{Summary, chi_square_p_value};
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{Ensemble, Lattice, PorosityEnsemble, StiffnessLaw, ThresholdLaw};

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

/// The Keller–Dykhne anchor (`keller-dykhne`).
pub struct KellerDykhne;

impl Check for KellerDykhne {
    fn ids(&self) -> &'static [&'static str] {
        &["keller-dykhne"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        keller_dykhne(context.profile, context.runner)
    }
}

/// Runs the Keller–Dykhne anchor.
fn keller_dykhne(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
    let laws = dual_laws();
    let sides = &profile.dual_sides;
    let runs = profile.dual_runs;
    let moduli = measure_moduli(profile, runner, &laws)?;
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
        let (mean, spread) = law_series(&law.to_string(), l, sides, &per_side, limit);
        means.push(mean);
        spreads.push(spread);
    }
    let figure = dual_figure(means, spreads, sides, runs);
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

/// The `l`-th law's (`label`) mean modulus ± standard error and its scatter against the
/// side (`per_side` at `sides`), both in units of its limit `limit`.
fn law_series(
    label: &str,
    l: usize,
    sides: &[usize],
    per_side: &[Summary],
    limit: f64,
) -> (Series, Series) {
    let mean = Series::points(
        label,
        sides
            .iter()
            .zip(per_side)
            .map(|(&side, s)| (side as f64, s.mean / limit))
            .collect(),
        Some(per_side.iter().map(|s| s.stderr / limit).collect()),
        l,
    );
    let spread = Series::points(
        label,
        sides
            .iter()
            .zip(per_side)
            .map(|(&side, s)| (side as f64, s.std / limit))
            .collect(),
        None,
        l,
    );
    (mean, spread)
}

/// `profile.dual_runs` moduli per law of `laws` and side of `profile.dual_sides`, by law,
/// then side.
fn measure_moduli(
    profile: &Profile,
    runner: &Runner,
    laws: &[(StiffnessLaw, f64)],
) -> Result<Vec<f64>, ValidationError> {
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
    runner.run("keller-dykhne: moduli", &jobs, |&(e, i), backends| {
        sampling::modulus(backends, &ensembles[e], i)
    })
}

/// `⟨E⟩/E∞` and the scatter against `L` (`means`, `spreads`: one series per law), with
/// the limit and a `1/L` guide.
fn dual_figure(
    mut means: Vec<Series>,
    mut spreads: Vec<Series>,
    sides: &[usize],
    runs: usize,
) -> Figure {
    let last = sides.len() - 1;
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
    Figure {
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
    }
}

/// Master seed of the disordered patterns (spread `a`, pattern `k`:
/// `sample_seed(DISORDER_SEED, 1000 a + k)`, the same pattern at every temperature).
const DISORDER_SEED: u64 = 12_101;
/// The spreads `S` of `gaussian:S` thresholds: their `F_c` at L = 50 (0.69, 0.54, 0.44,
/// about 0.37) reaches into the porous networks' (0.53 at Φ = 5% to 0.22 at 28%).
const SPREADS: [f64; 4] = [0.1, 0.2, 0.3, 0.4];
/// Temperatures: fig3-law's, and half of it to ask whether `g_d` depends on `T`.
const DISORDER_KT: [f64; 2] = [0.01, 0.005];

/// `⟨g⟩` of the porous networks at strength `fc`, interpolated linearly in `⟨F_c⟩`
/// between the two porosities around it (with the errors interpolated alike); `None`
/// outside their range.
fn porous_g_at(porous: &[(f64, Summary, Summary)], fc: f64) -> Option<(f64, f64)> {
    let mut by_strength: Vec<(f64, f64, f64)> = porous
        .iter()
        .map(|(_, g, f)| (f.mean, g.mean, g.stderr))
        .collect();
    by_strength.sort_by(|a, b| a.0.total_cmp(&b.0));
    by_strength.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        (a.0..=b.0).contains(&fc).then(|| {
            let t = (fc - a.0) / (b.0 - a.0);
            (a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2))
        })
    })
}

/// The lifetime law of `gaussian:S` threshold disorder at Φ = 0 (many fixed patterns
/// per spread, as fig3-law's porosity patterns), at two temperatures, beside the porous
/// networks' `⟨g⟩` of fig3-law (the context's quenched patterns), against the sample
/// strength (`disorder-vs-porosity`).
pub struct DisorderVsPorosity;

impl Check for DisorderVsPorosity {
    fn ids(&self) -> &'static [&'static str] {
        &["disorder-vs-porosity"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        let porous = context.quenched()?;
        let lattice = context.lifetime_lattice()?;
        versus_porosity(context.profile, context.runner, lattice, porous)
    }
}

/// What `disorder-vs-porosity` found, before it is put in words.
struct Findings {
    /// Every disordered line is linear in `x`.
    linear: bool,
    /// Pooled `χ²/dof` of the porous pattern lines.
    porous_reduced: f64,
    /// `g_d` does not depend on `T`, and the paired changes in words.
    same_in_t: bool,
    t_words: Vec<String>,
    /// `⟨g_d⟩` against `S`.
    trend: Option<LinearFit>,
    /// Spreads compared with the porous networks at equal `F_c`, whether they agree, and
    /// the comparisons in words.
    compared: usize,
    alike: bool,
    same_fc_words: Vec<String>,
}

fn versus_porosity(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
    porous_lines: &[PatternSet],
) -> Result<Checked, ValidationError> {
    let m = profile.disorder_patterns;
    let runs = profile.disorder_runs;
    let lines = measure_disorder(profile, runner, lattice)?;
    let porous: Vec<(f64, Summary, Summary)> = porous_lines
        .iter()
        .map(|q| (q.key, q.g(), q.critical_force()))
        .collect();
    let side = profile.lifetime_side;
    let mut measurements = Vec::new();
    let linear = linearity(&lines, &mut measurements);
    let porous_reduced = porous_reduced(porous_lines, &mut measurements);
    let (same_in_t, t_words) = paired(&lines, &mut measurements);
    let hot: Vec<&PatternSet> = lines.iter().filter(|l| l.kt == DISORDER_KT[0]).collect();
    let trend = trend(&hot, &mut measurements);
    let (compared, alike, same_fc_words) = same_strength(&hot, &porous, &mut measurements);
    let figure = disorder_figure(&lines, &porous, side, m);
    let findings = Findings {
        linear,
        porous_reduced,
        same_in_t,
        t_words,
        trend,
        compared,
        alike,
        same_fc_words,
    };
    let porous_alike = findings.compared > 0 && findings.alike;
    let finding = finding(&lines, &hot, &findings);
    let check = result(
        "disorder-vs-porosity",
        "Porosity acts on thermally activated rupture as quenched threshold disorder does \
         (the paper's introduction): ln τ linear in x with a slope g_d(S) for disorder too, \
         and at the same sample strength F_c the same g.",
        &format!(
            "{m} fixed {side}×{side} periodic patterns of gaussian:S thresholds (Φ = 0) per S \
             ∈ {SPREADS:?}, the same patterns at k_BT ∈ {DISORDER_KT:?}, each with its own F_c, \
             E and targets, {runs} runs per target (noise redrawn); beside them fig3-law's \
             porous patterns ({} per Φ ∈ 5…28%, {} runs per target, k_BT = {}).",
            profile.quenched_patterns, profile.quenched_runs, DISORDER_KT[0]
        ),
        "Stated before measuring: linear when the pooled χ² of the pattern lines has \
         p ≥ 0.001; g_d independent of T when the paired difference is within 3 standard \
         errors or 10%; porosity like disorder when, at every ⟨F_c⟩(S) inside the porous \
         range, the porous ⟨g⟩ (interpolated in ⟨F_c⟩) is within 3 combined standard errors \
         or 10% of ⟨g_d⟩. Pass only if all three hold; otherwise the model differs from the \
         paper's premise.",
        measurements,
        Verdict::from(
            linear && findings.same_in_t && porous_alike,
            Verdict::DiffersFromPaper,
        ),
        finding,
        &["disorder_vs_porosity"],
    );
    Ok((vec![check], vec![figure]))
}

/// The fixed disordered patterns, `profile.disorder_patterns` per spread and
/// temperature, with their slopes.
fn measure_disorder(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
) -> Result<Vec<PatternSet>, ValidationError> {
    let m = profile.disorder_patterns;
    let runs = profile.disorder_runs;
    let mut specs = Vec::new();
    for (a, &spread) in SPREADS.iter().enumerate() {
        for &kt in &DISORDER_KT {
            for k in 0..m {
                let seed = sample_seed(DISORDER_SEED, 1000 * a as u64 + k as u64);
                let ensemble =
                    Ensemble::homogeneous(Arc::clone(lattice), 0.0, seed, PorosityEnsemble::Fixed)
                        .and_then(|e| e.with_threshold_law(ThresholdLaw::Gaussian(spread)))
                        .map_err(|e| ValidationError::Setup(e.to_string()))?;
                specs.push((spread, kt, Arc::new(ensemble)));
            }
        }
    }
    let slopes = pattern_slopes(profile, runner, "disorder", &specs, runs)?;
    Ok(pattern_sets(&slopes, &specs, m))
}

/// Whether every line is linear (pooled χ² with p ≥ 0.001); `⟨g_d⟩` and the pooled
/// `χ²/dof` per line are pushed onto `measurements`.
fn linearity(lines: &[PatternSet], measurements: &mut Vec<Measurement>) -> bool {
    let mut linear = true;
    for line in lines {
        let (chi2, dof) = line.chi2();
        let p = chi_square_p_value(chi2, dof);
        linear &= p >= 1e-3;
        let g = line.g();
        measurements.push(Measurement::new(
            format!("⟨g_d⟩, gaussian:{}, k_BT = {}", line.key, line.kt),
            None,
            g.mean,
            g.stderr,
        ));
        measurements.push(Measurement::exact(
            format!(
                "pooled χ²/dof of the pattern lines, gaussian:{}, k_BT = {}",
                line.key, line.kt
            ),
            None,
            chi2 / dof as f64,
        ));
    }
    linear
}

/// The pooled `χ²/dof` of the porous pattern lines (pushed onto `measurements`).
fn porous_reduced(porous_lines: &[PatternSet], measurements: &mut Vec<Measurement>) -> f64 {
    // The same measure for the porous patterns, as context: their lines' χ² too.
    let (porous_chi2, porous_dof) = porous_lines
        .iter()
        .flat_map(|q| &q.slopes)
        .fold((0.0, 0), |(c, d), s| (c + s.chi2, d + s.dof));
    let porous_reduced = porous_chi2 / porous_dof as f64;
    measurements.push(Measurement::exact(
        "pooled χ²/dof of the porous pattern lines (fig3-law), for comparison",
        None,
        porous_reduced,
    ));
    porous_reduced
}

/// Whether `g_d` does not depend on `T` (paired over the same patterns), and the paired
/// changes in words (each pushed onto `measurements`).
fn paired(lines: &[PatternSet], measurements: &mut Vec<Measurement>) -> (bool, Vec<String>) {
    // The same patterns at both temperatures: paired differences of g.
    let mut same_in_t = true;
    let mut t_words = Vec::new();
    for pair in lines.chunks(DISORDER_KT.len()) {
        let (hot, cold) = (&pair[0], &pair[1]);
        let d = hot.paired_change(cold);
        let g = hot.g().mean;
        let same = d.mean.abs() <= (3.0 * d.stderr).max(SAME_G * g.abs());
        same_in_t &= same;
        measurements.push(Measurement::new(
            format!(
                "g_d(k_BT = {}) − g_d(k_BT = {}), gaussian:{}, paired over patterns",
                cold.kt, hot.kt, hot.key
            ),
            Some("0 if g_d does not depend on T"),
            d.mean,
            d.stderr,
        ));
        t_words.push(format!("{:+.2} ± {:.2}", d.mean, d.stderr));
    }
    (same_in_t, t_words)
}

/// How `⟨g_d⟩` falls with `S` at fig3-law's temperature (the slope pushed onto
/// `measurements`).
fn trend(hot: &[&PatternSet], measurements: &mut Vec<Measurement>) -> Option<LinearFit> {
    let design: Vec<Vec<f64>> = hot.iter().map(|l| vec![1.0, l.key]).collect();
    let y: Vec<f64> = hot.iter().map(|l| l.g().mean).collect();
    let sigma: Vec<f64> = hot.iter().map(|l| l.g().stderr).collect();
    let trend = weighted_least_squares(&design, &y, &sigma);
    if let Some(fit) = &trend {
        measurements.push(Measurement::new(
            format!("d⟨g_d⟩/dS at k_BT = {}", DISORDER_KT[0]),
            None,
            fit.params[1],
            fit.error(1),
        ));
    }
    trend
}

/// At the same strength: the porous networks' `⟨g⟩` interpolated at each `⟨F_c⟩(S)`;
/// how many spreads were compared, whether they all agree, and each comparison in words.
fn same_strength(
    hot: &[&PatternSet],
    porous: &[(f64, Summary, Summary)],
    measurements: &mut Vec<Measurement>,
) -> (usize, bool, Vec<String>) {
    let mut compared = 0;
    let mut alike = true;
    let mut same_fc_words = Vec::new();
    for line in hot {
        let fc = line.critical_force();
        measurements.push(Measurement::new(
            format!("⟨F_c⟩, gaussian:{}", line.key),
            None,
            fc.mean,
            fc.stderr,
        ));
        let g = line.g();
        match porous_g_at(porous, fc.mean) {
            Some((gp, sp)) => {
                compared += 1;
                let z = (g.mean - gp) / (g.stderr.powi(2) + sp.powi(2)).sqrt();
                alike &= z.abs() <= 3.0 || (g.mean - gp).abs() <= SAME_G * gp;
                measurements.push(Measurement::new(
                    format!("porous ⟨g⟩ at the F_c of gaussian:{}", line.key),
                    Some(&format!("{:.2} ± {:.2} (disordered)", g.mean, g.stderr)),
                    gp,
                    sp,
                ));
                same_fc_words.push(format!(
                    "at F_c = {:.2} gaussian:{} has g_d = {:.2} ± {:.2}, the porous networks \
                     {gp:.2} ± {sp:.2} ({z:+.1}σ)",
                    fc.mean, line.key, g.mean, g.stderr
                ));
            }
            None => same_fc_words.push(format!(
                "gaussian:{} (F_c = {:.2}) is outside the porous range",
                line.key, fc.mean
            )),
        }
    }
    (compared, alike, same_fc_words)
}

/// The finding of `disorder-vs-porosity` in words.
fn finding(lines: &[PatternSet], hot: &[&PatternSet], findings: &Findings) -> String {
    let &Findings {
        linear,
        porous_reduced,
        same_in_t,
        ref t_words,
        ref trend,
        compared,
        alike,
        ref same_fc_words,
    } = findings;
    let porous_alike = compared > 0 && alike;
    let trend_words = trend.as_ref().map_or_else(
        || "its trend with S could not be fitted".to_string(),
        |f| {
            format!(
                "⟨g_d⟩ changes by {:+.1} ± {:.1} per unit S",
                f.params[1],
                f.error(1)
            )
        },
    );
    let hot_g: Vec<String> = hot
        .iter()
        .map(|l| {
            let g = l.g();
            format!("{:.2} ± {:.2}", g.mean, g.stderr)
        })
        .collect();
    let reduced: Vec<String> = lines
        .iter()
        .map(|l| {
            let (c, d) = l.chi2();
            format!("{:.1}", c / d as f64)
        })
        .collect();
    format!(
        "ln⟨τ⟩ is {} in x for threshold disorder (pooled χ²/dof of the pattern lines {}, \
         against {porous_reduced:.1} for the porous patterns measured alike); \
         ⟨g_d⟩ at k_BT = {} for S = {:?}: {}; {trend_words}. Halving k_BT moves g_d by {} \
         (paired over the same patterns): g_d {} on T. Against the strength: {}. {}",
        if linear {
            "linear"
        } else {
            "not strictly linear"
        },
        reduced.join(", "),
        DISORDER_KT[0],
        SPREADS,
        hot_g.join(", "),
        t_words.join(", "),
        if same_in_t {
            "does not depend"
        } else {
            "depends"
        },
        same_fc_words.join("; "),
        if porous_alike {
            "Where their strengths overlap, a porous network has the g of a disordered one \
             of the same F_c."
        } else if compared == 0 {
            "No disorder reached the porous networks' strengths, so they cannot be compared \
             at equal F_c."
        } else {
            "At equal F_c, a porous network's g is not a disordered network's: porosity does \
             not act as this threshold disorder does."
        }
    )
}

/// `g` against `⟨F_c⟩` for disorder (both temperatures) and porosity, and `⟨g_d⟩`
/// against `S`.
fn disorder_figure(
    lines: &[PatternSet],
    porous: &[(f64, Summary, Summary)],
    side: usize,
    patterns: usize,
) -> Figure {
    let mut against_strength = vec![Series::points(
        "porosity Φ = 5…28% (fig3-law)",
        porous.iter().map(|(_, g, f)| (f.mean, g.mean)).collect(),
        Some(porous.iter().map(|(_, g, _)| g.stderr).collect()),
        0,
    )];
    let mut against_spread = Vec::new();
    for (c, &kt) in DISORDER_KT.iter().enumerate() {
        let at: Vec<&PatternSet> = lines.iter().filter(|l| l.kt == kt).collect();
        against_strength.push(Series::points(
            &format!("gaussian:S, k_BT = {kt}"),
            at.iter()
                .map(|l| (l.critical_force().mean, l.g().mean))
                .collect(),
            Some(at.iter().map(|l| l.g().stderr).collect()),
            c + 1,
        ));
        against_spread.push(Series::points(
            &format!("k_BT = {kt}"),
            at.iter().map(|l| (l.key, l.g().mean)).collect(),
            Some(at.iter().map(|l| l.g().stderr).collect()),
            c + 1,
        ));
    }
    Figure {
        name: "disorder_vs_porosity".into(),
        caption: format!(
            "Porosity against threshold disorder: the slope g of ln⟨τ⟩ against \
             x = (F_c − F0)²/(2E k_BT), averaged over {patterns} fixed {side} × {side} \
             patterns (± standard error over patterns), against the patterns' mean strength \
             ⟨F_c⟩ — porous networks (fig3-law) and intact networks with gaussian:S \
             thresholds, S ∈ {SPREADS:?} — and ⟨g_d⟩ against S."
        ),
        panels: vec![
            Panel {
                title: "g against the sample strength".into(),
                x: Axis::linear("⟨F_c⟩"),
                y: Axis::linear("⟨g⟩"),
                series: against_strength,
            },
            Panel {
                title: "threshold disorder".into(),
                x: Axis::linear("S (gaussian:S)"),
                y: Axis::linear("⟨g_d⟩"),
                series: against_spread,
            },
        ],
        columns: 2,
    }
}
