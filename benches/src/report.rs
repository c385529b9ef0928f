//! The backend report (`cargo xtask bench-report`): a short self-timed comparison, not
//! criterion. Each `(backend, L)` is measured in its own process (so its peak memory is
//! its own): the per-break cost along the sample's quasi-static breaking sequence, a
//! whole `F_c` run where feasible (the median of up to five), and — with the Cholesky
//! factor of the same network — the floor, one forward and one backward triangular
//! solve.

use crate::timing::median;
use crate::{ensemble, ensemble_of, equilibrium, limits, spanning_seed};
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};
use thermofrac_model::{
    Dynamics, EventCandidates, Fate, Geometry, LinearBackend, ThermalLoad, critical_force,
    most_loaded_spring, run_lifetime,
};
use thermofrac_solvers::{BackendKind, SparseCholesky};

/// Sizes of the default report.
pub const DEFAULT_SIZES: [usize; 7] = [16, 32, 64, 100, 128, 256, 512];
/// Sides of the default report's 3D cubic rows (L³ free nodes).
pub const DEFAULT_CUBIC_SIZES: [usize; 5] = [8, 12, 16, 24, 32];
/// At most this many breaks are timed per `(backend, L)`…
pub(crate) const MAX_BREAKS: usize = 200;
/// … and no more than this much time is spent on them (at least 3 breaks).
const BREAK_BUDGET: Duration = Duration::from_secs(3);
/// The floor is the median of this many triangular solves.
const FLOOR_REPEATS: usize = 20;

/// Thermal breaks timed per sample (see [`Row::thermal_break`]).
pub const THERMAL_BREAKS: usize = 20;
/// The temperatures at which [`Row::hazard_shares`] counts the springs whose hazard can
/// matter (F0 = 0.3).
pub const HAZARD_TEMPERATURES: [f64; 3] = [0.01, 0.003, 0.001];
/// A whole `F_c` run is timed up to this many times (the median is reported: this
/// machine's timings vary by tens of percent from run to run) …
pub(crate) const STRENGTH_REPEATS: usize = 5;
/// … while the runs so far took less than this (at least one run).
const STRENGTH_BUDGET: Duration = Duration::from_secs(10);

/// One `(backend, L)` measurement.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Row {
    /// Backend name.
    pub backend: String,
    /// The lattice: `square` or `cubic`.
    #[serde(default = "square")]
    pub geometry: String,
    /// Lattice side.
    pub side: usize,
    /// Unknowns of the linear system.
    pub unknowns: usize,
    /// Breaks timed.
    pub breaks: usize,
    /// Wall time per break: choosing the spring, updating connectivity and the backend,
    /// and re-solving.
    pub per_break_seconds: f64,
    /// The backend's share of it (remove + solve).
    pub backend_per_break_seconds: f64,
    /// One forward + backward triangular solve with the Cholesky factor of the same
    /// network (measured in the `cholesky` row only).
    pub floor_seconds: Option<f64>,
    /// A whole `F_c` run, where feasible (the median of up to five).
    pub strength_seconds: Option<f64>,
    /// The same run with a full solve and a scan of every spring after each break
    /// instead of the backend's own search (`cholesky` row only).
    pub full_field_strength_seconds: Option<f64>,
    /// Peak resident memory of the measuring process (Linux), bytes.
    pub peak_memory_bytes: Option<u64>,
    /// One hazard pass of the event-driven dynamics over every intact spring (its
    /// hazard or the bound of it on the event line, F0 = 0.3, k_BT = 0.01; measured in
    /// the `cholesky` row).
    pub hazard_pass_seconds: Option<f64>,
    /// One thermal break as the event-driven dynamics makes it (the `cholesky` row of
    /// the square lattice): breaking one spring (connectivity, the rank-1 update, the
    /// re-solve by correction, the forces), then the hazard pass of the next event
    /// (F0 = 0.3, k_BT = 0.01); medians over [`THERMAL_BREAKS`] breaks, each of the most
    /// loaded spring.
    #[serde(default)]
    pub thermal_break: Option<ThermalBreak>,
    /// At each of [`HAZARD_TEMPERATURES`] (F0 = 0.3, the unbroken sample; the
    /// `cholesky` row of the square lattice): the share of intact springs whose hazard
    /// can matter, those the event line holds (none negligible next to the largest,
    /// below `e^{−50}` of it). A bound that skips only springs whose hazard cannot
    /// matter can spare at most the rest.
    #[serde(default)]
    pub hazard_shares: Option<Vec<HazardShare>>,
    /// A whole thermal lifetime sample, event-driven, of the same network (F0 = 0.3,
    /// k_BT = 0.01; the median of up to five; the cubic lattice's `cholesky` and
    /// `multigrid` rows).
    #[serde(default)]
    pub lifetime_seconds: Option<f64>,
    /// That sample's breaks (thermal and overload).
    #[serde(default)]
    pub lifetime_breaks: Option<u64>,
}

/// The share of intact springs on the event line at one temperature (see
/// [`Row::hazard_shares`]).
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct HazardShare {
    /// `k_BT`.
    pub kt: f64,
    /// Springs on the event line over intact springs.
    pub share: f64,
}

/// One thermal break's parts (see [`Row::thermal_break`]).
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct ThermalBreak {
    /// Breaking the spring and re-solving (the median break).
    pub break_seconds: f64,
    /// The next event's hazard pass (the median pass).
    pub hazard_seconds: f64,
}

fn square() -> String {
    "square".into()
}

fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn backend_seconds(r: &thermofrac_model::BackendReport) -> f64 {
    (r.factor_time + r.update_time + r.solve_time).as_secs_f64()
}

/// Measures `kind` on the `geometry` lattice of side `side` (run in a process of its
/// own by the report).
pub fn measure(kind: BackendKind, geometry: Geometry, side: usize) -> Row {
    let ens = ensemble_of(geometry, side);
    let seed = spanning_seed(&ens);
    // Per break, along the quasi-static sequence chosen by this backend's own forces.
    let mut eq = equilibrium(&ens, seed, kind);
    let unknowns = ens.system().dofs();
    let before = backend_seconds(&eq.backend_report());
    let start = Instant::now();
    let mut breaks = 0;
    while breaks < MAX_BREAKS && (breaks < 3 || start.elapsed() < BREAK_BUDGET) {
        let Some((spring, _)) = most_loaded_spring(&eq) else {
            break;
        };
        eq.break_springs(&[spring]).expect("solvable");
        breaks += 1;
    }
    let elapsed = start.elapsed().as_secs_f64();
    let backend = backend_seconds(&eq.backend_report()) - before;
    // The triangular solves cost the same on any network of the pattern (the factor's
    // structure is fixed): timed on the unbroken sample.
    let floor_seconds = (kind == BackendKind::Cholesky)
        .then(|| floor(&ens, &ens.network(seed).expect("the spanning sample")));
    let hazard_pass_seconds = (kind == BackendKind::Cholesky).then(|| {
        let eq = equilibrium(&ens, seed, kind);
        hazard_pass(&eq, 0.3, 0.01)
    });
    let thermal_break =
        (kind == BackendKind::Cholesky && geometry == Geometry::Square).then(|| {
            let mut eq = equilibrium(&ens, seed, kind);
            thermal_break(&mut eq, 0.3, 0.01)
        });
    let hazard_shares =
        (kind == BackendKind::Cholesky && geometry == Geometry::Square).then(|| {
            let eq = equilibrium(&ens, seed, kind);
            hazard_shares(&eq, 0.3)
        });
    let strength_seconds = (side <= limits(kind, geometry).strength).then(|| {
        median_run_time(|| {
            let mut eq = equilibrium(&ens, seed, kind);
            let start = Instant::now();
            critical_force(&mut eq).expect("solvable");
            start.elapsed().as_secs_f64()
        })
    });
    let full_field_strength_seconds = (kind == BackendKind::Cholesky).then(|| {
        median_run_time(|| {
            let mut eq = equilibrium(&ens, seed, kind);
            let start = Instant::now();
            while let Some((spring, _)) = most_loaded_spring(&eq) {
                eq.break_springs(&[spring]).expect("solvable");
            }
            start.elapsed().as_secs_f64()
        })
    });
    let thermal = (matches!(kind, BackendKind::Cholesky | BackendKind::Multigrid)
        && geometry == Geometry::Cubic)
        .then(|| {
            let mut breaks = 0;
            let seconds = median_run_time(|| {
                let mut eq = equilibrium(&ens, seed, kind);
                let load = unbounded_load(0.3, 0.01);
                let start = Instant::now();
                let out = run_lifetime(&mut eq, load, Dynamics::Event, &mut ens.noise(seed))
                    .expect("solvable");
                breaks = out.thermal_breaks + out.overload_breaks;
                start.elapsed().as_secs_f64()
            });
            (seconds, breaks)
        });
    Row {
        backend: kind.name().into(),
        geometry: geometry.to_string(),
        side,
        unknowns,
        breaks,
        per_break_seconds: elapsed / breaks.max(1) as f64,
        backend_per_break_seconds: backend / breaks.max(1) as f64,
        floor_seconds,
        strength_seconds,
        full_field_strength_seconds,
        peak_memory_bytes: peak_memory(),
        hazard_pass_seconds,
        thermal_break,
        hazard_shares,
        lifetime_seconds: thermal.map(|(t, _)| t),
        lifetime_breaks: thermal.map(|(_, b)| b),
    }
}

/// The median of up to [`STRENGTH_REPEATS`] timed runs, while they take under
/// [`STRENGTH_BUDGET`] in all (at least one).
fn median_run_time(mut run: impl FnMut() -> f64) -> f64 {
    let mut times = Vec::new();
    while times.len() < STRENGTH_REPEATS
        && times.iter().sum::<f64>() < STRENGTH_BUDGET.as_secs_f64()
    {
        times.push(run());
    }
    median(&times)
}

/// A thermal load `F0 = force` at `k_BT = kt`, with no cap on the steps and the
/// default breaking criterion.
fn unbounded_load(force: f64, kt: f64) -> ThermalLoad {
    ThermalLoad {
        force,
        kt,
        max_steps: None,
        criterion: Default::default(),
    }
}

/// Median time of the event-driven dynamics' hazard pass over the sample
/// ([`EventCandidates::lay_out`]: every intact spring's hazard or its bound, on the
/// event line).
fn hazard_pass(eq: &thermofrac_model::Equilibrium, force: f64, kt: f64) -> f64 {
    let load = unbounded_load(force, kt);
    let mut events = EventCandidates::new();
    let times: Vec<f64> = (0..FLOOR_REPEATS)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(events.lay_out(eq, &load));
            start.elapsed().as_secs_f64()
        })
        .collect();
    median(&times)
}

/// The share of `eq`'s intact springs on the event line at each of
/// [`HAZARD_TEMPERATURES`] under `force` (see [`Row::hazard_shares`]).
fn hazard_shares(eq: &thermofrac_model::Equilibrium, force: f64) -> Vec<HazardShare> {
    let mut events = EventCandidates::new();
    let intact = eq.network().intact_count().max(1) as f64;
    HAZARD_TEMPERATURES
        .iter()
        .map(|&kt| {
            events.lay_out(eq, &unbounded_load(force, kt));
            HazardShare {
                kt,
                share: events.candidate_count() as f64 / intact,
            }
        })
        .collect()
}

/// Times [`THERMAL_BREAKS`] thermal breaks of `eq` (see [`Row::thermal_break`]): each
/// breaks the spring with the largest `|f_s| / f_c,s` (found untimed from the forces),
/// as the dynamics' own re-solve leaves the backend (no quasi-static search).
fn thermal_break(eq: &mut thermofrac_model::Equilibrium, force: f64, kt: f64) -> ThermalBreak {
    let load = unbounded_load(force, kt);
    let mut events = EventCandidates::new();
    let (mut breaks, mut passes) = (Vec::new(), Vec::new());
    for _ in 0..THERMAL_BREAKS {
        let net = eq.network();
        let most_loaded = eq
            .unit_forces()
            .iter()
            .enumerate()
            .filter(|&(s, _)| net.is_intact(s))
            .map(|(s, &f)| (s, f.abs() / net.thresholds().get(s)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let Some((spring, _)) = most_loaded else {
            break;
        };
        let start = Instant::now();
        eq.break_springs(&[spring]).expect("solvable");
        breaks.push(start.elapsed().as_secs_f64());
        if !eq.network().is_spanning() {
            break;
        }
        let start = Instant::now();
        std::hint::black_box(events.lay_out(eq, &load));
        passes.push(start.elapsed().as_secs_f64());
    }
    ThermalBreak {
        break_seconds: median(&breaks),
        hazard_seconds: median(&passes),
    }
}

/// Median time of one forward + backward solve with the Cholesky factor of `network`
/// (the median of [`FLOOR_REPEATS`] timed solves, after an untimed one: page faults and
/// cold caches are not the floor).
fn floor(ens: &thermofrac_model::Ensemble, network: &thermofrac_model::Network) -> f64 {
    let mut factor = SparseCholesky::new(Arc::clone(ens.system())).expect("factor");
    factor.load(network).expect("factorisable");
    let mut rhs = ens.system().unit_load(network.lattice());
    factor.solve_in_place(&mut rhs).expect("solvable");
    let times: Vec<f64> = (0..FLOOR_REPEATS)
        .map(|_| {
            let start = Instant::now();
            factor.solve_in_place(&mut rhs).expect("solvable");
            start.elapsed().as_secs_f64()
        })
        .collect();
    median(&times)
}

/// Event-driven against stepped dynamics on the same L = 50 samples at `k_BT = 0.005`,
/// with `F0` set so that `⟨τ⟩` is about 10⁵ steps.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct DynamicsComparison {
    /// The load used.
    pub force: f64,
    /// Samples timed with each dynamics.
    pub samples: usize,
    /// Mean lifetime of the timed samples (event-driven).
    pub mean_lifetime: f64,
    /// Wall time per sample, event-driven.
    pub event_seconds: f64,
    /// Wall time per sample, stepped.
    pub stepped_seconds: f64,
}

#[cfg(test)]
impl DynamicsComparison {
    /// A comparison for tests of the report's tables: 1000× faster event-driven.
    pub(crate) fn example() -> Self {
        Self {
            force: 0.3,
            samples: 1,
            mean_lifetime: 1e5,
            event_seconds: 0.01,
            stepped_seconds: 10.0,
        }
    }
}

/// Runs the dynamics comparison (`samples` samples each).
pub fn compare_dynamics(samples: usize) -> DynamicsComparison {
    let ens = ensemble(50);
    let kt = 0.005;
    let run = |force: f64, index: u64, dynamics: Dynamics| {
        let seed = ens.sample_seed(index);
        let mut eq = equilibrium(&ens, seed, BackendKind::Cholesky);
        let load = unbounded_load(force, kt);
        let start = Instant::now();
        let out = run_lifetime(&mut eq, load, dynamics, &mut ens.noise(seed)).expect("solvable");
        let tau = match out.fate {
            Fate::Ruptured { lifetime, .. } => lifetime,
            _ => f64::INFINITY,
        };
        (tau, start.elapsed().as_secs_f64())
    };
    // Bisect F0 on the event-driven mean of 16 samples until ln⟨τ⟩ ≈ ln 10⁵.
    let mean_tau = |force: f64| {
        (0..16)
            .map(|i| run(force, i, Dynamics::Event).0)
            .sum::<f64>()
            / 16.0
    };
    let (mut lo, mut hi) = (0.05, 0.6);
    for _ in 0..25 {
        let mid = 0.5 * (lo + hi);
        if mean_tau(mid) > 1e5 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let force = 0.5 * (lo + hi);
    let (mut tau, mut event, mut stepped) = (0.0, 0.0, 0.0);
    for i in 0..samples as u64 {
        let (t, e) = run(force, i, Dynamics::Event);
        tau += t;
        event += e;
        stepped += run(force, i, Dynamics::Stepped).1;
    }
    let n = samples as f64;
    DynamicsComparison {
        force,
        samples,
        mean_lifetime: tau / n,
        event_seconds: event / n,
        stepped_seconds: stepped / n,
    }
}

/// The fibre bundle's own path at one size: medians of timed runs (the equilibrium's
/// set-up included, as a command runs it).
#[derive(Debug, Clone, Serialize)]
pub struct BundleRow {
    /// Fibres `N`.
    pub fibres: usize,
    /// A thermal lifetime of homogeneous fibres ([`crate::BUNDLE_LOAD`], event-driven).
    pub lifetime_seconds: f64,
    /// `F_c` with `uniform:0.5` thresholds.
    pub strength_seconds: f64,
    /// That `F_c` (Daniels' limit: 0.5625).
    pub critical_force: f64,
}

/// Sizes of the bundle rows.
pub const BUNDLE_SIZES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];

/// Times the bundle's own path at `fibres` fibres.
pub fn measure_bundle(fibres: usize) -> BundleRow {
    use thermofrac_model::{Dynamics, ThresholdLaw, critical_force, run_lifetime};
    let homogeneous = crate::bundle(fibres, ThresholdLaw::Homogeneous);
    let lifetime_seconds = median_run_time(|| {
        let start = Instant::now();
        let mut eq = crate::equilibrium(&homogeneous, 0, BackendKind::Cholesky);
        run_lifetime(
            &mut eq,
            crate::BUNDLE_LOAD,
            Dynamics::Event,
            &mut homogeneous.noise(0),
        )
        .expect("solvable");
        start.elapsed().as_secs_f64()
    });
    let disordered = crate::bundle(fibres, ThresholdLaw::Uniform(0.5));
    let mut critical = 0.0;
    let strength_seconds = median_run_time(|| {
        let start = Instant::now();
        let mut eq = crate::equilibrium(
            &disordered,
            disordered.sample_seed(0),
            BackendKind::Cholesky,
        );
        critical = critical_force(&mut eq).expect("solvable").critical_force;
        start.elapsed().as_secs_f64()
    });
    BundleRow {
        fibres,
        lifetime_seconds,
        strength_seconds,
        critical_force: critical,
    }
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Every measurement.
    pub rows: Vec<Row>,
    /// The fibre bundle by N.
    pub bundle: Vec<BundleRow>,
    /// The recommended backend per side of the square lattice: the fastest whole `F_c`
    /// run, else the cheapest break.
    pub recommended: Vec<(usize, String)>,
    /// The same for the cubic lattice.
    pub recommended_cubic: Vec<(usize, String)>,
    /// Event-driven vs stepped dynamics.
    pub dynamics: DynamicsComparison,
    /// Quasi-static runs under threshold disorder: the profile and the peer (when
    /// measured).
    pub disorder: Option<crate::disorder::Disorder>,
}

/// Reference times per `F_c` run of a careful SciPy + CHOLMOD implementation that
/// refactors per break, on this machine (given to the project, not measured
/// here): L = 100 and L = 256 at Φ = 0.1.
pub const SCIPY_REFERENCE: [(usize, f64); 2] = [(100, 1.0), (256, 29.0)];

/// Per side of `geometry`'s rows: the backend of the fastest whole `F_c` run, else of
/// the cheapest break.
fn recommend(rows: &[Row], geometry: &str) -> Vec<(usize, String)> {
    let mut sides: Vec<usize> = rows
        .iter()
        .filter(|r| r.geometry == geometry)
        .map(|r| r.side)
        .collect();
    sides.dedup();
    sides
        .iter()
        .map(|&side| {
            let at: Vec<&Row> = rows
                .iter()
                .filter(|r| r.geometry == geometry && r.side == side)
                .collect();
            let by_strength = at
                .iter()
                .filter(|r| r.strength_seconds.is_some())
                .min_by(|a, b| {
                    a.strength_seconds
                        .partial_cmp(&b.strength_seconds)
                        .expect("finite")
                });
            let best = by_strength.or_else(|| {
                at.iter()
                    .min_by(|a, b| a.per_break_seconds.total_cmp(&b.per_break_seconds))
            });
            (side, best.map_or_else(String::new, |r| r.backend.clone()))
        })
        .collect()
}

impl Report {
    /// Assembles the report from the rows.
    pub fn new(rows: Vec<Row>, bundle: Vec<BundleRow>, dynamics: DynamicsComparison) -> Self {
        let recommended = recommend(&rows, "square");
        let recommended_cubic = recommend(&rows, "cubic");
        Self {
            rows,
            bundle,
            recommended,
            recommended_cubic,
            dynamics,
            disorder: None,
        }
    }

    /// The report with the disorder sections.
    pub fn with_disorder(self, disorder: crate::disorder::Disorder) -> Self {
        Self {
            disorder: Some(disorder),
            ..self
        }
    }

    pub(crate) fn at(&self, geometry: &str, backend: &str, side: usize) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.geometry == geometry && r.backend == backend && r.side == side)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_ratios_and_recommendation_on_a_small_lattice() {
        let rows: Vec<Row> = BackendKind::CONCRETE
            .iter()
            .map(|&k| measure(k, Geometry::Square, 12))
            .collect();
        for r in &rows {
            assert!(r.breaks >= 3 && r.per_break_seconds > 0.0, "{r:?}");
            assert!(r.backend_per_break_seconds <= r.per_break_seconds, "{r:?}");
            assert!(r.strength_seconds.is_some(), "{r:?}");
            assert_eq!(r.floor_seconds.is_some(), r.backend == "cholesky");
            assert_eq!(
                r.full_field_strength_seconds.is_some(),
                r.backend == "cholesky"
            );
            assert!(
                r.lifetime_seconds.is_none(),
                "a square row times no thermal sample"
            );
            assert_eq!(r.hazard_shares.is_some(), r.backend == "cholesky");
            if let Some(shares) = &r.hazard_shares {
                let kts: Vec<f64> = shares.iter().map(|h| h.kt).collect();
                assert_eq!(kts, HAZARD_TEMPERATURES);
                // Fewer springs can matter the colder it is, and some always do.
                assert!(
                    shares.windows(2).all(|w| w[1].share <= w[0].share),
                    "{shares:?}"
                );
                assert!(shares.iter().all(|h| h.share > 0.0 && h.share <= 1.0));
            }
        }
        let dynamics = DynamicsComparison::example();
        // The bundle's row: its F_c near Daniels' 0.5625 at N = 1000 (finite-size shift
        // and spread of a few percent).
        let bundle = measure_bundle(1_000);
        assert!((bundle.critical_force - 0.5625).abs() < 0.05, "{bundle:?}");
        let report = Report::new(rows.clone(), vec![bundle], dynamics);
        let fastest = rows
            .iter()
            .min_by(|a, b| a.strength_seconds.partial_cmp(&b.strength_seconds).unwrap())
            .unwrap();
        assert_eq!(report.recommended, vec![(12, fastest.backend.clone())]);
        let md = report.markdown();
        for r in &rows {
            assert!(md.contains(&format!("| {} | 12 |", r.backend)), "{md}");
        }
        assert!(md.contains("1000× faster"), "{md}");
        assert!(md.contains("| 1000 | "), "{md}");
        assert!(!md.contains("3D cubic"), "{md}");
        assert!(md.contains("whose hazard can matter") && md.contains("## Targets"));
        // A cubic row gets its own table and recommendation.
        let mut with_cubic = rows.clone();
        let cubic = measure(BackendKind::Cholesky, Geometry::Cubic, 5);
        assert!(cubic.lifetime_seconds.is_some_and(|t| t > 0.0), "{cubic:?}");
        assert!(cubic.lifetime_breaks.is_some_and(|b| b > 0), "{cubic:?}");
        with_cubic.push(cubic);
        let report = Report::new(with_cubic, Vec::new(), report.dynamics.clone());
        assert_eq!(report.recommended_cubic, vec![(5, "cholesky".to_string())]);
        assert_eq!(report.recommended.len(), 1);
        let md = report.markdown();
        assert!(
            md.contains("## The 3D cubic lattice")
                && md.contains("| cholesky | 5 | 126 |")
                && md.contains(" breaks) |"),
            "{md}"
        );
    }
}
