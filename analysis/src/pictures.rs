//! Pictures of a network by what became of its springs (the crack pictures, the 3D
//! slices, the frames of a film): intact grey, absent orange, broken blue, the final
//! crack black, each spring a segment at its place in the lattice.

use crate::figure::{Axis, Panel, Series, Style};
use thermofrac_model::{Network, Orientation, SpringId, Terminal};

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

/// The whole 2D network titled `title`: every spring at its place, drawn by what became of it.
pub fn picture(initial: &Network, broken: &Network, title: String, crack: bool) -> Panel {
    let lattice = broken.lattice();
    drawing(
        initial,
        broken,
        (title, crack),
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
pub fn slice(initial: &Network, broken: &Network, across_y: bool, index: usize) -> Panel {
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
        (format!("slice {plane} = {index}"), true),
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
/// absent orange, broken blue and, with `crack` (a ruptured network), the final crack
/// (broken springs joining the bottom side to the top side) black.
fn drawing(
    initial: &Network,
    broken: &Network,
    (title, crack): (String, bool),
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
    let (mut intact, mut absent, mut cut, mut cracked) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (s, spring) in lattice.springs().iter().enumerate() {
        let Some([a, b]) = place(s) else {
            continue;
        };
        let (sa, sb) = (side(spring.lower), side(spring.upper));
        let separates = (sa.0 && sb.1) || (sa.1 && sb.0);
        let target = if broken.is_intact(s) {
            &mut intact
        } else if separates && crack {
            &mut cracked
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
            segments("final crack", cracked, Some(6), 3),
        ],
    }
}
