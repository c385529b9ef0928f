//! The validated parameter layer: one rule per quantity, and [`Scenario`] and
//! [`ThermalParameters`], each built by one function that checks every field and
//! names the field at fault. The command line and sweep plans both go through it, so a
//! value is allowed, or refused with the same words, wherever it is given.
//!
//! It also holds the reduced load `x = (F_c − F0)²/(2 E k_BT)` of eq. (1) and its
//! inverse, written once for the whole project.

use crate::ensemble::{Ensemble, PorosityEnsemble};
use crate::geometry::{
    Geometry, GeometryError, LateralBoundary, Lattice, MAX_CUBIC_SIDE, MAX_FIBRES, MAX_SIDE,
};
use crate::normal::{BreakingCriterion, NoiseVariance};
use crate::porosity::PoreSites;
use crate::stiffness::StiffnessLaw;
use crate::thermal::{Dynamics, ThermalLoad};
use crate::thresholds::ThresholdLaw;
use std::fmt;
use std::sync::Arc;

/// A parameter of a simulation, as [`ParameterError`] names it. Its name is the command
/// line's flag without the dashes (`porosity`, `max-steps`); the other front ends spell
/// it from there (Python's `max_steps`, a plan's `grid.pore_sites`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// The lattice width `Lx` (or the side `L` of a square one).
    Width,
    /// The lattice height `Ly` (`Lz` of a cubic lattice: along the load).
    Height,
    /// The cubic lattice's second lateral side `Ly`.
    Depth,
    /// The porosity `Φ`.
    Porosity,
    /// The per-column force `F0`.
    Force,
    /// The temperature `k_BT`.
    Temperature,
    /// The step cap of a thermal run.
    MaxSteps,
    /// The threshold law.
    Thresholds,
    /// The stiffness law.
    Stiffness,
    /// Which springs porosity may remove.
    PoreSites,
}

crate::named_enum!(Field {
    Width => "width",
    Height => "height",
    Depth => "depth",
    Porosity => "porosity",
    Force => "force",
    Temperature => "kt",
    MaxSteps => "max-steps",
    Thresholds => "thresholds",
    Stiffness => "stiffness",
    PoreSites => "pore-sites",
});

/// A parameter that is not allowed, with what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParameterError {
    /// Which parameter.
    pub field: Field,
    /// What is wrong (`1.5 is not allowed: it must be in [0, 1)`).
    pub problem: String,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}: {}", self.field, self.problem)
    }
}

impl std::error::Error for ParameterError {}

/// The allowed range of a real parameter.
#[derive(Debug, Clone, Copy)]
pub struct Rule {
    /// The range in words, as it ends an error message (`in [0, 1)`, `> 0`).
    pub allowed: &'static str,
    ok: fn(f64) -> bool,
}

impl Rule {
    /// `value` if it is finite and in range, else the problem in words.
    pub fn check(&self, value: f64) -> Result<f64, String> {
        if value.is_finite() && (self.ok)(value) {
            Ok(value)
        } else {
            Err(format!(
                "{value} is not allowed: it must be {}",
                self.allowed
            ))
        }
    }

    /// Parses a number written as text and checks it.
    pub fn parse(&self, text: &str) -> Result<f64, String> {
        let value: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("'{text}' is not a number"))?;
        self.check(value)
    }
}

/// Porosity `Φ ∈ [0, 1)`.
pub const POROSITY: Rule = Rule {
    allowed: "in [0, 1)",
    ok: |v| (0.0..1.0).contains(&v),
};
/// Per-column force `F0 > 0` (also a relative load and a target `x`).
pub const POSITIVE: Rule = Rule {
    allowed: "> 0",
    ok: |v| v > 0.0,
};
/// Temperature `k_BT ≥ 0`.
pub const TEMPERATURE: Rule = Rule {
    allowed: "≥ 0",
    ok: |v| v >= 0.0,
};

/// Default step cap of the stepped dynamics (its cost is per step).
pub const STEPPED_DEFAULT_MAX_STEPS: u64 = 1_000_000;

/// The step cap of a thermal run: `requested`, else 10⁶ for the stepped dynamics and
/// none for the event-driven one.
pub fn max_steps(dynamics: Dynamics, requested: Option<u64>) -> Option<u64> {
    requested.or(match dynamics {
        Dynamics::Stepped => Some(STEPPED_DEFAULT_MAX_STEPS),
        Dynamics::Event => None,
    })
}

/// Nanoseconds the stepped dynamics spends per intact spring and step (a normal draw
/// and a comparison), taken low so the estimate below is a lower bound: `thermofrac
/// lifetime --size 64 --force 0.2 --kt 0.005 --dynamics stepped --max-steps 20000
/// --threads 1` (8256 springs, no break) measures about 27 ns on the project's 2-core
/// machine with the other core busy.
pub const STEPPED_NS_PER_SPRING_STEP: f64 = 10.0;

/// A stepped sample that would take longer than this to reach its cap is warned of.
pub const STEPPED_WARNING_SECONDS: f64 = 3600.0;

/// A warning when a stepped sample on `springs` springs that lasts to its cap would
/// take over [`STEPPED_WARNING_SECONDS`] (at [`STEPPED_NS_PER_SPRING_STEP`]), with the
/// estimate; `None` for the event dynamics, whose cost is per break. A sample that
/// cannot break before its cap still ends at once (the dynamics see it from the
/// hazards); this is for the ones that might.
pub fn stepped_cap_warning(load: &ThermalLoad, dynamics: Dynamics, springs: f64) -> Option<String> {
    let cap = load.max_steps.filter(|_| dynamics == Dynamics::Stepped)?;
    let seconds = cap * springs * STEPPED_NS_PER_SPRING_STEP * 1e-9;
    (seconds > STEPPED_WARNING_SECONDS).then(|| {
        format!(
            "warning: a stepped sample that lasts to its cap of {cap} steps would take at \
             least {} (every step draws a noise for each of its {springs} springs); the \
             event dynamics gives the same lifetimes at a cost per break, or lower the \
             step cap",
            readable_duration(seconds)
        )
    })
}

/// `seconds` in the largest unit that keeps the number readable (`3.2 hours`,
/// `1.5e5 years`).
fn readable_duration(seconds: f64) -> String {
    const UNITS: [(&str, f64); 4] = [
        ("years", 365.25 * 86400.0),
        ("days", 86400.0),
        ("hours", 3600.0),
        ("minutes", 60.0),
    ];
    let (unit, size) = UNITS
        .into_iter()
        .find(|&(_, size)| seconds >= size)
        .unwrap_or(("seconds", 1.0));
    let value = seconds / size;
    if value < 1000.0 {
        format!("{value:.1} {unit}")
    } else {
        format!("{value:.1e} {unit}")
    }
}

/// Checks a square lattice's side against the smallest a boundary allows and
/// [`MAX_SIDE`].
pub fn check_side(side: usize, least: usize) -> Result<usize, String> {
    side_within(side, least, MAX_SIDE, "it")
}

/// Checks a cubic lattice's side against the smallest a boundary allows and
/// [`MAX_CUBIC_SIDE`].
pub fn check_cubic_side(side: usize, least: usize) -> Result<usize, String> {
    side_within(side, least, MAX_CUBIC_SIDE, "a cubic lattice's side")
}

/// `side` if it is in `[least, most]`, else why not (`what` names it in the message).
fn side_within(side: usize, least: usize, most: usize, what: &str) -> Result<usize, String> {
    if side < least || side > most {
        Err(format!(
            "{side} is not allowed: {what} must be in [{least}, {most}]"
        ))
    } else {
        Ok(side)
    }
}

/// The smallest width a lateral boundary allows (periodic needs three columns).
pub fn least_width(lateral: LateralBoundary) -> usize {
    match lateral {
        LateralBoundary::Periodic => 3,
        LateralBoundary::Free => 1,
    }
}

/// The reduced load of eq. (1), `x = (F_c − F0)²/(2 E k_BT)`.
pub fn reduced_load(critical_force: f64, modulus: f64, kt: f64, force: f64) -> f64 {
    (critical_force - force).powi(2) / (2.0 * modulus * kt)
}

/// The force whose reduced load is `x`: `F0 = F_c − √(2 E k_BT x)` (the smaller root).
pub fn force_at_reduced_load(critical_force: f64, modulus: f64, kt: f64, x: f64) -> f64 {
    critical_force - (2.0 * modulus * kt * x).sqrt()
}

/// The unchecked parameters of a [`Scenario`], as a front end collects them: the one
/// declaration of a scenario's fields and defaults ([`ScenarioSpec::DEFAULT`]) that the
/// command line, the sweep plans and Python start from. Built as
/// `ScenarioSpec { porosity: 0.1, ..ScenarioSpec::sized(geometry, size) }`; its serde form
/// names every field, and a missing one takes its default.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScenarioSpec {
    /// The network's geometry.
    pub geometry: Geometry,
    /// Free nodes per row, `Lx` (a bundle: its fibres `N`).
    pub width: usize,
    /// Rows of free nodes, `Ly` (a bundle: equal to `width`, as `--size N` gives it;
    /// a cubic lattice: its layers `Lz`, along the load).
    pub height: usize,
    /// A cubic lattice's second lateral side `Ly` (1 for the other geometries).
    pub depth: usize,
    /// Lateral boundary.
    pub lateral: LateralBoundary,
    /// Porosity `Φ`.
    pub porosity: f64,
    /// Porosity ensemble.
    pub ensemble: PorosityEnsemble,
    /// Which springs porosity may remove.
    pub pore_sites: PoreSites,
    /// How each sample's breaking thresholds are drawn.
    pub thresholds: ThresholdLaw,
    /// How each sample's spring stiffnesses are drawn.
    pub stiffness: StiffnessLaw,
}

impl Default for ScenarioSpec {
    fn default() -> Self {
        ScenarioSpec::DEFAULT
    }
}

/// Most fibres of a thermal run of a bundle with disordered thresholds (see
/// [`ScenarioSpec::check_thermal`]).
pub const MAX_DISORDERED_THERMAL_FIBRES: usize = 100_000;

impl ScenarioSpec {
    /// The defaults every front end starts from (the command line's flags, Python's
    /// keyword arguments): the paper's 50 × 50 square lattice, periodic laterally, no
    /// pores, no disorder.
    pub const DEFAULT: ScenarioSpec = ScenarioSpec {
        geometry: Geometry::Square,
        width: 50,
        height: 50,
        depth: 1,
        lateral: LateralBoundary::Periodic,
        porosity: 0.0,
        ensemble: PorosityEnsemble::Redrawn,
        pore_sites: PoreSites::All,
        thresholds: ThresholdLaw::Homogeneous,
        stiffness: StiffnessLaw::Homogeneous,
    };

    /// The default scenario on the `size`-sided lattice of `geometry` (what `--size L`
    /// gives): `L × L` in 2D, `L × L × L` for a cubic lattice, `L` fibres for a bundle.
    pub const fn sized(geometry: Geometry, size: usize) -> Self {
        Self {
            geometry,
            width: size,
            height: size,
            depth: geometry.depth_of(size),
            ..Self::DEFAULT
        }
    }

    /// This scenario with its sides given one by one (what `--width`, `--height` and
    /// `--depth` give): a cubic lattice without a depth is as deep as it is wide, the
    /// other geometries have depth 1 (and refuse another in [`Self::check_dimensions`]).
    pub const fn with_sides(self, width: usize, height: usize, depth: Option<usize>) -> Self {
        let depth = match (depth, self.geometry) {
            (Some(depth), _) => depth,
            (None, Geometry::Cubic) => width,
            (None, Geometry::Square | Geometry::Bundle) => 1,
        };
        Self {
            width,
            height,
            depth,
            ..self
        }
    }

    /// The side `L` of a lattice given as [`Self::sized`] (its width).
    pub const fn size(&self) -> usize {
        self.width
    }

    /// Checks the dimensions against the geometry, without building anything (so a
    /// front end can refuse a size before estimating its memory).
    pub fn check_dimensions(&self) -> Result<(), ParameterError> {
        let error = |field, problem| ParameterError { field, problem };
        if self.geometry != Geometry::Cubic && self.depth != 1 {
            return Err(error(
                Field::Depth,
                format!(
                    "only a cubic lattice has a depth ({} has none)",
                    self.geometry
                ),
            ));
        }
        match self.geometry {
            Geometry::Square => {
                check_side(self.width, least_width(self.lateral))
                    .map_err(|p| error(Field::Width, p))?;
                check_side(self.height, 1).map_err(|p| error(Field::Height, p))?;
            }
            Geometry::Cubic => {
                let least = least_width(self.lateral);
                for (field, value, min) in [
                    (Field::Width, self.width, least),
                    (Field::Depth, self.depth, least),
                    (Field::Height, self.height, 1),
                ] {
                    check_cubic_side(value, min).map_err(|p| error(field, p))?;
                }
            }
            Geometry::Bundle => {
                if self.height != self.width {
                    return Err(error(
                        Field::Height,
                        "a bundle has no height: give its fibres as the size N".into(),
                    ));
                }
                if !(1..=MAX_FIBRES).contains(&self.width) {
                    return Err(error(
                        Field::Width,
                        format!(
                            "{} is not allowed: a bundle has 1 to {MAX_FIBRES} fibres",
                            self.width
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks what a thermal run adds: a bundle with disordered thresholds runs on the
    /// general per-fibre dynamics, whose cost grows as `N²` (70 s at 10⁵ fibres on one
    /// core), so it is limited to [`MAX_DISORDERED_THERMAL_FIBRES`]; homogeneous fibres
    /// take the bundle's own path at any size.
    pub fn check_thermal(&self) -> Result<(), ParameterError> {
        if self.geometry == Geometry::Bundle
            && !self.thresholds.is_homogeneous()
            && self.width > MAX_DISORDERED_THERMAL_FIBRES
        {
            return Err(ParameterError {
                field: Field::Width,
                problem: format!(
                    "{} is not allowed: a thermal run of a bundle with disordered thresholds \
                     follows every fibre (its cost grows as N², about 70 s at N = 10⁵), so it \
                     takes at most {MAX_DISORDERED_THERMAL_FIBRES} fibres",
                    self.width
                ),
            });
        }
        Ok(())
    }

    /// Checks every field, as [`Scenario::new`] does, without building the lattice (what
    /// a plan that is only checked, or written as a job script, needs).
    pub fn check(&self) -> Result<(), ParameterError> {
        let error = |field, problem| ParameterError { field, problem };
        POROSITY
            .check(self.porosity)
            .map_err(|p| error(Field::Porosity, p))?;
        self.thresholds
            .check()
            .map_err(|p| error(Field::Thresholds, p))?;
        self.stiffness
            .check()
            .map_err(|p| error(Field::Stiffness, p))?;
        if self.geometry == Geometry::Bundle && !self.stiffness.is_homogeneous() {
            return Err(error(
                Field::Stiffness,
                format!(
                    "'{}' is not allowed: the equal-load-sharing bundle's fibres share the load \
                     equally whatever their stiffness (stiffness disorder is for the lattice)",
                    self.stiffness
                ),
            ));
        }
        if self.geometry == Geometry::Bundle && self.pore_sites == PoreSites::Interior {
            return Err(error(
                Field::PoreSites,
                "'interior' is not allowed with the bundle geometry: every fibre of a bundle \
                 joins the two bars, so none is interior (a bundle's porosity removes fibres \
                 from all of them: pore sites 'all')"
                    .into(),
            ));
        }
        self.check_dimensions()
    }

    /// Unknowns of the linear system (free nodes and the top bar).
    pub fn unknowns(&self) -> f64 {
        match self.geometry {
            Geometry::Square => self.width as f64 * self.height as f64 + 1.0,
            Geometry::Bundle => 1.0,
            Geometry::Cubic => self.width as f64 * self.depth as f64 * self.height as f64 + 1.0,
        }
    }

    /// Springs of the network before porosity.
    pub fn springs(&self) -> f64 {
        let (w, h) = (self.width as f64, self.height as f64);
        match self.geometry {
            Geometry::Square => w * (h + 1.0) + w * h,
            Geometry::Bundle => w,
            Geometry::Cubic => {
                let d = self.depth as f64;
                w * d * (h + 1.0) + 2.0 * w * d * h
            }
        }
    }
}

/// A checked lattice, porosity and porosity ensemble: everything a sample's network
/// depends on but its seed.
#[derive(Debug, Clone)]
pub struct Scenario {
    spec: ScenarioSpec,
    lattice: Arc<Lattice>,
}

impl Scenario {
    /// Checks every field of `spec` and builds the lattice.
    pub fn new(spec: ScenarioSpec) -> Result<Self, ParameterError> {
        let error = |field, problem| ParameterError { field, problem };
        spec.check()?;
        let lattice = match spec.geometry {
            Geometry::Square => Lattice::square(spec.width, spec.height, spec.lateral),
            Geometry::Bundle => Lattice::bundle(spec.width),
            Geometry::Cubic => Lattice::cubic(spec.width, spec.depth, spec.height, spec.lateral),
        }
        .map_err(|e| {
            let field = match e {
                GeometryError::TooSmall { name: "Ly", .. }
                | GeometryError::TooLarge { name: "Ly", .. } => Field::Height,
                _ => Field::Width,
            };
            error(field, e.to_string())
        })?;
        Ok(Self {
            spec,
            lattice: Arc::new(lattice),
        })
    }

    /// The parameters.
    pub fn spec(&self) -> &ScenarioSpec {
        &self.spec
    }

    /// The lattice.
    pub fn lattice(&self) -> &Arc<Lattice> {
        &self.lattice
    }

    /// The ensemble of this scenario with master seed `seed`.
    pub fn ensemble(&self, seed: u64) -> Ensemble {
        Ensemble::homogeneous(
            Arc::clone(&self.lattice),
            self.spec.porosity,
            seed,
            self.spec.ensemble,
        )
        .and_then(|e| e.with_pore_sites(self.spec.pore_sites))
        .and_then(|e| e.with_threshold_law(self.spec.thresholds))
        .and_then(|e| e.with_stiffness_law(self.spec.stiffness))
        .expect("the porosity was checked and every spring id drawn is on the lattice")
    }
}

/// A checked thermal run: load, temperature, dynamics and step cap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalParameters {
    /// Load, noise variance and step cap (the dynamics' default applied).
    pub load: ThermalLoad,
    /// The temperature `k_BT` as given (`load.kt` is the noise's variance).
    pub kt: f64,
    /// What the temperature is the variance of.
    pub noise: NoiseVariance,
    /// Dynamics.
    pub dynamics: Dynamics,
    /// The step cap as a whole number (`None`: no cap), as given (`load` holds it as
    /// the `f64` the dynamics count in).
    pub max_steps: Option<u64>,
}

impl ThermalParameters {
    /// Checks `F0 > 0`, `k_BT ≥ 0` and a step cap of at least 1, and applies the
    /// dynamics' default cap.
    pub fn new(
        force: f64,
        kt: f64,
        dynamics: Dynamics,
        max_steps: Option<u64>,
        criterion: BreakingCriterion,
    ) -> Result<Self, ParameterError> {
        let error = |field, problem| ParameterError { field, problem };
        POSITIVE.check(force).map_err(|p| error(Field::Force, p))?;
        TEMPERATURE
            .check(kt)
            .map_err(|p| error(Field::Temperature, p))?;
        if max_steps == Some(0) {
            return Err(error(
                Field::MaxSteps,
                "0 is not allowed: at least 1 step".into(),
            ));
        }
        let max_steps = self::max_steps(dynamics, max_steps);
        Ok(Self {
            load: ThermalLoad {
                force,
                kt,
                max_steps: max_steps.map(|m| m as f64),
                criterion,
            },
            kt,
            noise: NoiseVariance::Kt,
            dynamics,
            max_steps,
        })
    }

    /// The same run with the noise's variance `noise` of the temperature.
    pub fn with_noise_variance(self, noise: NoiseVariance) -> Self {
        Self {
            load: ThermalLoad {
                kt: noise.of(self.kt),
                ..self.load
            },
            noise,
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_accept_their_range_and_name_it_otherwise() {
        assert_eq!(POROSITY.check(0.0), Ok(0.0));
        assert_eq!(
            POROSITY.check(1.0).unwrap_err(),
            "1 is not allowed: it must be in [0, 1)"
        );
        assert!(POROSITY.check(f64::NAN).is_err());
        assert!(POSITIVE.check(0.0).is_err());
        assert!(TEMPERATURE.check(f64::INFINITY).is_err());
        assert_eq!(TEMPERATURE.parse(" 0.5"), Ok(0.5));
        assert_eq!(POSITIVE.parse("x").unwrap_err(), "'x' is not a number");
        assert_eq!(
            check_side(2, 3).unwrap_err(),
            "2 is not allowed: it must be in [3, 8192]"
        );
    }

    #[test]
    fn a_scenario_is_built_from_its_size_and_its_defaults() {
        let cubic = ScenarioSpec::sized(Geometry::Cubic, 6);
        assert_eq!((cubic.width, cubic.height, cubic.depth), (6, 6, 6));
        assert_eq!(cubic.size(), 6);
        assert_eq!(ScenarioSpec::sized(Geometry::Bundle, 9).depth, 1);
        let tall = cubic.with_sides(4, 8, None);
        assert_eq!((tall.width, tall.height, tall.depth), (4, 8, 4));
        let square = ScenarioSpec::sized(Geometry::Square, 6).with_sides(4, 8, None);
        assert_eq!((square.width, square.height, square.depth), (4, 8, 1));
        assert_eq!(
            ScenarioSpec {
                porosity: 0.0,
                ..ScenarioSpec::sized(Geometry::Square, 50)
            },
            ScenarioSpec::default()
        );
        // The serde form names every field; a missing one takes its default, an unknown
        // one is refused.
        let given: ScenarioSpec =
            serde_json::from_str(r#"{"porosity": 0.2, "thresholds": "weibull:5"}"#).unwrap();
        assert_eq!(
            given,
            ScenarioSpec {
                porosity: 0.2,
                thresholds: "weibull:5".parse().unwrap(),
                ..ScenarioSpec::DEFAULT
            }
        );
        let text = serde_json::to_string(&given).unwrap();
        assert_eq!(serde_json::from_str::<ScenarioSpec>(&text).unwrap(), given);
        assert!(serde_json::from_str::<ScenarioSpec>(r#"{"sise": 5}"#).is_err());
    }

    #[test]
    fn a_scenario_names_the_field_at_fault() {
        let spec = ScenarioSpec {
            width: 8,
            height: 8,
            porosity: 0.1,
            ..ScenarioSpec::DEFAULT
        };
        assert!(Scenario::new(spec).is_ok());
        let e = Scenario::new(ScenarioSpec { depth: 4, ..spec }).unwrap_err();
        assert!(
            e.field == Field::Depth && e.problem.contains("only a cubic"),
            "{e}"
        );
        let cubic = ScenarioSpec {
            geometry: Geometry::Cubic,
            depth: 8,
            ..spec
        };
        assert_eq!(Scenario::new(cubic).unwrap().lattice().node_count(), 512);
        for (bad, field) in [
            (ScenarioSpec { depth: 2, ..cubic }, Field::Depth),
            (ScenarioSpec { height: 0, ..cubic }, Field::Height),
            (
                ScenarioSpec {
                    width: 1025,
                    ..cubic
                },
                Field::Width,
            ),
        ] {
            assert_eq!(Scenario::new(bad).unwrap_err().field, field);
        }
        let e = Scenario::new(ScenarioSpec {
            stiffness: StiffnessLaw::LogUniform(20.0),
            ..spec
        })
        .unwrap_err();
        assert_eq!(e.field, Field::Stiffness);
        let e = Scenario::new(ScenarioSpec {
            geometry: Geometry::Bundle,
            stiffness: StiffnessLaw::LogUniform(1.0),
            ..spec
        })
        .unwrap_err();
        assert!(
            e.field == Field::Stiffness
                && e.problem.contains("stiffness disorder is for the lattice"),
            "{e}"
        );
        // A bundle has no interior fibre: `interior` pore sites would leave porosity
        // nothing to remove, so the combination is refused, naming the geometry.
        let bundle = ScenarioSpec {
            geometry: Geometry::Bundle,
            porosity: 0.5,
            ..spec
        };
        assert!(Scenario::new(bundle).is_ok());
        let e = Scenario::new(ScenarioSpec {
            pore_sites: PoreSites::Interior,
            ..bundle
        })
        .unwrap_err();
        assert!(
            e.field == Field::PoreSites && e.problem.contains("bundle geometry"),
            "{e}"
        );
        let e = Scenario::new(ScenarioSpec {
            thresholds: ThresholdLaw::Uniform(1.5),
            ..spec
        })
        .unwrap_err();
        assert_eq!(e.field, Field::Thresholds);
        // A cap the stepped dynamics cannot reach in an hour is warned of, with the
        // estimate; the default cap and the event dynamics are not.
        let thermal = |dynamics, cap| {
            ThermalParameters::new(0.3, 0.01, dynamics, cap, BreakingCriterion::default()).unwrap()
        };
        let warn = |t: ThermalParameters| stepped_cap_warning(&t.load, t.dynamics, spec.springs());
        assert_eq!(warn(thermal(Dynamics::Stepped, None)), None);
        assert_eq!(warn(thermal(Dynamics::Event, Some(u64::MAX))), None);
        let w = warn(thermal(Dynamics::Stepped, Some(u64::MAX))).unwrap();
        assert!(
            w.contains("18446744073709552000 steps") && w.contains("e5 years"),
            "{w}"
        );
        let e = Scenario::new(ScenarioSpec { height: 0, ..spec }).unwrap_err();
        assert_eq!(e.field, Field::Height);
        let e = Scenario::new(ScenarioSpec { width: 2, ..spec }).unwrap_err();
        assert_eq!(e.field, Field::Width);
        let e = Scenario::new(ScenarioSpec {
            porosity: -0.1,
            ..spec
        })
        .unwrap_err();
        assert_eq!(e.field, Field::Porosity);
        let e = ThermalParameters::new(
            0.3,
            -1.0,
            Dynamics::Event,
            None,
            BreakingCriterion::TwoSided,
        )
        .unwrap_err();
        assert_eq!(e.field, Field::Temperature);
        let t = ThermalParameters::new(
            0.3,
            0.01,
            Dynamics::Stepped,
            None,
            BreakingCriterion::OneSided,
        )
        .unwrap();
        assert_eq!(t.max_steps, Some(STEPPED_DEFAULT_MAX_STEPS));
        // The noise's variance is the temperature, or twice it; the temperature stays.
        assert_eq!((t.load.kt, t.kt, t.noise), (0.01, 0.01, NoiseVariance::Kt));
        let twice = t.with_noise_variance(NoiseVariance::TwoKt);
        assert_eq!((twice.load.kt, twice.kt), (0.02, 0.01));
        assert_eq!(twice.with_noise_variance(NoiseVariance::Kt), t);
    }

    #[test]
    fn the_reduced_load_and_its_inverse_agree() {
        let (fc, e, kt) = (0.6, 0.8, 0.01);
        for x in [0.5, 1.0, 3.0] {
            let f = force_at_reduced_load(fc, e, kt, x);
            assert!((reduced_load(fc, e, kt, f) - x).abs() < 1e-12);
        }
        assert_eq!(reduced_load(fc, e, kt, 0.0), fc * fc / (2.0 * e * kt));
    }
}
