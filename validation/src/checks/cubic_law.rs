//! The 3D lifetime law (`cubic-law`), which nobody has published: on the porous cubic
//! lattice, is `ln τ` linear in `x = (F_c − F0)²/(2E k_BT)` with a slope `g₃(Φ)`
//! independent of `T`, and what are `γ₃` and `χ₃` of `g₃ = γ₃(χ₃Φ + 1)` — beside 2D's
//! (fig3-law's, measured alike) and the experiment's `χ_e = 3`. Many fixed patterns per
//! porosity, each with its own `F_c`, `E` and targets, as fig3-law.

use super::context::{Check, Checked, Context, result};
use super::distribution::{Shape, histograms, shape};
use super::laws::{FittedLaw, SAME_G, law_of};
use super::patterns::{PatternSet, pattern_sets, pattern_slopes};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::lsq::weighted_least_squares;
use thermofrac_analysis::pictures;
use thermofrac_analysis::stats::Summary;
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{BreakingCriterion, Dynamics, Lattice, Network, PorosityEnsemble};
use thermofrac_sweep::Backends;

/// Master seed (porosity `a`, pattern `k`: `sample_seed(SEED, 1000 a + k)`, the same
/// pattern at both temperatures).
const SEED: u64 = 14_001;
/// Porosities of the 3D law.
const POROSITIES: [f64; 4] = [0.05, 0.10, 0.20, 0.30];
/// Temperatures: fig3-law's, and half of it.
const KT: [f64; 2] = [0.01, 0.005];
/// The experiment's fitted `χ_e` (the paper, Section 5).
const EXPERIMENT_CHI: f64 = 3.0;
/// Porosities of the 3D lifetime distributions (Fig. 5 in 3D).
const DISTRIBUTION_POROSITIES: [f64; 4] = [0.0, 0.1, 0.2, 0.3];

/// `(Φ, ⟨g⟩, σ/√M)` of lines.
fn averaged<'a>(lines: impl Iterator<Item = &'a PatternSet>) -> Vec<(f64, f64, f64)> {
    lines
        .map(|l| {
            let g = l.g();
            (l.key, g.mean, g.stderr)
        })
        .collect()
}

/// The 3D lifetime law (`cubic-law`), beside 2D's (the context's quenched patterns).
pub struct CubicLaw;

impl Check for CubicLaw {
    fn ids(&self) -> &'static [&'static str] {
        &["cubic-law"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        let porous = context.quenched()?;
        cubic_law(context.profile, context.runner, porous)
    }
}

/// Runs the 3D law beside the 2D one (`porous`: fig3-law's patterns).
fn cubic_law(
    profile: &Profile,
    runner: &Runner,
    porous: &[PatternSet],
) -> Result<Checked, ValidationError> {
    let side = profile.cubic_law_side;
    let lattice = sampling::cube(side)?;
    let m = profile.cubic_patterns;
    let runs = profile.cubic_law_runs;
    let lines = measure_cubic(profile, runner, &lattice)?;
    let mut measurements = Vec::new();
    for line in &lines {
        let g = line.g();
        measurements.push(Measurement::new(
            format!("⟨g₃⟩ at Φ = {}, k_BT = {}", line.key, line.kt),
            None,
            g.mean,
            g.stderr,
        ));
    }
    let (same_in_t, t_words) = paired(&lines, &mut measurements);
    let hot: Vec<&PatternSet> = lines.iter().filter(|l| l.kt == KT[0]).collect();
    // γ₃(χ₃Φ + 1) at fig3-law's temperature, and 2D's measured alike.
    let law3 = law_of(&averaged(hot.iter().copied()));
    let law2 = law_of(&averaged(porous.iter()));
    let (linear, law_words) = law_words(law3.as_ref(), law2.as_ref(), &mut measurements);
    let strength_words = strength(&hot, &mut measurements);
    let figure = figure(&lines, porous, law3.as_ref(), law2.as_ref(), side, m);
    // Fig. 5 in 3D: one load, half the 3D patterns' ⟨F_c⟩ at Φ = 30%.
    let weakest = hot.last().map_or(0.0, |l| l.critical_force().mean);
    let force = (50.0 * weakest).floor() / 100.0;
    let (shapes, distribution) = distributions(profile, runner, &lattice, force)?;
    let shape_words = shape_words(&shapes, &mut measurements);
    let holds = linear && same_in_t;
    let check = result(
        "cubic-law",
        "The paper's lifetime law carries over to the 3D porous network (its stated future \
         work): ln τ linear in x with g₃(Φ) independent of T, and g₃ = γ₃(χ₃Φ + 1); beside \
         2D and the experiment's χ_e = 3.",
        &format!(
            "{m} fixed periodic {side}³ patterns per porosity Φ ∈ {POROSITIES:?}, the same \
             patterns at k_BT ∈ {KT:?}, each with its own F_c, E and targets, {runs} runs per \
             target (noise redrawn); ⟨g₃⟩ ± σ/√M; 2D: fig3-law's patterns."
        ),
        "Stated before measuring: ⟨g₃⟩(Φ) linear (p ≥ 0.01 for γ₃(χ₃Φ + 1) through the \
         means) and g₃ independent of T (paired differences within 3 standard errors or \
         10%). χ₃ is reported against χ_e and 2D, not judged.",
        measurements,
        Verdict::from(holds, Verdict::DiffersFromPaper),
        format!(
            "{law_words}. Halving k_BT moves g₃ by {} (paired): g₃ {} on T. {strength_words}. \
             Fig. 5 in 3D (F0 = {force}, k_BT = 0.01): {}.",
            t_words.join(", "),
            if same_in_t {
                "does not depend"
            } else {
                "depends"
            },
            shape_words.join("; ")
        ),
        &[
            "cubic_law",
            "cubic_fig5_fixed",
            "cubic_fig5_redrawn",
            "cubic_crack",
        ],
    );
    let mut figures = vec![figure];
    figures.extend(distribution);
    figures.push(crack_picture(&lattice)?);
    Ok((vec![check], figures))
}

/// The 3D lifetime distributions' CV and skewness per porosity and ensemble (pushed onto
/// `measurements`), and their trend in words.
fn shape_words(
    shapes: &[(PorosityEnsemble, Vec<Shape>)],
    measurements: &mut Vec<Measurement>,
) -> Vec<String> {
    let mut shape_words = Vec::new();
    for (pattern, shapes) in shapes {
        for s in shapes {
            let tag = format!("Φ = {:.0}%, {pattern}", 100.0 * s.porosity);
            measurements.push(Measurement::new(
                format!("3D CV, {tag}"),
                None,
                s.cv.0,
                s.cv.1,
            ));
            measurements.push(Measurement::new(
                format!("3D skewness, {tag}"),
                None,
                s.skew.0,
                s.skew.1,
            ));
        }
        let (first, last) = (&shapes[0], &shapes[shapes.len() - 1]);
        shape_words.push(format!(
            "{pattern}: CV {:.2} → {:.2}, skewness {:.2} → {:.2} from Φ = 0 to 30% (KS p vs \
             normal at Φ = 0: {:.2})",
            first.cv.0, last.cv.0, first.skew.0, last.skew.0, first.ks_normal
        ));
    }
    shape_words
}

/// The fixed 3D patterns, `profile.cubic_patterns` per porosity and temperature (the
/// same patterns at both), with their slopes.
fn measure_cubic(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
) -> Result<Vec<PatternSet>, ValidationError> {
    let (m, runs) = (profile.cubic_patterns, profile.cubic_law_runs);
    let mut specs = Vec::new();
    for (a, &phi) in POROSITIES.iter().enumerate() {
        for &kt in &KT {
            for k in 0..m {
                let seed = sample_seed(SEED, 1000 * a as u64 + k as u64);
                let ensemble = sampling::ensemble(lattice, phi, seed, PorosityEnsemble::Fixed)?;
                specs.push((phi, kt, ensemble));
            }
        }
    }
    let slopes = pattern_slopes(profile, runner, "cubic-law", &specs, runs)?;
    Ok(pattern_sets(&slopes, &specs, m))
}

/// Whether `g₃` does not depend on `T` (paired over the same patterns), and the paired
/// changes in words (each pushed onto `measurements`).
fn paired(lines: &[PatternSet], measurements: &mut Vec<Measurement>) -> (bool, Vec<String>) {
    let mut same_in_t = true;
    let mut t_words = Vec::new();
    for pair in lines.chunks(KT.len()) {
        let (hot, cold) = (&pair[0], &pair[1]);
        let d = hot.paired_change(cold);
        let g = hot.g().mean;
        same_in_t &= d.mean.abs() <= (3.0 * d.stderr).max(SAME_G * g.abs());
        measurements.push(Measurement::new(
            format!(
                "g₃(k_BT = {}) − g₃(k_BT = {}) at Φ = {}, paired",
                cold.kt, hot.kt, hot.key
            ),
            Some("0 if g₃ does not depend on T"),
            d.mean,
            d.stderr,
        ));
        t_words.push(format!("{:+.2} ± {:.2}", d.mean, d.stderr));
    }
    (same_in_t, t_words)
}

/// Whether `⟨g₃⟩(Φ)` is linear, and the 3D law beside 2D's in words (their γ and χ
/// pushed onto `measurements`).
fn law_words(
    law3: Option<&FittedLaw>,
    law2: Option<&FittedLaw>,
    measurements: &mut Vec<Measurement>,
) -> (bool, String) {
    let mut linear = false;
    let mut law_words = "the law could not be fitted".to_string();
    if let Some(f) = law3 {
        linear = f.p_linear >= 0.01;
        measurements.push(Measurement::new("γ₃", None, f.gamma.0, f.gamma.1));
        measurements.push(Measurement::new(
            "χ₃",
            Some("χ_e = 3 (the experiment)"),
            f.chi.0,
            f.chi.1,
        ));
        measurements.push(Measurement::exact(
            "p of γ₃(χ₃Φ + 1) through ⟨g₃⟩ were it linear",
            None,
            f.p_linear,
        ));
        law_words = format!(
            "g₃(Φ) = ({:.2} ± {:.2})(({:.1} ± {:.1})Φ + 1), χ²/dof = {:.1}; χ₃ is {:.1} \
             standard errors from the experiment's χ_e = {EXPERIMENT_CHI}{}",
            f.gamma.0,
            f.gamma.1,
            f.chi.0,
            f.chi.1,
            f.reduced_chi2,
            (f.chi.0 - EXPERIMENT_CHI).abs() / f.chi.1,
            law2.map_or(String::new(), |l| format!(
                "; 2D measured alike: γ = {:.2} ± {:.2}, χ = {:.1} ± {:.1}",
                l.gamma.0, l.gamma.1, l.chi.0, l.chi.1
            ))
        );
    }
    if let Some(l) = law2 {
        measurements.push(Measurement::new(
            "χ in 2D (fig3-law)",
            None,
            l.chi.0,
            l.chi.1,
        ));
    }
    (linear, law_words)
}

/// `F_c(Φ)` of the 3D patterns fitted as Fig. 1b, `ln F_c = ln A − νΦ`, in words; the
/// patterns' `⟨F_c⟩`, `⟨E⟩` and `ν` are pushed onto `measurements`.
fn strength(hot: &[&PatternSet], measurements: &mut Vec<Measurement>) -> String {
    let design: Vec<Vec<f64>> = hot.iter().map(|l| vec![1.0, -l.key]).collect();
    let y: Vec<f64> = hot.iter().map(|l| l.critical_force().mean.ln()).collect();
    let sigma: Vec<f64> = hot
        .iter()
        .map(|l| {
            let f = l.critical_force();
            f.stderr / f.mean
        })
        .collect();
    let strength_fit = weighted_least_squares(&design, &y, &sigma);
    for line in hot {
        let (f, e) = (line.critical_force(), line.modulus());
        measurements.push(Measurement::new(
            format!("⟨F_c⟩ at Φ = {}", line.key),
            None,
            f.mean,
            f.stderr,
        ));
        measurements.push(Measurement::new(
            format!("⟨E⟩ at Φ = {}", line.key),
            Some(&format!("{:.3} (1 − 3Φ/2)", 1.0 - 1.5 * line.key)),
            e.mean,
            e.stderr,
        ));
    }
    strength_fit.as_ref().map_or_else(
        || "F_c(Φ) could not be fitted".to_string(),
        |f| {
            measurements.push(Measurement::new(
                "ν of F_c ≈ A e^(−νΦ), 3D",
                None,
                f.params[1],
                f.error(1),
            ));
            format!(
                "F_c ≈ {:.2} e^(−({:.2} ± {:.2})Φ)",
                f.params[0].exp(),
                f.params[1],
                f.error(1)
            )
        },
    )
}

/// Porosity and reduced load of the pictured 3D crack.
const CRACK_POROSITY: f64 = 0.1;
const CRACK_TARGET: f64 = 2.0;

/// The crack of one ruptured 3D sample: per column `(i, j)`, its height — how many of
/// the column's nodes stayed with the bottom bar — as a map (a colour per height), and
/// the histogram of the heights, and two slices through it.
fn crack_picture(lattice: &Arc<Lattice>) -> Result<Figure, ValidationError> {
    let seed = sample_seed(SEED ^ 2, 0);
    let ensemble = sampling::ensemble(lattice, CRACK_POROSITY, seed, PorosityEnsemble::Fixed)?;
    let initial = ensemble
        .network(ensemble.sample_seed(0))
        .map_err(thermofrac_model::SampleError::from)?;
    let mut backends = Backends::default();
    let strength = sampling::strength(&mut backends, &ensemble, 0)?;
    let load = Load::Target {
        x: CRACK_TARGET,
        strength,
    };
    let (sample, eq) = sampling::thermal_run(
        &mut backends,
        &ensemble,
        0,
        load,
        KT[0],
        (Dynamics::Event, BreakingCriterion::TwoSided),
        &mut (),
    )?;
    let heights = crack_heights(eq.network());
    let (lx, ly, lz) = (lattice.width(), lattice.depth(), lattice.height());
    let map = height_map(&heights, lx, lz);
    let histogram = height_histogram(&heights, lz);
    let h = Summary::of(&heights.iter().map(|&h| h as f64).collect::<Vec<_>>());
    Ok(Figure {
        name: "cubic_crack".into(),
        caption: format!(
            "The final crack of one {lx}×{ly}×{lz} sample (Φ = {:.0}%, k_BT = {}, F0 = {:.3}, \
             τ = {:.3e} steps, {} thermal breaks): per column, the crack's height (the \
             column's nodes left with the bottom bar), mean {:.2}, roughness (sd) {:.2} \
             layers; the heights' distribution; and the two middle slices, x–z and y–z \
             (intact springs grey, absent orange, broken blue, the final crack black).",
            100.0 * CRACK_POROSITY,
            KT[0],
            sample.force,
            sample.lifetime,
            sample.thermal_breaks,
            h.mean,
            h.std
        ),
        panels: vec![
            Panel {
                title: "crack height over the base".into(),
                x: Axis::linear("i"),
                y: Axis::linear("j"),
                series: map,
            },
            Panel {
                title: "crack heights".into(),
                x: Axis::linear("height (layers)"),
                y: Axis::linear("fraction of columns"),
                series: vec![histogram],
            },
            pictures::slice(&initial, eq.network(), false, ly / 2),
            pictures::slice(&initial, eq.network(), true, lx / 2),
        ],
        columns: 2,
    })
}

/// The crack `heights` per column (`lx` columns a row, at most `lz` layers) as a map:
/// one series per height that occurs (a crack spans a few layers).
fn height_map(heights: &[usize], lx: usize, lz: usize) -> Vec<Series> {
    (0..=lz)
        .filter(|h| heights.contains(h))
        .enumerate()
        .map(|(colour, h)| {
            let points = heights
                .iter()
                .enumerate()
                .filter(|&(_, &x)| x == h)
                .map(|(c, _)| ((c % lx) as f64, (c / lx) as f64))
                .collect();
            Series::points(&format!("height {h}"), points, None, colour)
        })
        .collect()
}

/// The fraction of columns at each crack height `0..=lz`, as bars.
fn height_histogram(heights: &[usize], lz: usize) -> Series {
    let mut counts = vec![0usize; lz + 1];
    for &h in heights {
        counts[h] += 1;
    }
    Series {
        label: "columns".into(),
        points: counts
            .iter()
            .enumerate()
            .map(|(h, &c)| (h as f64, c as f64 / heights.len() as f64))
            .collect(),
        style: thermofrac_analysis::figure::Style::Bars { width: 0.8 },
        colour: Some(0),
    }
}

/// Per column `c = j Lx + i` of a ruptured cubic network, how many of its nodes, from
/// the bottom, stay with the bottom bar before the first that does not.
fn crack_heights(network: &Network) -> Vec<usize> {
    let lattice = network.lattice();
    let columns = lattice.width() * lattice.depth();
    let contacts = network.bar_contacts();
    (0..columns)
        .map(|c| {
            (0..lattice.height())
                .take_while(|&k| contacts[k * columns + c].0)
                .count()
        })
        .collect()
}

/// Fig. 5 in 3D: the lifetimes of `profile.distribution_runs / 2` runs per porosity at
/// one load `force` and `k_BT = 0.01`, in both ensembles; their shapes and histograms.
#[allow(clippy::type_complexity)]
fn distributions(
    profile: &Profile,
    runner: &Runner,
    lattice: &Arc<Lattice>,
    force: f64,
) -> Result<(Vec<(PorosityEnsemble, Vec<Shape>)>, Vec<Figure>), ValidationError> {
    let n = profile.distribution_runs / 2;
    let side = lattice.width();
    let mut sets = Vec::new();
    let mut figures = Vec::new();
    for (e, pattern) in [PorosityEnsemble::Fixed, PorosityEnsemble::Redrawn]
        .into_iter()
        .enumerate()
    {
        let ensembles = DISTRIBUTION_POROSITIES
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                sampling::ensemble(
                    lattice,
                    p,
                    sample_seed(SEED ^ 1, (4 * e + k) as u64),
                    pattern,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let jobs: Vec<(usize, u64)> = (0..DISTRIBUTION_POROSITIES.len())
            .flat_map(|k| (0..n as u64).map(move |i| (k, i)))
            .collect();
        let samples = runner.run(&format!("cubic fig 5: {pattern}"), &jobs, |&(k, i), b| {
            sampling::lifetime(
                b,
                &ensembles[k],
                i,
                Load::Absolute(force),
                0.01,
                Dynamics::Event,
            )
        })?;
        let shapes: Vec<Shape> = DISTRIBUTION_POROSITIES
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                let taus: Vec<f64> = samples[k * n..(k + 1) * n]
                    .iter()
                    .map(|s| s.lifetime)
                    .collect();
                shape(p, &taus)
            })
            .collect();
        let ensemble = format!(
            "Periodic {side}³, k_BT = 0.01, one load F0 = {force} (half the 3D patterns' mean \
             F_c at Φ = 30%), {n} runs per porosity, {pattern} patterns."
        );
        figures.push(histograms(
            &format!("cubic_fig5_{pattern}"),
            &format!("Fig. 5 in 3D ({pattern} patterns)"),
            &shapes,
            &ensemble,
        ));
        sets.push((pattern, shapes));
    }
    Ok((sets, figures))
}

fn figure(
    lines: &[PatternSet],
    porous: &[PatternSet],
    law3: Option<&FittedLaw>,
    law2: Option<&FittedLaw>,
    side: usize,
    patterns: usize,
) -> Figure {
    let mut slopes: Vec<Series> = KT
        .iter()
        .enumerate()
        .map(|(c, &kt)| {
            let at: Vec<&PatternSet> = lines.iter().filter(|l| l.kt == kt).collect();
            Series::points(
                &format!("3D {side}³, k_BT = {kt}"),
                at.iter().map(|l| (l.key, l.g().mean)).collect(),
                Some(at.iter().map(|l| l.g().stderr).collect()),
                c,
            )
        })
        .collect();
    slopes.push(Series::points(
        "2D (fig3-law)",
        porous.iter().map(|q| (q.key, q.g().mean)).collect(),
        Some(porous.iter().map(|q| q.g().stderr).collect()),
        2,
    ));
    for (law, label, colour) in [(law3, "γ₃(χ₃Φ + 1)", 0), (law2, "γ(χΦ + 1), 2D", 2)] {
        if let Some(f) = law {
            slopes.push(Series::line(
                label,
                vec![(0.0, f.law.g(0.0)), (0.3, f.law.g(0.3))],
                colour,
            ));
        }
    }
    let hot: Vec<&PatternSet> = lines.iter().filter(|l| l.kt == KT[0]).collect();
    let elastic = vec![
        Series::points(
            "⟨F_c⟩",
            hot.iter()
                .map(|l| (l.key, l.critical_force().mean))
                .collect(),
            Some(hot.iter().map(|l| l.critical_force().stderr).collect()),
            0,
        ),
        Series::points(
            "⟨E⟩",
            hot.iter().map(|l| (l.key, l.modulus().mean)).collect(),
            Some(hot.iter().map(|l| l.modulus().stderr).collect()),
            1,
        ),
    ];
    Figure {
        name: "cubic_law".into(),
        caption: format!(
            "The 3D lifetime law: the slope g₃ of ln⟨τ⟩ against x = (F_c − F0)²/(2E k_BT), \
             averaged over {patterns} fixed {side}³ patterns per porosity (± standard error), \
             at two temperatures, beside 2D's (fig3-law) with both linear fits; and the 3D \
             patterns' ⟨F_c⟩ and ⟨E⟩."
        ),
        panels: vec![
            Panel {
                title: "g(Φ): 3D against 2D".into(),
                x: Axis::linear("porosity Φ"),
                y: Axis::linear("⟨g⟩"),
                series: slopes,
            },
            Panel {
                title: "3D strength and modulus".into(),
                x: Axis::linear("porosity Φ"),
                y: Axis::linear("⟨F_c⟩, ⟨E⟩"),
                series: elastic,
            },
        ],
        columns: 2,
    }
}
