//! Sweep plans: the TOML file, its checks, and its expansion into points.
//!
//! A plan names one observable, a grid of parameters, the load (lifetime plans), the
//! replicas per point and a master seed. Every problem is reported as
//! `FILE: KEY: PROBLEM`.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use thermofrac_analysis::numbers::count;
use thermofrac_model::parameters::{self, POROSITY, POSITIVE, Rule, TEMPERATURE};
use thermofrac_model::rng::sample_seed;
use thermofrac_model::{
    BreakingCriterion, Dynamics, Geometry, LateralBoundary, ParameterError, PoreSites,
    PorosityEnsemble, ScenarioSpec, StiffnessLaw, ThresholdLaw,
};
use thermofrac_solvers::BackendKind;

/// A plan that cannot be used, with the file and key at fault.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanError {
    /// The plan file (or the database that stores the plan).
    pub file: PathBuf,
    /// The key at fault (`grid.porosity[2]`), empty for a syntax error.
    pub key: String,
    /// What is wrong.
    pub problem: String,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.problem)
        } else {
            write!(f, "{}: {}: {}", self.file.display(), self.key, self.problem)
        }
    }
}

impl std::error::Error for PlanError {}

/// What each sample of a plan measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObservableName {
    /// Young modulus `E`.
    Modulus,
    /// Critical force `F_c` (and `E`).
    Strength,
    /// Thermal lifetime `τ` at a load and temperature.
    Lifetime,
}

thermofrac_model::named_enum!(ObservableName {
    Modulus => "modulus",
    Strength => "strength",
    Lifetime => "lifetime",
});

/// The parameter grid (`[grid]`); every list is one axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Geometries (default `square`; a bundle's size is its fibres).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<Vec<Geometry>>,
    /// Lattice sides L (L × L nodes), or a bundle's fibres.
    pub size: Vec<usize>,
    /// Porosities Φ in [0, 1).
    pub porosity: Vec<f64>,
    /// Temperatures `k_BT` (lifetime plans only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt: Option<Vec<f64>>,
    /// Lateral boundaries.
    #[serde(default = "default_lateral")]
    pub lateral: Vec<LateralBoundary>,
    /// Linear-solver backends.
    #[serde(default = "default_backend")]
    pub backend: Vec<BackendKind>,
    /// Dynamics (lifetime plans only; default event).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamics: Option<Vec<Dynamics>>,
    /// Porosity-pattern ensembles: `redrawn` per replica, or one `fixed` pattern.
    #[serde(default = "default_ensemble")]
    pub ensemble: Vec<PorosityEnsemble>,
    /// Which springs porosity may remove (a reading of the paper; default `all`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pore_sites: Option<Vec<PoreSites>>,
    /// Threshold laws (quenched disorder; default `homogeneous`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<Vec<ThresholdLaw>>,
    /// Stiffness laws (quenched disorder; default `homogeneous`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<Vec<StiffnessLaw>>,
    /// When the noise breaks a spring (lifetime plans only; a reading of the paper;
    /// default `two-sided`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub criterion: Option<Vec<BreakingCriterion>>,
}

fn default_lateral() -> Vec<LateralBoundary> {
    vec![LateralBoundary::Periodic]
}
fn default_backend() -> Vec<BackendKind> {
    vec![BackendKind::Auto]
}
fn default_ensemble() -> Vec<PorosityEnsemble> {
    vec![PorosityEnsemble::Redrawn]
}
/// Strength runs of a calibration when the plan does not say.
const DEFAULT_CALIBRATION: u64 = 20;

/// The most samples a plan may hold (its task list and the set of stored samples are
/// kept in memory while it runs, about 100 bytes a sample): split larger campaigns.
pub const MAX_PLAN_SAMPLES: u64 = 10_000_000;

/// The load of a lifetime plan (`[load]`): exactly one of `force`, `relative`, `target`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Absolute per-column forces `F0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<Vec<f64>>,
    /// Fractions of the measured `⟨F_c⟩`: `F0 = r ⟨F_c⟩`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative: Option<Vec<f64>>,
    /// Targets `x = (F_c − F0)²/(2 E k_BT)`: `F0 = ⟨F_c⟩ − √(2⟨E⟩k_BT x)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Vec<f64>>,
    /// Strength runs per ensemble that measure `⟨F_c⟩` and `⟨E⟩` for relative and
    /// target loads (a fixed pattern needs one; default 20). A force load has none.
    /// The canonical form writes the value in effect, as it always has.
    #[serde(default, serialize_with = "serialize_calibration")]
    pub calibration_samples: Option<u64>,
}

fn serialize_calibration<S: serde::Serializer>(n: &Option<u64>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u64(n.unwrap_or(DEFAULT_CALIBRATION))
}

impl LoadSpec {
    /// Strength runs per calibration.
    pub fn calibration_runs(&self) -> u64 {
        self.calibration_samples.unwrap_or(DEFAULT_CALIBRATION)
    }

    /// The load lists given, with their kinds (a checked plan has exactly one).
    fn given(&self) -> Vec<(LoadKind, &[f64])> {
        [
            (LoadKind::Force, &self.force),
            (LoadKind::Relative, &self.relative),
            (LoadKind::Target, &self.target),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.as_deref().map(|v| (k, v)))
        .collect()
    }
}

/// A plan file as written (after defaults), which is also its stored canonical form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// A name for the study (default: the file's stem).
    #[serde(default)]
    pub name: String,
    /// What each sample measures.
    pub observable: ObservableName,
    /// Replicas per point.
    pub samples: u64,
    /// Master seed.
    pub seed: u64,
    /// Step cap of a lifetime sample (default: 1e6 stepped, none event).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
    /// Also measure each lifetime sample's own `F_c` and `E`.
    #[serde(default)]
    pub measure_strength: bool,
    /// Strength plans: also each sample's plastic-limit bound `F_plastic ≥ F_c`.
    #[serde(default)]
    pub plastic_bound: bool,
    /// The grid.
    pub grid: Grid,
    /// The load (lifetime plans).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<LoadSpec>,
}

/// How a lifetime point's `F0` is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LoadKind {
    /// `F0` itself.
    Force,
    /// `F0 / ⟨F_c⟩`.
    Relative,
    /// `(F_c − F0)²/(2 E k_BT)`.
    Target,
}

thermofrac_model::named_enum!(LoadKind {
    Force => "force",
    Relative => "relative",
    Target => "target",
});

/// The thermal part of a lifetime point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalPoint {
    /// Dynamics.
    pub dynamics: Dynamics,
    /// When the noise breaks a spring.
    pub criterion: BreakingCriterion,
    /// Temperature.
    pub kt: f64,
    /// How the load is given …
    pub load_kind: LoadKind,
    /// … and its value.
    pub load_value: f64,
}

/// The plan settings a point key holds besides the point's own parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeySettings {
    /// The plan's master seed.
    pub seed: u64,
    /// Whether strength samples also compute the plastic bound.
    pub plastic_bound: bool,
    /// A lifetime point's step cap.
    pub max_steps: Option<u64>,
    /// Whether lifetime samples also measure their own `F_c` and `E`.
    pub measure_strength: bool,
    /// Strength runs calibrating a relative or target load.
    pub calibration_samples: u64,
}

impl KeySettings {
    /// The settings a stored point key names, or `None` when it names them in no form
    /// a plan writes (a damaged key).
    pub fn of_key(key: &str) -> Option<Self> {
        let mut parts = key.split(';').map(|part| part.split_once('='));
        let seed = match parts.next()? {
            Some(("seed", seed)) => seed.parse().ok()?,
            _ => return None,
        };
        let mut settings = Self {
            seed,
            plastic_bound: false,
            max_steps: None,
            measure_strength: false,
            calibration_samples: 0,
        };
        for part in parts {
            match part? {
                ("plastic_bound", v) => settings.plastic_bound = v == "true",
                ("max_steps", "none") => settings.max_steps = None,
                ("max_steps", v) => settings.max_steps = Some(v.parse().ok()?),
                ("measure_strength", v) => settings.measure_strength = v.parse().ok()?,
                ("calibration_samples", v) => settings.calibration_samples = v.parse().ok()?,
                _ => {}
            }
        }
        Some(settings)
    }
}

/// One point of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Position in the plan's enumeration order.
    pub index: usize,
    /// Its identity in the store: every parameter and plan setting that its samples
    /// depend on, in a fixed text form.
    pub key: String,
    /// Its lattice, porosity, porosity ensemble and disorder laws (the size `L` as
    /// [`ScenarioSpec::sized`] gives it), to be checked by
    /// [`thermofrac_model::Scenario::new`].
    pub scenario: ScenarioSpec,
    /// Backend.
    pub backend: BackendKind,
    /// Lifetime points only.
    pub thermal: Option<ThermalPoint>,
}

/// Every combination of two axes, the first varying slowest.
fn pairs<'a, A, B>(a: &'a [A], b: &'a [B]) -> impl Iterator<Item = (&'a A, &'a B)> {
    a.iter().flat_map(move |x| b.iter().map(move |y| (x, y)))
}

/// FNV-1a of a string: a stable 64-bit label (the standard library's hasher is not
/// guaranteed stable across releases).
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

impl Point {
    /// The ensemble's identity: size, lateral boundary, porosity and pattern ensemble.
    /// A reading other than the default is named; the default adds nothing, so the
    /// keys and seeds of plans written before the readings existed are unchanged.
    pub fn ensemble_key(&self) -> String {
        let sc = &self.scenario;
        let mut key = format!(
            "size={};lateral={};porosity={};ensemble={}",
            sc.size(),
            sc.lateral.name(),
            sc.porosity,
            sc.ensemble.name()
        );
        if sc.geometry != Geometry::default() {
            key.push_str(&format!(";geometry={}", sc.geometry));
        }
        if sc.pore_sites != PoreSites::default() {
            key.push_str(&format!(";pore_sites={}", sc.pore_sites));
        }
        if !sc.thresholds.is_homogeneous() {
            key.push_str(&format!(";thresholds={}", sc.thresholds));
        }
        if !sc.stiffness.is_homogeneous() {
            key.push_str(&format!(";stiffness={}", sc.stiffness));
        }
        key
    }

    /// The calibration's identity: the ensemble and the backend that measures it.
    pub fn calibration_key(&self) -> String {
        format!("{};backend={}", self.ensemble_key(), self.backend.name())
    }

    /// The point's store identity under a plan's `settings` (what [`Plan::points`] sets
    /// as [`Point::key`]): the seed, its parameters and, for lifetime points, the plan
    /// settings its samples depend on.
    pub fn key_with(&self, settings: &KeySettings) -> String {
        let mut key = format!("seed={};{}", settings.seed, self.calibration_key());
        if settings.plastic_bound {
            key.push_str(";plastic_bound=true");
        }
        if let Some(t) = &self.thermal {
            key.push_str(&format!(
                ";dynamics={};kt={};{}={};max_steps={};measure_strength={}",
                t.dynamics.name(),
                t.kt,
                t.load_kind.name(),
                t.load_value,
                settings
                    .max_steps
                    .map_or_else(|| "none".into(), |m| m.to_string()),
                settings.measure_strength
            ));
            if t.criterion != BreakingCriterion::default() {
                key.push_str(&format!(";criterion={}", t.criterion));
            }
            if t.load_kind != LoadKind::Force {
                key.push_str(&format!(
                    ";calibration_samples={}",
                    settings.calibration_samples
                ));
            }
        }
        key
    }

    /// The ensemble's master seed, from the plan's seed and the ensemble's identity
    /// (not its position in the grid): replica `r` of every point of one ensemble shares
    /// its porosity pattern and noise stream (common random numbers across loads,
    /// temperatures, dynamics and backends), and adding grid values leaves the seeds of
    /// existing points unchanged.
    pub fn ensemble_seed(&self, plan_seed: u64) -> u64 {
        sample_seed(plan_seed, fnv1a(&self.ensemble_key()))
    }
}

/// A checked plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Where it was read from.
    pub file: PathBuf,
    /// The plan as written, with defaults filled in.
    pub spec: PlanSpec,
    /// The source text.
    pub source: String,
}

impl Plan {
    /// Reads and checks a plan file.
    pub fn read(path: &Path) -> Result<Self, PlanError> {
        let source = std::fs::read_to_string(path).map_err(|e| PlanError {
            file: path.to_path_buf(),
            key: String::new(),
            problem: format!("cannot read the plan: {e}"),
        })?;
        Self::parse(path, &source)
    }

    /// Parses and checks a plan's text; `path` names it in messages and gives the
    /// default name.
    pub fn parse(path: &Path, source: &str) -> Result<Self, PlanError> {
        Self::parse_checked(path, source, false)
    }

    /// Parses a plan that a store holds: as [`Plan::parse`], except that what earlier
    /// versions accepted and ignored (`calibration_samples` with a force load) is still
    /// read, so that no store becomes unreadable.
    pub fn parse_stored(path: &Path, source: &str) -> Result<Self, PlanError> {
        Self::parse_checked(path, source, true)
    }

    fn parse_checked(path: &Path, source: &str, stored: bool) -> Result<Self, PlanError> {
        let mut spec: PlanSpec = toml::from_str(source).map_err(|e| PlanError {
            file: path.to_path_buf(),
            key: String::new(),
            problem: e.to_string().trim_end().to_string(),
        })?;
        if spec.name.is_empty() {
            spec.name = path
                .file_stem()
                .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
        }
        let plan = Self {
            file: path.to_path_buf(),
            spec,
            source: source.to_string(),
        };
        plan.check(stored)?;
        Ok(plan)
    }

    fn error(&self, key: impl Into<String>, problem: impl Into<String>) -> PlanError {
        PlanError {
            file: self.file.clone(),
            key: key.into(),
            problem: problem.into(),
        }
    }

    /// The canonical form compared when a plan meets an existing store: the plan with
    /// defaults filled in, as JSON (comments and layout do not count).
    pub fn canonical(&self) -> String {
        serde_json::to_string(&self.spec).expect("plans serialise")
    }

    /// A list must be non-empty and without repeats (a repeated value would make two
    /// points of one identity, counted twice by `status` and stored once).
    fn check_list<T: PartialEq>(&self, key: &str, values: &[T]) -> Result<(), PlanError> {
        if values.is_empty() {
            return Err(self.error(key, "empty list: give at least one value"));
        }
        for (i, v) in values.iter().enumerate() {
            if let Some(j) = values[..i].iter().position(|w| w == v) {
                return Err(self.error(
                    format!("{key}[{i}]"),
                    format!("repeats {key}[{j}]: every value of a list must be distinct"),
                ));
            }
        }
        Ok(())
    }

    fn check_numbers(&self, key: &str, values: &[f64], rule: Rule) -> Result<(), PlanError> {
        self.check_list(key, values)?;
        for (i, &v) in values.iter().enumerate() {
            rule.check(v)
                .map_err(|problem| self.error(format!("{key}[{i}]"), problem))?;
        }
        Ok(())
    }

    fn check(&self, stored: bool) -> Result<(), PlanError> {
        self.check_grid(stored)?;
        let (points, samples) = (self.point_count(), self.spec.samples);
        // A stored plan is read whatever its size, so that its samples stay readable.
        if !stored && points.saturating_mul(samples) > MAX_PLAN_SAMPLES {
            return Err(self.error(
                "samples",
                format!(
                    "{} × {} is more than the {MAX_PLAN_SAMPLES} samples a plan may hold: \
                     split the campaign into several plans",
                    count(points, "point"),
                    count(samples, "replica")
                ),
            ));
        }
        Ok(())
    }

    /// Points in the grid, counted without expanding it (saturating).
    fn point_count(&self) -> u64 {
        let g = &self.spec.grid;
        let len = |n: Option<usize>| n.map_or(1, |n| n as u64);
        let mut axes = vec![
            len(g.geometry.as_ref().map(Vec::len)),
            g.size.len() as u64,
            g.lateral.len() as u64,
            g.porosity.len() as u64,
            g.ensemble.len() as u64,
            len(g.pore_sites.as_ref().map(Vec::len)),
            len(g.thresholds.as_ref().map(Vec::len)),
            len(g.stiffness.as_ref().map(Vec::len)),
            g.backend.len() as u64,
        ];
        if let Some((_, values)) = self.load() {
            axes.extend([
                len(g.dynamics.as_ref().map(Vec::len)),
                len(g.criterion.as_ref().map(Vec::len)),
                len(g.kt.as_ref().map(Vec::len)),
                values.len() as u64,
            ]);
        }
        axes.into_iter().fold(1, u64::saturating_mul)
    }

    fn check_grid(&self, stored: bool) -> Result<(), PlanError> {
        let s = &self.spec;
        if s.samples == 0 {
            return Err(self.error("samples", "0 is not allowed: at least 1 replica per point"));
        }
        self.check_sizes()?;
        self.check_axes()?;
        let lifetime = s.observable == ObservableName::Lifetime;
        if s.plastic_bound && s.observable != ObservableName::Strength {
            return Err(self.error(
                "plastic_bound",
                "only a strength plan has it (observable = \"strength\")",
            ));
        }
        if lifetime {
            self.check_thermal(stored)
        } else {
            self.check_no_thermal()
        }
    }

    /// Every size of every geometry and lateral boundary (and, in a lifetime plan, of
    /// every threshold law) is one a lattice can be built at.
    fn check_sizes(&self) -> Result<(), PlanError> {
        let s = &self.spec;
        let g = &s.grid;
        self.check_list("grid.size", &g.size)?;
        self.check_list("grid.lateral", &g.lateral)?;
        if let Some(geometries) = &g.geometry {
            self.check_list("grid.geometry", geometries)?;
        }
        for &geometry in g.geometry.as_deref().unwrap_or(&[Geometry::Square]) {
            for &lateral in &g.lateral {
                for (i, &size) in g.size.iter().enumerate() {
                    let spec = ScenarioSpec {
                        lateral,
                        ..ScenarioSpec::sized(geometry, size)
                    };
                    let what = match geometry {
                        Geometry::Square => format!("a {lateral} square lattice"),
                        Geometry::Bundle => "a bundle".into(),
                        Geometry::Cubic => format!("a {lateral} cubic lattice"),
                    };
                    let at = |e: ParameterError| {
                        self.error(format!("grid.size[{i}]"), format!("{} ({what})", e.problem))
                    };
                    spec.check_dimensions().map_err(at)?;
                    if s.observable == ObservableName::Lifetime {
                        for &thresholds in g.thresholds.as_deref().unwrap_or(&[]) {
                            ScenarioSpec { thresholds, ..spec }
                                .check_thermal()
                                .map_err(at)?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The porosity, backend, ensemble and disorder axes.
    fn check_axes(&self) -> Result<(), PlanError> {
        let g = &self.spec.grid;
        self.check_numbers("grid.porosity", &g.porosity, POROSITY)?;
        self.check_list("grid.backend", &g.backend)?;
        self.check_list("grid.ensemble", &g.ensemble)?;
        if let Some(sites) = &g.pore_sites {
            self.check_list("grid.pore_sites", sites)?;
        }
        if let Some(laws) = &g.thresholds {
            self.check_list("grid.thresholds", laws)?;
        }
        if let Some(laws) = &g.stiffness {
            self.check_list("grid.stiffness", laws)?;
        }
        Ok(())
    }

    /// A plan that is not a lifetime plan has none of its settings.
    fn check_no_thermal(&self) -> Result<(), PlanError> {
        let (s, g) = (&self.spec, &self.spec.grid);
        let given = [
            ("grid.kt", g.kt.is_some()),
            ("grid.dynamics", g.dynamics.is_some()),
            ("grid.criterion", g.criterion.is_some()),
            ("load", s.load.is_some()),
            ("max_steps", s.max_steps.is_some()),
            ("measure_strength", s.measure_strength),
        ];
        match given.into_iter().find(|&(_, given)| given) {
            Some((key, _)) => Err(self.error(
                key,
                "only a lifetime plan has it (observable = \"lifetime\")",
            )),
            None => Ok(()),
        }
    }

    /// A lifetime plan's temperatures, dynamics, step cap and load (a `stored` plan may
    /// keep a force load's calibration count, as older versions wrote it).
    fn check_thermal(&self, stored: bool) -> Result<(), PlanError> {
        let (s, g) = (&self.spec, &self.spec.grid);
        let Some(kt) = &g.kt else {
            return Err(self.error("grid.kt", "missing: a lifetime plan needs temperatures"));
        };
        self.check_numbers("grid.kt", kt, TEMPERATURE)?;
        if let Some(d) = &g.dynamics {
            self.check_list("grid.dynamics", d)?;
        }
        if let Some(c) = &g.criterion {
            self.check_list("grid.criterion", c)?;
        }
        if s.max_steps == Some(0) {
            return Err(self.error("max_steps", "0 is not allowed: at least 1 step"));
        }
        let Some(load) = &s.load else {
            return Err(self.error(
                "load",
                "missing: a lifetime plan needs a [load] table with force, relative or target",
            ));
        };
        let given = load.given();
        let [(kind, values)] = given.as_slice() else {
            return Err(self.error(
                "load",
                format!(
                    "give exactly one of force, relative, target (found {})",
                    given.len()
                ),
            ));
        };
        let key = format!("load.{}", kind.name());
        self.check_numbers(&key, values, POSITIVE)?;
        if *kind == LoadKind::Force && load.calibration_samples.is_some() && !stored {
            return Err(self.error(
                "load.calibration_samples",
                "only a relative or target load has it (a force load needs no calibration)",
            ));
        }
        if *kind != LoadKind::Force && load.calibration_runs() == 0 {
            return Err(self.error(
                "load.calibration_samples",
                "0 is not allowed: ⟨F_c⟩ needs at least 1 strength run",
            ));
        }
        if *kind == LoadKind::Target && kt.contains(&0.0) {
            return Err(self.error(
                "grid.kt",
                "0 is not allowed with a target load (x = (F_c − F0)²/(2E k_BT) needs k_BT > 0)",
            ));
        }
        Ok(())
    }

    /// The load kind and values of a lifetime plan.
    pub fn load(&self) -> Option<(LoadKind, &[f64])> {
        self.spec.load.as_ref()?.given().into_iter().next()
    }

    /// The step cap of a lifetime point.
    pub fn max_steps(&self, dynamics: Dynamics) -> Option<u64> {
        parameters::max_steps(dynamics, self.spec.max_steps)
    }

    /// Every point, in a fixed order: size, lateral, porosity, ensemble, backend, then
    /// (lifetime) dynamics, temperature and load.
    pub fn points(&self) -> Vec<Point> {
        let g = &self.spec.grid;
        let mut points = Vec::new();
        let dynamics = g.dynamics.clone().unwrap_or(vec![Dynamics::Event]);
        let criteria = g
            .criterion
            .clone()
            .unwrap_or(vec![BreakingCriterion::default()]);
        let sites = g.pore_sites.clone().unwrap_or(vec![PoreSites::default()]);
        let laws = g
            .thresholds
            .clone()
            .unwrap_or(vec![ThresholdLaw::default()]);
        let stiffnesses = g.stiffness.clone().unwrap_or(vec![StiffnessLaw::default()]);
        let media: Vec<(ThresholdLaw, StiffnessLaw)> =
            pairs(&laws, &stiffnesses).map(|(&t, &k)| (t, k)).collect();
        let kts = g.kt.clone().unwrap_or_default();
        let geometries = g.geometry.clone().unwrap_or(vec![Geometry::default()]);
        for (&geometry, &size) in pairs(&geometries, &g.size) {
            for &lateral in &g.lateral {
                for (&porosity, &(thresholds, stiffness)) in pairs(&g.porosity, &media) {
                    for (&ensemble, &pore_sites) in pairs(&g.ensemble, &sites) {
                        for &backend in &g.backend {
                            let base = Point {
                                index: 0,
                                key: String::new(),
                                scenario: ScenarioSpec {
                                    lateral,
                                    porosity,
                                    ensemble,
                                    pore_sites,
                                    thresholds,
                                    stiffness,
                                    ..ScenarioSpec::sized(geometry, size)
                                },
                                backend,
                                thermal: None,
                            };
                            let Some((load_kind, values)) = self.load() else {
                                points.push(base);
                                continue;
                            };
                            for (&d, &criterion) in pairs(&dynamics, &criteria) {
                                for &kt in &kts {
                                    for &load_value in values {
                                        points.push(Point {
                                            thermal: Some(ThermalPoint {
                                                dynamics: d,
                                                criterion,
                                                kt,
                                                load_kind,
                                                load_value,
                                            }),
                                            ..base.clone()
                                        });
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        for (i, p) in points.iter_mut().enumerate() {
            p.index = i;
            p.key = self.point_key(p);
        }
        points
    }

    /// A point's store identity: the seed, its parameters and, for lifetime points,
    /// the plan settings its samples depend on.
    fn point_key(&self, p: &Point) -> String {
        let s = &self.spec;
        p.key_with(&KeySettings {
            seed: s.seed,
            plastic_bound: s.plastic_bound,
            max_steps: p.thermal.and_then(|t| self.max_steps(t.dynamics)),
            measure_strength: s.measure_strength,
            calibration_samples: s.load.as_ref().map_or(0, LoadSpec::calibration_runs),
        })
    }

    /// Samples in the plan.
    pub fn sample_count(&self) -> u64 {
        self.point_count().saturating_mul(self.spec.samples)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Plan, PlanError> {
        Plan::parse(Path::new("study.toml"), text)
    }

    const LIFETIME: &str = r#"
observable = "lifetime"
samples = 3
seed = 7
[grid]
size = [8, 12]
porosity = [0.0, 0.1]
kt = [0.01, 0.02]
[load]
target = [1.0, 2.0, 3.0]
"#;

    #[test]
    fn expands_every_combination_in_order() {
        let plan = parse(LIFETIME).unwrap();
        assert_eq!(plan.spec.name, "study");
        let points = plan.points();
        assert_eq!(points.len(), 2 * 2 * 2 * 3);
        assert_eq!(plan.sample_count(), 24 * 3);
        assert_eq!(points[0].scenario.size(), 8);
        assert_eq!(points[23].scenario.size(), 12);
        let t = points[1].thermal.unwrap();
        assert_eq!((t.kt, t.load_value), (0.01, 2.0));
        let keys: std::collections::HashSet<String> =
            points.iter().map(|p| p.key.clone()).collect();
        assert_eq!(keys.len(), points.len(), "point keys are distinct");
        // Points of one ensemble share its seed; other ensembles differ.
        assert_eq!(points[0].ensemble_seed(7), points[5].ensemble_seed(7));
        assert_ne!(points[0].ensemble_seed(7), points[6].ensemble_seed(7));
    }

    #[test]
    fn layout_and_comments_do_not_change_the_canonical_form() {
        let a = parse(LIFETIME).unwrap();
        let b = parse(&format!("# a comment\n{}", LIFETIME.replace("= [", "=["))).unwrap();
        assert_eq!(a.canonical(), b.canonical());
        let c = parse(&LIFETIME.replace("seed = 7", "seed = 8")).unwrap();
        assert_ne!(a.canonical(), c.canonical());
    }

    #[test]
    fn shipped_plans_read() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../plans");
        let mut read = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let plan = Plan::read(&path).unwrap_or_else(|e| panic!("{e}"));
                assert!(plan.sample_count() > 0);
                read += 1;
            }
        }
        assert!(read >= 4, "plans/ holds the example plans");
    }

    fn problem(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn bad_plans_name_file_key_and_problem() {
        let e = problem(&LIFETIME.replace("porosity =", "porosty ="));
        assert!(e.starts_with("study.toml: "), "{e}");
        assert!(e.contains("porosty"), "{e}");
        let e = problem(&LIFETIME.replace("samples = 3\n", ""));
        assert!(e.contains("missing field `samples`"), "{e}");
        let e = problem(&LIFETIME.replace("[0.0, 0.1]", "[0.0, 1.2]"));
        assert_eq!(
            e,
            "study.toml: grid.porosity[1]: 1.2 is not allowed: it must be in [0, 1)"
        );
        let e = problem(&LIFETIME.replace("kt = [0.01, 0.02]", "kt = []"));
        assert_eq!(
            e,
            "study.toml: grid.kt: empty list: give at least one value"
        );
        let e = problem(&LIFETIME.replace("kt = [0.01, 0.02]", "kt = [nan]"));
        assert!(e.contains("grid.kt[0]: NaN is not allowed"), "{e}");
        let e = problem(&LIFETIME.replace("target", "force = [0.1]\nrelative"));
        assert!(e.contains("load: give exactly one"), "{e}");
        let e = problem(
            &LIFETIME
                .replace("observable = \"lifetime\"", "observable = \"strength\"")
                .replace("[load]\ntarget = [1.0, 2.0, 3.0]\n", ""),
        );
        assert!(e.contains("grid.kt: only a lifetime plan"), "{e}");
        let e = problem(&LIFETIME.replace("size = [8, 12]", "size = [2]"));
        assert!(e.contains("grid.size[0]: 2 is not allowed"), "{e}");
        // Repeated grid values would be one point counted twice.
        let e = problem(&LIFETIME.replace("size = [8, 12]", "size = [8, 8]"));
        assert_eq!(
            e,
            "study.toml: grid.size[1]: repeats grid.size[0]: every value of a list must be distinct"
        );
        let e = problem(&LIFETIME.replace("[0.0, 0.1]", "[0.1, 0.1]"));
        assert!(
            e.contains("grid.porosity[1]: repeats grid.porosity[0]"),
            "{e}"
        );
        let e = problem(&LIFETIME.replace("target = [1.0, 2.0, 3.0]", "target = [1.0, 1.0]"));
        assert!(e.contains("load.target[1]: repeats"), "{e}");
    }
}
