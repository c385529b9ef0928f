//! A network kept in equilibrium by a backend: the force field at unit load, updated
//! as springs break.

use crate::geometry::SpringId;
use crate::network::{Network, Removal};
use crate::solver::{BackendReport, LinearBackend, SolverError};
use crate::system::SparsityPattern;
use std::sync::Arc;

/// A network, its backend, and the current equilibrium at a per-column force of 1
/// (forces are linear in the load, so one solve serves every `F0`).
pub struct Equilibrium {
    network: Network,
    backend: Box<dyn LinearBackend>,
    pattern: Arc<SparsityPattern>,
    displacement: Vec<f64>,
    forces: Vec<f64>,
    /// False while the fields lag the network: inside a quasi-static run whose
    /// backend finds the next break itself (see [`Self::break_deferred`]).
    fields_current: bool,
}

impl Equilibrium {
    /// Loads `network` into `backend` and solves it. `pattern` must be the pattern
    /// of the network's lattice (shared between samples of one lattice).
    pub fn new(
        network: Network,
        mut backend: Box<dyn LinearBackend>,
        pattern: Arc<SparsityPattern>,
    ) -> Result<Self, SolverError> {
        backend.load(&network)?;
        let mut eq = Self {
            displacement: vec![0.0; pattern.dofs()],
            forces: vec![0.0; network.lattice().spring_count()],
            network,
            backend,
            pattern,
            fields_current: false,
        };
        eq.solve_again()?;
        Ok(eq)
    }

    fn solve_again(&mut self) -> Result<(), SolverError> {
        self.fields_current = true;
        if !self.network.is_spanning() {
            self.displacement.fill(0.0);
            self.forces.fill(0.0);
            return Ok(());
        }
        self.backend
            .solve_unit_load(&self.network, &mut self.displacement)?;
        self.pattern
            .spring_forces(&self.network, &self.displacement, &mut self.forces);
        Ok(())
    }

    /// Breaks springs, updates the backend and re-solves.
    pub fn break_springs(&mut self, springs: &[SpringId]) -> Result<Removal, SolverError> {
        let removal = self.network.break_springs(springs);
        if !removal.leaves_system_unchanged() {
            if self.network.is_spanning() {
                self.backend.remove(&self.network, &removal)?;
            }
            self.solve_again()?;
        }
        Ok(removal)
    }

    /// Like [`Self::break_springs`], but when the backend has its own search for the
    /// next quasi-static break the re-solve is left to that search (the fields lag
    /// until [`Self::bring_fields_up_to_date`]).
    pub(crate) fn break_deferred(&mut self, springs: &[SpringId]) -> Result<(), SolverError> {
        if self.backend.most_loaded_search().is_none() {
            return self.break_springs(springs).map(|_| ());
        }
        let removal = self.network.break_springs(springs);
        if removal.leaves_system_unchanged() {
            return Ok(());
        }
        if self.network.is_spanning() {
            self.backend.remove(&self.network, &removal)?;
            self.fields_current = false;
            Ok(())
        } else {
            self.solve_again()
        }
    }

    /// The next quasi-static break (see [`most_loaded_spring`]), from the
    /// current fields or from the backend's own search when they lag (`record`: the
    /// smallest ratio so far, see
    /// [`crate::MostLoadedSearch::most_loaded_spring`]).
    pub(crate) fn next_quasi_static_break(
        &mut self,
        record: f64,
    ) -> Result<Option<(SpringId, f64)>, SolverError> {
        if self.fields_current {
            return Ok(most_loaded_spring(self));
        }
        match self.backend.most_loaded_search() {
            Some(search) => search.most_loaded_spring(&self.network, record),
            None => {
                self.solve_again()?;
                Ok(most_loaded_spring(self))
            }
        }
    }

    /// Re-solves if the fields lag the network (after deferred breaks).
    pub(crate) fn bring_fields_up_to_date(&mut self) -> Result<(), SolverError> {
        if self.fields_current {
            Ok(())
        } else {
            self.solve_again()
        }
    }

    /// The network.
    pub fn network(&self) -> &Network {
        &self.network
    }

    /// Spring forces at a per-column force of 1 (zero for inactive springs).
    pub fn unit_forces(&self) -> &[f64] {
        &self.forces
    }

    /// Displacement of every dof at a per-column force of 1.
    pub fn unit_displacement(&self) -> &[f64] {
        &self.displacement
    }

    /// Top-bar displacement at a per-column force of 1.
    pub fn unit_top_displacement(&self) -> f64 {
        self.displacement[self.pattern.top_dof()]
    }

    /// Hands the backend back, to be loaded with the next sample's network.
    pub fn into_backend(self) -> Box<dyn LinearBackend> {
        self.backend
    }

    /// The backend's report.
    pub fn backend_report(&self) -> BackendReport {
        self.backend.report()
    }
}

/// The spring with the largest `|f_s| / f_c,s` at unit load (lowest id on exact ties)
/// and that ratio: the next to break quasi-statically. `None` once nothing carries force.
pub fn most_loaded_spring(eq: &Equilibrium) -> Option<(SpringId, f64)> {
    largest_ratio(eq.unit_forces(), eq.network().thresholds().values())
}

/// The spring with the largest `|forces[s]| / thresholds[s]` (lowest id on exact
/// ties) and that ratio; `None` when no force is nonzero.
pub fn largest_ratio(forces: &[f64], thresholds: &[f64]) -> Option<(SpringId, f64)> {
    let ratio = |f: f64, t: f64| f.abs() / t;
    // The largest ratio over lanes of 8 (independent maxima the compiler can run as
    // vectors; NaN ratios never win), then the first spring that has it.
    let mut lanes = [0.0f64; 8];
    let mut force_chunks = forces.chunks_exact(8);
    let mut threshold_chunks = thresholds.chunks_exact(8);
    for (f, t) in (&mut force_chunks).zip(&mut threshold_chunks) {
        for k in 0..8 {
            let r = ratio(f[k], t[k]);
            lanes[k] = if r > lanes[k] { r } else { lanes[k] };
        }
    }
    let rest = force_chunks
        .remainder()
        .iter()
        .zip(threshold_chunks.remainder());
    let worst = rest.fold(lanes.into_iter().fold(0.0, f64::max), |m, (&f, &t)| {
        m.max(ratio(f, t))
    });
    if worst <= 0.0 {
        return None;
    }
    let spring = forces
        .iter()
        .zip(thresholds)
        .position(|(&f, &t)| ratio(f, t) == worst)?;
    Some((spring, worst))
}
