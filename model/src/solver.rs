//! The seam between the physics and the linear algebra: what a backend implements to
//! give the equilibrium of the current network.

use crate::geometry::SpringId;
use crate::network::{Network, Removal};
use serde::Serialize;
use std::time::Duration;
use thiserror::Error;

/// Why a backend could not give an equilibrium.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    /// The problem is too large for this backend.
    #[error(
        "backend {backend} refuses {unknowns} unknowns (its limit is {limit}); choose another --backend"
    )]
    TooLarge {
        /// Backend name.
        backend: &'static str,
        /// Unknowns of the problem.
        unknowns: usize,
        /// The backend's limit.
        limit: usize,
    },
    /// The stiffness contrast is beyond what this backend solves to the backends'
    /// agreement.
    #[error(
        "backend {backend} refuses a stiffness contrast of {contrast:.1e} (its limit is {limit:.0e}: beyond it its solves cannot reach the other backends' accuracy); choose another --backend"
    )]
    IllConditioned {
        /// Backend name.
        backend: &'static str,
        /// The largest ratio of two stiffnesses of the network's law.
        contrast: f64,
        /// The backend's limit.
        limit: f64,
    },
    /// An iterative method did not reach its tolerance.
    #[error(
        "backend {backend} did not converge: relative residual {residual:.3e} after {iterations} iterations (tolerance {tolerance:.1e})"
    )]
    NotConverged {
        /// Backend name.
        backend: &'static str,
        /// Iterations performed.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
        /// Relative residual asked for.
        tolerance: f64,
    },
    /// The factorisation failed (the matrix was not positive definite).
    #[error("backend {backend}: factorisation failed: {reason}")]
    Factorisation {
        /// Backend name.
        backend: &'static str,
        /// What the linear algebra reported.
        reason: String,
    },
    /// The run's caller asked it to stop (Ctrl-C) before it ended.
    #[error("interrupted")]
    Interrupted,
}

/// What a backend did, accumulated since its network was loaded.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct BackendReport {
    /// Backend name.
    pub name: &'static str,
    /// Unknowns of the linear system.
    pub unknowns: usize,
    /// Stored nonzeros (of the matrix, or of the factor for direct methods).
    pub nonzeros: usize,
    /// Numeric factorisations performed (a factor copied for a network loaded again
    /// counts as one: the counters describe the sample, whatever ran before it on
    /// the same worker).
    pub factorisations: usize,
    /// Solves performed.
    pub solves: usize,
    /// Iterations of iterative solves, summed.
    pub iterations: usize,
    /// Rank-1 factor modifications (incremental backends).
    pub updates: usize,
    /// Time spent analysing and factorising.
    #[serde(with = "seconds")]
    pub factor_time: Duration,
    /// Time spent modifying factors incrementally.
    #[serde(with = "seconds")]
    pub update_time: Duration,
    /// Time spent solving.
    #[serde(with = "seconds")]
    pub solve_time: Duration,
}

impl BackendReport {
    /// The same backend and problem size with every counter at zero (for a new
    /// network).
    pub fn restarted(&self) -> Self {
        Self {
            name: self.name,
            unknowns: self.unknowns,
            nonzeros: self.nonzeros,
            ..Self::default()
        }
    }
}

/// Runs `work` and says how long it took: the one way a backend times its work (for
/// one of its [`BackendReport`]'s timings).
pub fn timed<T>(work: impl FnOnce() -> T) -> (T, Duration) {
    let start = std::time::Instant::now();
    let out = work();
    (out, start.elapsed())
}

mod seconds {
    use serde::Serializer;
    use std::time::Duration;
    pub fn serialize<S: Serializer>(d: &Duration, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(d.as_secs_f64())
    }
}

/// A linear-solver backend for the stiffness system of [`crate::system`].
///
/// The calls come in this order: [`load`](Self::load) once per network, then
/// [`solve_unit_load`](Self::solve_unit_load), then any number of
/// ([`remove`](Self::remove), `solve_unit_load`) pairs as springs break. A backend
/// that rebuilds from scratch ignores the details of `remove`; one that updates
/// incrementally uses them. `solve_unit_load` is only called while the network spans.
pub trait LinearBackend: Send {
    /// Short stable name (`dense-lu`, `cg`, `cholesky`).
    fn name(&self) -> &'static str;

    /// Takes a new network (analysis, first factorisation).
    fn load(&mut self, network: &Network) -> Result<(), SolverError>;

    /// Springs left the system (`network` is already updated).
    fn remove(&mut self, network: &Network, removal: &Removal) -> Result<(), SolverError>;

    /// Displacements of every dof at a per-column force of 1 (inactive dofs 0).
    fn solve_unit_load(
        &mut self,
        network: &Network,
        displacement: &mut [f64],
    ) -> Result<(), SolverError>;

    /// What the backend did since [`load`](Self::load).
    fn report(&self) -> BackendReport;

    /// The backend's own search for the next quasi-static break, when it has one
    /// (one that need not solve for the whole field); `None` (the default): the
    /// caller solves and scans every spring.
    fn most_loaded_search(&mut self) -> Option<&mut dyn MostLoadedSearch> {
        None
    }
}

/// A backend that finds the next quasi-static break without necessarily computing
/// every displacement (see [`LinearBackend::most_loaded_search`]).
pub trait MostLoadedSearch {
    /// For the network as last loaded or modified (spanning): the active spring with
    /// the largest `|f_s| / f_c,s` at unit load, the lowest id on exact ties, and that
    /// ratio — the spring a full solve and a scan would give — or `None` when no
    /// spring carries force. `record` is the smallest ratio of the run so far (its
    /// largest breaking load is `1 / record`; `∞` before the first break): a ratio
    /// clearly above it sets no new record, and a search may then return it to
    /// within its own tolerance (the spring is still the one a full solve gives,
    /// unless another's ratio ties it within that tolerance). A later
    /// `solve_unit_load` still gives the whole field.
    fn most_loaded_spring(
        &mut self,
        network: &Network,
        record: f64,
    ) -> Result<Option<(SpringId, f64)>, SolverError>;
}
