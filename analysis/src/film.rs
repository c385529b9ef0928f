//! A film of one thermal run (`lifetime --film FILE`): frames of the network as in the
//! crack pictures ([`crate::pictures`]) — springs turning from grey to blue as they
//! break, the final crack black in the last frame — beside the creep curve advancing
//! with time, the whole run's curve faint behind it.

use crate::figure::{Axis, Figure, Panel, Series};
use crate::pictures::picture;
use thermofrac_model::{Network, TracedStep};

/// One run as a film needs it: the network at load and every event with the springs
/// its step broke.
pub struct Run<'a> {
    /// The network before any break.
    pub initial: &'a Network,
    /// The run's events, in order (the first the state at load).
    pub steps: &'a [TracedStep],
}

/// The film's frames: `count` states evenly spaced in the run's events (the state at
/// load first, the ruptured network with its crack last; every event gets a frame in a
/// run of fewer events), each a two-panel figure.
pub fn frames(run: &Run<'_>, count: usize) -> Vec<Figure> {
    let steps = run.steps;
    let total: u64 = steps.iter().map(|(e, _)| e.thermal + e.overload).sum();
    let lifetime = steps.last().map_or(1.0, |(e, _)| e.time.max(1.0));
    let initial_strain = steps.first().map_or(1.0, |(e, _)| e.strain);
    // The creep curve before rupture, ε/ε0 against t/τ (the rupturing step's strain is
    // infinite).
    let curve: Vec<(f64, f64)> = steps
        .iter()
        .filter(|(e, _)| e.strain.is_finite())
        .map(|(e, _)| (e.time / lifetime, e.strain / initial_strain))
        .collect();
    let count = count.clamp(2, steps.len().max(2));
    let mut network = run.initial.clone();
    let mut broken = 0u64;
    let mut next = 0usize;
    let mut figures = Vec::with_capacity(count);
    for k in 0..count {
        let last = k + 1 == count;
        // The events shown: up to event `k (n − 1)/(count − 1)`, all of them last.
        let upto = if last {
            steps.len()
        } else {
            k * steps.len().saturating_sub(1) / (count - 1) + 1
        };
        while next < upto {
            let (e, springs) = &steps[next];
            network.break_springs(springs);
            broken += e.thermal + e.overload;
            next += 1;
        }
        let time = next.checked_sub(1).map_or(0.0, |i| steps[i].0.time);
        let title = format!(
            "step {time:.0} of {lifetime:.0}: {broken} of {total} springs broken{}",
            if last { ", ruptured" } else { "" }
        );
        let shown: Vec<(f64, f64)> = curve
            .iter()
            .copied()
            .take_while(|&(u, _)| u <= time / lifetime)
            .collect();
        let now = shown.last().copied().into_iter().collect();
        figures.push(Figure {
            name: format!("frame_{k:03}"),
            caption: String::new(),
            panels: vec![
                picture(run.initial, &network, title, last),
                Panel {
                    title: "creep curve".into(),
                    x: Axis::linear("t/τ"),
                    y: Axis::linear("strain ε/ε0"),
                    series: vec![
                        Series {
                            colour: None,
                            ..Series::line("whole run", curve.clone(), 0)
                        },
                        Series::line("so far", shown, 0),
                        Series::points("now", now, None, 1),
                    ],
                },
            ],
            columns: 2,
        });
    }
    figures
}
