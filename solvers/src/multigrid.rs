//! Conjugate gradient preconditioned by a smoothed-aggregation multigrid V-cycle
//! (`multigrid`), warm-started from the previous solution; the hierarchy is kept across
//! breaks and rebuilt when the solves slow down. A quasi-static run's search for the
//! next break solves only as far as the pick needs (see
//! [`MultigridSettings::search_tolerance`]).

mod hierarchy;

use crate::BackendKind;
use crate::krylov::conjugate_gradient;
use crate::setting_rules::{SettingsError, fraction, positive};
use hierarchy::{Csr, Hierarchy, Layout, Operator};
use std::sync::Arc;
use thermofrac_model::{
    BackendReport, LinearBackend, MostLoadedSearch, Network, Removal, SolverError, SparsityPattern,
    SpringId, Terminal, largest_ratio, timed,
};

/// The tunables of the multigrid backend.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultigridSettings {
    /// Relative-residual tolerance `‖b − Kx‖ / ‖b‖` a solve must reach (default
    /// `1e-10`, as `cg`), in `(0, 1)`.
    pub tolerance: f64,
    /// Iterations a solve may take (default 500; a fresh hierarchy needs a few tens from
    /// a cold start). A solve on a hierarchy older than the network that reaches it is
    /// continued once on a rebuilt one; on a fresh one it is an error. At least 1.
    pub max_iterations: usize,
    /// Rebuild the hierarchy before the next solve once a solve needs more than this
    /// many times the iterations per decade of residual reduction of the first solve on
    /// the hierarchy (default 1.5). Only solves of at least 3 iterations and 2 decades
    /// are judged, so the rule depends only on the arithmetic. At least 1.
    pub rebuild_slowdown: f64,
    /// The coarsest level has at most this many unknowns (default 64) and is solved by
    /// a dense Cholesky factor; a system this small is solved by that factor alone. At
    /// least 1.
    pub coarse_size: usize,
    /// The relative residual a quasi-static run's search for the next break first
    /// solves to (default `1e-6`), in `(0, 1)`. Its pick stands when the leading
    /// spring's ratio beats every other's, and stays above the run's record (sets no
    /// new largest load), by more than [`SEARCH_MARGIN`] times this; otherwise the
    /// solve goes on to `tolerance` and the pick is exact. So `F_c` and the bursts are
    /// those of full solves, while the loads of breaks that set no record are known
    /// to about this tolerance. At most `tolerance` turns the search off.
    pub search_tolerance: f64,
}

/// How many times [`MultigridSettings::search_tolerance`] a pick must win by to stand
/// without the full solve. From a cold start the largest error of the ratios,
/// relative to the largest ratio, is measured at 1–11 times the relative residual
/// reached (cubic 16³ and 32³, Φ = 0.1, along breaking sequences): a thousand leaves
/// a factor of about a hundred.
pub const SEARCH_MARGIN: f64 = 1000.0;

impl MultigridSettings {
    /// Today's values (see the fields).
    pub const DEFAULT: Self = Self {
        tolerance: 1e-10,
        max_iterations: 500,
        rebuild_slowdown: 1.5,
        coarse_size: 64,
        search_tolerance: 1e-6,
    };

    /// Refuses tolerances outside `(0, 1)`, zero counts and a slowdown below 1.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let backend = BackendKind::Multigrid;
        fraction(backend, "tolerance", self.tolerance)?;
        positive(backend, "max_iterations", self.max_iterations)?;
        if self.rebuild_slowdown.is_nan() || self.rebuild_slowdown < 1.0 {
            return Err(SettingsError::new(
                backend,
                "rebuild_slowdown",
                self.rebuild_slowdown,
                "at least 1",
            ));
        }
        positive(backend, "coarse_size", self.coarse_size)?;
        fraction(backend, "search_tolerance", self.search_tolerance)
    }
}

impl Default for MultigridSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Solves judged by [`MultigridSettings::rebuild_slowdown`]: at least this many
/// iterations…
const JUDGED_ITERATIONS: usize = 3;
/// …and this many decades of residual reduction.
const JUDGED_DECADES: f64 = 2.0;

/// CG preconditioned by an algebraic multigrid V-cycle on the assembled matrix,
/// warm-started from the previous solution. Dofs outside the force-carrying cluster are
/// an identity block the preconditioner keeps apart, so their displacements stay
/// exactly 0. Fails with [`SolverError::NotConverged`] rather than return an answer
/// above its tolerance.
pub struct Multigrid {
    pattern: Arc<SparsityPattern>,
    fine: Operator,
    /// Whether each dof is in the force-carrying cluster.
    active: Vec<bool>,
    /// Where the dofs lie in the lattice (set by `load`).
    layout: Option<Layout>,
    hierarchy: Option<Hierarchy>,
    /// The network changed since the hierarchy was built.
    aged: bool,
    /// Rebuild before the next solve.
    stale: bool,
    /// Iterations per decade of the first judged solve on the hierarchy.
    baseline: Option<f64>,
    loaded: bool,
    /// The last solution (the next solve's start), to the last solve's tolerance.
    previous: Vec<f64>,
    /// The spring forces of `previous` (the search's work vector).
    forces: Vec<f64>,
    /// The unit load's right-hand side (set by `load`: every solve's `b`).
    unit_load: Vec<f64>,
    settings: MultigridSettings,
    report: BackendReport,
}

impl Multigrid {
    /// A multigrid backend with these settings (unchecked: [`BackendKind::create_with`]
    /// validates them first).
    pub fn with_settings(pattern: Arc<SparsityPattern>, settings: &MultigridSettings) -> Self {
        let n = pattern.dofs();
        let matrix = Csr::new(
            n,
            pattern.col_ptr().to_vec(),
            pattern.row_idx().iter().map(|&i| i as u32).collect(),
            vec![1.0; pattern.nonzeros()],
        );
        Self {
            report: BackendReport {
                name: BackendKind::Multigrid.name(),
                unknowns: n,
                nonzeros: pattern.nonzeros(),
                ..Default::default()
            },
            fine: Operator::new(matrix),
            active: vec![false; n],
            layout: None,
            hierarchy: None,
            aged: false,
            stale: true,
            baseline: None,
            loaded: false,
            previous: vec![0.0; n],
            forces: vec![0.0; pattern.spring_count()],
            unit_load: vec![0.0; n],
            settings: *settings,
            pattern,
        }
    }

    /// Unknowns of each level of the current hierarchy, finest first (empty before the
    /// first solve).
    pub fn level_sizes(&self) -> Vec<usize> {
        self.hierarchy
            .as_ref()
            .map_or_else(Vec::new, Hierarchy::level_sizes)
    }

    fn assemble(&mut self, network: &Network) {
        let ((), took) = timed(|| {
            // The pattern is symmetric: its compressed columns are the matrix's rows.
            self.pattern
                .assemble(network, self.fine.matrix_mut().values_mut());
            self.fine.refresh();
            let nodes = network.lattice().node_count();
            for (d, active) in self.active.iter_mut().enumerate() {
                *active = if d < nodes {
                    network.is_active_terminal(Terminal::Node(d))
                } else {
                    network.is_spanning()
                };
            }
        });
        self.report.factor_time += took;
    }

    fn rebuild(&mut self) -> Result<(), SolverError> {
        self.hierarchy = None;
        let layout = self.layout.as_ref().expect("set by load");
        let (built, took) =
            timed(|| Hierarchy::build(&self.fine, &self.active, layout, self.settings.coarse_size));
        self.report.factor_time += took;
        let hierarchy = built.ok_or_else(|| SolverError::Factorisation {
            backend: BackendKind::Multigrid.name(),
            reason: "a coarse level is not positive definite".to_string(),
        })?;
        self.report.nonzeros = self.fine.matrix().nonzeros() + hierarchy.nonzeros();
        self.hierarchy = Some(hierarchy);
        self.aged = false;
        self.stale = false;
        self.baseline = None;
        self.report.factorisations += 1;
        Ok(())
    }

    /// Preconditioned CG on the unit load from `x` to `tolerance`, for at most
    /// `max_iterations`; the iterations made and the relative residuals started from
    /// and reached.
    fn iterate(&mut self, x: &mut [f64], tolerance: f64) -> (usize, f64, f64) {
        let hierarchy = self.hierarchy.as_mut().expect("built before iterating");
        let (fine, active, b) = (&self.fine, &self.active, &self.unit_load);
        let run = conjugate_gradient(
            b,
            x,
            tolerance,
            self.settings.max_iterations,
            |v, y| fine.matrix().multiply(v, y),
            |r, z| {
                hierarchy.apply(fine, active, r, z);
                Ok(())
            },
        )
        .expect("the V-cycle does not fail");
        (run.iterations, run.initial, run.residual)
    }

    /// Solves the unit load from the last solution until the relative residual is at
    /// most `tolerance`, into `previous`: on a hierarchy older than the network, a
    /// solve that does not converge is continued once on a rebuilt one.
    fn solve_to(&mut self, tolerance: f64) -> Result<(), SolverError> {
        if !self.loaded {
            return Err(SolverError::Factorisation {
                backend: BackendKind::Multigrid.name(),
                reason: "no network loaded".to_string(),
            });
        }
        if self.stale || self.hierarchy.is_none() {
            self.rebuild()?;
        }
        let mut x = std::mem::take(&mut self.previous);
        let ((mut iterations, mut initial, mut residual), took) =
            timed(|| self.iterate(&mut x, tolerance));
        self.report.solve_time += took;
        let mut total = iterations;
        if residual > tolerance && self.aged {
            // Too slow on a hierarchy older than the network: once more on a new one.
            self.rebuild()?;
            let (again, took) = timed(|| self.iterate(&mut x, tolerance));
            self.report.solve_time += took;
            (iterations, initial, residual) = again;
            total += iterations;
        }
        self.report.iterations += total;
        if residual > tolerance {
            self.previous = vec![0.0; x.len()];
            return Err(SolverError::NotConverged {
                backend: BackendKind::Multigrid.name(),
                iterations: total,
                residual,
                tolerance,
            });
        }
        self.judge(iterations, initial, residual);
        self.previous = x;
        self.report.solves += 1;
        Ok(())
    }

    /// The leading spring of `previous`, its ratio, and the largest ratio of the
    /// others.
    fn leader(&mut self, network: &Network) -> Option<(SpringId, f64, f64)> {
        self.pattern
            .spring_forces(network, &self.previous, &mut self.forces);
        let thresholds = network.thresholds().values();
        let (spring, ratio) = largest_ratio(&self.forces, thresholds)?;
        let runner_up = (self.forces.iter().zip(thresholds).enumerate())
            .filter(|&(s, _)| s != spring)
            .map(|(_, (f, t))| f.abs() / t)
            .fold(0.0, f64::max);
        Some((spring, ratio, runner_up))
    }

    /// Applies [`MultigridSettings::rebuild_slowdown`] to a converged solve.
    fn judge(&mut self, iterations: usize, initial: f64, residual: f64) {
        let decades = (initial / residual).log10();
        if iterations < JUDGED_ITERATIONS || decades < JUDGED_DECADES {
            return;
        }
        let rate = iterations as f64 / decades;
        match self.baseline {
            None => self.baseline = Some(rate),
            Some(baseline) => {
                self.stale |= rate > self.settings.rebuild_slowdown * baseline;
            }
        }
    }
}

impl LinearBackend for Multigrid {
    fn name(&self) -> &'static str {
        BackendKind::Multigrid.name()
    }

    fn load(&mut self, network: &Network) -> Result<(), SolverError> {
        self.previous.fill(0.0);
        let lattice = network.lattice();
        self.pattern.write_unit_load(lattice, &mut self.unit_load);
        let nodes = lattice.node_count();
        self.layout = Some(Layout::lattice(
            lattice.width(),
            lattice.depth(),
            nodes / (lattice.width() * lattice.depth()).max(1),
            self.pattern.dofs() - nodes,
        ));
        self.report = self.report.restarted();
        self.report.nonzeros = self.pattern.nonzeros();
        self.assemble(network);
        self.loaded = true;
        self.stale = true;
        Ok(())
    }

    fn remove(&mut self, network: &Network, removal: &Removal) -> Result<(), SolverError> {
        self.assemble(network);
        for &n in &removal.detached_nodes {
            self.previous[n] = 0.0;
        }
        self.aged = true;
        Ok(())
    }

    fn solve_unit_load(
        &mut self,
        _network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError> {
        // The network is the one `load` and `remove` assembled, on the lattice whose
        // unit load `load` wrote.
        self.solve_to(self.settings.tolerance)?;
        displacement.copy_from_slice(&self.previous);
        Ok(())
    }

    fn most_loaded_search(&mut self) -> Option<&mut dyn MostLoadedSearch> {
        (self.settings.search_tolerance > self.settings.tolerance).then_some(self)
    }

    fn report(&self) -> BackendReport {
        self.report.clone()
    }
}

/// Solves to [`MultigridSettings::search_tolerance`], keeps the pick when it wins by
/// the margin and sets no record, and otherwise solves on to the tolerance.
impl MostLoadedSearch for Multigrid {
    fn most_loaded_spring(
        &mut self,
        network: &Network,
        record: f64,
    ) -> Result<Option<(SpringId, f64)>, SolverError> {
        self.solve_to(self.settings.search_tolerance)?;
        let margin = SEARCH_MARGIN * self.settings.search_tolerance;
        if let Some((spring, ratio, runner_up)) = self.leader(network)
            && ratio > record * (1.0 + margin)
            && ratio - runner_up > margin * ratio
        {
            return Ok(Some((spring, ratio)));
        }
        self.solve_to(self.settings.tolerance)?;
        self.pattern
            .spring_forces(network, &self.previous, &mut self.forces);
        Ok(largest_ratio(&self.forces, network.thresholds().values()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::krylov::dot;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use thermofrac_model::{Ensemble, Equilibrium, LateralBoundary, Lattice, PorosityEnsemble};

    fn cubic(side: usize, porosity: f64, lateral: LateralBoundary) -> Ensemble {
        let lattice = Arc::new(Lattice::cubic(side, side, side, lateral).unwrap());
        Ensemble::homogeneous(lattice, porosity, 11, PorosityEnsemble::Redrawn).unwrap()
    }

    /// The first spanning sample's network, and its equilibrium on `backend`.
    fn spanning(ensemble: &Ensemble, backend: Box<dyn LinearBackend>) -> Equilibrium {
        let seed = (0..)
            .map(|i| ensemble.sample_seed(i))
            .find(|&s| ensemble.network(s).unwrap().is_spanning())
            .unwrap();
        ensemble.equilibrium(seed, backend).unwrap()
    }

    #[test]
    fn the_v_cycle_is_symmetric_and_positive_definite() {
        // A porous network with detached clusters, with breaks after the hierarchy was
        // built (the fine level then differs from the one it was built on).
        let ensemble = cubic(10, 0.4, LateralBoundary::Free);
        let settings = MultigridSettings {
            coarse_size: 8,
            ..MultigridSettings::DEFAULT
        };
        let pattern = Arc::clone(ensemble.system());
        let mut eq = spanning(
            &ensemble,
            Box::new(Multigrid::with_settings(Arc::clone(&pattern), &settings)),
        );
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..40 {
            let intact: Vec<usize> = (0..pattern.spring_count())
                .filter(|&s| eq.network().is_intact(s))
                .collect();
            eq.break_springs(&[intact[rng.random_range(0..intact.len())]])
                .unwrap();
        }
        assert!(eq.network().is_spanning());
        let network = eq.network().clone();
        let mut mg = Multigrid::with_settings(Arc::clone(&pattern), &settings);
        let mut x = vec![0.0; pattern.dofs()];
        let first = (0..)
            .map(|i| ensemble.network(ensemble.sample_seed(i)).unwrap())
            .find(|n| n.is_spanning())
            .unwrap();
        mg.load(&first).unwrap();
        mg.solve_unit_load(&first, &mut x).unwrap();
        mg.remove(&network, &Removal::default()).unwrap();
        assert!(mg.level_sizes().len() >= 3, "{:?}", mg.level_sizes());
        assert!(mg.active.iter().any(|&a| !a), "inactive dofs are covered");
        let n = pattern.dofs();
        let random = |rng: &mut ChaCha8Rng| -> Vec<f64> {
            (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
        };
        let hierarchy = mg.hierarchy.as_mut().unwrap();
        for _ in 0..5 {
            let (u, v) = (random(&mut rng), random(&mut rng));
            let (mut mu, mut mv) = (vec![0.0; n], vec![0.0; n]);
            hierarchy.apply(&mg.fine, &mg.active, &u, &mut mu);
            hierarchy.apply(&mg.fine, &mg.active, &v, &mut mv);
            let (a, b) = (dot(&mu, &v), dot(&u, &mv));
            let scale = dot(&mu, &mu).sqrt() * dot(&v, &v).sqrt();
            assert!((a - b).abs() <= 1e-13 * scale, "<Mu,v> = {a}, <u,Mv> = {b}");
            assert!(dot(&mu, &u) > 0.0);
            for d in (0..n).filter(|&d| !mg.active[d]) {
                assert_eq!(mu[d], u[d], "inactive dofs are the identity");
            }
        }
    }

    #[test]
    fn the_v_cycle_needs_far_fewer_iterations_than_jacobi() {
        let ensemble = cubic(16, 0.1, LateralBoundary::Periodic);
        let iterations = |kind: BackendKind| {
            let backend = kind.create(ensemble.system()).unwrap();
            spanning(&ensemble, backend).backend_report().iterations
        };
        let (multigrid, jacobi) = (
            iterations(BackendKind::Multigrid),
            iterations(BackendKind::Cg),
        );
        // Measured: 12 against 102.
        assert!(
            4 * multigrid < jacobi,
            "multigrid {multigrid}, Jacobi {jacobi} iterations"
        );
    }

    #[test]
    fn detached_dofs_stay_exactly_zero_and_the_hierarchy_is_rebuilt() {
        let ensemble = cubic(10, 0.2, LateralBoundary::Free);
        let pattern = Arc::clone(ensemble.system());
        let mut eq = spanning(&ensemble, BackendKind::Multigrid.create(&pattern).unwrap());
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut detached = 0;
        while eq.network().is_spanning() {
            let intact: Vec<usize> = (0..pattern.spring_count())
                .filter(|&s| eq.network().is_intact(s))
                .collect();
            let removal = eq
                .break_springs(&[intact[rng.random_range(0..intact.len())]])
                .unwrap();
            detached += removal.detached_nodes.len();
            if !eq.network().is_spanning() {
                break;
            }
            let network = eq.network();
            for (node, &u) in eq.unit_displacement()[..pattern.top_dof()]
                .iter()
                .enumerate()
            {
                if !network.is_active_terminal(Terminal::Node(node)) {
                    assert_eq!(u, 0.0, "node {node}");
                }
            }
        }
        let report = eq.backend_report();
        assert!(detached > 50, "{detached} detached nodes");
        assert!(report.factorisations > 1, "{report:?}");
        assert!(report.factorisations * 10 < report.solves, "{report:?}");
    }

    #[test]
    fn a_solve_that_cannot_converge_is_an_error() {
        let ensemble = cubic(8, 0.1, LateralBoundary::Periodic);
        let settings = MultigridSettings {
            max_iterations: 1,
            coarse_size: 8,
            ..MultigridSettings::DEFAULT
        };
        let mut backend = Multigrid::with_settings(Arc::clone(ensemble.system()), &settings);
        let network = ensemble.network(ensemble.sample_seed(0)).unwrap();
        assert!(network.is_spanning());
        backend.load(&network).unwrap();
        let mut x = vec![0.0; ensemble.system().dofs()];
        match backend.solve_unit_load(&network, &mut x) {
            Err(SolverError::NotConverged {
                backend,
                iterations,
                ..
            }) => assert_eq!((backend, iterations), ("multigrid", 1)),
            Err(e) => panic!("{e}"),
            Ok(_) => panic!("converged in one iteration"),
        }
    }

    #[test]
    fn a_small_system_is_solved_by_the_dense_factor() {
        let ensemble = cubic(3, 0.0, LateralBoundary::Periodic);
        let eq = spanning(
            &ensemble,
            BackendKind::Multigrid.create(ensemble.system()).unwrap(),
        );
        assert_eq!(eq.backend_report().iterations, 1);
        assert_eq!(eq.backend_report().factorisations, 1);
        let e = thermofrac_model::young_modulus(&eq);
        assert!((e - 1.0).abs() < 1e-13, "E = {e}");
    }
}
