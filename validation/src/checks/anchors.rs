//! Check 9, the exact anchors: the intact network (`E0 = 1`, `F_c = 1`), one missing
//! spring against the infinite lattice, and the event-driven dynamics against the
//! paper's time-stepped definition.

use super::context::{Check, Checked, Context, result};
use crate::check::{Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use std::sync::Arc;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_analysis::stats::{Summary, ks_two_sample};
use thermofrac_model::exact::{
    GAP_RATIO_INFINITE, NEIGHBOUR_RATIO_INFINITE, single_missing_spring,
};
use thermofrac_model::{
    Dynamics, Equilibrium, LinearBackend, Network, PorosityEnsemble, SolverError, SparsityPattern,
    Thresholds, critical_force, young_modulus,
};
use thermofrac_solvers::{BackendKind, BackendSettings, CgSettings, MultigridSettings};
use thermofrac_sweep::Backends;

/// Residual asked of CG and multigrid here, so their forces are exact like the direct
/// backends'.
const EXACT_CG_TOLERANCE: f64 = 1e-14;
/// Master seed of the dynamics comparison.
const DYNAMICS_SEED: u64 = 9_001;

/// The exact anchors: the intact network, one missing spring, the dynamics.
pub struct Anchors;

impl Check for Anchors {
    fn ids(&self) -> &'static [&'static str] {
        &["anchor-intact", "anchor-defect", "anchor-dynamics"]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        anchors(context.profile, context.runner)
    }
}

/// Runs the three anchors.
fn anchors(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
    let mut results = vec![intact(profile)?];
    let (defect, defect_figure) = defect(profile)?;
    results.push(defect);
    let (dynamics, dynamics_figure) = dynamics(profile, runner)?;
    results.push(dynamics);
    Ok((results, vec![defect_figure, dynamics_figure]))
}

pub(crate) fn exact_backend(
    kind: BackendKind,
    pattern: &Arc<SparsityPattern>,
) -> Result<Box<dyn LinearBackend>, SolverError> {
    let cg = CgSettings {
        tolerance: EXACT_CG_TOLERANCE,
        ..Default::default()
    };
    let multigrid = MultigridSettings {
        tolerance: EXACT_CG_TOLERANCE,
        ..Default::default()
    };
    kind.create_with(
        pattern,
        &BackendSettings {
            cg,
            multigrid,
            ..Default::default()
        },
    )
}

/// The largest `|E − 1|` and `|F_c − 1|` of the intact network of each lattice on
/// every backend that takes it (CG and multigrid at [`EXACT_CG_TOLERANCE`]), and the `backend@side`
/// pairs tried.
pub(crate) fn intact_deviations(
    lattices: &[Arc<thermofrac_model::Lattice>],
) -> Result<(f64, f64, Vec<String>), ValidationError> {
    let (mut worst_e, mut worst_f) = (0.0f64, 0.0f64);
    let mut tried = Vec::new();
    for lattice in lattices {
        let pattern = Arc::new(SparsityPattern::new(lattice));
        for kind in BackendKind::CONCRETE {
            let backend = match exact_backend(kind, &pattern) {
                Ok(b) => b,
                Err(SolverError::TooLarge { .. }) => continue,
                Err(e) => return Err(e.into()),
            };
            let thresholds = Arc::new(
                Thresholds::homogeneous(lattice.spring_count(), 1.0)
                    .expect("1 is a valid threshold"),
            );
            let network = Network::new(Arc::clone(lattice), thresholds, &[])
                .map_err(|e| ValidationError::Setup(e.to_string()))?;
            let mut eq = Equilibrium::new(network, backend, Arc::clone(&pattern))?;
            worst_e = worst_e.max((young_modulus(&eq) - 1.0).abs());
            worst_f = worst_f.max((critical_force(&mut eq)?.critical_force - 1.0).abs());
            tried.push(format!("{}@{}", kind.name(), lattice.width()));
        }
    }
    Ok((worst_e, worst_f, tried))
}

fn intact(profile: &Profile) -> Result<crate::check::CheckResult, ValidationError> {
    let lattices = [
        sampling::square(16)?,
        sampling::square(profile.elastic_side)?,
    ];
    let (worst_e, worst_f, tried) = intact_deviations(&lattices)?;
    let holds = worst_e <= 1e-12 && worst_f <= 1e-12;
    Ok(result(
        "anchor-intact",
        "The intact network has E0 = 1 and F_c = f_c = 1 exactly.",
        "One intact periodic network per size and backend.",
        "max |E − 1| and max |F_c − 1| ≤ 1e-12 over every backend and size (round-off of a \
         direct solve is ~1e-15; CG asked for residual 1e-14).",
        vec![
            Measurement::exact("max |E − 1|", Some("0"), worst_e),
            Measurement::exact("max |F_c − 1|", Some("0"), worst_f),
        ],
        Verdict::from(holds, Verdict::Fail),
        format!("Backends and sizes: {}.", tried.join(", ")),
        &[],
    ))
}

fn defect(profile: &Profile) -> Result<(crate::check::CheckResult, Figure), ValidationError> {
    let mut gap_err = Vec::new();
    let mut nb_err = Vec::new();
    for &side in &profile.defect_sides {
        let r =
            single_missing_spring(sampling::square(side)?, |p| BackendKind::Cholesky.create(p))?;
        gap_err.push((r.gap_ratio - GAP_RATIO_INFINITE).abs());
        nb_err.push((r.neighbour_ratio - NEIGHBOUR_RATIO_INFINITE).abs());
    }
    // Bars and periodic images sit ~L/2 away: the error falls as L⁻³ (8× per doubling);
    // demanding 4× leaves room for the pre-asymptotic small sizes.
    let shrinks = |e: &[f64]| e.windows(2).all(|w| w[1] < w[0] / 4.0);
    let holds = shrinks(&gap_err) && shrinks(&nb_err);
    let last = profile.defect_sides.len() - 1;
    let l_max = profile.defect_sides[last];
    let mut measurements = Vec::new();
    for (k, &side) in profile.defect_sides.iter().enumerate() {
        measurements.push(Measurement::exact(
            format!("|gap/far − 2| at L = {side}"),
            Some("→ 0"),
            gap_err[k],
        ));
        measurements.push(Measurement::exact(
            format!("|neighbour/far − 4/π| at L = {side}"),
            Some("→ 0"),
            nb_err[k],
        ));
    }
    let rate = (gap_err[last - 1] / gap_err[last]).log2();
    let sides: Vec<f64> = profile.defect_sides.iter().map(|&s| s as f64).collect();
    let guide: Vec<(f64, f64)> = sides
        .iter()
        .map(|&l| (l, gap_err[0] * (sides[0] / l).powi(3)))
        .collect();
    let figure = Figure::single(
        "anchor_defect",
        "One missing vertical spring in an L × L periodic lattice: distance of the gap jump and \
         of the nearest parallel spring's force from the infinite-lattice values 2 and 4/π.",
        Panel {
            title: "Single missing spring → infinite lattice".into(),
            x: Axis::log("lattice side L (springs)"),
            y: Axis::log("|ratio − infinite-lattice value|"),
            series: vec![
                Series::points(
                    "|gap/far − 2|",
                    sides.iter().copied().zip(gap_err.clone()).collect(),
                    None,
                    0,
                ),
                Series::points(
                    "|neighbour/far − 4/π|",
                    sides.iter().copied().zip(nb_err.clone()).collect(),
                    None,
                    1,
                ),
                Series::line("∝ L⁻³", guide, 6),
            ],
        },
    );
    Ok((
        result(
            "anchor-defect",
            "Around one missing spring the gap jump → 2× and the nearest parallel force → 4/π of \
             the far field as L grows (square-lattice Green's function).",
            "One network per size: a single missing vertical spring in the middle.",
            "Both errors shrink at least 4× per doubling of L (expected 8×, L⁻³).",
            measurements,
            Verdict::from(holds, Verdict::Fail),
            format!(
                "Convergence order from the last doubling: L^-{rate:.2}; error at L = {l_max}: \
                 {:.1e} (gap), {:.1e} (neighbour).",
                gap_err[last], nb_err[last]
            ),
            &["anchor_defect"],
        ),
        figure,
    ))
}

/// The lifetime distribution functions of the `stepped` and the `event`-driven
/// dynamics.
fn dynamics_figure(stepped: &[f64], event: &[f64]) -> Figure {
    let ecdf = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len() as f64;
        s.iter()
            .enumerate()
            .map(|(k, &t)| (t, (k + 1) as f64 / n))
            .collect::<Vec<_>>()
    };
    Figure::single(
        "anchor_dynamics",
        "Lifetime distribution functions of the paper's time-stepped dynamics and the exact \
         event-driven form on one 16 × 16 network (Φ = 10%, k_BT = 0.02).",
        Panel {
            title: "Stepped vs event-driven dynamics".into(),
            x: Axis::log("lifetime τ (steps)"),
            y: Axis::linear("fraction of samples with lifetime ≤ τ"),
            series: vec![
                Series::line("stepped", ecdf(stepped), 0),
                Series::line("event-driven", ecdf(event), 1),
            ],
        },
    )
}

/// The `anchor-dynamics` check: the event-driven dynamics against the stepped one.
fn dynamics(
    profile: &Profile,
    runner: &Runner,
) -> Result<(crate::check::CheckResult, Figure), ValidationError> {
    let (side, porosity, kt, target) = (16, 0.1, 0.02, 1.0);
    let lattice = sampling::square(side)?;
    let ensemble = sampling::ensemble(&lattice, porosity, DYNAMICS_SEED, PorosityEnsemble::Fixed)?;
    let n = profile.dynamics_runs as u64;
    let load = Load::Target {
        x: target,
        strength: sampling::strength(&mut Backends::default(), &ensemble, 0)?,
    };
    let mut taus = Vec::new();
    for dynamics in [Dynamics::Stepped, Dynamics::Event] {
        let jobs: Vec<u64> = (0..n).collect();
        let what = format!(
            "anchor: {} dynamics",
            if dynamics == Dynamics::Stepped {
                "stepped"
            } else {
                "event"
            }
        );
        let samples = runner.run(&what, &jobs, |&i, backends| {
            sampling::lifetime(backends, &ensemble, i, load, kt, dynamics)
        })?;
        taus.push(samples.iter().map(|s| s.lifetime).collect::<Vec<f64>>());
    }
    let ks = ks_two_sample(&taus[0], &taus[1]);
    let (a, b) = (Summary::of(&taus[0]), Summary::of(&taus[1]));
    let z = (a.mean - b.mean) / (a.stderr.powi(2) + b.stderr.powi(2)).sqrt();
    // Both samples come from one law if the event form is exact. At α = 0.001 a correct
    // implementation is rejected with probability 0.1%, and with n = 200+ per side a
    // 20% shift of the mean (≈ 0.2σ… 0.3σ of τ) is detected by the z test.
    let holds = ks.p_value >= 1e-3 && z.abs() < 3.3;
    let figure = dynamics_figure(&taus[0], &taus[1]);
    Ok((
        result(
            "anchor-dynamics",
            "The event-driven dynamics gives the same lifetime distribution as stepping one \
             noise configuration at a time (docs/src/model.md).",
            &format!(
                "One fixed 16×16 pattern at Φ = 10%, noise redrawn; k_BT = 0.02, F0 from \
                 (F_c − F0)²/(2E k_BT) = 1; {n} runs per dynamics."
            ),
            "Two-sample KS p ≥ 0.001 and |Δ⟨τ⟩| < 3.3 standard errors (each a 0.1% false alarm).",
            vec![
                Measurement::new("⟨τ⟩ stepped", None, a.mean, a.stderr),
                Measurement::new("⟨τ⟩ event-driven", None, b.mean, b.stderr),
                Measurement::exact("KS statistic D", None, ks.statistic),
                Measurement::exact("KS p-value", None, ks.p_value),
            ],
            Verdict::from(holds, Verdict::Fail),
            format!(
                "Mean difference {z:+.2} standard errors; KS p = {:.3}.",
                ks.p_value
            ),
            &["anchor_dynamics"],
        ),
        figure,
    ))
}
