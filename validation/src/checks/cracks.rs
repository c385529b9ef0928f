//! Pictures of broken networks, one per porosity: intact, absent and broken springs,
//! and the final crack (the missing springs that join the bottom side to the top side).

use super::context::{Check, Checked, Context};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use thermofrac_analysis::figure::Figure;
use thermofrac_analysis::pictures::picture;
use thermofrac_model::{BreakingCriterion, Dynamics};

/// Master seed (porosity `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 10_001;
/// Porosities drawn.
const POROSITIES: [f64; 4] = [0.0, 0.10, 0.20, 0.28];
/// Temperature and load target of the pictured runs.
const KT: f64 = 0.01;
const TARGET: f64 = 2.0;

/// The crack pictures (figures only).
pub struct Cracks;

impl Check for Cracks {
    fn ids(&self) -> &'static [&'static str] {
        &[]
    }

    fn run(&self, context: &Context) -> Result<Checked, ValidationError> {
        cracks(context.profile, context.runner)
    }
}

/// Runs one thermal sample per porosity and draws it.
fn cracks(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
    let lattice = sampling::square(profile.lifetime_side)?;
    let ensembles = sampling::ensembles(&lattice, POROSITIES, SEED)?;
    let jobs: Vec<usize> = (0..POROSITIES.len()).collect();
    let runs = runner.run("crack pictures", &jobs, |&k, backends| {
        let initial = ensembles[k]
            .network(ensembles[k].sample_seed(0))
            .map_err(thermofrac_model::SampleError::from)?;
        let load = Load::Target {
            x: TARGET,
            strength: sampling::strength(backends, &ensembles[k], 0)?,
        };
        let (sample, eq) = sampling::thermal_run(
            backends,
            &ensembles[k],
            0,
            load,
            KT,
            (Dynamics::Event, BreakingCriterion::TwoSided),
            &mut (),
        )?;
        Ok((initial, eq.network().clone(), sample))
    })?;
    let figures = runs
        .iter()
        .zip(POROSITIES)
        .map(|((initial, broken, sample), phi)| {
            let name = format!("crack_phi{:02}", (100.0 * phi).round() as u32);
            let caption = format!(
                "Broken {side}×{side} network at Φ = {:.0}% after a thermal run (k_BT = {KT}, F0 = \
                 {:.3}, τ = {:.3e} steps, {} thermal breaks): intact springs grey, absent springs \
                 orange, broken springs blue, the final crack black.",
                100.0 * phi,
                sample.force,
                sample.lifetime,
                sample.thermal_breaks,
                side = profile.lifetime_side
            );
            let title = format!("Broken network, Φ = {:.0}%", 100.0 * phi);
            Figure::single(&name, &caption, picture(initial, broken, title, true))
        })
        .collect();
    Ok((Vec::new(), figures))
}
