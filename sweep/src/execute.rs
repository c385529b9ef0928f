//! Runs a plan into its store: calibrates relative and target loads, skips stored
//! samples, runs the rest (or one shard of them) in parallel, and commits each batch of
//! completed samples as they arrive.

use crate::batch::Input;
use crate::memory::{self, Need};
use crate::plan::{LoadKind, LoadSpec, ObservableName, Plan, PlanError, Point};
use crate::runner::{Backends, Interrupted, Progress, Runner, RunnerError};
use crate::sample::{Observable, RunError, SampleRecord, run_sample};
use crate::shard::Shard;
use crate::store::{Calibration, SampleRow, Store, StoreError};
use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;
use thermofrac_analysis::numbers::count;
use thermofrac_analysis::stats::Summary;
use thermofrac_model::parameters::{force_at_reduced_load, reduced_load};
use thermofrac_model::{
    Ensemble, Field, ParameterError, PorosityEnsemble, Scenario, ThermalParameters,
};
use thermofrac_solvers::SystemSize;
use thiserror::Error;

/// A sweep that could not run.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The plan is unusable.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The store is unusable.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A sample failed.
    #[error("point {point} replica {replica}: {source}")]
    Sample {
        /// The point's key.
        point: String,
        /// The replica.
        replica: u64,
        /// What failed.
        source: RunError,
    },
    /// The worker threads could not start.
    #[error(transparent)]
    Threads(#[from] RunnerError),
    /// The run was interrupted; what it stored is kept, and a rerun resumes.
    #[error(transparent)]
    Interrupted(#[from] Interrupted),
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOutcome {
    /// Samples the plan (this shard) has.
    pub planned: u64,
    /// Samples found already stored.
    pub already: u64,
    /// Samples this run stored.
    pub written: u64,
    /// Samples of the plan (this shard) stored when the run ended, by any run
    /// (another run into the same store may have added some meanwhile).
    pub stored: u64,
}

/// Salt of the calibration ensembles' seeds (distinct from every replica's network).
const CALIBRATION_SALT: u64 = 0xC411_B4A7_E000_0001;

/// The ensembles of a plan, one per ensemble key.
struct Ensembles(HashMap<String, Arc<Ensemble>>);

impl Ensembles {
    /// Checks every point's scenario and that its backend takes its size, without
    /// building a lattice.
    fn check(plan: &Plan, points: &[Point]) -> Result<(), PlanError> {
        for p in points {
            let spec = p.scenario;
            spec.check().map_err(|e| scenario_error(plan, p, e))?;
            let unknowns = spec.unknowns() as usize;
            p.backend
                .accepts_scenario(unknowns, spec.stiffness)
                .map_err(|e| {
                    plan_error(
                        plan,
                        "grid.backend",
                        format!("at size {}: {e}", p.scenario.size()),
                    )
                })?;
        }
        Ok(())
    }

    /// Builds every point's ensemble (once [`Ensembles::check`] and [`check_memory`]
    /// have accepted them).
    fn build(plan: &Plan, points: &[Point]) -> Result<Self, PlanError> {
        use std::collections::hash_map::Entry;
        let mut map: HashMap<String, Arc<Ensemble>> = HashMap::new();
        for p in points {
            if let Entry::Vacant(e) = map.entry(p.ensemble_key()) {
                let scenario = Scenario::new(p.scenario).map_err(|e| scenario_error(plan, p, e))?;
                e.insert(Arc::new(scenario.ensemble(p.ensemble_seed(plan.spec.seed))));
            }
        }
        Ok(Self(map))
    }

    fn of(&self, p: &Point) -> &Arc<Ensemble> {
        &self.0[&p.ensemble_key()]
    }
}

fn plan_error(plan: &Plan, key: &str, problem: String) -> PlanError {
    PlanError {
        file: plan.file.clone(),
        key: key.into(),
        problem,
    }
}

/// A point's refused scenario, under the grid key of its field.
fn scenario_error(plan: &Plan, p: &Point, e: ParameterError) -> PlanError {
    let key = match e.field {
        Field::Stiffness | Field::Thresholds | Field::PoreSites => {
            format!("grid.{}", Input::Field(e.field).keyword())
        }
        _ => "grid".into(),
    };
    let problem = format!(
        "size {} with a {} boundary: {}",
        p.scenario.size(),
        p.scenario.lateral.name(),
        e.problem
    );
    plan_error(plan, &key, problem)
}

/// Refuses a plan whose factors and networks would not fit in memory, before any
/// lattice is built: each worker keeps a backend per ensemble and backend it has run.
fn check_memory(plan: &Plan, points: &[Point], threads: usize) -> Result<(), PlanError> {
    let mut seen = std::collections::HashSet::new();
    let per_worker: f64 = points
        .iter()
        .filter(|p| {
            let size = SystemSize::of_scenario(&p.scenario);
            seen.insert((p.ensemble_key(), p.backend.concrete(size)))
        })
        .map(|p| memory::worker_bytes(&p.scenario, p.backend))
        .sum();
    let workers = threads.min(plan.sample_count().max(1) as usize) as f64;
    memory::check(&[(Need::Size, per_worker * workers)])
        .map_err(|e| plan_error(plan, "grid.size", e.to_string()))
}

fn calibration_key(plan: &Plan, p: &Point) -> String {
    let runs = plan
        .spec
        .load
        .as_ref()
        .map_or(0, LoadSpec::calibration_runs);
    format!(
        "seed={};{};runs={runs}",
        plan.spec.seed,
        p.calibration_key()
    )
}

/// An ensemble to calibrate: its first point, its calibration key, the ensemble its
/// strength runs draw from, and how many.
type Uncalibrated<'a> = (&'a Point, String, Arc<Ensemble>, u64);

/// The ensembles a relative or target load refers to that have no stored calibration
/// (those stored are put in `found`).
fn uncalibrated<'a>(
    plan: &Plan,
    points: &'a [Point],
    ensembles: &Ensembles,
    store: Option<&Store>,
    found: &mut HashMap<String, Calibration>,
) -> Result<Vec<Uncalibrated<'a>>, SweepError> {
    let runs = plan
        .spec
        .load
        .as_ref()
        .map_or(1, LoadSpec::calibration_runs);
    let mut seen = HashSet::new();
    let mut missing = Vec::new();
    for p in points {
        let key = calibration_key(plan, p);
        if !seen.insert(key.clone()) {
            continue;
        }
        if let Some(c) = store.map(|s| s.calibration(&key)).transpose()?.flatten() {
            found.insert(key, c);
            continue;
        }
        // A fixed pattern has one F_c; a redrawn ensemble is calibrated on networks of
        // its own seeds.
        let (ensemble, n) = match p.scenario.ensemble {
            PorosityEnsemble::Fixed => (Arc::clone(ensembles.of(p)), 1),
            PorosityEnsemble::Redrawn => (
                Arc::new(
                    ensembles
                        .of(p)
                        .reseeded(p.ensemble_seed(plan.spec.seed) ^ CALIBRATION_SALT),
                ),
                runs,
            ),
        };
        missing.push((p, key, ensemble, n));
    }
    Ok(missing)
}

/// `⟨F_c⟩` (a sample broken at start counts as 0) and `⟨E⟩` of an ensemble's strength
/// runs.
fn calibration_of(records: &[SampleRecord]) -> Calibration {
    let n = records.len();
    let strengths: Vec<f64> = records
        .iter()
        .map(|r| r.critical_force.unwrap_or(0.0))
        .collect();
    let moduli: Vec<f64> = records.iter().map(|r| r.modulus.unwrap_or(0.0)).collect();
    let s = Summary::of(&strengths);
    Calibration {
        runs: n as u64,
        mean_critical_force: s.mean,
        stderr_critical_force: if n > 1 { s.stderr } else { 0.0 },
        mean_modulus: Summary::of(&moduli).mean,
        broken_at_start: records.iter().filter(|r| r.broken_at_start).count() as u64,
    }
}

/// Measures (or reads back from the store, and stores) `⟨F_c⟩` and `⟨E⟩` of every
/// ensemble that a relative or target load refers to.
fn calibrate(
    plan: &Plan,
    points: &[Point],
    ensembles: &Ensembles,
    store: Option<&Store>,
    runner: &Runner,
    progress: &dyn Progress,
) -> Result<HashMap<String, Calibration>, SweepError> {
    let mut found = HashMap::new();
    let Some((kind, _)) = plan.load() else {
        return Ok(found);
    };
    if kind == LoadKind::Force {
        return Ok(found);
    }
    let missing = uncalibrated(plan, points, ensembles, store, &mut found)?;
    if missing.is_empty() {
        return Ok(found);
    }
    let jobs: Vec<(usize, u64)> = missing
        .iter()
        .enumerate()
        .flat_map(|(m, entry)| (0..entry.3).map(move |i| (m, i)))
        .collect();
    let strength = Observable::Strength {
        plastic_bound: false,
    };
    let results = runner.run("calibrating", &jobs, progress, |&(m, i), backends| {
        let (p, _, ensemble, _) = &missing[m];
        let fail = |source: RunError| SweepError::Sample {
            point: format!("calibration of {}", p.calibration_key()),
            replica: i,
            source,
        };
        backends
            .with(p.backend, ensemble, |backend| {
                run_sample(
                    ensemble,
                    strength,
                    i,
                    ensemble.sample_seed(i),
                    backend,
                    &|| false,
                    &mut (),
                )
            })
            .map_err(fail)
    })?;
    let mut at = 0;
    for (_, key, _, n) in missing {
        let n = n as usize;
        let c = calibration_of(&results[at..at + n]);
        at += n;
        if let Some(store) = store {
            store.put_calibration(&key, &c)?;
        }
        found.insert(key, c);
    }
    Ok(found)
}

/// The load of a lifetime point: `F0`, and the calibration that set it (relative and
/// target loads).
#[derive(Debug, Clone, Copy, Default)]
struct Applied {
    thermal: Option<ThermalParameters>,
    reference: Option<Calibration>,
}

/// The thermal run of a lifetime point, with the `F0` its load gives.
fn applied_force(
    plan: &Plan,
    p: &Point,
    calibrations: &HashMap<String, Calibration>,
) -> Result<Applied, PlanError> {
    let Some(t) = p.thermal else {
        return Ok(Applied::default());
    };
    let thermal = |force: f64| {
        ThermalParameters::new(force, t.kt, t.dynamics, plan.spec.max_steps, t.criterion)
            .map_err(|e| plan_error(plan, &format!("load.{}", t.load_kind.name()), e.problem))
    };
    if t.load_kind == LoadKind::Force {
        return Ok(Applied {
            thermal: Some(thermal(t.load_value)?),
            reference: None,
        });
    }
    let c = calibrations[&calibration_key(plan, p)];
    let at = format!(
        "at porosity {} (size {}, {} boundary, {} ensemble)",
        p.scenario.porosity,
        p.scenario.size(),
        p.scenario.lateral.name(),
        p.scenario.ensemble.name()
    );
    let key = format!("load.{}", t.load_kind.name());
    let error = |problem: String| PlanError {
        file: plan.file.clone(),
        key: key.clone(),
        problem,
    };
    if c.mean_critical_force <= 0.0 {
        return Err(error(format!(
            "the measured ⟨F_c⟩ is 0 {at}: {} of {} calibration networks are broken at start, \
             so no load can be set relative to F_c",
            c.broken_at_start, c.runs
        )));
    }
    let force = match t.load_kind {
        LoadKind::Relative => t.load_value * c.mean_critical_force,
        _ => force_at_reduced_load(c.mean_critical_force, c.mean_modulus, t.kt, t.load_value),
    };
    if force <= 0.0 {
        let largest = reduced_load(c.mean_critical_force, c.mean_modulus, t.kt, 0.0);
        return Err(error(format!(
            "{} gives F0 = {force:.4} ≤ 0 {at} and k_BT = {} (⟨F_c⟩ = {:.4}, ⟨E⟩ = {:.4}): \
             targets must be below {largest:.4} there",
            t.load_value, t.kt, c.mean_critical_force, c.mean_modulus
        )));
    }
    Ok(Applied {
        thermal: Some(thermal(force)?),
        reference: Some(c),
    })
}

/// One sample to run.
struct Task<'a> {
    point: &'a Point,
    replica: u64,
    applied: Applied,
}

fn observable(plan: &Plan, task: &Task) -> Observable {
    match task.applied.thermal {
        Some(thermal) => Observable::Lifetime {
            thermal,
            with_strength: plan.spec.measure_strength,
        },
        None => match plan.spec.observable {
            ObservableName::Modulus => Observable::Modulus,
            _ => Observable::Strength {
                plastic_bound: plan.spec.plastic_bound,
            },
        },
    }
}

/// How to run a plan: worker threads, shard, whether to adopt a changed plan, and who
/// watches the progress.
pub struct RunOptions<'a> {
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    /// Which slice of the samples.
    pub shard: Shard,
    /// Adopt a plan that differs from the stored one (keeping unchanged points).
    pub replan: bool,
    /// Progress observer.
    pub progress: &'a dyn Progress,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        Self {
            threads: None,
            shard: Shard::ALL,
            replan: false,
            progress: &crate::runner::Silent,
        }
    }
}

/// Checks what [`Plan::parse`] cannot: that every point's lattice can be built and its
/// backend takes its size, without building any (what `sweep slurm` asks). [`run`] does
/// this, and checks the memory, before it creates the store.
pub fn check(plan: &Plan) -> Result<(), PlanError> {
    Ensembles::check(plan, &plan.points())
}

/// Runs `plan` (the samples of the shard not yet stored) into the store at `db`.
pub fn run(plan: &Plan, db: &Path, options: &RunOptions) -> Result<RunOutcome, SweepError> {
    let runner = Runner::new(options.threads)?;
    let threads = runner.threads();
    let points = plan.points();
    // Every point is checked before the store is created or touched.
    Ensembles::check(plan, &points)?;
    check_memory(plan, &points, threads)?;
    let ensembles = Ensembles::build(plan, &points)?;
    let (mut store, loads) = open_calibrated(plan, db, &points, &ensembles, &runner, options)?;
    let (planned, tasks) = tasks_to_run(plan, &points, &loads, &store.completed()?, options.shard);
    let already = planned - tasks.len() as u64;
    options.progress.message(&format!(
        "sweep {}: {} × {}; shard {}: {}, {already} already stored, {} to run on {} → {}",
        plan.spec.name,
        count(points.len() as u64, "point"),
        count(plan.spec.samples, "replica"),
        options.shard,
        count(planned, "sample"),
        tasks.len(),
        count(threads as u64, "thread"),
        db.display()
    ));
    let run_id = store.begin_run(&options.shard.to_string(), threads)?;
    let started = Instant::now();
    let mut written = 0usize;
    let streamed = runner.stream(
        "samples",
        &tasks,
        options.progress,
        |task, backends| run_task(plan, task, &ensembles, backends, options),
        |batch| {
            written += store.insert(batch)?;
            store.log_run(run_id, written, false)?;
            Ok(())
        },
    );
    let failure = streamed.err();
    store.log_run(run_id, written, failure.is_none())?;
    if let Some(e) = failure {
        options.progress.message(&format!(
            "sweep {}: stopped after storing {}",
            plan.spec.name,
            count(written as u64, "sample")
        ));
        return Err(e);
    }
    options.progress.message(&format!(
        "sweep {}: stored {} in {:.1} s",
        plan.spec.name,
        count(written as u64, "sample"),
        started.elapsed().as_secs_f64()
    ));
    let now = store.completed()?;
    let missing = tasks
        .iter()
        .filter(|t| !now.contains(&(t.point.key.clone(), t.replica)))
        .count() as u64;
    Ok(RunOutcome {
        planned,
        already,
        written: written as u64,
        stored: planned - missing,
    })
}

/// The plan's store, opened (or created), and every point's load. A new store is
/// created only once its loads are known to be valid: the calibration runs first, and
/// is stored with it; an existing one gives its stored calibrations.
fn open_calibrated(
    plan: &Plan,
    db: &Path,
    points: &[Point],
    ensembles: &Ensembles,
    runner: &Runner,
    options: &RunOptions,
) -> Result<(Store, Vec<Applied>), SweepError> {
    let loads_of = |calibrations: &HashMap<String, Calibration>| {
        points
            .iter()
            .map(|p| applied_force(plan, p, calibrations))
            .collect::<Result<Vec<_>, _>>()
    };
    let measured = match db.exists() {
        true => None,
        false => {
            let found = calibrate(plan, points, ensembles, None, runner, options.progress)?;
            loads_of(&found)?;
            Some(found)
        }
    };
    let store = Store::for_plan(db, plan, options.replan)?;
    store.prepare_for_writing()?;
    let calibrations = match measured {
        Some(found) => {
            for (key, c) in &found {
                store.put_calibration(key, c)?;
            }
            found
        }
        None => calibrate(
            plan,
            points,
            ensembles,
            Some(&store),
            runner,
            options.progress,
        )?,
    };
    let loads = loads_of(&calibrations)?;
    Ok((store, loads))
}

/// The shard's samples (`planned`) and, of them, the tasks not yet `done`.
fn tasks_to_run<'a>(
    plan: &Plan,
    points: &'a [Point],
    loads: &[Applied],
    done: &HashSet<(String, u64)>,
    shard: Shard,
) -> (u64, Vec<Task<'a>>) {
    let replicas = plan.spec.samples;
    let mut planned = 0;
    let mut tasks = Vec::new();
    for (p, &applied) in points.iter().zip(loads) {
        for replica in 0..replicas {
            if !shard.contains(p.index as u64 * replicas + replica) {
                continue;
            }
            planned += 1;
            if !done.contains(&(p.key.clone(), replica)) {
                tasks.push(Task {
                    point: p,
                    replica,
                    applied,
                });
            }
        }
    }
    (planned, tasks)
}

/// Runs one task on a worker's backends: the row to store.
fn run_task(
    plan: &Plan,
    task: &Task,
    ensembles: &Ensembles,
    backends: &mut Backends,
    options: &RunOptions,
) -> Result<SampleRow, SweepError> {
    let p = task.point;
    let ensemble = ensembles.of(p);
    let fail = |source: RunError| {
        if source.is_interrupted() {
            return SweepError::Interrupted(Interrupted);
        }
        SweepError::Sample {
            point: p.key.clone(),
            replica: task.replica,
            source,
        }
    };
    let record = backends
        .with(p.backend, ensemble, |backend| {
            let seed = ensemble.sample_seed(task.replica);
            run_sample(
                ensemble,
                observable(plan, task),
                task.replica,
                seed,
                backend,
                &|| options.progress.cancelled(),
                &mut (),
            )
        })
        .map_err(fail)?;
    Ok(SampleRow {
        point: p.clone(),
        replica: task.replica,
        observable: plan.spec.observable.name(),
        force: task.applied.thermal.map(|t| t.load.force),
        reference: task.applied.reference,
        record,
    })
}
