//! A sample's run on the path that fits it: an equal-load-sharing fibre bundle on its
//! own load-sharing path ([`crate::bundle`]), every other network on the general
//! quasi-static search ([`crate::observables`]) or thermal dynamics
//! ([`crate::dynamics`]). The one place that chooses between them.

use crate::equilibrium::Equilibrium;
use crate::observables::{Burst, Strength, quasi_static_search};
use crate::solver::SolverError;
use crate::thermal::{CascadeLog, Dynamics, Fate, Lifetime, RunObserver, StopRequest, ThermalLoad};
use rand::Rng;

/// The quasi-static algorithm of docs/src/model.md: at unit load the spring with the largest
/// `|f_s| / f_c,s` (lowest id on ties) breaks next at load `λ_k = f_c,s / |f_s|`;
/// remove it, re-solve, repeat until rupture; `F_c = max_k λ_k`. Consumes the
/// network's intact springs (the equilibrium ends ruptured; a fibre bundle's is left
/// as it was, its `F_c` found by [`crate::bundle::strength`]). A backend with its own
/// search for the next break ([`crate::MostLoadedSearch`]) gives it without the
/// whole field; the fields are up to date again when this returns.
pub fn critical_force(eq: &mut Equilibrium) -> Result<Strength, SolverError> {
    Ok(critical_force_with_bursts(eq)?.0)
}

/// [`critical_force`] with the run's bursts, in order.
pub fn critical_force_with_bursts(
    eq: &mut Equilibrium,
) -> Result<(Strength, Vec<Burst>), SolverError> {
    // A bundle shares its load equally: sorting its thresholds is the same search.
    match crate::bundle::strength(eq.network()) {
        Some(run) => Ok(run),
        None => quasi_static_search(eq),
    }
}

/// Runs one sample to rupture (or the cap) with the chosen dynamics, drawing noise
/// from `rng`. Both dynamics give the same lifetime distribution. A fibre bundle whose
/// intact fibres share one threshold runs on its own load-sharing path
/// ([`crate::bundle::lifetime`]): the same process, at a cost per break step.
pub fn run_lifetime<R: Rng + ?Sized>(
    eq: &mut Equilibrium,
    load: ThermalLoad,
    dynamics: Dynamics,
    rng: &mut R,
) -> Result<Lifetime, SolverError> {
    run_lifetime_or_stop(eq, load, dynamics, rng, &|| false)
}

/// [`run_lifetime`], ending early with [`SolverError::Interrupted`] once `stop` says so
/// (how a Ctrl-C in Python reaches a sample in flight). A run that is not stopped is
/// the same run, bit for bit.
pub fn run_lifetime_or_stop<R: Rng + ?Sized>(
    eq: &mut Equilibrium,
    load: ThermalLoad,
    dynamics: Dynamics,
    rng: &mut R,
    stop: StopRequest<'_>,
) -> Result<Lifetime, SolverError> {
    run_lifetime_observed(eq, load, dynamics, rng, stop, &mut ())
}

/// [`run_lifetime_or_stop`] with `observer` told the run's state at load and after
/// each step with breaks ([`crate::thermal::TraceEvent`]; nothing for a sample broken
/// from the start). The same run, draw for draw, whoever observes it.
pub fn run_lifetime_observed<R: Rng + ?Sized>(
    eq: &mut Equilibrium,
    load: ThermalLoad,
    dynamics: Dynamics,
    rng: &mut R,
    stop: StopRequest<'_>,
    observer: &mut dyn RunObserver,
) -> Result<Lifetime, SolverError> {
    if !eq.network().is_spanning() {
        return Ok(CascadeLog::default().finish(Fate::Ruptured {
            lifetime: 0.0,
            log_lifetime: f64::NEG_INFINITY,
        }));
    }
    if let Some(lifetime) =
        crate::bundle::lifetime(eq.network(), load, dynamics, rng, stop, &mut *observer)
    {
        return lifetime;
    }
    crate::dynamics::run_on_network(eq, load, dynamics, rng, stop, observer)
}
