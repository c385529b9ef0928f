//! What every check is: the [`Check`] trait, the [`Context`] it runs in (the profile,
//! the runner and the measurements several checks share, each made once, on first
//! use), and the `result` every check fills.

use super::baseline::Baseline;
use super::lifetimes::Lifetimes;
use super::patterns::{PatternSet, measure_quenched};
use crate::check::{CheckResult, Measurement, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Runner};
use std::cell::OnceCell;
use std::sync::Arc;
use thermofrac_analysis::figure::Figure;
use thermofrac_model::Lattice;

/// What a check returns: its results and its figures.
pub type Checked = (Vec<CheckResult>, Vec<Figure>);

/// One check of the report: a claim (or a few measured on the same runs), run in a
/// [`Context`]. The report lists the checks in the order of the registry
/// (`checks::registry::CHECKS`).
pub trait Check: Sync {
    /// The ids of the results [`run`](Check::run) returns, in order (none for a check
    /// that only draws figures).
    fn ids(&self) -> &'static [&'static str];

    /// Measures the claim and returns its results and figures.
    fn run(&self, context: &Context) -> Result<Checked, ValidationError>;
}

/// What a check runs with: the profile, the runner, and the measurements shared
/// between checks, each measured the first time a check asks for it.
pub struct Context<'a> {
    /// The profile of the run.
    pub profile: &'a Profile,
    /// The runner every sample goes through.
    pub runner: &'a Runner,
    baseline: OnceCell<Baseline>,
    lifetime_lattice: OnceCell<Arc<Lattice>>,
    lifetimes: OnceCell<Lifetimes>,
    quenched: OnceCell<Vec<PatternSet>>,
}

/// The value of `cell`, made by `make` if it has none yet.
fn once<T>(
    cell: &OnceCell<T>,
    make: impl FnOnce() -> Result<T, ValidationError>,
) -> Result<&T, ValidationError> {
    if let Some(value) = cell.get() {
        return Ok(value);
    }
    let value = make()?;
    Ok(cell.get_or_init(|| value))
}

impl<'a> Context<'a> {
    /// A context with nothing measured yet.
    pub fn new(profile: &'a Profile, runner: &'a Runner) -> Self {
        Self {
            profile,
            runner,
            baseline: OnceCell::new(),
            lifetime_lattice: OnceCell::new(),
            lifetimes: OnceCell::new(),
            quenched: OnceCell::new(),
        }
    }

    /// `F_c` and `E` at the lifetime size ([`Baseline`]).
    pub fn baseline(&self) -> Result<&Baseline, ValidationError> {
        once(&self.baseline, || {
            Baseline::measure(self.profile, self.runner)
        })
    }

    /// The square lattice of the lifetime checks (`profile.lifetime_side`).
    pub(crate) fn lifetime_lattice(&self) -> Result<&Arc<Lattice>, ValidationError> {
        once(&self.lifetime_lattice, || {
            sampling::square(self.profile.lifetime_side)
        })
    }

    /// The lifetime lines of Figs. 2–4 ([`Lifetimes`]).
    pub(crate) fn lifetimes(&self) -> Result<&Lifetimes, ValidationError> {
        once(&self.lifetimes, || {
            let lattice = self.lifetime_lattice()?;
            let baseline = self.baseline()?;
            Lifetimes::measure(self.profile, self.runner, baseline, lattice)
        })
    }

    /// fig3-law's fixed patterns per porosity, with their slopes.
    pub(crate) fn quenched(&self) -> Result<&[PatternSet], ValidationError> {
        once(&self.quenched, || {
            measure_quenched(self.profile, self.runner, self.lifetime_lattice()?)
        })
        .map(Vec::as_slice)
    }
}

/// A result with the fields every check fills.
#[allow(clippy::too_many_arguments)]
pub(crate) fn result(
    id: &str,
    claim: &str,
    ensemble: &str,
    criterion: &str,
    measurements: Vec<Measurement>,
    verdict: Verdict,
    finding: String,
    figures: &[&str],
) -> CheckResult {
    CheckResult {
        id: id.into(),
        claim: claim.into(),
        ensemble: ensemble.into(),
        criterion: criterion.into(),
        measurements,
        verdict,
        finding,
        figures: figures.iter().map(|f| f.to_string()).collect(),
        data: None,
    }
}
