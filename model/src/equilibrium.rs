//! A network kept in equilibrium by a backend: the force field at unit load, updated
//! as springs break.

use crate::geometry::SpringId;
use crate::network::{Network, Removal};
use crate::solver::{BackendReport, LinearBackend, SolverError};
use crate::system::SystemPattern;
use std::sync::Arc;

/// A network, its backend, and the current equilibrium at a per-column force of 1
/// (forces are linear in the load, so one solve serves every `F0`).
pub struct Equilibrium {
    network: Network,
    backend: Box<dyn LinearBackend>,
    pattern: Arc<SystemPattern>,
    displacement: Vec<f64>,
    forces: Vec<f64>,
}

impl Equilibrium {
    /// Loads `network` into `backend` and solves it. `pattern` must be the pattern
    /// of the network's lattice (shared between samples of one lattice).
    pub fn new(
        network: Network,
        mut backend: Box<dyn LinearBackend>,
        pattern: Arc<SystemPattern>,
    ) -> Result<Self, SolverError> {
        backend.load(&network)?;
        let mut eq = Self {
            displacement: vec![0.0; pattern.dofs()],
            forces: vec![0.0; network.lattice().spring_count()],
            network,
            backend,
            pattern,
        };
        eq.resolve()?;
        Ok(eq)
    }

    fn resolve(&mut self) -> Result<(), SolverError> {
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
            self.resolve()?;
        }
        Ok(removal)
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
