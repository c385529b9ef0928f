//! faer sparse Cholesky backends, layered: one symbolic analysis per lattice and the
//! numeric factor on it ([`Factor`], shared); after removals either rank-1 updates of
//! the factor ([`SparseCholesky`], `cholesky`, with the search for quasi-static breaks)
//! or a numeric refactorisation on the fixed pattern ([`RefactoringCholesky`],
//! `cholesky-refactor`, the baseline).
//!
//! Laid out as faer lays out its own: [`analysis`] (the symbolic analysis),
//! [`ordering`] (its fill-reducing orderings: AMD or nested dissection), [`factor`]
//! (the numeric factor both backends share), [`updating`] (the `cholesky` backend:
//! updates, corrections, the search) and [`refactoring`] (`cholesky-refactor`); the
//! kernels of the updates are in [`crate::updown`], the search's in [`crate::search`].

mod analysis;
mod factor;
mod ordering;
mod refactoring;
mod updating;

pub use ordering::FillOrdering;
pub use refactoring::RefactoringCholesky;
pub use updating::{CholeskySettings, SearchCounts, SparseCholesky};

#[cfg(test)]
mod tests {

    use super::ordering::FillOrdering;
    use super::refactoring::*;
    use super::updating::*;

    use crate::updown::solve_transposed;

    use faer::sparse::SparseColMatRef;
    use faer::{Conj, MatMut, Par};
    use std::sync::Arc;
    use thermofrac_model::{
        Ensemble, LateralBoundary, Lattice, PorosityEnsemble, StiffnessLaw, ThresholdLaw,
    };
    use thermofrac_model::{LinearBackend, MostLoadedSearch, Network, SpringId};

    /// A homogeneous ensemble of porosity `porosity` on `lattice`, master seed `seed`.
    fn porous(lattice: Lattice, porosity: f64, seed: u64) -> Ensemble {
        Ensemble::homogeneous(Arc::new(lattice), porosity, seed, PorosityEnsemble::Redrawn).unwrap()
    }

    /// The ensemble's first spanning network.
    fn first_spanning(ensemble: &Ensemble) -> Network {
        (0..)
            .map(|i| ensemble.network(ensemble.sample_seed(i)).unwrap())
            .find(Network::is_spanning)
            .unwrap()
    }

    #[test]
    fn supernodal_route_gives_the_simplicial_factor() {
        // 96 × 96 + the bar: above the default supernodal_factor_from, so `new` factors through the
        // supernodal blocks; the same backend without them factors directly.
        let ensemble = porous(
            Lattice::square(96, 96, LateralBoundary::Periodic).unwrap(),
            0.2,
            5,
        );
        let network = first_spanning(&ensemble);
        let mut via_blocks = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        assert!(ensemble.system().dofs() >= CholeskySettings::DEFAULT.supernodal_factor_from);
        assert!(via_blocks.factor.supernodal.is_some());
        let mut direct = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        direct.factor.supernodal = None;
        via_blocks.load(&network).unwrap();
        direct.load(&network).unwrap();
        // Both are the Cholesky factor of the same matrix in the same ordering: equal
        // up to rounding (entries are O(1); the diagonal is at least the grounding's).
        let scale = direct
            .factor
            .values
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = via_blocks
            .factor
            .values
            .iter()
            .zip(&direct.factor.values)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(worst <= 1e-12 * scale, "factors differ by {worst:.2e}");
        assert!(direct.factor.values.iter().any(|&v| v != 0.0));
    }

    #[test]
    fn a_springs_path_is_the_reach_of_its_first_column() {
        // The columns of `path_entries` are those where the forward solve of a unit
        // vector at the spring's first column is nonzero (its elimination-tree reach),
        // found here numerically from the factor's values, not from its tree (without
        // pores: a detached dof's column has structural entries of value zero).
        let ensemble = porous(
            Lattice::square(12, 12, LateralBoundary::Periodic).unwrap(),
            0.0,
            7,
        );
        let network = first_spanning(&ensemble);
        let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        backend.load(&network).unwrap();
        let structure = &backend.updates.structure;
        let (col_ptr, rows) = (&structure.col_ptr, structure.pattern.row_idx());
        let values = &backend.factor.values;
        let n = col_ptr.len() - 1;
        let pattern = ensemble.system();
        let mut longest = 0;
        for spring in 0..pattern.spring_count() {
            let (a, b) = pattern.spring_dofs(spring);
            let Some(first) = [a, b]
                .into_iter()
                .flatten()
                .map(|d| backend.updates.position[d])
                .min()
            else {
                continue;
            };
            let mut y = vec![0.0; n];
            y[first] = 1.0;
            for j in 0..n {
                let yj = y[j] / values[col_ptr[j]];
                y[j] = yj;
                for k in col_ptr[j] + 1..col_ptr[j + 1] {
                    y[rows[k] as usize] -= values[k] * yj;
                }
            }
            let reach: u64 = (0..n)
                .filter(|&j| y[j] != 0.0)
                .map(|j| (col_ptr[j + 1] - col_ptr[j]) as u64)
                .sum();
            assert_eq!(backend.path_entries(spring), reach, "spring {spring}");
            longest = longest.max(reach);
        }
        // Paths differ in length and none covers the whole factor.
        assert!(longest > 0 && longest < col_ptr[n] as u64);
    }

    #[test]
    fn the_search_leaves_most_of_the_field_unsolved() {
        // A whole quasi-static run at L = 64 through the search gives the critical
        // force of the refactoring backend's full solves, while solving on average
        // under a third of the factor's columns per break (a search that solved
        // everything would give the same answer: this shows that it searches).
        let ensemble = porous(
            Lattice::square(64, 64, LateralBoundary::Periodic).unwrap(),
            0.1,
            3,
        );
        let seed = ensemble.sample_seed(0);
        let mut network = ensemble.network(seed).unwrap();
        assert!(network.is_spanning());
        let mut reference = ensemble
            .equilibrium(
                seed,
                Box::new(RefactoringCholesky::new(Arc::clone(ensemble.system())).unwrap()),
            )
            .unwrap();
        let expected = thermofrac_model::critical_force(&mut reference).unwrap();
        let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        backend.load(&network).unwrap();
        let (mut critical_force, mut breaks) = (0.0f64, 0);
        while let Some((spring, ratio)) =
            backend.most_loaded_spring(&network, f64::INFINITY).unwrap()
        {
            critical_force = critical_force.max(1.0 / ratio);
            let removal = network.break_springs(&[spring]);
            breaks += 1;
            if !network.is_spanning() {
                break;
            }
            if !removal.leaves_system_unchanged() {
                backend.remove(&network, &removal).unwrap();
            }
        }
        assert_eq!(breaks, expected.breaks_to_rupture);
        let relative = (critical_force - expected.critical_force).abs() / expected.critical_force;
        assert!(
            relative < 1e-12,
            "{critical_force} vs {}",
            expected.critical_force
        );
        let search = &backend.search;
        let share = search.columns_solved as f64 / (breaks * ensemble.system().dofs()) as f64;
        assert!(
            share < 1.0 / 3.0,
            "{share:.3} of the columns solved per break"
        );
    }

    #[test]
    fn the_search_picks_the_break_of_a_full_backward_solve_under_every_law() {
        // Whole quasi-static runs under every threshold law (at the ends of their
        // ranges where they have them) and every stiffness law at the ends of its
        // range: at each break the search's spring and ratio are, to the bit, those of
        // a full backward solve from the same forward solution and a scan of every
        // spring with the same tie rule; and the search leaves columns unsolved.
        let uniform = ThresholdLaw::Uniform(0.9);
        let mut cases: Vec<(ThresholdLaw, StiffnessLaw)> = [
            ThresholdLaw::Homogeneous,
            uniform,
            ThresholdLaw::Uniform(0.02),
            ThresholdLaw::Gaussian(0.3),
            ThresholdLaw::Gaussian(2.0),
            ThresholdLaw::Weibull(0.1),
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
            cases.push((uniform, stiffness));
            cases.push((ThresholdLaw::Homogeneous, stiffness));
        }
        cases.push((ThresholdLaw::Weibull(0.1), StiffnessLaw::LogUniform(10.0)));
        let mut breaks = 0;
        let orderings = [FillOrdering::Amd, FillOrdering::NestedDissection];
        for (k, (ordering, &(thresholds, stiffness))) in orderings
            .iter()
            .flat_map(|o| cases.iter().map(move |c| (o, c)))
            .enumerate()
        {
            let lateral = [LateralBoundary::Periodic, LateralBoundary::Free][k % 2];
            let lattice = Arc::new(Lattice::square(40, 40, lateral).unwrap());
            let ensemble = Ensemble::homogeneous(lattice, 0.1, 13, PorosityEnsemble::Redrawn)
                .and_then(|e| e.with_threshold_law(thresholds))
                .and_then(|e| e.with_stiffness_law(stiffness))
                .unwrap();
            let mut network = first_spanning(&ensemble);
            let settings = CholeskySettings {
                ordering: *ordering,
                ..CholeskySettings::DEFAULT
            };
            let mut backend =
                SparseCholesky::with_settings(Arc::clone(ensemble.system()), &settings).unwrap();
            backend.load(&network).unwrap();
            let mut run = 0;
            while let Some((spring, ratio)) =
                backend.most_loaded_spring(&network, f64::INFINITY).unwrap()
            {
                let factor = backend.updates.factor();
                let scanned = backend
                    .search
                    .scanned(&factor, &backend.factor.values, &network);
                assert_eq!(
                    scanned,
                    Some((spring, ratio)),
                    "{ordering:?}: {thresholds} {stiffness}, break {run}"
                );
                let removal = network.break_springs(&[spring]);
                run += 1;
                if !network.is_spanning() {
                    break;
                }
                if !removal.leaves_system_unchanged() {
                    backend.remove(&network, &removal).unwrap();
                }
            }
            assert!(run >= 10, "{thresholds} {stiffness}: {run} breaks");
            let columns = (run * ensemble.system().dofs()) as u64;
            assert!(
                backend.search.columns_solved < columns,
                "{thresholds} {stiffness}: every column solved"
            );
            breaks += run;
        }
        assert!(breaks >= 4000, "{breaks} breaks");
    }

    #[test]
    fn every_unsolved_subtree_is_bounded() {
        // The search's invariant, checked directly: after every break of whole
        // quasi-static runs, each spring owned by a node the search left unsolved has
        // a ratio (from a full solve with a separate backend) at most the node's own
        // maximum-principle bound, which is at most its subtree's bound, below the
        // largest ratio; and the maximum principle behind it. Free lateral edges and high
        // porosity give subtrees on the grounded bottom row and detached clusters; the
        // third case has disordered thresholds (f_c = 0.5 or 1.5 at random, so that each
        // subtree's largest 1/f_c, 2 or 2/3, enters its bound); the last two have
        // disordered stiffnesses (the maximum principle holds for any positive k_s, each
        // subtree's bound scales with its largest k_s/f_c,s).
        // Cases alternate between the two orderings.
        let (mut checked, mut hull_checks) = (0, 0);
        for (case, (lateral, porosity, disordered, stiffness)) in [
            (
                LateralBoundary::Periodic,
                0.1,
                false,
                StiffnessLaw::Homogeneous,
            ),
            (LateralBoundary::Free, 0.3, false, StiffnessLaw::Homogeneous),
            (
                LateralBoundary::Periodic,
                0.1,
                true,
                StiffnessLaw::Homogeneous,
            ),
            (
                LateralBoundary::Periodic,
                0.1,
                true,
                StiffnessLaw::LogUniform(2.0),
            ),
            (
                LateralBoundary::Free,
                0.2,
                false,
                StiffnessLaw::TwoPhase {
                    hard: 0.01,
                    fraction: 0.5,
                },
            ),
        ]
        .into_iter()
        .enumerate()
        {
            let ordering = [FillOrdering::Amd, FillOrdering::NestedDissection][case % 2];
            let lattice = Arc::new(Lattice::square(48, 48, lateral).unwrap());
            let thresholds = (0..lattice.spring_count())
                .map(|s| match (disordered, s % 3) {
                    (false, _) => 1.0,
                    (true, 0) => 0.5,
                    (true, _) => 1.5,
                })
                .collect();
            let thresholds =
                Arc::new(thermofrac_model::Thresholds::from_values(thresholds).unwrap());
            let ensemble =
                Ensemble::new(lattice, thresholds, porosity, 11, PorosityEnsemble::Redrawn)
                    .and_then(|e| e.with_stiffness_law(stiffness))
                    .unwrap();
            let system = ensemble.system();
            let (seed, mut reference) = (0..)
                .map(|i| ensemble.sample_seed(i))
                .map(|seed| {
                    let backend = Box::new(RefactoringCholesky::new(Arc::clone(system)).unwrap());
                    (seed, ensemble.equilibrium(seed, backend).unwrap())
                })
                .find(|(_, eq)| eq.network().is_spanning())
                .unwrap();
            let mut network = ensemble.network(seed).unwrap();
            let settings = CholeskySettings {
                ordering,
                ..CholeskySettings::DEFAULT
            };
            let mut backend = SparseCholesky::with_settings(Arc::clone(system), &settings).unwrap();
            backend.load(&network).unwrap();
            let position = backend.updates.position.clone();
            let owner = |s: usize| {
                let (a, b) = system.spring_dofs(s);
                [a, b]
                    .into_iter()
                    .flatten()
                    .map(|d| position[d])
                    .min()
                    .unwrap()
            };
            let mut owned = vec![Vec::new(); system.dofs()];
            for s in 0..system.spring_count() {
                owned[owner(s)].push(s);
            }
            let mut before = reference.unit_displacement().to_vec();
            let mut forces_in_state = std::collections::HashMap::new();
            while let Some((spring, largest)) =
                backend.most_loaded_spring(&network, f64::INFINITY).unwrap()
            {
                // The maximum principle itself: the change of the solution over a
                // subtree skipped after a break lies within the hull of its change over
                // the subtree's pattern (and 0 where the subtree is grounded).
                let mut change = vec![0.0; system.dofs()];
                let now = reference.unit_displacement();
                for (d, (&now, &was)) in now.iter().zip(&before).enumerate() {
                    change[position[d]] = now - was;
                }
                let scale = change.iter().fold(0.0f64, |m, c| m.max(c.abs()));
                // (Dofs without an active spring are decoupled, held at 0: no force.)
                let mut coupled = vec![false; system.dofs()];
                for s in (0..system.spring_count()).filter(|&s| network.is_active_spring(s)) {
                    let (a, b) = system.spring_dofs(s);
                    for d in [a, b].into_iter().flatten() {
                        coupled[position[d]] = true;
                    }
                }
                let factor = backend.updates.factor();
                let search = &backend.search;
                for (columns, grounded) in search.skipped_roots() {
                    let root = columns.end - 1;
                    let rows = &factor.row_idx[factor.col_ptr[root] + 1..factor.col_ptr[root + 1]];
                    let first = if grounded {
                        0.0
                    } else {
                        change[rows[0] as usize]
                    };
                    let (lo, hi) = rows.iter().fold((first, first), |(lo, hi), &r| {
                        (lo.min(change[r as usize]), hi.max(change[r as usize]))
                    });
                    let tolerance = 1e-9 * scale;
                    let width = search.hull_width(&factor, root);
                    assert!(
                        (width - (hi - lo)).abs() <= tolerance,
                        "{width} against {}",
                        hi - lo
                    );
                    for u in columns.filter(|&u| coupled[u]) {
                        let c = change[u];
                        assert!(
                            c >= lo - tolerance && c <= hi + tolerance,
                            "{c} outside [{lo}, {hi}]"
                        );
                        hull_checks += 1;
                    }
                }
                let forces = reference.unit_forces();
                let thresholds = network.thresholds();
                forces_in_state.insert(search.state(), forces.to_vec());
                let tolerance = 1e-9 * forces.iter().fold(0.0f64, |m, f| m.max(f.abs()));
                for (columns, bound) in search.unsolved_subtrees() {
                    assert!(bound < largest);
                    for j in columns {
                        let node_bound = search.node_bound(j);
                        assert!(node_bound <= bound * (1.0 + 1e-12));
                        // Each owned force has changed since the node was last solved
                        // by at most its summed widening (the per-spring claim).
                        let (solved_in, widening) = search.unsolved_node(j);
                        let then = &forces_in_state[&solved_in];
                        for &s in &owned[j] {
                            let ratio = forces[s].abs() / thresholds.get(s);
                            let margin = 1e-9 * largest;
                            assert!(ratio <= node_bound + margin, "{ratio} > {node_bound}");
                            // A force moves by k_s × its elongation's change.
                            let moved = (forces[s] - then[s]).abs() / network.stiffness(s);
                            assert!(moved <= widening + tolerance, "{moved} > {widening}");
                            checked += 1;
                        }
                    }
                }
                before = reference.unit_displacement().to_vec();
                reference.break_springs(&[spring]).unwrap();
                let removal = network.break_springs(&[spring]);
                if !network.is_spanning() {
                    break;
                }
                if !removal.leaves_system_unchanged() {
                    backend.remove(&network, &removal).unwrap();
                }
            }
        }
        assert!(
            hull_checks > 50_000,
            "{hull_checks} changes checked against hulls"
        );
        assert!(
            checked > 100_000,
            "{checked} springs checked against bounds"
        );
    }

    #[test]
    fn a_network_loaded_again_gets_its_factor_back() {
        let ensemble = porous(
            Lattice::square(20, 20, LateralBoundary::Periodic).unwrap(),
            0.1,
            9,
        );
        let mut spanning = (0..)
            .map(|i| ensemble.network(ensemble.sample_seed(i)).unwrap())
            .filter(|n| n.is_spanning());
        let (first, second) = (spanning.next().unwrap(), spanning.next().unwrap());
        let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        backend.load(&first).unwrap();
        let fresh = backend.factor.values.clone();
        // Modify the factor, as breaks do; loading the network again starts afresh
        // (factorised the second time, copied from then on: counted as one each time,
        // so that a sample's counters do not depend on what ran before it).
        let spring = (0..first.lattice().spring_count())
            .find(|&s| first.is_active_spring(s))
            .unwrap();
        let mut broken = first.clone();
        let removal = broken.break_springs(&[spring]);
        backend.remove(&broken, &removal).unwrap();
        assert_ne!(backend.factor.values, fresh);
        assert!(backend.factor.loaded.factor.is_none());
        for _ in 0..3 {
            backend.load(&first).unwrap();
            assert_eq!(backend.factor.values, fresh);
            assert_eq!(backend.report().factorisations, 1);
            assert!(backend.factor.loaded.factor.is_some());
        }
        let mut x = vec![0.0; ensemble.system().dofs()];
        backend.solve_unit_load(&first, &mut x).unwrap();
        assert!(x.iter().all(|v| v.is_finite()) && x[ensemble.system().top_dof()] > 0.0);
        backend.load(&second).unwrap();
        assert_eq!(backend.report().factorisations, 1);
        assert_ne!(backend.factor.values, fresh);
    }

    #[test]
    fn the_same_springs_with_other_stiffnesses_are_factorised_afresh() {
        // Intact networks all share one mask; their stiffnesses differ per sample.
        let lattice = Arc::new(Lattice::square(12, 12, LateralBoundary::Periodic).unwrap());
        let ensemble = Ensemble::homogeneous(lattice, 0.0, 2, PorosityEnsemble::Redrawn)
            .and_then(|e| e.with_stiffness_law(StiffnessLaw::LogUniform(1.0)))
            .unwrap();
        let (first, second) = (
            ensemble.network(ensemble.sample_seed(0)).unwrap(),
            ensemble.network(ensemble.sample_seed(1)).unwrap(),
        );
        assert_eq!(first.active_mask(), second.active_mask());
        let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        let mut factor_of = |net: &Network| {
            backend.load(net).unwrap();
            backend.load(net).unwrap();
            backend.factor.values.clone()
        };
        let (a, b) = (factor_of(&first), factor_of(&second));
        assert_ne!(a, b);
        let mut fresh = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
        fresh.load(&second).unwrap();
        assert_eq!(fresh.factor.values, b);
    }

    #[test]
    fn a_large_removal_refactors_and_a_small_one_updates() {
        // 10³ cubic (simplicial route): one removal of every active spring of a middle
        // layer but a few (an overload cascade's worth: more rank-1 work than a
        // factorisation), and one removal of a single spring.
        let ensemble = porous(
            Lattice::cubic(10, 10, 10, LateralBoundary::Periodic).unwrap(),
            0.1,
            3,
        );
        let network = first_spanning(&ensemble);
        let system = Arc::clone(ensemble.system());
        let mut backend = SparseCholesky::new(Arc::clone(&system)).unwrap();
        backend.load(&network).unwrap();
        let mut x = vec![0.0; system.dofs()];
        backend.solve_unit_load(&network, &mut x).unwrap();
        let mut broken = network.clone();
        let single = (0..broken.lattice().spring_count())
            .find(|&s| broken.is_active_spring(s))
            .unwrap();
        let removal = broken.break_springs(&[single]);
        backend.remove(&broken, &removal).unwrap();
        assert_eq!(
            backend.report().factorisations,
            1,
            "one spring: a rank-1 update"
        );
        assert_eq!(backend.report().updates, removal.deactivated_springs.len());
        // Vertical springs between layers 2 and 3, 4 and 5, 6 and 7: all but the first
        // three active ones of each.
        let pattern = system.as_ref();
        let cascade: Vec<SpringId> = [2, 4, 6]
            .into_iter()
            .flat_map(|k| {
                (0..broken.lattice().spring_count())
                    .filter(|&s| broken.is_active_spring(s))
                    .filter(move |&s| {
                        let (a, b) = pattern.spring_dofs(s);
                        let layers = [a, b].map(|d| d.map(|d| d / 100));
                        layers == [Some(k), Some(k + 1)] || layers == [Some(k + 1), Some(k)]
                    })
                    .skip(3)
            })
            .collect();
        assert!(cascade.len() > 200, "{} springs", cascade.len());
        let removal = broken.break_springs(&cascade);
        let state = &backend.updates;
        assert!(state.refactoring_is_cheaper(&system, &removal));
        backend.remove(&broken, &removal).unwrap();
        assert_eq!(
            backend.report().factorisations,
            2,
            "the cascade: refactored"
        );
        backend.solve_unit_load(&broken, &mut x).unwrap();
        // The same field as a backend that updates every change (to rounding).
        let mut updating = SparseCholesky::new(Arc::clone(&system)).unwrap();
        updating.load(&network).unwrap();
        let mut y = vec![0.0; system.dofs()];
        updating.solve_unit_load(&network, &mut y).unwrap();
        let mut by_updates = network.clone();
        let removal = by_updates.break_springs(&[single]);
        updating.remove(&by_updates, &removal).unwrap();
        let removal = by_updates.break_springs(&cascade);
        let state = &mut updating.updates;
        assert!(state.apply(&system, &by_updates, &mut updating.factor.values, &removal));
        updating.solve_unit_load(&by_updates, &mut y).unwrap();
        assert_eq!(updating.report().factorisations, 1);
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b}");
        }
    }

    #[test]
    fn the_transposed_solve_is_faers_bit_for_bit() {
        // Porous 12³ and 40² factors (supernodes of every size, the 3D one's dense top).
        use faer::sparse::linalg::triangular_solve::solve_lower_triangular_transpose_in_place;
        let lattices = [
            Lattice::cubic(12, 12, 12, LateralBoundary::Periodic).unwrap(),
            Lattice::square(40, 40, LateralBoundary::Free).unwrap(),
        ];
        for lattice in lattices {
            let ensemble = porous(lattice, 0.2, 4);
            let network = first_spanning(&ensemble);
            let mut backend = SparseCholesky::new(Arc::clone(ensemble.system())).unwrap();
            backend.load(&network).unwrap();
            let state = &backend.updates;
            let n = ensemble.system().dofs();
            assert!(
                state
                    .structure
                    .supernode_end
                    .iter()
                    .enumerate()
                    .any(|(j, &e)| e as usize > j + 8)
            );
            let rhs: Vec<f64> = (0..n)
                .map(|i| ((i * 7919) % 1009) as f64 / 1009.0 - 0.5)
                .collect();
            let mut ours = rhs.clone();
            solve_transposed(
                &state.factor(),
                &backend.factor.values,
                &mut ours,
                &mut Vec::new(),
            );
            let mut faers = rhs.clone();
            solve_lower_triangular_transpose_in_place(
                SparseColMatRef::new(state.structure.pattern.as_ref(), &backend.factor.values),
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut faers, n, 1),
                Par::Seq,
            );
            assert_eq!(ours, faers);
            assert_ne!(ours, rhs);
        }
    }
}
