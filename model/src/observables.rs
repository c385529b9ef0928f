//! Static observables: Young modulus, and the quasi-static search for the critical
//! force on a network (its results, [`Strength`] and its [`Burst`]s).

use crate::equilibrium::Equilibrium;
use crate::solver::SolverError;
use serde::Serialize;

/// Young modulus `E = F0 / ε` with `ε = U / (Ly + 1)`; `0` for a network that does not
/// span.
pub fn young_modulus(eq: &Equilibrium) -> f64 {
    if !eq.network().is_spanning() {
        return 0.0;
    }
    eq.network().lattice().bar_separation() as f64 / eq.unit_top_displacement()
}

/// Result of a quasi-static breaking run at `k_BT = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Strength {
    /// `F_c = max_k λ_k`: the smallest constant per-column force that breaks the sample.
    pub critical_force: f64,
    /// Young modulus of the network before any break.
    pub modulus: f64,
    /// Springs broken, one at a time, until rupture.
    pub breaks_to_rupture: usize,
    /// Bursts before the one that ruptures the sample (see [`bursts`]).
    pub bursts: usize,
    /// The largest of those bursts (0 when there is none).
    pub largest_burst: usize,
    /// Springs in the burst that ruptures it (at `F_c`).
    pub rupture_burst: usize,
}

/// A burst (avalanche) of a quasi-static run: the springs that break at one load
/// before the load must rise again.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Burst {
    /// The load at which they break (a record of the breaking loads).
    pub load: f64,
    /// How many break.
    pub size: usize,
}

/// The bursts of a quasi-static run from its breaking loads `λ_1, λ_2, …` in order: a
/// burst starts at each new record of `λ` (the load must rise to it) and takes every
/// following break whose `λ` is no higher (it breaks at the load already applied).
/// The last burst is the one that ruptures the sample, at `F_c`.
pub fn bursts(loads: &[f64]) -> Vec<Burst> {
    let mut out: Vec<Burst> = Vec::new();
    for &load in loads {
        match out.last_mut() {
            Some(burst) if load <= burst.load => burst.size += 1,
            _ => out.push(Burst { load, size: 1 }),
        }
    }
    out
}

impl Strength {
    /// A strength known only by its `F_c` and `E` (an ensemble's means, a homogenised
    /// threshold), to set loads from: no breaks, no bursts.
    pub fn reference(critical_force: f64, modulus: f64) -> Self {
        Strength {
            critical_force,
            modulus,
            breaks_to_rupture: 0,
            bursts: 0,
            largest_burst: 0,
            rupture_burst: 0,
        }
    }

    /// The strength of a run with modulus `modulus` and breaking loads `loads`, and
    /// its bursts.
    pub fn from_loads(modulus: f64, loads: &[f64]) -> (Self, Vec<Burst>) {
        let bursts = bursts(loads);
        let (rupture, before) = bursts
            .split_last()
            .map_or((0, &[][..]), |(r, b)| (r.size, b));
        let strength = Strength {
            critical_force: loads.iter().copied().fold(0.0, f64::max),
            modulus,
            breaks_to_rupture: loads.len(),
            bursts: before.len(),
            largest_burst: before.iter().map(|b| b.size).max().unwrap_or(0),
            rupture_burst: rupture,
        };
        (strength, bursts)
    }
}

/// The quasi-static search of [`crate::critical_force`] on any network, one break and
/// one solve at a time (what it runs on every network but a bundle).
pub fn quasi_static_search(eq: &mut Equilibrium) -> Result<(Strength, Vec<Burst>), SolverError> {
    let modulus = young_modulus(eq);
    let mut loads = Vec::new();
    let mut record = f64::INFINITY;
    while let Some((s, ratio)) = eq.next_quasi_static_break(record)? {
        record = record.min(ratio);
        loads.push(1.0 / ratio);
        eq.break_deferred(&[s])?;
    }
    eq.bring_fields_up_to_date()?;
    Ok(Strength::from_loads(modulus, &loads))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bursts_run_from_one_record_load_to_the_next() {
        let loads = [0.5, 0.4, 0.5, 0.7, 0.6, 0.65, 0.9, 0.2, 0.1];
        let b = bursts(&loads);
        let sizes: Vec<usize> = b.iter().map(|b| b.size).collect();
        assert_eq!(sizes, [3, 3, 3]);
        assert_eq!(
            b.iter().map(|b| b.load).collect::<Vec<_>>(),
            [0.5, 0.7, 0.9]
        );
        let (s, _) = Strength::from_loads(1.0, &loads);
        assert_eq!((s.critical_force, s.breaks_to_rupture), (0.9, 9));
        assert_eq!((s.bursts, s.largest_burst, s.rupture_burst), (2, 3, 3));
        let (s, b) = Strength::from_loads(0.0, &[]);
        assert!(b.is_empty());
        assert_eq!((s.critical_force, s.bursts, s.rupture_burst), (0.0, 0, 0));
    }
}
