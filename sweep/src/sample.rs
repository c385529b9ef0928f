//! One sample: what it measures ([`Observable`]), its results ([`SampleRecord`]) and
//! [`run_sample`], shared by command-line runs, sweeps and calibrations.

use crate::schema::{PLAIN, SUMMARY, TIMING};
use std::time::Instant;
use thermofrac_analysis::plastic::{self, PlasticError};
use thermofrac_model::{
    Burst, Cascade, Ensemble, Equilibrium, LinearBackend, RunObserver, SampleError, SolverError,
    StopRequest, ThermalParameters, critical_force_with_bursts, run_lifetime_observed,
    young_modulus,
};
use thiserror::Error;

/// What each sample measures.
#[derive(Debug, Clone, Copy)]
pub enum Observable {
    /// Young modulus.
    Modulus,
    /// Critical force (and modulus), optionally with the plastic-limit bound.
    Strength {
        /// Also compute the plastic-limit bound `F_plastic ≥ F_c`.
        plastic_bound: bool,
    },
    /// Thermal lifetime, optionally with the sample's own `F_c` and `E`.
    Lifetime {
        /// Load, temperature, dynamics and step cap, checked.
        thermal: ThermalParameters,
        /// Also measure `F_c` and `E`.
        with_strength: bool,
    },
}

/// Fields every record reports: its index, seed and `broken_at_start`, the backend's
/// statistics and the timings.
const ALWAYS_REPORTED: usize = 12;
/// Fields a strength measurement adds (`modulus` … `rupture_burst`).
const STRENGTH_FIELDS: usize = 7;
/// Fields a thermal run adds (`lifetime` … `rupture_cascade`).
const LIFETIME_FIELDS: usize = 9;

impl Observable {
    /// The fields a sample's record reports for this observable (those [`run_sample`]
    /// sets; the others are `None` and left out): what its results cost to hold.
    pub fn reported_fields(self) -> usize {
        ALWAYS_REPORTED
            + match self {
                Observable::Modulus => 1,
                Observable::Strength { plastic_bound } => {
                    STRENGTH_FIELDS + usize::from(plastic_bound)
                }
                Observable::Lifetime { with_strength, .. } => {
                    LIFETIME_FIELDS + if with_strength { STRENGTH_FIELDS } else { 0 }
                }
            }
    }
}

crate::record! {
    /// One sample's results: the row of the CSV output, an element of the JSON
    /// `samples` array and (with its point's parameters) a row of the store. Fields that
    /// do not apply to the command are `None` and left out.
    #[derive(Debug, Clone, PartialEq)]
    pub struct SampleRecord {
        /// Position in the run.
        index: u64 => ("", PLAIN),
        /// The sample seed: `--sample-seed` with it re-runs this sample alone.
        seed: u64 => ("TEXT NOT NULL", PLAIN),
        /// No intact path joined the bars before loading.
        broken_at_start: bool => ("INTEGER NOT NULL", PLAIN),
        /// Young modulus `E`.
        modulus: Option<f64> => ("REAL", SUMMARY),
        /// Critical force `F_c`.
        critical_force: Option<f64> => ("REAL", SUMMARY),
        /// The load at which the first spring breaks, `λ_1 = min_s f_c,s / |f_s|` at unit load (null when none does): where damage starts, `≤ F_c`.
        first_break_force: Option<Option<f64>> => ("REAL", SUMMARY, since 5),
        /// Plastic-limit load per column (max flow between the bars), `≥ F_c`.
        plastic_bound: Option<f64> => ("REAL", SUMMARY),
        /// Springs broken one at a time until rupture in the `F_c` run.
        breaks_to_rupture: Option<usize> => ("INTEGER", PLAIN),
        /// Quasi-static bursts (avalanches) before the one that ruptures the sample.
        bursts: Option<usize> => ("INTEGER", SUMMARY, since 3),
        /// The largest of those bursts (springs).
        largest_burst: Option<usize> => ("INTEGER", SUMMARY, since 3),
        /// Springs in the burst that ruptures the sample, at `F_c`.
        rupture_burst: Option<usize> => ("INTEGER", PLAIN, since 3),
        /// Lifetime `τ` in steps (null when censored).
        lifetime: Option<Option<f64>> => ("REAL", SUMMARY),
        /// `ln τ`.
        log_lifetime: Option<Option<f64>> => ("REAL", SUMMARY),
        /// The sample did not rupture within the step cap (or can never rupture).
        censored: Option<bool> => ("INTEGER", PLAIN),
        /// Steps simulated without rupture when censored (null when not censored, or when no spring can ever break).
        censored_after: Option<Option<f64>> => ("REAL", PLAIN),
        /// Breaks of springs whose static force was below threshold.
        thermal_breaks: Option<u64> => ("INTEGER", SUMMARY),
        /// Breaks of statically overloaded springs.
        overload_breaks: Option<u64> => ("INTEGER", SUMMARY),
        /// Thermal cascades (a thermal break and the overload breaks after it) before the one that ruptures the sample (all of them when it did not rupture).
        cascades: Option<usize> => ("INTEGER", SUMMARY, since 4),
        /// The largest of those cascades (springs).
        largest_cascade: Option<u64> => ("INTEGER", SUMMARY, since 4),
        /// Springs in the cascade that ruptures the sample (null when it did not).
        rupture_cascade: Option<Option<u64>> => ("INTEGER", PLAIN, since 4),
        /// Backend that solved it.
        backend: &'static str => ("TEXT NOT NULL", PLAIN),
        /// Unknowns of its linear system.
        unknowns: usize => ("INTEGER NOT NULL", PLAIN),
        /// Factorisations performed.
        factorisations: usize => ("INTEGER NOT NULL", PLAIN),
        /// Solves performed.
        solves: usize => ("INTEGER NOT NULL", PLAIN),
        /// Iterations (iterative backends).
        iterations: usize => ("INTEGER NOT NULL", PLAIN),
        /// Rank-1 factor modifications (incremental backends).
        updates: usize => ("INTEGER NOT NULL", PLAIN),
        /// Seconds in factorisation and updates.
        factor_seconds: f64 => ("REAL NOT NULL", TIMING),
        /// Seconds in solves.
        solve_seconds: f64 => ("REAL NOT NULL", TIMING),
        /// Wall time of the whole sample.
        wall_seconds: f64 => ("REAL NOT NULL", SUMMARY | TIMING),
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// A sample that failed.
#[derive(Debug, Error)]
pub enum RunError {
    /// Setting it up or solving it failed.
    #[error(transparent)]
    Sample(#[from] SampleError),
    /// The plastic-limit program failed.
    #[error(transparent)]
    Plastic(#[from] PlasticError),
}

impl RunError {
    /// Whether the sample was stopped at its caller's request rather than failed.
    pub fn is_interrupted(&self) -> bool {
        matches!(
            self,
            RunError::Sample(SampleError::Solver(SolverError::Interrupted))
        )
    }
}

impl From<SolverError> for RunError {
    fn from(e: SolverError) -> Self {
        RunError::Sample(e.into())
    }
}

/// Listens to a sample's run: told the events the run measured, once, as it measured
/// them (what `strength --bursts` and `lifetime --cascades` write, without a second
/// run), and, as a [`RunObserver`], a thermal run's trace step by step (what
/// `lifetime --trace` writes). `()` listens to nothing.
pub trait RunListener: RunObserver {
    /// The bursts of the sample's quasi-static run, in order; the last ruptured it.
    fn bursts(&mut self, _bursts: &[Burst]) {}
    /// The cascades of its thermal run, in order, and whether the last ruptured it (not
    /// when the run was censored or stable).
    fn cascades(&mut self, _cascades: &[Cascade], _ruptured: bool) {}
}

impl RunListener for () {}

/// Measures `F_c` and `E` into the record (breaks the network to rupture), telling
/// `listener` the bursts.
fn measure_strength(
    eq: &mut Equilibrium,
    record: &mut SampleRecord,
    listener: &mut dyn RunListener,
) -> Result<(), RunError> {
    let (s, bursts) = critical_force_with_bursts(eq)?;
    listener.bursts(&bursts);
    record.modulus = Some(s.modulus);
    record.critical_force = Some(s.critical_force);
    record.first_break_force = Some(bursts.first().map(|b| b.load));
    record.breaks_to_rupture = Some(s.breaks_to_rupture);
    record.bursts = Some(s.bursts);
    record.largest_burst = Some(s.largest_burst);
    record.rupture_burst = Some(s.rupture_burst);
    Ok(())
}

/// Runs one sample on `backend`, which is handed back for the next one; a thermal run
/// polls `stop` between its steps and events (and ends interrupted once it says so).
/// `listener` is told the run's events.
pub fn run_sample(
    ensemble: &Ensemble,
    observable: Observable,
    index: u64,
    seed: u64,
    backend: Box<dyn LinearBackend>,
    stop: StopRequest<'_>,
    listener: &mut dyn RunListener,
) -> Result<(SampleRecord, Box<dyn LinearBackend>), RunError> {
    let start = Instant::now();
    let mut eq = ensemble.equilibrium(seed, backend)?;
    let mut record = SampleRecord {
        index,
        seed,
        broken_at_start: !eq.network().is_spanning(),
        modulus: None,
        critical_force: None,
        first_break_force: None,
        plastic_bound: None,
        breaks_to_rupture: None,
        bursts: None,
        largest_burst: None,
        rupture_burst: None,
        lifetime: None,
        log_lifetime: None,
        censored: None,
        censored_after: None,
        thermal_breaks: None,
        overload_breaks: None,
        cascades: None,
        largest_cascade: None,
        rupture_cascade: None,
        backend: "",
        unknowns: 0,
        factorisations: 0,
        solves: 0,
        iterations: 0,
        updates: 0,
        factor_seconds: 0.0,
        solve_seconds: 0.0,
        wall_seconds: 0.0,
    };
    let mut reports = Vec::new();
    match observable {
        Observable::Modulus => record.modulus = Some(young_modulus(&eq)),
        Observable::Strength { plastic_bound } => {
            if plastic_bound {
                record.plastic_bound = Some(plastic::plastic_bound(eq.network())?);
            }
            measure_strength(&mut eq, &mut record, listener)?
        }
        Observable::Lifetime {
            thermal,
            with_strength,
        } => {
            if with_strength {
                measure_strength(&mut eq, &mut record, &mut ())?;
                reports.push(eq.backend_report());
                eq = ensemble.equilibrium(seed, eq.into_backend())?;
            }
            let out = run_lifetime_observed(
                &mut eq,
                thermal.load,
                thermal.dynamics,
                &mut ensemble.noise(seed),
                stop,
                listener,
            )?;
            let (lifetime, log_lifetime, censored_after) = out.fate.outcome();
            record.lifetime = Some(lifetime.and_then(finite));
            record.log_lifetime = Some(log_lifetime.and_then(finite));
            record.censored = Some(censored_after.is_some());
            // Present for every lifetime sample (null unless censored after a finite
            // cap), so every sample of a run has the same fields.
            record.censored_after = Some(censored_after.and_then(finite));
            record.thermal_breaks = Some(out.thermal_breaks);
            record.overload_breaks = Some(out.overload_breaks);
            let (before, rupture) = out.precursors();
            listener.cascades(&out.cascades, rupture.is_some());
            record.cascades = Some(before.len());
            record.largest_cascade = Some(before.iter().map(|c| c.size).max().unwrap_or(0));
            record.rupture_cascade = Some(rupture.map(|c| c.size));
        }
    }
    reports.push(eq.backend_report());
    for r in &reports {
        record.backend = r.name;
        record.unknowns = r.unknowns;
        record.factorisations += r.factorisations;
        record.solves += r.solves;
        record.iterations += r.iterations;
        record.updates += r.updates;
        record.factor_seconds += (r.factor_time + r.update_time).as_secs_f64();
        record.solve_seconds += r.solve_time.as_secs_f64();
    }
    record.wall_seconds = start.elapsed().as_secs_f64();
    Ok((record, eq.into_backend()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use thermofrac_model::{BreakingCriterion, Dynamics, Scenario, ScenarioSpec};
    use thermofrac_solvers::BackendKind;

    #[test]
    fn reported_fields_are_the_fields_a_record_reports() {
        let spec = ScenarioSpec {
            width: 4,
            height: 4,
            porosity: 0.1,
            ..ScenarioSpec::DEFAULT
        };
        let ensemble = Scenario::new(spec).unwrap().ensemble(1);
        let thermal = |dynamics| {
            ThermalParameters::new(0.1, 0.05, dynamics, Some(100), BreakingCriterion::TwoSided)
                .unwrap()
        };
        for observable in [
            Observable::Modulus,
            Observable::Strength {
                plastic_bound: false,
            },
            Observable::Strength {
                plastic_bound: true,
            },
            Observable::Lifetime {
                thermal: thermal(Dynamics::Event),
                with_strength: false,
            },
            Observable::Lifetime {
                thermal: thermal(Dynamics::Stepped),
                with_strength: true,
            },
        ] {
            let backend = BackendKind::Auto.create(ensemble.system()).unwrap();
            let seed = ensemble.sample_seed(0);
            let (record, _) =
                run_sample(&ensemble, observable, 0, seed, backend, &|| false, &mut ()).unwrap();
            let json = serde_json::to_value(&record).unwrap();
            assert_eq!(
                json.as_object().unwrap().len(),
                observable.reported_fields(),
                "{observable:?}"
            );
        }
    }

    /// The first break's load: exactly 1 on the intact network (every vertical spring
    /// carries the unit load per column and breaks at `f_c = 1`, so `λ_1 = F_c = 1`),
    /// and between 0 and `F_c` on porous ones; null for a network broken at start.
    #[test]
    fn the_first_break_is_at_most_the_critical_force() {
        let strength = Observable::Strength {
            plastic_bound: false,
        };
        for porosity in [0.0, 0.2, 0.6] {
            let spec = ScenarioSpec {
                porosity,
                ..ScenarioSpec::sized(thermofrac_model::Geometry::Square, 8)
            };
            let ensemble = Scenario::new(spec).unwrap().ensemble(3);
            for i in 0..6 {
                let backend = BackendKind::Cholesky.create(ensemble.system()).unwrap();
                let seed = ensemble.sample_seed(i);
                let (r, _) =
                    run_sample(&ensemble, strength, i, seed, backend, &|| false, &mut ()).unwrap();
                let (first, fc) = (r.first_break_force.unwrap(), r.critical_force.unwrap());
                match first {
                    None => assert!(r.broken_at_start && fc == 0.0),
                    Some(first) if porosity == 0.0 => {
                        assert!((first - 1.0).abs() < 1e-12 && (fc - 1.0).abs() < 1e-12)
                    }
                    Some(first) => assert!(0.0 < first && first <= fc, "{first} > {fc}"),
                }
            }
        }
    }
}
