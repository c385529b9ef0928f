//! Physics validation of thermofrac against Guarino & Ciliberto, "Thermally Activated
//! Fracture of Porous Media": every claim of the paper is a check with a measured
//! value, an uncertainty, a criterion and a verdict, and every figure is drawn.
//!
//! [`run`] runs all checks of a [`Profile`] and [`report`] writes `report.md`,
//! `report.json` and the figures.
//!
//! A report of one (made-up) check, as `report.md` writes it:
//!
//! ```
//! use std::time::Duration;
//! use thermofrac_validation::{CheckResult, Measurement, Profile, Report, Verdict};
//!
//! let check = CheckResult {
//!     id: "modulus".into(),
//!     claim: "E = 1 for the intact network".into(),
//!     ensemble: "one 8×8 lattice".into(),
//!     criterion: "|E − 1| < 1e-9".into(),
//!     measurements: vec![Measurement::exact("E", Some("1"), 1.0)],
//!     verdict: Verdict::Pass,
//!     finding: "exact".into(),
//!     figures: vec![],
//!     data: None,
//! };
//! let report = Report::new(&Profile::quick(), 1, Duration::ZERO, vec![check], &[]);
//! assert!(!report.failed());
//! assert!(report.markdown().contains("| [modulus](#modulus) | pass |"));
//! ```

pub mod check;
pub mod checks;
pub mod error;
pub mod profile;
pub mod report;
pub mod sampling;
pub mod study;

pub use check::{CheckResult, Measurement, Verdict};
pub use error::ValidationError;
pub use profile::Profile;
pub use report::Report;

use crate::checks::context::Context;
use crate::checks::registry::CHECKS;
use std::path::Path;
use std::time::Instant;

/// Runs every check of `profile` on `threads` workers (`None`: all cores), drawing the
/// figures into `out`, and returns the report (not yet written).
pub fn run(
    profile: &Profile,
    threads: Option<usize>,
    out: &Path,
) -> Result<Report, ValidationError> {
    let start = Instant::now();
    std::fs::create_dir_all(out)
        .map_err(|e| ValidationError::Output(format!("{}: {e}", out.display())))?;
    let runner = sampling::Runner::new(threads)?;
    let mut figures = Vec::new();
    let mut checks = Vec::new();
    let context = Context::new(profile, &runner);
    for check in CHECKS {
        let (results, figs) = check.run(&context)?;
        for f in &figs {
            f.save(out).map_err(ValidationError::Output)?;
        }
        checks.extend(results);
        figures.extend(figs);
    }
    Ok(Report::new(
        profile,
        runner.threads(),
        start.elapsed(),
        checks,
        &figures,
    ))
}
