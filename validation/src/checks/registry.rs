//! Every check, in the order of the report.

use super::anchors::Anchors;
use super::arrhenius::{Fig2, Fig3, Fig4, Sec5Laws};
use super::bundle::Bundle;
use super::context::Check;
use super::cracks::Cracks;
use super::cubic::Cubic;
use super::cubic_law::CubicLaw;
use super::disorder::{DisorderVsPorosity, KellerDykhne};
use super::distribution::Distribution;
use super::elastic::Elastic;
use super::failure::Failure;
use super::homogenisation::Homogenisation;
use super::plastic::Plastic;
use super::precursors::Precursors;
use super::quenched::Fig3Law;

/// Every check of a validation run, in report order. A check that needs a measurement
/// of another (the lifetime lines, fig3-law's patterns) gets it from the context
/// ([`Check::run`]'s argument), which makes it when it is first asked for.
pub static CHECKS: &[&dyn Check] = &[
    &Anchors,
    &Elastic,
    &Plastic,
    &Fig2,
    &Fig3,
    &Fig3Law,
    &DisorderVsPorosity,
    &CubicLaw,
    &Fig4,
    &Sec5Laws,
    &Homogenisation,
    &Distribution,
    &Precursors,
    &Failure,
    &Cracks,
    &Bundle,
    &KellerDykhne,
    &Cubic,
];

#[cfg(test)]
mod tests {
    use super::CHECKS;
    use std::collections::HashSet;

    #[test]
    fn ids_are_unique() {
        let mut seen = HashSet::new();
        for id in CHECKS.iter().flat_map(|c| c.ids().iter()) {
            assert!(seen.insert(*id), "{id} is registered twice");
        }
        assert_eq!(seen.len(), 28);
    }
}
