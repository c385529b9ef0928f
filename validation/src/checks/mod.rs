//! The checks, one module per claim of the paper (Figs. 2–4 and the homogenisation
//! check share one set of lifetime runs).

pub mod anchors;
pub mod arrhenius;
pub mod baseline;
pub mod bundle;
pub mod cracks;
pub mod cubic;
pub mod cubic_law;
pub mod disorder;
pub mod distribution;
pub mod elastic;
pub mod plastic;
pub mod precursors;
pub mod quenched;

use crate::check::{CheckResult, Measurement, Verdict};
use thermofrac_analysis::figure::Figure;

/// What a check module returns: its results and its figures.
pub type Checked = (Vec<CheckResult>, Vec<Figure>);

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
