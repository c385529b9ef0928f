//! The fidelity study (`cargo xtask study`): why the paper's headline numbers are or
//! are not reproduced. It measures the lifetime law `g(Φ) = γ(χΦ + 1)` as an ensemble
//! property (many fixed patterns per porosity) against the lattice size, under each
//! reading of the paper (docs/src/model.md, "Readings of the paper": the breaking criterion,
//! the springs porosity removes, the lateral boundary, own or ensemble `F_c` and `E`,
//! and `⟨τ⟩`, `⟨ln τ⟩` or the median), the CV of Fig. 5 under each reading, and the
//! homogenised network's own law, the noise-variance reading ([`noise`]) and a
//! weakest-link theory of `g(L)` beside the measurement ([`barrier`]). Each stage is
//! kept in `stages/` of the output directory as it finishes, so an interrupted study
//! resumes where it stopped.

pub mod barrier;
pub mod cubic;
pub mod noise;

use crate::checks::laws::{FittedLaw, law_of};
use crate::checks::lifetimes::within_reach;
use crate::error::ValidationError;
use crate::sampling::{self, LifetimeSample, Load, Runner};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::files::write_whole;
use thermofrac_analysis::lsq::weighted_least_squares;
use thermofrac_analysis::stats::{Summary, chi_square_p_value, coefficient_of_variation};
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{
    BreakingCriterion, Dynamics, Ensemble, Geometry, LateralBoundary, Lattice, NoiseVariance,
    PoreSites, PorosityEnsemble, Strength, force_at_reduced_load, reduced_load,
};

/// The porosities of the lifetime law (the paper's Fig. 3).
const POROSITIES: [f64; 4] = [0.05, 0.10, 0.20, 0.28];
/// The porosities of Fig. 5's CV.
const CV_POROSITIES: [f64; 4] = [0.0, 0.14, 0.22, 0.28];
/// The paper's law.
const PAPER_GAMMA: f64 = 0.75;
const PAPER_CHI: f64 = 27.6;
/// The paper's CV of τ, `0.56 ± 0.1`.
const PAPER_CV: (f64, f64) = (0.56, 0.1);
/// The temperature of the study.
const KT: f64 = 0.01;
/// Master seed of the study's patterns.
const SEED: u64 = 9_001;
/// Mixed into the master seed of the cubic lattice's patterns.
const CUBIC_SALT: u64 = 0x3D;

/// Sizes and sample counts of one study.
#[derive(Debug, Clone, Serialize)]
pub struct StudyProfile {
    /// `full` or `small`.
    pub name: &'static str,
    /// Lattice sides of the size study.
    pub sizes: Vec<usize>,
    /// Fixed patterns per porosity and size.
    pub size_patterns: usize,
    /// Runs per pattern and target in the size study.
    pub size_runs: usize,
    /// Lattice side of the readings.
    pub reading_side: usize,
    /// Fixed patterns per porosity and reading.
    pub reading_patterns: usize,
    /// Runs per pattern and target in the readings (and per target with redrawn
    /// patterns: that many per pattern count).
    pub reading_runs: usize,
    /// Runs per porosity and ensemble for Fig. 5's CV.
    pub cv_runs: usize,
    /// Targets `x` (up to half the `x` of `F0 = 0` of each pattern).
    pub targets: Vec<f64>,
    /// Square sides beyond `sizes`, each with its own counts (a thermal run at 256²
    /// costs about 30 times one at 100²).
    pub large: Vec<SideDesign>,
    /// Sides beyond the size study where the weakest-link prediction ([`barrier`]) is
    /// computed from quasi-static runs alone, over `size_patterns` patterns per
    /// porosity.
    pub predicted_sizes: Vec<usize>,
    /// The sides of the cubic lattice in the 3D size study ([`cubic`]), each with its
    /// own sample counts (a thermal run at 32³ costs about 50 times one at 16³).
    pub cubic: Vec<SideDesign>,
}

/// One side of a size study and what is sampled there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SideDesign {
    /// Lattice side `L` (`L³` free nodes).
    pub side: usize,
    /// Fixed patterns per porosity.
    pub patterns: usize,
    /// Runs per pattern and target.
    pub runs: usize,
    /// Targets `x` (up to half the `x` of `F0 = 0` of each pattern).
    pub targets: Vec<f64>,
    /// The porosities sampled: all four of the study (left out of the JSON) unless a
    /// side is too costly.
    #[serde(default = "all_porosities", skip_serializing_if = "is_all_porosities")]
    pub porosities: Vec<f64>,
}

fn all_porosities() -> Vec<f64> {
    POROSITIES.to_vec()
}

fn is_all_porosities(porosities: &[f64]) -> bool {
    porosities == POROSITIES
}

impl SideDesign {
    fn new(side: usize, patterns: usize, runs: usize, targets: &[f64]) -> Self {
        Self {
            side,
            patterns,
            runs,
            targets: targets.to_vec(),
            porosities: all_porosities(),
        }
    }

    /// The same design at `porosities` only.
    fn at_porosities(self, porosities: &[f64]) -> Self {
        Self {
            porosities: porosities.to_vec(),
            ..self
        }
    }

    /// Its stage's name in a square size study: `size-L`, or `size-L-phi5-10` when it
    /// samples only some porosities (a side may have several such designs).
    fn stage_key(&self) -> String {
        if is_all_porosities(&self.porosities) {
            format!("size-{}", self.side)
        } else {
            format!("size-{}-phi{}", self.side, self.percents().join("-"))
        }
    }

    /// Its porosities for a heading: empty when it samples all of the study's.
    fn porosity_note(&self) -> String {
        if is_all_porosities(&self.porosities) {
            return String::new();
        }
        format!(" at Φ = {}%", self.percents().join(", "))
    }

    /// Its porosities in percent.
    fn percents(&self) -> Vec<String> {
        self.porosities
            .iter()
            .map(|p| format!("{:.0}", 100.0 * p))
            .collect()
    }
}

impl StudyProfile {
    /// Every square side of the size study, `sizes` then `large`.
    pub fn square_sides(&self) -> Vec<usize> {
        let mut sides: Vec<usize> = Vec::new();
        for side in self
            .sizes
            .iter()
            .copied()
            .chain(self.large.iter().map(|d| d.side))
        {
            if !sides.contains(&side) {
                sides.push(side);
            }
        }
        sides
    }

    /// The readings' design: `reading_side` with the readings' counts.
    fn reading_design(&self) -> SideDesign {
        SideDesign::new(
            self.reading_side,
            self.reading_patterns,
            self.reading_runs,
            &self.targets,
        )
    }

    /// Every square side's design: `sizes` with the shared counts, then `large`.
    fn square_designs(&self) -> Vec<SideDesign> {
        self.sizes
            .iter()
            .map(|&side| SideDesign::new(side, self.size_patterns, self.size_runs, &self.targets))
            .chain(self.large.iter().cloned())
            .collect()
    }

    /// The study of `docs/src/fidelity.md` (well under an hour on two cores) and of
    /// `docs/src/fidelity-cubic.md` (about an hour more, most of it at 32³).
    pub fn full() -> Self {
        let targets = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
        let mut cubic: Vec<SideDesign> = [6, 8, 10, 12, 16]
            .into_iter()
            .map(|side| SideDesign::new(side, 8, 16, &targets))
            .collect();
        // At 24³ and 32³ a thermal run costs 2 s and 17 s: fewer runs per pattern (and
        // three targets at 32³) keep the 8 patterns per porosity.
        cubic.push(SideDesign::new(24, 8, 4, &targets));
        cubic.push(SideDesign::new(32, 8, 2, &[0.5, 1.5, 2.5]));
        Self {
            name: "full",
            sizes: vec![16, 24, 32, 50, 64, 100],
            size_patterns: 8,
            size_runs: 40,
            reading_side: 50,
            reading_patterns: 8,
            reading_runs: 40,
            cv_runs: 300,
            targets: targets.to_vec(),
            // Beyond L = 100 a pattern at Φ = 28% has its x of F0 = 0 below 3.6, so
            // x = 2.5 is out of reach and its targets stop at 1.5 (a slope needs three).
            // A thermal run at 512² costs about 6 s: that side at one porosity only.
            large: [128, 192, 256]
                .into_iter()
                .flat_map(|side| {
                    [
                        SideDesign::new(side, 8, 8, &[0.5, 1.5, 2.5])
                            .at_porosities(&[0.05, 0.10, 0.20]),
                        SideDesign::new(side, 8, 8, &[0.5, 1.0, 1.5]).at_porosities(&[0.28]),
                    ]
                })
                .chain([SideDesign::new(512, 8, 8, &[0.5, 1.5, 2.5]).at_porosities(&[0.10])])
                .collect(),
            predicted_sizes: vec![384, 512],
            cubic,
        }
    }

    /// A small study (seconds): what the tests recompute against the committed
    /// `docs/src/fidelity-small.json`.
    pub fn small() -> Self {
        Self {
            name: "small",
            sizes: vec![8, 10, 12],
            size_patterns: 3,
            size_runs: 6,
            reading_side: 10,
            reading_patterns: 3,
            reading_runs: 6,
            cv_runs: 12,
            targets: vec![0.5, 1.5, 2.5],
            large: vec![
                SideDesign::new(14, 2, 4, &[0.5, 1.5, 2.5]),
                SideDesign::new(20, 2, 4, &[0.5, 1.5, 2.5]).at_porosities(&[0.10]),
            ],
            predicted_sizes: vec![16, 20],
            cubic: [4, 5]
                .into_iter()
                .map(|side| SideDesign::new(side, 3, 6, &[0.5, 1.5, 2.5]))
                .collect(),
        }
    }
}

/// A reading of the paper: the model's options a fidelity study varies.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Reading {
    /// Its name in the tables.
    pub name: &'static str,
    /// When the noise breaks a spring.
    pub criterion: BreakingCriterion,
    /// Which springs porosity removes.
    pub pore_sites: PoreSites,
    /// Lateral boundary.
    pub lateral: LateralBoundary,
}

/// The readings studied: the default (docs/src/model.md), each alternative alone, and all
/// alternatives together.
pub const READINGS: [Reading; 5] = [
    Reading {
        name: "default",
        criterion: BreakingCriterion::TwoSided,
        pore_sites: PoreSites::All,
        lateral: LateralBoundary::Periodic,
    },
    Reading {
        name: "one-sided criterion",
        criterion: BreakingCriterion::OneSided,
        pore_sites: PoreSites::All,
        lateral: LateralBoundary::Periodic,
    },
    Reading {
        name: "interior pores",
        criterion: BreakingCriterion::TwoSided,
        pore_sites: PoreSites::Interior,
        lateral: LateralBoundary::Periodic,
    },
    Reading {
        name: "free lateral boundary",
        criterion: BreakingCriterion::TwoSided,
        pore_sites: PoreSites::All,
        lateral: LateralBoundary::Free,
    },
    Reading {
        name: "all three alternatives",
        criterion: BreakingCriterion::OneSided,
        pore_sites: PoreSites::Interior,
        lateral: LateralBoundary::Free,
    },
];

/// How lifetimes at one `x` are averaged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub(crate) enum Average {
    /// `ln⟨τ⟩`, `σ = stderr/⟨τ⟩`.
    MeanTau,
    /// `⟨ln τ⟩`, `σ` its standard error.
    MeanLogTau,
    /// `ln median τ`, `σ ≈ 1.2533 σ(ln τ)/√n` (the median's large-sample error).
    Median,
}

impl Average {
    const ALL: [Average; 3] = [Average::MeanTau, Average::MeanLogTau, Average::Median];

    fn name(self) -> &'static str {
        match self {
            Average::MeanTau => "ln⟨τ⟩",
            Average::MeanLogTau => "⟨ln τ⟩",
            Average::Median => "ln median τ",
        }
    }

    /// `(y, σ)` of the lifetimes `tau` (all positive) and their logs.
    fn of(self, tau: &[f64], ln_tau: &[f64]) -> (f64, f64) {
        let n = tau.len() as f64;
        match self {
            Average::MeanTau => {
                let s = Summary::of(tau);
                (s.mean.ln(), s.stderr / s.mean)
            }
            Average::MeanLogTau => {
                let s = Summary::of(ln_tau);
                (s.mean, s.stderr)
            }
            Average::Median => {
                let mut sorted = ln_tau.to_vec();
                sorted.sort_by(f64::total_cmp);
                let m = sorted.len();
                let median = if m % 2 == 1 {
                    sorted[m / 2]
                } else {
                    0.5 * (sorted[m / 2 - 1] + sorted[m / 2])
                };
                (median, 1.2533 * Summary::of(ln_tau).std / n.sqrt())
            }
        }
    }
}

/// The lifetimes of one pattern (or of a redrawn ensemble) at its targets.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Lifetimes {
    /// `F_c` and `E` that set the loads.
    critical_force: f64,
    modulus: f64,
    /// `(x, τ of each run)`, runs broken before loading left out.
    targets: Vec<(f64, Vec<f64>)>,
}

/// A fitted slope, its standard error and the linearity p-value.
pub(crate) type Slope = (f64, f64, f64);

impl Lifetimes {
    /// The slope of `average` against `x`, its error, and the linearity p-value.
    pub(crate) fn slope(&self, average: Average) -> Option<Slope> {
        let (mut design, mut y, mut s) = (Vec::new(), Vec::new(), Vec::new());
        for (x, taus) in &self.targets {
            if taus.len() < 2 {
                continue;
            }
            let ln: Vec<f64> = taus.iter().map(|t| t.ln()).collect();
            let (v, e) = average.of(taus, &ln);
            if !(e.is_finite() && e > 0.0) {
                continue;
            }
            design.push(vec![1.0, *x]);
            y.push(v);
            s.push(e);
        }
        if y.len() < 3 {
            return None;
        }
        let fit = weighted_least_squares(&design, &y, &s)?;
        Some((
            fit.params[1],
            fit.error(1),
            chi_square_p_value(fit.chi2, fit.dof),
        ))
    }
}

/// Targets usable with this `F_c` and `E`: up to half the `x` of `F0 = 0`.
fn usable(targets: &[f64], critical_force: f64, modulus: f64) -> Vec<f64> {
    within_reach(targets, critical_force, modulus, KT)
}

/// An ensemble of one reading on the square lattice `side × side`, or the cubic one
/// `side³`.
fn ensemble(
    geometry: Geometry,
    side: usize,
    reading: &Reading,
    porosity: f64,
    seed: u64,
    pattern: PorosityEnsemble,
) -> Result<Arc<Ensemble>, ValidationError> {
    let lattice = match geometry {
        Geometry::Cubic => Lattice::cubic(side, side, side, reading.lateral),
        _ => Lattice::square(side, side, reading.lateral),
    }
    .map_err(|e| ValidationError::Setup(e.to_string()))?;
    Ensemble::homogeneous(Arc::new(lattice), porosity, seed, pattern)
        .and_then(|e| e.with_pore_sites(reading.pore_sites))
        .map(Arc::new)
        .map_err(|e| ValidationError::Setup(e.to_string()))
}

/// Runs `runs` lifetimes of each ensemble at each of its targets (`F0` from `loads`
/// at the study's `k_BT`), the noise's variance `noise` of it.
#[allow(clippy::too_many_arguments)]
fn lifetimes(
    runner: &Runner,
    label: &str,
    ensembles: &[Arc<Ensemble>],
    loads: &[Strength],
    targets: &[Vec<f64>],
    runs: usize,
    criterion: BreakingCriterion,
    noise: NoiseVariance,
) -> Result<Vec<Lifetimes>, ValidationError> {
    let jobs: Vec<(usize, usize, u64)> = targets
        .iter()
        .enumerate()
        .flat_map(|(k, ts)| {
            (0..ts.len()).flat_map(move |t| (0..runs as u64).map(move |r| (k, t, r)))
        })
        .collect();
    let samples: Vec<LifetimeSample> = runner.run(label, &jobs, |&(k, t, r), backends| {
        // x is the paper's, at k_BT; the noise's variance is `noise` of k_BT.
        let (critical_force, modulus) = (loads[k].critical_force, loads[k].modulus);
        let force = force_at_reduced_load(critical_force, modulus, KT, targets[k][t]).max(0.0);
        // Each target draws its own samples (redrawn ensembles: its own patterns).
        let index = ((t as u64) << 32) + r;
        sampling::lifetime_by(
            backends,
            &ensembles[k],
            index,
            Load::Absolute(force),
            noise.of(KT),
            Dynamics::Event,
            criterion,
        )
    })?;
    let mut at = 0;
    Ok(targets
        .iter()
        .zip(loads)
        .map(|(ts, load)| Lifetimes {
            critical_force: load.critical_force,
            modulus: load.modulus,
            targets: ts
                .iter()
                .map(|&x| {
                    let chunk = &samples[at..at + runs];
                    at += runs;
                    let taus = chunk.iter().map(|s| s.lifetime).filter(|&t| t > 0.0);
                    (x, taus.collect())
                })
                .collect(),
        })
        .collect())
}

/// `patterns` fixed patterns per porosity of one reading at one size, porosity by
/// porosity: the study's patterns, each from its own seed.
fn fixed_patterns(
    geometry: Geometry,
    side: usize,
    reading: &Reading,
    porosities: &[f64],
    patterns: usize,
) -> Result<Vec<Arc<Ensemble>>, ValidationError> {
    let mut ensembles = Vec::new();
    for &phi in porosities {
        for m in 0..patterns {
            // The cubic lattice's patterns draw from their own master seed.
            let master = match geometry {
                Geometry::Cubic => SEED ^ CUBIC_SALT,
                _ => SEED,
            };
            let seed = sample_seed(
                master,
                ((side as u64) << 40) + ((1000.0 * phi) as u64) * 1000 + m as u64,
            );
            ensembles.push(ensemble(
                geometry,
                side,
                reading,
                phi,
                seed,
                PorosityEnsemble::Fixed,
            )?);
        }
    }
    Ok(ensembles)
}

/// The quasi-static `F_c` and `E` of each pattern.
fn pattern_strengths(
    runner: &Runner,
    geometry: Geometry,
    side: usize,
    reading: &Reading,
    ensembles: &[Arc<Ensemble>],
) -> Result<Vec<Strength>, ValidationError> {
    let label = format!("study {geometry} L = {side}, {}: F_c", reading.name);
    runner.run(&label, ensembles, |e, backends| {
        sampling::strength(backends, e, 0)
    })
}

/// The fixed patterns of `design` at one reading, with their lifetimes:
/// `[porosity][pattern]`.
pub(crate) fn quenched(
    runner: &Runner,
    geometry: Geometry,
    reading: &Reading,
    design: &SideDesign,
) -> Result<Vec<Vec<Lifetimes>>, ValidationError> {
    let SideDesign {
        side,
        patterns,
        runs,
        ref targets,
        ref porosities,
    } = *design;
    let ensembles = fixed_patterns(geometry, side, reading, porosities, patterns)?;
    let strengths = pattern_strengths(runner, geometry, side, reading, &ensembles)?;
    let reachable: Vec<Vec<f64>> = strengths
        .iter()
        .map(|s| usable(targets, s.critical_force, s.modulus))
        .collect();
    let label = format!("study {geometry} L = {side}, {}: lifetimes", reading.name);
    let all = lifetimes(
        runner,
        &label,
        &ensembles,
        &strengths,
        &reachable,
        runs,
        reading.criterion,
        NoiseVariance::Kt,
    )?;
    Ok(all.chunks(patterns).map(<[_]>::to_vec).collect())
}

/// Redrawn patterns at one reading, `F0` from the quenched patterns' mean `F_c`, `E`:
/// `[porosity]`.
fn redrawn(
    runner: &Runner,
    reading: &Reading,
    quenched: &[Vec<Lifetimes>],
    profile: &StudyProfile,
) -> Result<Vec<Lifetimes>, ValidationError> {
    let side = profile.reading_side;
    let mut ensembles = Vec::new();
    let mut loads = Vec::new();
    let mut targets = Vec::new();
    for (k, (&phi, patterns)) in POROSITIES.iter().zip(quenched).enumerate() {
        let mean =
            |f: fn(&Lifetimes) -> f64| patterns.iter().map(f).sum::<f64>() / patterns.len() as f64;
        let load = Strength::reference(mean(|l| l.critical_force), mean(|l| l.modulus));
        let seed = sample_seed(SEED ^ 0x5EED, k as u64);
        ensembles.push(ensemble(
            Geometry::Square,
            side,
            reading,
            phi,
            seed,
            PorosityEnsemble::Redrawn,
        )?);
        targets.push(usable(&profile.targets, load.critical_force, load.modulus));
        loads.push(load);
    }
    let label = format!("study {}: redrawn", reading.name);
    let runs = profile.reading_runs * profile.reading_patterns;
    lifetimes(
        runner,
        &label,
        &ensembles,
        &loads,
        &targets,
        runs,
        reading.criterion,
        NoiseVariance::Kt,
    )
}

/// One row of the readings table.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LawRow {
    /// The reading.
    pub reading: String,
    /// Own `F_c`, `E` per pattern (quenched) or the ensemble's (redrawn).
    pub ensemble: String,
    /// The average of the lifetimes at each `x`.
    pub average: String,
    /// `(Φ, ⟨g⟩, its error)`.
    pub g: Vec<(f64, f64, f64)>,
    /// `γ ± σ`.
    pub gamma: (f64, f64),
    /// `χ ± σ`.
    pub chi: (f64, f64),
    /// `χ²/dof` of the straight line through `g`.
    pub reduced_chi2: f64,
    /// p of that χ² (linearity).
    pub p_linear: f64,
    /// `g` rises with Φ (every step up by more than its error).
    pub rises: bool,
    /// Fraction of slopes whose `ln τ`-against-`x` line has p ≥ 0.01 (the Arrhenius form).
    pub arrhenius: f64,
    /// γ, χ and linearity within the criterion of `fig3-law`.
    pub agrees: bool,
}

pub(crate) fn law_row(
    reading: &str,
    ensemble: &str,
    average: Average,
    slopes: &[Vec<(f64, f64, f64)>],
    quenched: bool,
) -> Option<LawRow> {
    // slopes[porosity] = (g, error, p) of each pattern (or the one redrawn line).
    let mut g = Vec::new();
    let (mut linear, mut total) = (0usize, 0usize);
    for (phi, s) in POROSITIES.iter().zip(slopes) {
        if s.is_empty() {
            return None;
        }
        total += s.len();
        linear += s.iter().filter(|x| x.2 >= 0.01).count();
        if quenched {
            let sum = Summary::of(&s.iter().map(|x| x.0).collect::<Vec<_>>());
            g.push((*phi, sum.mean, sum.stderr));
        } else {
            g.push((*phi, s[0].0, s[0].1));
        }
    }
    let law: FittedLaw = law_of(&g)?;
    let rises = g
        .windows(2)
        .all(|w| w[1].1 - w[0].1 > (w[0].2.powi(2) + w[1].2.powi(2)).sqrt());
    Some(LawRow {
        reading: reading.into(),
        ensemble: ensemble.into(),
        average: average.name().into(),
        g,
        gamma: law.gamma,
        chi: law.chi,
        reduced_chi2: law.reduced_chi2,
        p_linear: law.p_linear,
        rises,
        arrhenius: linear as f64 / total as f64,
        agrees: law.agrees(),
    })
}

/// Fig. 5's CV at one reading, porosity and ensemble.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CvRow {
    /// The reading.
    pub reading: String,
    /// `fixed` or `redrawn`.
    pub ensemble: String,
    /// Porosity.
    pub porosity: f64,
    /// `σ(τ)/⟨τ⟩ ± σ`.
    pub cv: (f64, f64),
    /// Within the paper's `0.56 ± 0.1` (porous samples only).
    pub agrees: bool,
}

fn cv_rows(
    runner: &Runner,
    reading: &Reading,
    quenched: &[Vec<Lifetimes>],
    profile: &StudyProfile,
) -> Result<Vec<CvRow>, ValidationError> {
    let side = profile.reading_side;
    // One load for every porosity: half the mean F_c at Φ = 28% (as `fig5`).
    let at28 = &quenched[POROSITIES.len() - 1];
    let force = 0.5 * at28.iter().map(|l| l.critical_force).sum::<f64>() / at28.len() as f64;
    let mut specs = Vec::new();
    for (k, &phi) in CV_POROSITIES.iter().enumerate() {
        for pattern in [PorosityEnsemble::Fixed, PorosityEnsemble::Redrawn] {
            let seed = sample_seed(
                SEED ^ 0xC5,
                (2 * k + usize::from(pattern == PorosityEnsemble::Redrawn)) as u64,
            );
            specs.push((
                phi,
                pattern,
                ensemble(Geometry::Square, side, reading, phi, seed, pattern)?,
            ));
        }
    }
    let jobs: Vec<(usize, u64)> = (0..specs.len())
        .flat_map(|s| (0..profile.cv_runs as u64).map(move |r| (s, r)))
        .collect();
    let label = format!("study {}: Fig. 5 CV", reading.name);
    let samples = runner.run(&label, &jobs, |&(s, r), backends| {
        let e = &specs[s].2;
        sampling::lifetime_by(
            backends,
            e,
            r,
            Load::Absolute(force),
            KT,
            Dynamics::Event,
            reading.criterion,
        )
    })?;
    Ok(specs
        .iter()
        .zip(samples.chunks(profile.cv_runs))
        .map(|((phi, pattern, _), chunk)| {
            let taus: Vec<f64> = chunk
                .iter()
                .map(|s| s.lifetime)
                .filter(|&t| t > 0.0)
                .collect();
            let cv = coefficient_of_variation(&taus);
            CvRow {
                reading: reading.name.into(),
                ensemble: pattern.name().into(),
                porosity: *phi,
                cv,
                agrees: (cv.0 - PAPER_CV.0).abs() <= PAPER_CV.1 + 2.0 * cv.1,
            }
        })
        .collect())
}

/// `⟨g⟩` at one size and porosity (default reading, `ln⟨τ⟩`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SizeRow {
    /// Lattice side.
    pub side: usize,
    /// Porosity.
    pub porosity: f64,
    /// `⟨g⟩`, its standard error, the spread and the pattern count.
    pub g: (f64, f64, f64, usize),
    /// The weakest-link prediction over the same patterns.
    pub theory: barrier::PatternTheory,
}

/// The trend of `g` with `L` at one porosity.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SizeTrend {
    /// Porosity.
    pub porosity: f64,
    /// `g = a + b ln L`: `(a, b, χ²/dof)`.
    pub log_law: (f64, f64, f64),
    /// `g = A L^β`: `(A, β, χ²/dof)`.
    pub power_law: (f64, f64, f64),
    /// `g = g∞ + c L^−ω` (saturation at `g∞` when `c < 0`, `ω > 0`):
    /// `(g∞, c, ω, χ²/dof)`; `ω` on a grid from 0.01 to 4.
    pub saturating_law: (f64, f64, f64, f64),
    /// The AIC of each law (`χ² + 2k`, `k` its parameters), `(log, power, saturating)`.
    pub aic: (f64, f64, f64),
    /// The law with the smallest AIC (`log`, `power` or `saturating`).
    pub preferred: String,
    /// The paper's `g(Φ)`.
    pub paper_g: f64,
    /// The side at which the preferred law gives the paper's `g(Φ)`, if any.
    pub paper_met_at: Option<f64>,
}

/// The trend of `(L, value, standard error)` points with `L` at one porosity.
fn size_trend(porosity: f64, points: &[(f64, f64, f64)]) -> Option<SizeTrend> {
    let pts: Vec<(f64, f64, f64)> = points
        .iter()
        .map(|&(l, v, e)| (l, v, e.max(1e-9)))
        .collect();
    if pts.len() < 3 {
        return None;
    }
    // A law linear in its parameters: each point's row of the design is `row(L)`.
    let fit = |row: &dyn Fn(f64) -> Vec<f64>| {
        let design: Vec<Vec<f64>> = pts.iter().map(|p| row(p.0)).collect();
        let y: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let s: Vec<f64> = pts.iter().map(|p| p.2).collect();
        weighted_least_squares(&design, &y, &s)
    };
    let log = fit(&|l: f64| vec![1.0, l.ln()])?;
    // β and ω on grids of 0.01 (each law is linear in its other parameters at a fixed
    // exponent): the best fit of each.
    let best = |steps: usize, row: &dyn Fn(f64, f64) -> Vec<f64>| {
        (1..=steps)
            .map(|i| i as f64 * 0.01)
            .filter_map(|e| fit(&|l: f64| row(e, l)).map(|f| (e, f)))
            .min_by(|a, b| a.1.chi2.total_cmp(&b.1.chi2))
    };
    let power = best(300, &|beta, l| vec![l.powf(beta)])?;
    let saturating = best(400, &|omega, l| vec![1.0, l.powf(-omega)])?;
    let per_dof = |chi2: f64, k: f64| chi2 / (pts.len() as f64 - k).max(1.0);
    let aic = (
        log.chi2 + 2.0 * 2.0,
        power.1.chi2 + 2.0 * 2.0,
        saturating.1.chi2 + 2.0 * 3.0,
    );
    let paper_g = PAPER_GAMMA * (PAPER_CHI * porosity + 1.0);
    let reachable = |l: f64| (l.is_finite() && l >= 2.0).then_some(l);
    let (preferred, met) = if aic.0 <= aic.1 && aic.0 <= aic.2 {
        let (a, b) = (log.params[0], log.params[1]);
        (
            "log",
            reachable(((paper_g - a) / b).exp()).filter(|_| b != 0.0),
        )
    } else if aic.1 <= aic.2 {
        let (amplitude, beta) = (power.1.params[0], power.0);
        ("power", reachable((paper_g / amplitude).powf(1.0 / beta)))
    } else {
        let (g_inf, c, omega) = (saturating.1.params[0], saturating.1.params[1], saturating.0);
        let ratio = (paper_g - g_inf) / c;
        (
            "saturating",
            reachable(ratio.powf(-1.0 / omega)).filter(|_| ratio > 0.0),
        )
    };
    Some(SizeTrend {
        porosity,
        log_law: (log.params[0], log.params[1], log.reduced_chi2()),
        power_law: (power.1.params[0], power.0, per_dof(power.1.chi2, 2.0)),
        saturating_law: (
            saturating.1.params[0],
            saturating.1.params[1],
            saturating.0,
            per_dof(saturating.1.chi2, 3.0),
        ),
        aic,
        preferred: preferred.into(),
        paper_g,
        paper_met_at: met,
    })
}

impl SizeTrend {
    /// The preferred law's value at side `l`.
    fn at(&self, l: f64) -> f64 {
        match self.preferred.as_str() {
            "log" => self.log_law.0 + self.log_law.1 * l.ln(),
            "power" => self.power_law.0 * l.powf(self.power_law.1),
            _ => self.saturating_law.0 + self.saturating_law.1 * l.powf(-self.saturating_law.2),
        }
    }

    /// The three laws' header cells for a table of trends of `quantity`.
    pub(crate) fn header(quantity: &str) -> String {
        format!(
            "{quantity} = a + b ln L (a, b, χ²/dof) | = A L^β (A, β, χ²/dof) | \
             = g∞ + c L^−ω (g∞, c, ω, χ²/dof) | AIC (log, power, saturating) | preferred"
        )
    }

    /// The three laws' cells of its row, matching [`SizeTrend::header`].
    pub(crate) fn cells(&self) -> String {
        let (l, p, q, a) = (self.log_law, self.power_law, self.saturating_law, self.aic);
        format!(
            "{:.2}, {:.2}, {:.1} | {:.2}, {:.2}, {:.1} | {:.2}, {:.2}, {:.2}, {:.1} | {:.1}, {:.1}, {:.1} | {}",
            l.0, l.1, l.2, p.0, p.1, p.2, q.0, q.1, q.2, q.3, a.0, a.1, a.2, self.preferred
        )
    }
}

/// The homogenised network's own law beside the porous `⟨g⟩` (default reading).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HomogenisedRow {
    /// Porosity.
    pub porosity: f64,
    /// The porous `⟨g⟩ ± σ` (patterns' own `F_c`, `E`; `ln⟨τ⟩`).
    pub porous_g: (f64, f64),
    /// Uniform threshold `f_c` = the porous patterns' mean `F_c`.
    pub threshold: f64,
    /// The intact network's slope `a ± σ` on its own `x` (50–90% of the `x` of `F0 = 0`).
    pub a: (f64, f64),
    /// `g/a ± σ`.
    pub ratio: (f64, f64),
}

/// The targets of an intact network with uniform threshold `threshold` (`E = 1`):
/// 50–90% of its `x` of `F0 = 0`, to two decimals (at smaller `x` its `~L²` equally
/// loaded springs break within a step).
pub(crate) fn intact_targets(threshold: f64) -> Vec<f64> {
    let x_max = reduced_load(threshold, 1.0, KT, 0.0);
    [0.5, 0.6, 0.7, 0.8, 0.9]
        .iter()
        .map(|f| (100.0 * f * x_max).round() / 100.0)
        .collect()
}

fn homogenised(
    runner: &Runner,
    quenched: &[Vec<Lifetimes>],
    profile: &StudyProfile,
) -> Result<Vec<HomogenisedRow>, ValidationError> {
    let side = profile.reading_side;
    let lattice = sampling::square(side)?;
    let mut ensembles = Vec::new();
    let mut loads = Vec::new();
    let mut targets = Vec::new();
    for (k, patterns) in quenched.iter().enumerate() {
        let threshold =
            patterns.iter().map(|l| l.critical_force).sum::<f64>() / patterns.len() as f64;
        ensembles.push(sampling::uniform_threshold_ensemble(
            &lattice,
            threshold,
            sample_seed(SEED ^ 0x40, k as u64),
        )?);
        loads.push(Strength::reference(threshold, 1.0));
        targets.push(intact_targets(threshold));
    }
    let runs = profile.reading_runs * 2;
    let own = lifetimes(
        runner,
        "study: homogenised",
        &ensembles,
        &loads,
        &targets,
        runs,
        BreakingCriterion::TwoSided,
        NoiseVariance::Kt,
    )?;
    Ok(POROSITIES
        .iter()
        .zip(quenched)
        .zip(&own)
        .map(|((&porosity, patterns), h)| {
            let g = Summary::of(&mean_tau_slopes(patterns));
            let (a, ae, _) = h
                .slope(Average::MeanTau)
                .unwrap_or((f64::NAN, f64::NAN, f64::NAN));
            let ratio = g.mean / a;
            HomogenisedRow {
                porosity,
                porous_g: (g.mean, g.stderr),
                threshold: h.critical_force,
                a: (a, ae),
                ratio: (
                    ratio,
                    ratio * ((g.stderr / g.mean).powi(2) + (ae / a).powi(2)).sqrt(),
                ),
            }
        })
        .collect())
}

/// Everything the study measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Study {
    /// The profile's name.
    pub profile: String,
    /// `⟨g⟩` by size and porosity.
    pub sizes: Vec<SizeRow>,
    /// Its trend with size, per porosity.
    pub trends: Vec<SizeTrend>,
    /// The weakest-link prediction at sizes without thermal runs.
    pub predicted: Vec<barrier::PredictedRow>,
    /// The prediction's trend with size over every size (measured and predicted), per
    /// porosity.
    pub predicted_trends: Vec<SizeTrend>,
    /// The intact network's own `g(0, L)`.
    pub intact: Vec<barrier::IntactRow>,
    /// The law under each reading and average.
    pub laws: Vec<LawRow>,
    /// Fig. 5's CV under each reading.
    pub cvs: Vec<CvRow>,
    /// The homogenised network's own law.
    pub homogenised: Vec<HomogenisedRow>,
    /// The noise-variance reading.
    pub noise: noise::NoiseReading,
}

/// Loads a finished stage from `dir`, or computes and stores it.
pub(crate) fn stage<T: Serialize + DeserializeOwned>(
    dir: &Path,
    key: &str,
    compute: impl FnOnce() -> Result<T, ValidationError>,
) -> Result<T, ValidationError> {
    let path = dir.join(format!("{key}.json"));
    if let Ok(text) = std::fs::read_to_string(&path)
        && let Ok(value) = serde_json::from_str(&text)
    {
        eprintln!("{key:>40}: kept from an earlier run");
        return Ok(value);
    }
    let value = compute()?;
    let text = serde_json::to_string(&value).map_err(|e| ValidationError::Output(e.to_string()))?;
    write_whole(&path, text)
        .map_err(|e| ValidationError::Output(format!("{}: {e}", path.display())))?;
    Ok(value)
}

/// The stage directory `out/stages/` (made if missing) and a runner on `threads`
/// workers.
pub(crate) fn stages_and_runner(
    out: &Path,
    threads: Option<usize>,
) -> Result<(std::path::PathBuf, Runner), ValidationError> {
    let stages = out.join("stages");
    std::fs::create_dir_all(&stages)
        .map_err(|e| ValidationError::Output(format!("{}: {e}", stages.display())))?;
    Ok((stages, Runner::new(threads)?))
}

/// Runs the study on `threads` workers (`None`: all cores), keeping finished stages in
/// `out/stages/` (a rerun with the same profile resumes from them).
pub fn run(
    profile: &StudyProfile,
    threads: Option<usize>,
    out: &Path,
) -> Result<Study, ValidationError> {
    let (stages, runner) = stages_and_runner(out, threads)?;
    let sizes = size_rows(&stages, &runner, profile)?;
    let trends = POROSITIES
        .iter()
        .filter_map(|&phi| {
            let points: Vec<(f64, f64, f64)> = sizes
                .iter()
                .filter(|r| r.porosity == phi)
                .map(|r| (r.side as f64, r.g.0, r.g.1))
                .collect();
            size_trend(phi, &points)
        })
        .collect();
    let predicted = barrier::predicted_rows(&stages, &runner, profile)?;
    let intact = barrier::intact_rows(&stages, &runner, profile)?;
    let predicted_trends = POROSITIES
        .iter()
        .filter_map(|&phi| {
            let measured = sizes
                .iter()
                .filter(|r| r.porosity == phi)
                .map(|r| (r.side as f64, r.theory.barrier.0, r.theory.barrier.1));
            let beyond = barrier::beyond_measured(&predicted, &sizes, phi)
                .map(|r| (r.side as f64, r.barrier.0, r.barrier.1));
            size_trend(phi, &measured.chain(beyond).collect::<Vec<_>>())
        })
        .collect();
    let ReadingRows {
        laws,
        cvs,
        homogenised,
        noise,
    } = reading_rows(&stages, &runner, profile)?;
    Ok(Study {
        profile: profile.name.into(),
        sizes,
        trends,
        predicted,
        predicted_trends,
        intact,
        laws,
        cvs,
        homogenised,
        noise,
    })
}

/// Computes and keeps only the 2D stages at side `side` (its size, intact and
/// strength-only stages), one task of a job array: a later [`run`] on the same `out`
/// collects them. Returns how many of the profile's lists hold `side`.
pub fn run_side(
    profile: &StudyProfile,
    side: usize,
    threads: Option<usize>,
    out: &Path,
) -> Result<usize, ValidationError> {
    let only = StudyProfile {
        sizes: profile
            .sizes
            .iter()
            .copied()
            .filter(|&s| s == side)
            .collect(),
        large: profile
            .large
            .iter()
            .filter(|d| d.side == side)
            .cloned()
            .collect(),
        predicted_sizes: profile
            .predicted_sizes
            .iter()
            .copied()
            .filter(|&s| s == side)
            .collect(),
        ..profile.clone()
    };
    let found = only.sizes.len() + only.large.len() + only.predicted_sizes.len();
    if found == 0 {
        let sides: std::collections::BTreeSet<usize> = profile
            .square_sides()
            .into_iter()
            .chain(profile.predicted_sizes.iter().copied())
            .collect();
        let sides: Vec<String> = sides.iter().map(usize::to_string).collect();
        return Err(ValidationError::Setup(format!(
            "side {side} is not in the {} profile (its square sides: {})",
            profile.name,
            sides.join(", ")
        )));
    }
    let (stages, runner) = stages_and_runner(out, threads)?;
    size_rows(&stages, &runner, &only)?;
    barrier::intact_rows(&stages, &runner, &only)?;
    barrier::predicted_rows(&stages, &runner, &only)?;
    Ok(found)
}

/// The `g` of each fixed pattern, from `ln⟨τ⟩`.
fn mean_tau_slopes(patterns: &[Lifetimes]) -> Vec<f64> {
    patterns
        .iter()
        .filter_map(|l| l.slope(Average::MeanTau).map(|s| s.0))
        .collect()
}

/// The size study: `⟨g⟩` at the default reading per size and porosity, each size a
/// stage.
fn size_rows(
    stages: &Path,
    runner: &Runner,
    profile: &StudyProfile,
) -> Result<Vec<SizeRow>, ValidationError> {
    let default = &READINGS[0];
    let mut sizes = Vec::new();
    for design in profile.square_designs() {
        let side = design.side;
        let q = stage(
            stages,
            &format!("{}-{}", profile.name, design.stage_key()),
            || quenched(runner, Geometry::Square, default, &design),
        )?;
        for (&phi, patterns) in design.porosities.iter().zip(&q) {
            let slopes: Vec<Option<f64>> = patterns
                .iter()
                .map(|l| l.slope(Average::MeanTau).map(|s| s.0))
                .collect();
            let s = Summary::of(&slopes.iter().flatten().copied().collect::<Vec<_>>());
            sizes.push(SizeRow {
                side,
                porosity: phi,
                g: (s.mean, s.stderr, s.std, s.n),
                theory: barrier::pattern_theory(patterns, &slopes),
            });
        }
    }
    Ok(sizes)
}

/// What the readings measured.
struct ReadingRows {
    /// The law under each reading, ensemble and average.
    laws: Vec<LawRow>,
    /// Fig. 5's CV under each reading.
    cvs: Vec<CvRow>,
    /// The homogenised network's own law (default reading).
    homogenised: Vec<HomogenisedRow>,
    /// The noise-variance reading (default reading's patterns).
    noise: noise::NoiseReading,
}

/// Every reading's laws and Fig. 5 CVs, and (at the default reading) the homogenised
/// network's law, each reading's parts a stage.
fn reading_rows(
    stages: &Path,
    runner: &Runner,
    profile: &StudyProfile,
) -> Result<ReadingRows, ValidationError> {
    let mut laws = Vec::new();
    let mut cvs = Vec::new();
    let mut homogenised_rows = Vec::new();
    let mut noise_reading = None;
    for (r, reading) in READINGS.iter().enumerate() {
        let key = format!("{}-reading-{r}", profile.name);
        let q = stage(stages, &format!("{key}-quenched"), || {
            quenched(runner, Geometry::Square, reading, &profile.reading_design())
        })?;
        let red = stage(stages, &format!("{key}-redrawn"), || {
            redrawn(runner, reading, &q, profile)
        })?;
        laws.extend(reading_laws(reading, &q, &red));
        cvs.extend(stage(stages, &format!("{key}-cv"), || {
            cv_rows(runner, reading, &q, profile)
        })?);
        if r == 0 {
            homogenised_rows = stage(stages, &format!("{key}-homogenised"), || {
                homogenised(runner, &q, profile)
            })?;
            noise_reading = Some(noise::noise_reading(stages, runner, profile, &q)?);
        }
    }
    Ok(ReadingRows {
        laws,
        cvs,
        homogenised: homogenised_rows,
        noise: noise_reading
            .ok_or_else(|| ValidationError::Unexpected("the default reading was not run".into()))?,
    })
}

/// The law of one reading under each average, over its fixed patterns (`quenched`) and
/// its redrawn ones (`redrawn`).
fn reading_laws(
    reading: &Reading,
    quenched: &[Vec<Lifetimes>],
    redrawn: &[Lifetimes],
) -> Vec<LawRow> {
    let mut laws = Vec::new();
    for average in Average::ALL {
        let slopes: Vec<Vec<(f64, f64, f64)>> = quenched
            .iter()
            .map(|patterns| patterns.iter().filter_map(|l| l.slope(average)).collect())
            .collect();
        laws.extend(law_row(
            reading.name,
            "own F_c, E (fixed patterns)",
            average,
            &slopes,
            true,
        ));
        let slopes: Vec<Vec<(f64, f64, f64)>> = redrawn
            .iter()
            .map(|l| l.slope(average).into_iter().collect())
            .collect();
        laws.extend(law_row(
            reading.name,
            "⟨F_c⟩, ⟨E⟩ (redrawn patterns)",
            average,
            &slopes,
            false,
        ));
    }
    laws
}

/// The least and the greatest of `values` (`(∞, −∞)` for none).
fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

impl Study {
    /// The figures: `g` against `L` per porosity, `⟨g⟩(Φ)` per reading, and the
    /// weakest-link prediction against `L`.
    pub fn figures(&self) -> Vec<Figure> {
        let mut by_size = Vec::new();
        for (c, &phi) in POROSITIES.iter().enumerate() {
            let rows: Vec<&SizeRow> = self.sizes.iter().filter(|r| r.porosity == phi).collect();
            by_size.push(Series::points(
                &format!("Φ = {:.0}%", 100.0 * phi),
                rows.iter().map(|r| (r.side as f64, r.g.0)).collect(),
                Some(rows.iter().map(|r| r.g.1).collect()),
                c,
            ));
            if let Some(t) = self.trends.iter().find(|t| t.porosity == phi) {
                let (lo, hi) = (rows[0].side as f64, rows[rows.len() - 1].side as f64);
                let curve: Vec<(f64, f64)> = (0..=20)
                    .map(|i| lo * (hi / lo).powf(i as f64 / 20.0))
                    .map(|l| (l, t.at(l)))
                    .collect();
                by_size.push(Series::line("", curve, c));
                by_size.push(Series::line(
                    if c == 0 { "paper's g(Φ)" } else { "" },
                    vec![(lo, t.paper_g), (hi, t.paper_g)],
                    6,
                ));
            }
        }
        let mut by_reading = Vec::new();
        for (c, row) in self
            .laws
            .iter()
            .filter(|l| l.average == Average::MeanTau.name() && l.ensemble.starts_with("own"))
            .enumerate()
        {
            by_reading.push(Series::points(
                &row.reading,
                row.g.iter().map(|g| (g.0, g.1)).collect(),
                Some(row.g.iter().map(|g| g.2).collect()),
                c,
            ));
        }
        by_reading.push(Series::line(
            "paper: g = 0.75 (27.6 Φ + 1)",
            (0..=30)
                .map(|k| k as f64 / 100.0)
                .map(|p| (p, PAPER_GAMMA * (PAPER_CHI * p + 1.0)))
                .collect(),
            6,
        ));
        vec![
            Figure::single(
                "fidelity_g_against_size",
                "⟨g⟩ over fixed patterns (± standard error) against the lattice side L at k_BT = 0.01, \
                 the preferred trend fit per porosity, and the paper's g(Φ) (grey lines).",
                Panel {
                    title: "g(Φ) against L".into(),
                    x: Axis::log("lattice side L"),
                    y: Axis::linear("⟨g⟩"),
                    series: by_size,
                },
            ),
            Figure::single(
                "fidelity_g_by_reading",
                "⟨g⟩(Φ) over fixed patterns (own F_c and E, ln⟨τ⟩) under each reading of the paper, \
                 and the paper's law.",
                Panel {
                    title: "g(Φ) under each reading".into(),
                    x: Axis::linear("porosity Φ"),
                    y: Axis::linear("⟨g⟩"),
                    series: by_reading,
                },
            ),
            self.theory_figure(),
        ]
    }

    /// The plain conclusion.
    pub fn conclusion(&self, profile: &StudyProfile) -> String {
        [
            self.law_verdict(),
            self.law_spread(),
            self.robust_findings(),
            self.cv_finding(),
            self.size_finding(profile),
            self.theory_finding(),
            self.noise.finding(profile.reading_side),
        ]
        .concat()
    }

    /// Whether any combination of reading, ensemble and average meets the paper's law.
    fn law_verdict(&self) -> String {
        let matching: Vec<&LawRow> = self.laws.iter().filter(|l| l.agrees).collect();
        let n = self.laws.len();
        if matching.is_empty() {
            return format!(
                "**No reading reproduces the paper's γ = 0.75, χ = 27.6**: in none of the {n} \
                 combinations of reading, ensemble and average are γ and χ within 3 standard \
                 errors of the paper's with ⟨g⟩(Φ) linear. "
            );
        }
        let rows: Vec<String> = matching
            .iter()
            .map(|l| {
                format!(
                    "{} / {} / {} (γ {:.1}σ and χ {:.1}σ from the paper's, p = {:.2})",
                    l.reading,
                    l.ensemble,
                    l.average,
                    (l.gamma.0 - PAPER_GAMMA).abs() / l.gamma.1,
                    (l.chi.0 - PAPER_CHI).abs() / l.chi.1,
                    l.p_linear
                )
            })
            .collect();
        format!(
            "**{} of {n} combinations of reading, ensemble and average meet the paper's law \
             within the criterion**: {}. With {n} combinations tried, a pass at the edge \
             of 3σ is what chance gives about once; it is not a reproduction unless the \
             neighbouring averages of the same reading agree. ",
            matching.len(),
            rows.join("; ")
        )
    }

    /// The range of γ and χ over every combination, and how often g is above the
    /// paper's.
    fn law_spread(&self) -> String {
        let (g_lo, g_hi) = extent(self.laws.iter().map(|l| l.gamma.0));
        let (c_lo, c_hi) = extent(self.laws.iter().map(|l| l.chi.0));
        let n = self.laws.len();
        let above = self
            .laws
            .iter()
            .filter(|l| {
                l.g.iter()
                    .all(|&(phi, g, _)| g > PAPER_GAMMA * (PAPER_CHI * phi + 1.0))
            })
            .count();
        format!(
            "Over every combination γ = {g_lo:.2} … {g_hi:.2} (paper 0.75) and χ = {c_lo:.1} … \
             {c_hi:.1} (paper 27.6); in {above} of {n} combinations g is above the paper's \
             g(Φ) at every porosity. "
        )
    }

    /// What holds under every reading: g rising with Φ, and the Arrhenius form.
    fn robust_findings(&self) -> String {
        let n = self.laws.len();
        let rises = self.laws.iter().filter(|l| l.rises).count();
        let arrhenius = self
            .laws
            .iter()
            .map(|l| l.arrhenius)
            .fold(f64::INFINITY, f64::min);
        format!(
            "Robust to every reading: g rises with Φ ({rises} of {n} combinations), and ln τ is \
             linear in x (the Arrhenius form of eq. (1)) for most slopes (at least {:.0}% in \
             every combination; the temperature independence of g is checked at the default \
             reading by the validation's `fig3`). ",
            100.0 * arrhenius
        )
    }

    /// Fig. 5's CV of τ over the porous samples, with fixed and with redrawn patterns.
    fn cv_finding(&self) -> String {
        let porous = |e: &str| {
            extent(
                self.cvs
                    .iter()
                    .filter(|c| c.porosity > 0.0 && c.ensemble == e)
                    .map(|c| c.cv.0),
            )
        };
        let (f_lo, f_hi) = porous("fixed");
        let (r_lo, r_hi) = porous("redrawn");
        format!(
            "Fig. 5's CV of τ is {f_lo:.2} … {f_hi:.2} with one pattern and {r_lo:.2} … \
             {r_hi:.2} with patterns redrawn (paper 0.56 ± 0.1): the paper's value is a \
             fixed-pattern value. "
        )
    }

    /// The trend of g with size, where it would meet the paper's, and the homogenised
    /// network's slope (empty without trends).
    fn size_finding(&self, profile: &StudyProfile) -> String {
        let (min_side, max_side) = (
            profile.square_sides().into_iter().min().unwrap_or(0) as f64,
            profile.square_sides().into_iter().max().unwrap_or(0) as f64,
        );
        let met: Vec<String> = self
            .trends
            .iter()
            .map(|t| match t.paper_met_at {
                Some(l) if l < min_side => format!(
                    "Φ = {:.0}%: L ≈ {l:.0}, below the smallest size measured",
                    100.0 * t.porosity
                ),
                Some(l) if l > max_side => format!(
                    "Φ = {:.0}%: L ≈ {l:.0}, beyond the largest size measured",
                    100.0 * t.porosity
                ),
                Some(l) => format!("Φ = {:.0}%: L ≈ {l:.0}", 100.0 * t.porosity),
                None => format!("Φ = {:.0}%: at no size", 100.0 * t.porosity),
            })
            .collect();
        if self.trends.is_empty() {
            return String::new();
        }
        let slopes: Vec<String> = self
            .trends
            .iter()
            .map(|t| format!("{:.2}", t.log_law.1))
            .collect();
        let preferred: Vec<String> = self
            .trends
            .iter()
            .map(|t| format!("{} at Φ = {:.0}%", t.preferred, 100.0 * t.porosity))
            .collect();
        // Saturation is seen only where the saturating law wins with a bound (c < 0)
        // and an exponent off its grid's lower edge (ω → 0 is the log law again).
        let saturated: Vec<String> = self
            .trends
            .iter()
            .filter(|t| {
                t.preferred == "saturating" && t.saturating_law.1 < 0.0 && t.saturating_law.2 > 0.01
            })
            .map(|t| {
                format!(
                    "Φ = {:.0}% (g∞ = {:.1})",
                    100.0 * t.porosity,
                    t.saturating_law.0
                )
            })
            .collect();
        let saturation = if saturated.is_empty() {
            format!("no porosity saturates up to L = {max_side:.0}")
        } else {
            format!("it saturates at {}", saturated.join(", "))
        };
        format!(
            "With size, g grows: of g = a + b ln L, A L^β and g∞ + c L^−ω the smallest AIC \
             picks {}, and {saturation} (the slopes b of g = a + b ln L are {}); the \
             paper's g(Φ) would be met at {}. The \
             homogenised network's own slope a is far below the porous g (g/a = {}): the \
             porous network does not follow the homogeneous network's law.",
            preferred.join(", "),
            slopes.join(", "),
            met.join("; "),
            self.homogenised
                .iter()
                .map(|h| format!("{:.1}", h.ratio.0))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }

    /// The study as Markdown, figures embedded as PNG.
    pub fn markdown(&self, profile: &StudyProfile) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Fidelity: the paper's lifetime law under its readings\n"
        );
        let _ = writeln!(
            s,
            "Generated by `cargo xtask study` ({} profile: sizes {:?} with {} fixed patterns per \
             porosity and {} runs per pattern and target at x = {:?}{}; readings at L = {} with {} \
             patterns and {} runs; Fig. 5 CV from {} runs per porosity and ensemble; k_BT = {KT}; \
             event-driven dynamics). Every g is the slope of the lifetime average against \
             x = (F_c − F0)²/(2E k_BT); ⟨g⟩ is its mean over the fixed patterns of a porosity, \
             ± the standard error of that mean (the pattern-to-pattern spread over √M).\n",
            profile.name,
            profile.sizes,
            profile.size_patterns,
            profile.size_runs,
            profile.targets,
            profile
                .large
                .iter()
                .map(|d| format!(
                    ", L = {} with {} patterns and {} runs at x = {:?}{}",
                    d.side,
                    d.patterns,
                    d.runs,
                    d.targets,
                    d.porosity_note()
                ))
                .collect::<String>(),
            profile.reading_side,
            profile.reading_patterns,
            profile.reading_runs,
            profile.cv_runs
        );
        let _ = writeln!(s, "## Conclusion\n\n{}\n", self.conclusion(profile));
        self.write_sizes(&mut s, profile);
        self.write_theory(&mut s, profile);
        self.write_readings(&mut s);
        self.write_cvs(&mut s);
        self.write_homogenisation(&mut s);
        self.noise.write(&mut s, profile);
        s
    }

    /// The size-dependence section: `⟨g⟩` per size and porosity, and its trends.
    fn write_sizes(&self, s: &mut String, profile: &StudyProfile) {
        let _ = writeln!(
            s,
            "## Size dependence (default reading, own F_c and E, ln⟨τ⟩)\n"
        );
        let _ = write!(s, "| Φ |");
        let sides = profile.square_sides();
        for side in &sides {
            let _ = write!(s, " L = {side} |");
        }
        let _ = writeln!(s, " paper |");
        let _ = writeln!(s, "|---|{}---|", "---|".repeat(sides.len()));
        for &phi in &POROSITIES {
            let _ = write!(s, "| {:.0}% |", 100.0 * phi);
            for side in &sides {
                if let Some(r) = self
                    .sizes
                    .iter()
                    .find(|r| r.side == *side && r.porosity == phi)
                {
                    let _ = write!(s, " {:.2} ± {:.2} |", r.g.0, r.g.1);
                } else {
                    let _ = write!(s, " — |");
                }
            }
            let _ = writeln!(s, " {:.2} |", PAPER_GAMMA * (PAPER_CHI * phi + 1.0));
        }
        let _ = writeln!(
            s,
            "\n| Φ | {} | paper's g met at |\n|---|---|---|---|---|---|---|",
            SizeTrend::header("g")
        );
        for t in &self.trends {
            let _ = writeln!(
                s,
                "| {:.0}% | {} | {} |",
                100.0 * t.porosity,
                t.cells(),
                t.paper_met_at
                    .map_or("no size".into(), |l| format!("L ≈ {l:.0} (extrapolated)"))
            );
        }
        let _ = writeln!(
            s,
            "\n![g against L](fidelity/fidelity_g_against_size.png)\n"
        );
    }

    /// The readings section: the law under each reading, ensemble and average.
    fn write_readings(&self, s: &mut String) {
        let _ = writeln!(s, "## Readings of the paper\n");
        let _ = writeln!(
            s,
            "γ and χ from the straight line g = γ(χΦ + 1) through ⟨g⟩ at Φ = 5, 10, 20, 28% \
             (errors from the stated errors of ⟨g⟩ alone); p: the χ² probability of that line; \
             Arrhenius: the fraction of slopes whose ln τ against x is a straight line (p ≥ 0.01); \
             verdict: `fig3-law`'s criterion (linear, γ and χ within 3σ of 0.75 and 27.6).\n"
        );
        let _ = writeln!(
            s,
            "| reading | F_c, E | average | γ | χ | χ²/dof | p | g rises | Arrhenius | verdict |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for l in &self.laws {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2} ± {:.2} | {:.1} ± {:.1} | {:.1} | {:.1e} | {} | {:.0}% | {} |",
                l.reading,
                l.ensemble,
                l.average,
                l.gamma.0,
                l.gamma.1,
                l.chi.0,
                l.chi.1,
                l.reduced_chi2,
                l.p_linear,
                if l.rises { "yes" } else { "no" },
                100.0 * l.arrhenius,
                if l.agrees {
                    "**matches the paper**"
                } else {
                    "differs"
                }
            );
        }
        let _ = writeln!(s, "\n![g by reading](fidelity/fidelity_g_by_reading.png)\n");
    }

    /// The Fig. 5 section: the CV of τ per reading and ensemble.
    fn write_cvs(&self, s: &mut String) {
        let _ = writeln!(s, "## Fig. 5: the CV of τ (paper: 0.56 ± 0.1)\n");
        let _ = write!(s, "| reading | ensemble |");
        for phi in CV_POROSITIES {
            let _ = write!(s, " Φ = {:.0}% |", 100.0 * phi);
        }
        let _ = writeln!(s, "\n|---|---|{}", "---|".repeat(CV_POROSITIES.len()));
        for reading in &READINGS {
            for ensemble in ["fixed", "redrawn"] {
                let _ = write!(s, "| {} | {ensemble} |", reading.name);
                for phi in CV_POROSITIES {
                    if let Some(c) = self.cvs.iter().find(|c| {
                        c.reading == reading.name && c.ensemble == ensemble && c.porosity == phi
                    }) {
                        let _ = write!(s, " {:.2} ± {:.2} |", c.cv.0, c.cv.1);
                    }
                }
                let _ = writeln!(s);
            }
        }
    }

    /// The homogenisation section: the porous g against the homogenised network's slope.
    fn write_homogenisation(&self, s: &mut String) {
        let _ = writeln!(s, "\n## Homogenisation, as the paper states it\n");
        let _ = writeln!(
            s,
            "The paper says a porous network's lifetime follows the law of a homogeneous network \
             whose thresholds all equal F_c(Φ). Here the intact network with f_c = ⟨F_c⟩ of the \
             patterns has its own law ln τ = ln τ0 + a x (fitted on 50–90% of the x of F0 = 0, where \
             its lifetimes exceed a step); the same law means g(Φ)/a = 1.\n"
        );
        let _ = writeln!(
            s,
            "| Φ | porous ⟨g⟩ | f_c | homogenised a | g/a |\n|---|---|---|---|---|"
        );
        for h in &self.homogenised {
            let _ = writeln!(
                s,
                "| {:.0}% | {:.2} ± {:.2} | {:.3} | {:.2} ± {:.2} | {:.2} ± {:.2} |",
                100.0 * h.porosity,
                h.porous_g.0,
                h.porous_g.1,
                h.threshold,
                h.a.0,
                h.a.1,
                h.ratio.0,
                h.ratio.1
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_side_and_porosity_is_sampled_by_one_design_under_its_own_stage() {
        for profile in [StudyProfile::full(), StudyProfile::small()] {
            let designs = profile.square_designs();
            let mut seen = Vec::new();
            for d in &designs {
                for &phi in &d.porosities {
                    assert!(
                        !seen.contains(&(d.side, phi.to_bits())),
                        "{}: L = {} at Φ = {phi} twice",
                        profile.name,
                        d.side
                    );
                    seen.push((d.side, phi.to_bits()));
                }
            }
            let mut keys: Vec<String> = designs.iter().map(SideDesign::stage_key).collect();
            keys.sort();
            keys.dedup();
            assert_eq!(
                keys.len(),
                designs.len(),
                "{}: a stage shared",
                profile.name
            );
        }
        let d = SideDesign::new(128, 8, 8, &[0.5]);
        assert_eq!(d.stage_key(), "size-128");
        let d = d.at_porosities(&[0.05, 0.28]);
        assert_eq!(
            (d.stage_key(), d.porosity_note()),
            ("size-128-phi5-28".into(), " at Φ = 5, 28%".into())
        );
    }
}
