//! Every backend gives the same forces on the same network, including networks with
//! detached clusters and along a breaking sequence.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use thermofrac_model::{
    Ensemble, Equilibrium, LateralBoundary, Lattice, PorosityEnsemble, StiffnessLaw, ThresholdLaw,
    Thresholds, critical_force, most_loaded_spring,
};
use thermofrac_solvers::BackendKind;

/// Largest force difference relative to the largest force.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if diff == 0.0 { 0.0 } else { diff / scale }
}

/// Forces must agree to 1e-9 of the largest force. The direct backends agree to
/// ~1e-13; CG stops at a relative residual of 1e-10, which on these 16×16 systems
/// (condition number ~10³) leaves force errors of ~1e-11.
const TOLERANCE: f64 = 1e-9;

fn equilibria(ensemble: &Ensemble, seed: u64) -> Vec<(BackendKind, Equilibrium)> {
    BackendKind::CONCRETE
        .iter()
        .map(|&kind| {
            let backend = kind.create(ensemble.system()).unwrap();
            (kind, ensemble.equilibrium(seed, backend).unwrap())
        })
        .collect()
}

fn assert_agree(eqs: &[(BackendKind, Equilibrium)], context: &str) {
    assert_within(eqs, context, TOLERANCE);
}

/// Applies up to 50 removals chosen by `pick` to every equilibrium, checking agreement
/// after each; returns how many were made.
fn break_along(
    eqs: &mut [(BackendKind, Equilibrium)],
    context: &str,
    mut pick: impl FnMut(&Equilibrium, usize) -> Option<usize>,
) -> usize {
    for step in 0..50 {
        if !eqs[0].1.network().is_spanning() {
            return step;
        }
        let Some(spring) = pick(&eqs[0].1, step) else {
            return step;
        };
        for (_, eq) in eqs.iter_mut() {
            eq.break_springs(&[spring]).unwrap();
        }
        assert_agree(eqs, &format!("{context}, removal {step}"));
    }
    50
}

#[test]
fn backends_agree_on_porous_networks_and_along_breaking_sequences() {
    let mut detached_seen = 0;
    let mut removals = 0;
    for lateral in [LateralBoundary::Periodic, LateralBoundary::Free] {
        let lattice = Arc::new(Lattice::square(16, 16, lateral).unwrap());
        for porosity in [0.1, 0.3, 0.45] {
            let ensemble = Ensemble::homogeneous(
                Arc::clone(&lattice),
                porosity,
                42,
                PorosityEnsemble::Redrawn,
            )
            .unwrap();
            let mut checked = 0;
            for index in 0..40 {
                let seed = ensemble.sample_seed(index);
                let mut eqs = equilibria(&ensemble, seed);
                let net = eqs[0].1.network();
                if !net.is_spanning() {
                    continue;
                }
                if (0..lattice.spring_count()).any(|s| net.is_intact(s) && !net.is_active_spring(s))
                {
                    detached_seen += 1;
                }
                let context = format!("{lateral:?} Φ = {porosity} sample {index}");
                assert_agree(&eqs, &context);
                // Up to 50 removals along the quasi-static breaking sequence (chosen from
                // the reference backend's forces, applied to all), then 50 random
                // removals of intact springs on a fresh copy, which detach clusters.
                removals += break_along(&mut eqs, &context, |eq, _| {
                    most_loaded_spring(eq).map(|(s, _)| s)
                });
                let mut eqs = equilibria(&ensemble, seed);
                let mut rng = ChaCha8Rng::seed_from_u64(index);
                removals += break_along(&mut eqs, &context, |eq, _| {
                    let intact: Vec<usize> = (0..lattice.spring_count())
                        .filter(|&s| eq.network().is_intact(s))
                        .collect();
                    Some(intact[rng.random_range(0..intact.len())])
                });
                checked += 1;
                if checked == 3 {
                    break;
                }
            }
            assert_eq!(
                checked, 3,
                "{lateral:?} Φ = {porosity}: too few spanning samples"
            );
        }
    }
    assert!(removals >= 500, "too few removals checked ({removals})");
    assert!(
        detached_seen >= 4,
        "networks with detached clusters must be covered ({detached_seen})"
    );
}

/// Disordered stiffnesses (a contrast of 100 in two phases, and e⁴ spread
/// log-uniformly) on porous networks: every backend gives the same forces on the
/// network and along its quasi-static breaking sequence (rank-1 downdates by `k_s`).
/// The contrast raises the condition number by about the contrast, so CG's 1e-10
/// residual still leaves force errors below 1e-9.
#[test]
fn backends_agree_with_disordered_stiffnesses() {
    let mut removals = 0;
    for stiffness in [
        StiffnessLaw::TwoPhase {
            hard: 0.01,
            fraction: 0.5,
        },
        StiffnessLaw::LogUniform(2.0),
    ] {
        removals += agree_along_sequences(stiffness, 16, 6);
    }
    assert!(removals >= 120, "too few removals checked ({removals})");
}

/// The agreement a backward-stable solve can promise under a stiffness contrast `c` on
/// an `L × L` lattice: its force error is at most about `κ ε` with the condition number
/// `κ ≲ c L²` (the homogeneous Laplacian's grows as `L²`), taken ten times for
/// margin, and never tighter than [`TOLERANCE`]. At `c = 10⁶`, `L = 10` it is 2.2e-7
/// (the direct backends measure within 2e-8 of each other there), at `c = e²⁰` 1.1e-4
/// (measured within 1.2e-6); at the contrasts of the test above it is [`TOLERANCE`].
fn conditioned_tolerance(contrast: f64, side: usize) -> f64 {
    TOLERANCE.max(10.0 * f64::EPSILON * contrast * (side * side) as f64)
}

/// The ends of every documented stiffness range (`two-phase:10⁶,P`, `two-phase:10⁻⁶,P`,
/// `log-uniform:10`), where the contrast makes the matrix ill-conditioned: along whole
/// breaking sequences and in whole quasi-static runs (`F_c`), every backend that takes
/// the ensemble agrees with `cholesky` to [`conditioned_tolerance`]; only `dense-lu`
/// refuses, and only beyond its contrast limit (`log-uniform:10`). Before its solves
/// were refined, `dense-lu` gave `F_c` up to 18% off here.
#[test]
fn backends_agree_at_the_ends_of_the_stiffness_ranges() {
    let side = 10;
    let (mut removals, mut runs) = (0, 0);
    for (stiffness, refused) in [
        (
            StiffnessLaw::TwoPhase {
                hard: 1e6,
                fraction: 0.5,
            },
            vec![],
        ),
        (
            StiffnessLaw::TwoPhase {
                hard: 1e-6,
                fraction: 0.5,
            },
            vec![],
        ),
        (
            StiffnessLaw::TwoPhase {
                hard: 1e6,
                fraction: 0.05,
            },
            vec![],
        ),
        (StiffnessLaw::LogUniform(8.0), vec![]),
        (StiffnessLaw::LogUniform(10.0), vec![BackendKind::DenseLu]),
    ] {
        let lattice = Arc::new(Lattice::square(side, side, LateralBoundary::Free).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.2, 3, PorosityEnsemble::Redrawn)
            .and_then(|e| e.with_stiffness_law(stiffness))
            .unwrap();
        let (kinds, refusing): (Vec<BackendKind>, Vec<BackendKind>) =
            BackendKind::CONCRETE.iter().partition(|k| {
                k.accepts_scenario(ensemble.system().dofs(), stiffness)
                    .is_ok()
            });
        assert_eq!(refusing, refused, "{stiffness}");
        // The reference first.
        let kinds: Vec<BackendKind> = std::iter::once(BackendKind::Cholesky)
            .chain(kinds.into_iter().filter(|&k| k != BackendKind::Cholesky))
            .collect();
        let tolerance = conditioned_tolerance(stiffness.contrast(), side);
        for index in 0..6 {
            let seed = ensemble.sample_seed(index);
            let solve = |kind: BackendKind| {
                let backend = kind.create(ensemble.system()).unwrap();
                ensemble.equilibrium(seed, backend).unwrap()
            };
            let mut eqs: Vec<(BackendKind, Equilibrium)> =
                kinds.iter().map(|&k| (k, solve(k))).collect();
            if !eqs[0].1.network().is_spanning() {
                continue;
            }
            let context = format!("{stiffness} sample {index}");
            assert_within(&eqs, &context, tolerance);
            for step in 0..50 {
                if !eqs[0].1.network().is_spanning() {
                    break;
                }
                let Some((spring, _)) = most_loaded_spring(&eqs[0].1) else {
                    break;
                };
                for (_, eq) in eqs.iter_mut() {
                    eq.break_springs(&[spring]).unwrap();
                }
                assert_within(&eqs, &format!("{context}, removal {step}"), tolerance);
                removals += 1;
            }
            // Whole quasi-static runs, each backend choosing its own breaks.
            let strengths: Vec<f64> = kinds
                .iter()
                .map(|&k| critical_force(&mut solve(k)).unwrap().critical_force)
                .collect();
            for (kind, f) in kinds.iter().zip(&strengths) {
                let d = (f - strengths[0]).abs() / strengths[0];
                assert!(d <= tolerance, "{context}: F_c of {kind:?} off by {d:.2e}");
            }
            runs += 1;
        }
    }
    assert!(
        removals >= 150 && runs >= 20,
        "{removals} removals, {runs} runs"
    );
}

/// Every backend against the first, to `tolerance` of the largest force.
fn assert_within(eqs: &[(BackendKind, Equilibrium)], context: &str, tolerance: f64) {
    let (ref_kind, reference) = &eqs[0];
    for (kind, eq) in &eqs[1..] {
        let d = relative_difference(reference.unit_forces(), eq.unit_forces());
        assert!(
            d < tolerance,
            "{context}: {kind:?} vs {ref_kind:?} differ by {d:.2e} (tolerance {tolerance:.1e})"
        );
    }
}

/// Checks every backend against the first on `samples` porous `side × side` networks
/// with stiffnesses from `stiffness` and along their quasi-static breaking sequences;
/// returns the removals checked.
fn agree_along_sequences(stiffness: StiffnessLaw, side: usize, samples: u64) -> usize {
    let mut removals = 0;
    let lattice = Arc::new(Lattice::square(side, side, LateralBoundary::Free).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.2, 3, PorosityEnsemble::Redrawn)
        .and_then(|e| e.with_stiffness_law(stiffness))
        .unwrap();
    for index in 0..samples {
        let mut eqs = equilibria(&ensemble, ensemble.sample_seed(index));
        if !eqs[0].1.network().is_spanning() {
            continue;
        }
        let context = format!("{stiffness} sample {index}");
        assert_agree(&eqs, &context);
        removals += break_along(&mut eqs, &context, |eq, _| {
            most_loaded_spring(eq).map(|(s, _)| s)
        });
    }
    removals
}

/// The 3D cubic lattice: every backend gives the same forces to 1e-9 on porous
/// networks (periodic and free) and along their quasi-static breaking sequences.
#[test]
fn backends_agree_on_cubic_networks() {
    let mut removals = 0;
    for lateral in [LateralBoundary::Periodic, LateralBoundary::Free] {
        let lattice = Arc::new(Lattice::cubic(6, 5, 6, lateral).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.25, 8, PorosityEnsemble::Redrawn).unwrap();
        for index in 0..3 {
            let mut eqs = equilibria(&ensemble, ensemble.sample_seed(index));
            if !eqs[0].1.network().is_spanning() {
                continue;
            }
            let context = format!("cubic {lateral:?} sample {index}");
            assert_agree(&eqs, &context);
            removals += break_along(&mut eqs, &context, |eq, _| {
                most_loaded_spring(eq).map(|(s, _)| s)
            });
        }
    }
    assert!(removals >= 100, "too few removals checked ({removals})");
}

#[test]
fn dense_backend_refuses_large_systems() {
    let lattice = Arc::new(Lattice::square(64, 64, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.0, 0, PorosityEnsemble::Redrawn).unwrap();
    let err = BackendKind::DenseLu
        .create(ensemble.system())
        .err()
        .unwrap();
    assert!(err.to_string().contains("4097 unknowns"), "{err}");
}

#[test]
fn auto_is_multigrid_on_large_3d_lattices_only() {
    use thermofrac_model::{Geometry, ScenarioSpec};
    use thermofrac_solvers::{AUTO_MULTIGRID_FROM, SystemSize};
    let auto = |unknowns, three_dimensional| {
        BackendKind::Auto.concrete(SystemSize {
            unknowns,
            three_dimensional,
        })
    };
    assert_eq!(auto(37, false), BackendKind::Cholesky);
    assert_eq!(auto(4097, false), BackendKind::Cholesky);
    assert_eq!(auto(1 << 30, false), BackendKind::Cholesky);
    assert_eq!(auto(AUTO_MULTIGRID_FROM - 1, true), BackendKind::Cholesky);
    assert_eq!(auto(AUTO_MULTIGRID_FROM, true), BackendKind::Multigrid);
    // A named backend is itself at every size.
    let big = SystemSize {
        unknowns: 1 << 30,
        three_dimensional: true,
    };
    assert_eq!(BackendKind::Cholesky.concrete(big), BackendKind::Cholesky);
    // The size of a pattern and of the scenario it comes from agree.
    for (lattice, spec) in [
        (
            Lattice::cubic(6, 5, 4, LateralBoundary::Free),
            ScenarioSpec {
                geometry: Geometry::Cubic,
                lateral: LateralBoundary::Free,
                ..ScenarioSpec::DEFAULT.with_sides(6, 4, Some(5))
            },
        ),
        (
            Lattice::square(7, 3, LateralBoundary::Free),
            ScenarioSpec {
                lateral: LateralBoundary::Free,
                ..ScenarioSpec::DEFAULT.with_sides(7, 3, None)
            },
        ),
    ] {
        let pattern = thermofrac_model::SparsityPattern::new(&lattice.unwrap());
        assert_eq!(SystemSize::of(&pattern), SystemSize::of_scenario(&spec));
    }
}

#[test]
fn the_cholesky_search_finds_the_breaks_a_full_solve_finds() {
    // Whole quasi-static runs to rupture. At every break the spring the updating
    // backend's own search reports (solving only the subtrees whose bound can reach the
    // largest ratio) must be the one a full solve with the same factor and a scan of
    // every spring give, with the same ratio to 1e-10 (both are the same backward
    // solve up to rounding, ~1e-13 here) — or, rarely, another spring whose ratio is
    // the same up to rounding (1e-12).
    // The fifth case has disordered thresholds (uniform on [0.5, 1.5]): each subtree's
    // bound uses its own largest 1/f_c; the last two disordered stiffnesses as well (the
    // bounds then use each subtree's largest k/f_c).
    let (mut breaks, mut near_ties) = (0, 0);
    let two_phase = StiffnessLaw::TwoPhase {
        hard: 0.01,
        fraction: 0.5,
    };
    for (side, lateral, porosity, disordered, stiffness) in [
        (
            40,
            LateralBoundary::Periodic,
            0.1,
            false,
            StiffnessLaw::Homogeneous,
        ),
        (
            40,
            LateralBoundary::Free,
            0.3,
            false,
            StiffnessLaw::Homogeneous,
        ),
        (
            64,
            LateralBoundary::Periodic,
            0.05,
            false,
            StiffnessLaw::Homogeneous,
        ),
        (
            96,
            LateralBoundary::Periodic,
            0.2,
            false,
            StiffnessLaw::Homogeneous,
        ),
        (
            64,
            LateralBoundary::Periodic,
            0.1,
            true,
            StiffnessLaw::Homogeneous,
        ),
        (
            64,
            LateralBoundary::Periodic,
            0.1,
            true,
            StiffnessLaw::LogUniform(2.0),
        ),
        (48, LateralBoundary::Free, 0.0, false, two_phase),
    ] {
        let lattice = Arc::new(Lattice::square(side, side, lateral).unwrap());
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let thresholds = (0..lattice.spring_count())
            .map(|_| {
                if disordered {
                    rng.random_range(0.5..1.5)
                } else {
                    1.0
                }
            })
            .collect();
        let thresholds = Arc::new(Thresholds::from_values(thresholds).unwrap());
        let ensemble = Ensemble::new(lattice, thresholds, porosity, 7, PorosityEnsemble::Redrawn)
            .and_then(|e| e.with_stiffness_law(stiffness))
            .unwrap();
        let context =
            format!("L = {side} {lateral:?} Φ = {porosity} disordered {disordered} {stiffness}");
        let (run, ties) = cholesky_search_against_full_solves(&ensemble, &context, 1e-10, 1e-12);
        breaks += run;
        near_ties += ties;
    }
    assert!(breaks >= 150, "whole runs to rupture ({breaks} breaks)");
    assert!(
        near_ties * 20 <= breaks,
        "{near_ties} near-ties in {breaks} breaks"
    );
}

/// Every threshold law (at the ends of its range where it has one) with homogeneous
/// stiffnesses, and every stiffness law at the ends of its range with homogeneous and
/// uniform:0.9 thresholds: the search's breaks are the full solve's, as in
/// [`the_cholesky_search_finds_the_breaks_a_full_solve_finds`] (to
/// [`conditioned_tolerance`] at the stiffness ends, whose contrast rounds the two solves
/// apart).
#[test]
fn the_cholesky_search_finds_the_full_solves_breaks_under_every_law() {
    let side = 40;
    let uniform = ThresholdLaw::Uniform(0.9);
    let mut cases: Vec<(ThresholdLaw, StiffnessLaw)> = [
        ThresholdLaw::Homogeneous,
        uniform,
        ThresholdLaw::Uniform(0.02),
        ThresholdLaw::Gaussian(0.3),
        ThresholdLaw::Gaussian(2.0),
        ThresholdLaw::Weibull(0.1),
        ThresholdLaw::Weibull(10.0),
        ThresholdLaw::Weibull(1000.0),
        ThresholdLaw::LogNormal(0.5),
        ThresholdLaw::LogNormal(3.0),
    ]
    .into_iter()
    .map(|t| (t, StiffnessLaw::Homogeneous))
    .collect();
    for stiffness in [
        StiffnessLaw::TwoPhase {
            hard: 1e6,
            fraction: 0.5,
        },
        StiffnessLaw::TwoPhase {
            hard: 1e-6,
            fraction: 0.5,
        },
        StiffnessLaw::LogUniform(10.0),
    ] {
        cases.push((ThresholdLaw::Homogeneous, stiffness));
        cases.push((uniform, stiffness));
    }
    let (mut breaks, mut near_ties) = (0, 0);
    for (k, (thresholds, stiffness)) in cases.into_iter().enumerate() {
        let lateral = [LateralBoundary::Periodic, LateralBoundary::Free][k % 2];
        let lattice = Arc::new(Lattice::square(side, side, lateral).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.1, 7, PorosityEnsemble::Redrawn)
            .and_then(|e| e.with_threshold_law(thresholds))
            .and_then(|e| e.with_stiffness_law(stiffness))
            .unwrap();
        let tolerance = conditioned_tolerance(stiffness.contrast(), side);
        let (ratio, tie) = if stiffness.is_homogeneous() {
            (1e-10, 1e-12)
        } else {
            (tolerance, tolerance)
        };
        let context = format!("{lateral:?} {thresholds} {stiffness}");
        let (run, ties) = cholesky_search_against_full_solves(&ensemble, &context, ratio, tie);
        assert!(run >= 10, "{context}: {run} breaks");
        breaks += run;
        near_ties += ties;
    }
    assert!(breaks >= 2000, "{breaks} breaks");
    assert!(
        near_ties * 20 <= breaks,
        "{near_ties} near-ties in {breaks} breaks"
    );
}

/// `multigrid`'s quasi-static search against full `cholesky` solves, over 240 whole
/// breaking sequences to rupture (120 samples each of a porous cubic 8³ lattice and a
/// disordered square 24² one, systems of several levels): a break that sets a record
/// load has the direct ratio to 1e-9; any other is within the search's margin
/// (`SEARCH_MARGIN × search_tolerance` = 1e-3); and the spring is the direct solves'
/// except where another ties it within that margin. Measured: 1 near-tie in 9 689
/// breaks (the search solves on to the full tolerance wherever the pick is within the
/// margin, so only ties closer than the full solves can tell differ); the test allows
/// one in a thousand.
#[test]
fn the_multigrid_search_picks_the_direct_solves_breaks() {
    let settings = thermofrac_solvers::MultigridSettings::DEFAULT;
    let margin = thermofrac_solvers::SEARCH_MARGIN * settings.search_tolerance;
    let tolerances = SearchTolerances {
        record: TOLERANCE,
        other: margin,
        tie: margin,
    };
    let cases = [
        (
            Lattice::cubic(8, 8, 8, LateralBoundary::Periodic),
            ThresholdLaw::Homogeneous,
        ),
        (
            Lattice::square(24, 24, LateralBoundary::Free),
            ThresholdLaw::Uniform(0.5),
        ),
    ];
    let (mut breaks, mut near_ties, mut sequences) = (0, 0, 0);
    for (lattice, thresholds) in cases {
        let lattice = Arc::new(lattice.unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.1, 23, PorosityEnsemble::Redrawn)
            .and_then(|e| e.with_threshold_law(thresholds))
            .unwrap();
        for sample in 0..120 {
            let seed = ensemble.sample_seed(sample);
            if !ensemble.network(seed).unwrap().is_spanning() {
                continue;
            }
            let context = format!("{thresholds} sample {sample}");
            let (run, ties) = search_against_full_solves(
                BackendKind::Multigrid,
                &ensemble,
                seed,
                &context,
                tolerances,
            );
            breaks += run;
            near_ties += ties;
            sequences += 1;
        }
    }
    eprintln!("{near_ties} near-ties in {breaks} breaks of {sequences} sequences");
    assert!(sequences >= 200, "{sequences} sequences");
    assert!(
        near_ties * 1000 <= breaks,
        "{near_ties} near-ties in {breaks} breaks"
    );
}

/// [`search_against_full_solves`] of the updating Cholesky backend on the first
/// spanning sample, every ratio to `ratio` and a different spring to `tie`.
fn cholesky_search_against_full_solves(
    ensemble: &Ensemble,
    context: &str,
    ratio: f64,
    tie: f64,
) -> (usize, usize) {
    let tolerances = SearchTolerances {
        record: ratio,
        other: ratio,
        tie,
    };
    let seed = first_spanning(ensemble);
    search_against_full_solves(BackendKind::Cholesky, ensemble, seed, context, tolerances)
}

/// The seed of the first spanning sample of `ensemble`.
fn first_spanning(ensemble: &Ensemble) -> u64 {
    (0..)
        .map(|i| ensemble.sample_seed(i))
        .find(|&seed| ensemble.network(seed).unwrap().is_spanning())
        .unwrap()
}

/// How a search's answers are held against full solves: the ratio of a break that
/// sets a record (a largest load) to `record` (relative), of any other to `other`;
/// a different spring to `tie` (relative difference of the two springs' ratios).
#[derive(Clone, Copy)]
struct SearchTolerances {
    record: f64,
    other: f64,
    tie: f64,
}

/// One whole quasi-static run to rupture of the sample `seed` of `ensemble` (spanning):
/// at every break the search of a `kind` backend must report the spring a full
/// `cholesky` solve and a scan give, with the same ratio (see [`SearchTolerances`]), or
/// another spring whose ratio ties it (both runs go on with the search's). Returns the
/// breaks and those near-ties.
fn search_against_full_solves(
    kind: BackendKind,
    ensemble: &Ensemble,
    seed: u64,
    context: &str,
    tolerances: SearchTolerances,
) -> (usize, usize) {
    let (mut breaks, mut near_ties) = (0, 0);
    let create = |kind: BackendKind| kind.create(ensemble.system()).unwrap();
    let mut reference = ensemble
        .equilibrium(seed, create(BackendKind::Cholesky))
        .unwrap();
    let mut network = ensemble.network(seed).unwrap();
    let mut searching = create(kind);
    searching.load(&network).unwrap();
    let mut record = f64::INFINITY;
    loop {
        let expected = most_loaded_spring(&reference);
        let found = searching
            .most_loaded_search()
            .expect("the backend searches")
            .most_loaded_spring(&network, record)
            .unwrap();
        let context = format!("{context}, break {breaks}");
        let spring = match (expected, found) {
            (Some((s, r)), Some((t, q))) => {
                let tolerance = if r <= record {
                    tolerances.record
                } else {
                    tolerances.other
                };
                assert!((r - q).abs() <= tolerance * r, "{context}: {r} vs {q}");
                if s != t {
                    // Two springs whose ratios differ by less than the search can tell
                    // (by symmetry, equal): either is right; both runs go on with the
                    // search's.
                    let other =
                        reference.unit_forces()[t].abs() / reference.network().thresholds().get(t);
                    assert!(
                        (other - r).abs() <= tolerances.tie * r,
                        "{context}: {s} or {t}"
                    );
                    near_ties += 1;
                }
                record = record.min(r);
                t
            }
            (None, None) => break,
            other => panic!("{context}: {other:?}"),
        };
        reference.break_springs(&[spring]).unwrap();
        let removal = network.break_springs(&[spring]);
        breaks += 1;
        if !network.is_spanning() {
            break;
        }
        if !removal.leaves_system_unchanged() {
            searching.remove(&network, &removal).unwrap();
        }
    }
    (breaks, near_ties)
}

/// `multigrid` against `cholesky` on networks large enough for several levels (the
/// tests above run systems its coarsest level nearly solves alone): porous 3D networks
/// (periodic and free) and disordered 2D ones, along whole quasi-static breaking
/// sequences to rupture (chosen from `cholesky`'s forces, applied to both), through
/// detached clusters and hierarchy rebuilds, to 1e-9 of the largest force.
#[test]
fn multigrid_agrees_with_cholesky_along_whole_breaking_sequences() {
    let two_phase = StiffnessLaw::TwoPhase {
        hard: 0.01,
        fraction: 0.5,
    };
    let cases = [
        (
            Lattice::cubic(12, 12, 12, LateralBoundary::Periodic),
            0.1,
            StiffnessLaw::Homogeneous,
        ),
        (
            Lattice::cubic(12, 10, 12, LateralBoundary::Free),
            0.35,
            StiffnessLaw::Homogeneous,
        ),
        (
            Lattice::square(40, 40, LateralBoundary::Periodic),
            0.2,
            two_phase,
        ),
        (
            Lattice::square(40, 40, LateralBoundary::Free),
            0.1,
            StiffnessLaw::LogUniform(2.0),
        ),
    ];
    let (mut removals, mut rebuilds, mut detached) = (0, 0, 0);
    for (lattice, porosity, stiffness) in cases {
        let lattice = Arc::new(lattice.unwrap());
        let ensemble = Ensemble::homogeneous(lattice, porosity, 17, PorosityEnsemble::Redrawn)
            .and_then(|e| e.with_stiffness_law(stiffness))
            .unwrap();
        let seed = (0..)
            .map(|i| ensemble.sample_seed(i))
            .find(|&s| ensemble.network(s).unwrap().is_spanning())
            .unwrap();
        let mut eqs: Vec<(BackendKind, Equilibrium)> =
            [BackendKind::Cholesky, BackendKind::Multigrid]
                .into_iter()
                .map(|k| {
                    let backend = k.create(ensemble.system()).unwrap();
                    (k, ensemble.equilibrium(seed, backend).unwrap())
                })
                .collect();
        let context = format!("{porosity} {stiffness}");
        assert_agree(&eqs, &context);
        while let Some((spring, _)) = most_loaded_spring(&eqs[0].1) {
            let mut removal = thermofrac_model::Removal::default();
            for (_, eq) in eqs.iter_mut() {
                removal = eq.break_springs(&[spring]).unwrap();
            }
            removals += 1;
            assert_agree(&eqs, &format!("{context}, removal {removals}"));
            if !eqs[0].1.network().is_spanning() {
                break;
            }
            detached += removal.detached_nodes.len();
        }
        assert!(!eqs[1].1.network().is_spanning(), "{context}: to rupture");
        rebuilds += eqs[1].1.backend_report().factorisations - 1;
    }
    assert!(removals >= 300, "{removals} removals");
    // Measured: 3 (the lattice-block hierarchy stays good through most of the damage).
    assert!(rebuilds >= 3, "{rebuilds} rebuilds");
    assert!(detached >= 20, "{detached} detached nodes");
}
