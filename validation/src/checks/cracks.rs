//! Pictures of broken networks, one per porosity: intact, absent and broken springs,
//! and the final crack (the missing springs that join the bottom side to the top side).

use super::context::{Check, Checked, Context};
use crate::error::ValidationError;
use crate::profile::Profile;
use crate::sampling::{self, Load, Runner};
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series, Style};
use thermofrac_model::BreakingCriterion;
use thermofrac_model::{Dynamics, Network, Orientation, SpringId, Terminal};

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

/// A spring drawn as a segment `(a, b)`; a periodic wrap spring (longer than one
/// spacing across) becomes a stub off the right edge.
fn segment(a: (f64, f64), b: (f64, f64), orientation: Orientation) -> [(f64, f64); 2] {
    if orientation == Orientation::Horizontal && (b.0 - a.0).abs() > 1.0 {
        [a, (a.0.max(b.0) + 1.0, a.1)]
    } else {
        [a, b]
    }
}

/// The whole 2D network: every spring at its place.
fn picture(initial: &Network, broken: &Network, porosity: f64) -> Panel {
    let lattice = broken.lattice();
    drawing(
        initial,
        broken,
        format!("Broken network, Φ = {:.0}%", 100.0 * porosity),
        "column i (lattice spacings)",
        |s| {
            let spring = lattice.spring(s);
            let column = match (spring.lower, spring.upper) {
                (Terminal::Node(n), _) | (_, Terminal::Node(n)) => {
                    lattice.node_position(n).0 as f64
                }
                _ => 0.0,
            };
            Some(segment(
                position(broken, spring.lower, column),
                position(broken, spring.upper, column),
                spring.orientation,
            ))
        },
    )
}

/// A vertical slice of a cubic network: the plane `y = index` (`across_y` false: the
/// `x`–`z` plane) or `x = index`, with the springs lying in it, drawn as in 2D (the
/// slice's lateral coordinate across, height up, bars at 0 and `Lz + 1`).
pub(crate) fn slice(initial: &Network, broken: &Network, across_y: bool, index: usize) -> Panel {
    let lattice = broken.lattice();
    let (lx, ly) = (lattice.width(), lattice.depth());
    // Node (i, j, k) → (lateral coordinate in the slice, its other one, layer k).
    let coordinates = |n: usize| {
        let (i, j, k) = (n % lx, (n / lx) % ly, n / (lx * ly));
        if across_y { (j, i, k) } else { (i, j, k) }
    };
    let top = lattice.height() as f64 + 1.0;
    let (plane, axis) = if across_y { ("x", "y") } else { ("y", "x") };
    drawing(
        initial,
        broken,
        format!("slice {plane} = {index}"),
        &format!("{axis} (lattice spacings)"),
        |s| {
            let spring = lattice.spring(s);
            let place = |t: Terminal, other: Terminal| match (t, other) {
                (Terminal::Node(n), _) => coordinates(n),
                (Terminal::Bottom, Terminal::Node(m)) => {
                    let (a, b, _) = coordinates(m);
                    (a, b, usize::MAX)
                }
                (Terminal::Top, Terminal::Node(m)) => {
                    let (a, b, _) = coordinates(m);
                    (a, b, usize::MAX - 1)
                }
                _ => (0, usize::MAX, 0),
            };
            let (a, b) = (
                place(spring.lower, spring.upper),
                place(spring.upper, spring.lower),
            );
            if a.1 != index || b.1 != index {
                return None;
            }
            let height = |k: usize| match k {
                usize::MAX => 0.0,
                k if k == usize::MAX - 1 => top,
                k => k as f64 + 1.0,
            };
            Some(segment(
                (a.0 as f64, height(a.2)),
                (b.0 as f64, height(b.2)),
                spring.orientation,
            ))
        },
    )
}

/// Draws the springs `place` puts in the picture, by what became of them: intact grey,
/// absent orange, broken blue, the final crack (broken springs joining the bottom
/// side to the top side) black.
fn drawing(
    initial: &Network,
    broken: &Network,
    title: String,
    x_label: &str,
    place: impl Fn(SpringId) -> Option<[(f64, f64); 2]>,
) -> Panel {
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
        let Some([a, b]) = place(s) else {
            continue;
        };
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
        title,
        x: Axis::linear(x_label),
        y: Axis::linear("height (lattice spacings; bars at 0 and L + 1)"),
        series: vec![
            segments("intact", intact, None, 1),
            segments("absent", absent, Some(4), 2),
            segments("broken", cut, Some(0), 2),
            segments("final crack", crack, Some(6), 3),
        ],
    }
}
