//! Pictures of broken networks, one per porosity: intact, absent and broken springs,
//! and the final crack (the missing springs that join the bottom side to the top side).

use super::Checked;
use crate::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series, Style};
use thermofrac_model::BreakingCriterion;
use thermofrac_model::{Dynamics, Network, Orientation, Terminal};

/// Master seed (porosity `k` uses `sample_seed(SEED, k)`).
const SEED: u64 = 10_001;
/// Porosities drawn.
const POROSITIES: [f64; 4] = [0.0, 0.10, 0.20, 0.28];
/// Temperature and load target of the pictured runs.
const KT: f64 = 0.01;
const TARGET: f64 = 2.0;

/// Runs one thermal sample per porosity and draws it.
pub fn run(profile: &Profile, runner: &Runner) -> Result<Checked, ValidationError> {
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
            Dynamics::Event,
            BreakingCriterion::TwoSided,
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
            Figure::single(&name, &caption, picture(initial, broken, phi))
        })
        .collect();
    Ok((Vec::new(), figures))
}

/// Where a terminal is drawn: node `(i, j)` at `(i, j + 1)`, bars at rows 0 and `Ly + 1`.
fn position(network: &Network, t: Terminal, column: f64) -> (f64, f64) {
    let lattice = network.lattice();
    match t {
        Terminal::Node(n) => {
            let (i, j) = lattice.node_position(n);
            (i as f64, j as f64 + 1.0)
        }
        Terminal::Bottom => (column, 0.0),
        Terminal::Top => (column, lattice.height() as f64 + 1.0),
    }
}

fn picture(initial: &Network, broken: &Network, porosity: f64) -> Panel {
    let lattice = broken.lattice();
    let contacts = broken.bar_contacts();
    let side = |t: Terminal| match t {
        Terminal::Node(n) => contacts[n],
        Terminal::Bottom => (true, false),
        Terminal::Top => (false, true),
    };
    let (mut intact, mut absent, mut cut, mut crack) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (s, spring) in lattice.springs().iter().enumerate() {
        let column = match (spring.lower, spring.upper) {
            (Terminal::Node(n), _) | (_, Terminal::Node(n)) => lattice.node_position(n).0 as f64,
            _ => 0.0,
        };
        let a = position(broken, spring.lower, column);
        let mut b = position(broken, spring.upper, column);
        if spring.orientation == Orientation::Horizontal && (b.0 - a.0).abs() > 1.0 {
            // The periodic wrap spring: drawn as a stub off the right edge.
            b = (a.0.max(b.0) + 1.0, a.1);
        }
        let (sa, sb) = (side(spring.lower), side(spring.upper));
        let separates = (sa.0 && sb.1) || (sa.1 && sb.0);
        let target = if broken.is_intact(s) {
            &mut intact
        } else if separates {
            &mut crack
        } else if initial.is_intact(s) {
            &mut cut
        } else {
            &mut absent
        };
        target.push(a);
        target.push(b);
    }
    let segments = |label: &str, points, colour, stroke| Series {
        label: label.into(),
        points,
        style: Style::Segments { stroke },
        colour,
    };
    Panel {
        title: format!("Broken network, Φ = {:.0}%", 100.0 * porosity),
        x: Axis::linear("column i (lattice spacings)"),
        y: Axis::linear("height (lattice spacings; bars at 0 and L + 1)"),
        series: vec![
            segments("intact", intact, None, 1),
            segments("absent", absent, Some(4), 2),
            segments("broken", cut, Some(0), 2),
            segments("final crack", crack, Some(6), 3),
        ],
    }
}
