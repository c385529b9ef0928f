//! Static observables: Young modulus and the quasi-static critical force.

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
}

/// The quasi-static algorithm of MODEL.md: at unit load the spring with the largest
/// `|f_s| / f_c,s` (lowest id on ties) breaks next at load `λ_k = f_c,s / |f_s|`;
/// remove it, re-solve, repeat until rupture; `F_c = max_k λ_k`. Consumes the
/// network's intact springs (the equilibrium ends ruptured; a fibre bundle's is left
/// as it was, its `F_c` found by [`crate::bundle::strength`]). A backend with its own
/// search for the next break ([`crate::MostLoadedSearch`]) gives it without the
/// whole field; the fields are up to date again when this returns.
pub fn critical_force(eq: &mut Equilibrium) -> Result<Strength, SolverError> {
    // A bundle shares its load equally: sorting its thresholds is the same search.
    match crate::bundle::strength(eq.network()) {
        Some(strength) => Ok(strength),
        None => quasi_static_search(eq),
    }
}

/// The quasi-static search of [`critical_force`] on any network, one break and one
/// solve at a time (what [`critical_force`] runs on every network but a bundle).
pub fn quasi_static_search(eq: &mut Equilibrium) -> Result<Strength, SolverError> {
    let modulus = young_modulus(eq);
    let mut critical_force: f64 = 0.0;
    let mut breaks = 0;
    while let Some((s, ratio)) = eq.next_quasi_static_break()? {
        critical_force = critical_force.max(1.0 / ratio);
        eq.break_deferred(&[s])?;
        breaks += 1;
    }
    eq.bring_fields_up_to_date()?;
    Ok(Strength {
        critical_force,
        modulus,
        breaks_to_rupture: breaks,
    })
}
