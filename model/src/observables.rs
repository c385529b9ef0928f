//! Static observables: Young modulus and the quasi-static critical force.

use crate::equilibrium::Equilibrium;
use crate::geometry::SpringId;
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

/// The spring with the largest `|f_s| / f_c,s` at unit load (lowest id on exact ties)
/// and that ratio: the next to break quasi-statically. `None` once nothing carries force.
pub fn most_loaded_spring(eq: &Equilibrium) -> Option<(SpringId, f64)> {
    let thresholds = eq.network().thresholds().values();
    let forces = eq.unit_forces();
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

/// The quasi-static algorithm of MODEL.md: at unit load the spring with the largest
/// `|f_s| / f_c,s` (lowest id on ties) breaks next at load `λ_k = f_c,s / |f_s|`;
/// remove it, re-solve, repeat until rupture; `F_c = max_k λ_k`. Consumes the
/// network's intact springs (the equilibrium ends ruptured). A backend with its own
/// search for the next break ([`crate::MostLoadedSearch`]) gives it without the
/// whole field; the fields are up to date again when this returns.
pub fn critical_force(eq: &mut Equilibrium) -> Result<Strength, SolverError> {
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
