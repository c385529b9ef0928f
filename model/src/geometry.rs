//! Lattice geometry: a two-terminal spring graph between a fixed bottom bar and a
//! loaded top bar.
//!
//! Everything downstream (connectivity, assembly, observables, dynamics) works on the
//! generic [`Lattice`] graph, so a new geometry (a 3D cubic lattice, a mean-field
//! bundle) only has to build one. [`Lattice::square`] builds the paper's 2D square
//! lattice of docs/src/model.md.

use serde::Serialize;
use thiserror::Error;

/// Index of a spring; stable for the lifetime of a lattice.
pub type SpringId = usize;

/// One end of a spring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Terminal {
    /// A free node with one scalar (antiplane) displacement.
    Node(usize),
    /// The rigid bottom bar, held at `u = 0`.
    Bottom,
    /// The rigid top bar: one unknown displacement `U`, pulled by the total load.
    Top,
}

/// Orientation of a spring relative to the load axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Orientation {
    /// Along the load (between rows, or to a bar).
    Vertical,
    /// Across the load (within a row).
    Horizontal,
}

/// A spring of unit stiffness between two terminals; `lower` is nearer the bottom bar,
/// so the force `u(upper) − u(lower)` is positive in tension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Spring {
    /// End nearer the bottom bar.
    pub lower: Terminal,
    /// End nearer the top bar.
    pub upper: Terminal,
    /// Vertical or horizontal.
    pub orientation: Orientation,
}

/// Lateral boundary condition of the square lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LateralBoundary {
    /// Column `Lx−1` is joined to column `0` (the default).
    #[default]
    Periodic,
    /// No springs across the lateral edges.
    Free,
}

crate::named_enum!(LateralBoundary {
    Periodic => "periodic",
    Free => "free",
});

/// Why a geometry was rejected.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GeometryError {
    /// A dimension is too small to make a network.
    #[error("{name} = {value} is too small: it must be at least {min}")]
    TooSmall {
        /// The dimension's name (`Lx`, `Ly`).
        name: &'static str,
        /// The value given.
        value: usize,
        /// The smallest value allowed.
        min: usize,
    },
    /// A dimension is too large for the index types used.
    #[error("{name} = {value} is too large: it must be at most {max}")]
    TooLarge {
        /// The dimension's name.
        name: &'static str,
        /// The value given.
        value: usize,
        /// The largest value allowed.
        max: usize,
    },
}

/// Largest lattice side accepted (keeps node and spring counts far below `u32`).
pub const MAX_SIDE: usize = 8192;

/// Most fibres of a bundle (about 100 bytes each while a sample runs).
pub const MAX_FIBRES: usize = 100_000_000;

/// The spring network's geometry (docs/src/model.md: the paper's lattice, and the extensions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Geometry {
    /// The 2D square lattice of the paper (the default).
    #[default]
    Square,
    /// The equal-load-sharing fibre bundle: `N` fibres in parallel between the bars,
    /// no free nodes (the lattice with no rows).
    Bundle,
    /// The 3D simple cubic lattice (docs/src/model.md, "3D cubic lattice"): load along the
    /// height, the lateral boundary in both lateral directions.
    Cubic,
}

crate::named_enum!(Geometry {
    Square => "square",
    Bundle => "bundle",
    Cubic => "cubic",
});

impl Geometry {
    /// The second lateral side of an `L`-sized lattice of this geometry: `L` for a
    /// cubic lattice (`L × L × L`), 1 for the others.
    pub const fn depth_of(self, size: usize) -> usize {
        match self {
            Geometry::Cubic => size,
            Geometry::Square | Geometry::Bundle => 1,
        }
    }
}

/// Largest side of a cubic lattice (10⁹ free nodes at most, far below `u32`).
pub const MAX_CUBIC_SIDE: usize = 1024;

/// The spring graph of a sample before porosity: nodes, springs, incidence, and the
/// two numbers that turn a displacement into strain and a per-column force into the
/// total load.
#[derive(Debug, Clone)]
pub struct Lattice {
    description: String,
    node_count: usize,
    springs: Vec<Spring>,
    /// CSR incidence: springs touching node `i` are
    /// `incident[incident_ptr[i]..incident_ptr[i + 1]]`.
    incident_ptr: Vec<usize>,
    incident: Vec<SpringId>,
    load_columns: usize,
    bar_separation: usize,
    width: usize,
    /// Nodes along the second lateral direction (1 in 2D).
    depth: usize,
    height: usize,
}

impl Lattice {
    /// The 2D square lattice of docs/src/model.md: `width × height` free nodes, `height + 1`
    /// vertical springs per column (bar springs included) and horizontal springs in
    /// each row, periodic or free across the lateral edges.
    ///
    /// Spring ids: first the vertical springs, column by column from the bottom bar
    /// (`id = i (Ly + 1) + j`, `j = 0` the bottom-bar spring), then the horizontal
    /// springs row by row (`id = n_v + j·n_per_row + i`, spring `(i, j)–(i+1, j)`).
    // One function: the numbering every other module indexes by, read in one place.
    pub fn square(
        width: usize,
        height: usize,
        lateral: LateralBoundary,
    ) -> Result<Self, GeometryError> {
        let min_width = match lateral {
            LateralBoundary::Periodic => 3,
            LateralBoundary::Free => 1,
        };
        if width < min_width {
            return Err(GeometryError::TooSmall {
                name: "Lx",
                value: width,
                min: min_width,
            });
        }
        if height < 1 {
            return Err(GeometryError::TooSmall {
                name: "Ly",
                value: height,
                min: 1,
            });
        }
        for (name, value) in [("Lx", width), ("Ly", height)] {
            if value > MAX_SIDE {
                return Err(GeometryError::TooLarge {
                    name,
                    value,
                    max: MAX_SIDE,
                });
            }
        }
        let node = |i: usize, j: usize| Terminal::Node(j * width + i);
        let mut springs = Vec::new();
        for i in 0..width {
            for j in 0..=height {
                let lower = if j == 0 {
                    Terminal::Bottom
                } else {
                    node(i, j - 1)
                };
                let upper = if j == height {
                    Terminal::Top
                } else {
                    node(i, j)
                };
                springs.push(Spring {
                    lower,
                    upper,
                    orientation: Orientation::Vertical,
                });
            }
        }
        let per_row = match lateral {
            LateralBoundary::Periodic => width,
            LateralBoundary::Free => width - 1,
        };
        for j in 0..height {
            for i in 0..per_row {
                springs.push(Spring {
                    lower: node(i, j),
                    upper: node((i + 1) % width, j),
                    orientation: Orientation::Horizontal,
                });
            }
        }
        let description = format!(
            "square {width}x{height}, {} lateral boundary",
            match lateral {
                LateralBoundary::Periodic => "periodic",
                LateralBoundary::Free => "free",
            }
        );
        Ok(Self::from_springs(
            description,
            width * height,
            springs,
            width,
            height + 1,
            (width, height),
        ))
    }

    /// The equal-load-sharing bundle of docs/src/model.md: `fibres` springs in parallel from the
    /// bottom bar to the top bar, no free nodes; the load is `F0 · fibres`, so `F0` is
    /// the force per fibre of the intact bundle. Spring id = fibre index.
    pub fn bundle(fibres: usize) -> Result<Self, GeometryError> {
        if fibres < 1 {
            return Err(GeometryError::TooSmall {
                name: "N",
                value: fibres,
                min: 1,
            });
        }
        if fibres > MAX_FIBRES {
            return Err(GeometryError::TooLarge {
                name: "N",
                value: fibres,
                max: MAX_FIBRES,
            });
        }
        let fibre = Spring {
            lower: Terminal::Bottom,
            upper: Terminal::Top,
            orientation: Orientation::Vertical,
        };
        Ok(Self::from_springs(
            format!("bundle of {fibres} fibres (equal load sharing)"),
            0,
            vec![fibre; fibres],
            fibres,
            1,
            (fibres, 0),
        ))
    }

    /// The 3D simple cubic lattice of docs/src/model.md: `width × depth × height` free nodes
    /// (`Lx × Ly × Lz`, load along the height), `height + 1` vertical springs per
    /// column `(i, j)` (bar springs included), and in every layer the springs along `x`
    /// and along `y`, periodic or free across the lateral edges in both directions.
    ///
    /// Node `(i, j, k)` is `(k Ly + j) Lx + i`. Spring ids: first the vertical springs,
    /// column `c = j Lx + i` by column from the bottom bar (`id = c (Lz + 1) + k`), then
    /// the `x` springs layer by layer (`(i, j, k)–(i+1, j, k)`), then the `y` springs
    /// (`(i, j, k)–(i, j+1, k)`).
    // One function: the numbering every other module indexes by, read in one place.
    pub fn cubic(
        width: usize,
        depth: usize,
        height: usize,
        lateral: LateralBoundary,
    ) -> Result<Self, GeometryError> {
        let least = match lateral {
            LateralBoundary::Periodic => 3,
            LateralBoundary::Free => 1,
        };
        for (name, value, min) in [
            ("Lx", width, least),
            ("Ly", depth, least),
            ("Lz", height, 1),
        ] {
            if value < min {
                return Err(GeometryError::TooSmall { name, value, min });
            }
            if value > MAX_CUBIC_SIDE {
                return Err(GeometryError::TooLarge {
                    name,
                    value,
                    max: MAX_CUBIC_SIDE,
                });
            }
        }
        let node = |i: usize, j: usize, k: usize| Terminal::Node((k * depth + j) * width + i);
        let mut springs = Vec::new();
        for j in 0..depth {
            for i in 0..width {
                for k in 0..=height {
                    springs.push(Spring {
                        lower: if k == 0 {
                            Terminal::Bottom
                        } else {
                            node(i, j, k - 1)
                        },
                        upper: if k == height {
                            Terminal::Top
                        } else {
                            node(i, j, k)
                        },
                        orientation: Orientation::Vertical,
                    });
                }
            }
        }
        let across = |n: usize| match lateral {
            LateralBoundary::Periodic => n,
            LateralBoundary::Free => n - 1,
        };
        for k in 0..height {
            for j in 0..depth {
                for i in 0..across(width) {
                    springs.push(Spring {
                        lower: node(i, j, k),
                        upper: node((i + 1) % width, j, k),
                        orientation: Orientation::Horizontal,
                    });
                }
            }
        }
        for k in 0..height {
            for j in 0..across(depth) {
                for i in 0..width {
                    springs.push(Spring {
                        lower: node(i, j, k),
                        upper: node(i, (j + 1) % depth, k),
                        orientation: Orientation::Horizontal,
                    });
                }
            }
        }
        let mut lattice = Self::from_springs(
            format!(
                "cubic {width}x{depth}x{height}, {} lateral boundary",
                lateral.name()
            ),
            width * depth * height,
            springs,
            width * depth,
            height + 1,
            (width, height),
        );
        lattice.depth = depth;
        Ok(lattice)
    }

    /// Whether this is a fibre bundle (no free nodes: every intact spring carries the
    /// same force).
    pub fn is_bundle(&self) -> bool {
        self.node_count == 0
    }

    /// Builds a lattice from any spring list. `load_columns` multiplies the
    /// per-column force `F0` into the total load; `bar_separation` divides the top-bar
    /// displacement into the strain.
    fn from_springs(
        description: String,
        node_count: usize,
        springs: Vec<Spring>,
        load_columns: usize,
        bar_separation: usize,
        (width, height): (usize, usize),
    ) -> Self {
        let mut degree = vec![0usize; node_count + 1];
        for spring in &springs {
            for t in [spring.lower, spring.upper] {
                if let Terminal::Node(n) = t {
                    degree[n + 1] += 1;
                }
            }
        }
        for n in 0..node_count {
            degree[n + 1] += degree[n];
        }
        let incident_ptr = degree;
        let mut fill = incident_ptr.clone();
        let mut incident = vec![0; incident_ptr[node_count]];
        for (id, spring) in springs.iter().enumerate() {
            for t in [spring.lower, spring.upper] {
                if let Terminal::Node(n) = t {
                    incident[fill[n]] = id;
                    fill[n] += 1;
                }
            }
        }
        Self {
            description,
            node_count,
            springs,
            incident_ptr,
            incident,
            load_columns,
            bar_separation,
            width,
            depth: 1,
            height,
        }
    }

    /// A short human description, e.g. `square 50x50, periodic lateral boundary`.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// Number of free nodes.
    pub fn node_count(&self) -> usize {
        self.node_count
    }

    /// Number of springs `N` (before porosity).
    pub fn spring_count(&self) -> usize {
        self.springs.len()
    }

    /// All springs, indexed by [`SpringId`].
    pub fn springs(&self) -> &[Spring] {
        &self.springs
    }

    /// One spring.
    pub fn spring(&self, id: SpringId) -> &Spring {
        &self.springs[id]
    }

    /// Springs touching free node `node`.
    pub fn incident(&self, node: usize) -> &[SpringId] {
        &self.incident[self.incident_ptr[node]..self.incident_ptr[node + 1]]
    }

    /// Number of load-carrying columns: the total load is `F0 · load_columns`.
    pub fn load_columns(&self) -> usize {
        self.load_columns
    }

    /// Number of springs in series between the bars: strain is `U / bar_separation`.
    pub fn bar_separation(&self) -> usize {
        self.bar_separation
    }

    /// Width `Lx` (nodes per row).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height `Ly` (rows of free nodes; `Lz`, the layers, of a cubic lattice).
    pub fn height(&self) -> usize {
        self.height
    }

    /// Nodes along the second lateral direction (`Ly` of a cubic lattice; 1 in 2D).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Position `(column, row)` of a free node of a square lattice; used for drawing.
    pub fn node_position(&self, node: usize) -> (usize, usize) {
        (node % self.width, node / self.width)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_counts_match_model() {
        let periodic = Lattice::square(5, 4, LateralBoundary::Periodic).unwrap();
        assert_eq!(periodic.spring_count(), 5 * 5 + 5 * 4);
        let free = Lattice::square(5, 4, LateralBoundary::Free).unwrap();
        assert_eq!(free.spring_count(), 5 * 5 + 4 * 4);
        assert_eq!(free.node_count(), 20);
        assert_eq!(free.load_columns(), 5);
        assert_eq!(free.bar_separation(), 5);
    }

    #[test]
    fn vertical_ids_follow_columns() {
        let l = Lattice::square(3, 2, LateralBoundary::Periodic).unwrap();
        assert_eq!(l.spring(0).lower, Terminal::Bottom);
        assert_eq!(l.spring(0).upper, Terminal::Node(0));
        assert_eq!(l.spring(2).upper, Terminal::Top);
        assert_eq!(l.spring(3).lower, Terminal::Bottom);
        assert_eq!(l.spring(3).upper, Terminal::Node(1));
        let wrap = l.spring(9 + 2);
        assert_eq!(
            (wrap.lower, wrap.upper),
            (Terminal::Node(2), Terminal::Node(0))
        );
        assert_eq!(l.incident(0).len(), 4);
    }

    #[test]
    fn cubic_counts_match_model() {
        // Periodic: Lx Ly (Lz + 1) vertical, Lx Ly Lz along x and along y.
        let l = Lattice::cubic(4, 3, 5, LateralBoundary::Periodic).unwrap();
        assert_eq!(l.spring_count(), 4 * 3 * 6 + 2 * 4 * 3 * 5);
        assert_eq!(
            (l.node_count(), l.load_columns(), l.bar_separation()),
            (60, 12, 6)
        );
        // Free: (Lx − 1) Ly Lz along x, Lx (Ly − 1) Lz along y.
        let f = Lattice::cubic(4, 3, 5, LateralBoundary::Free).unwrap();
        assert_eq!(f.spring_count(), 4 * 3 * 6 + 3 * 3 * 5 + 4 * 2 * 5);
        // Every interior node of a periodic lattice has six springs; vertical ids run
        // along a column from the bottom bar.
        assert!((0..l.node_count()).all(|n| l.incident(n).len() == 6));
        assert_eq!(l.spring(0).lower, Terminal::Bottom);
        assert_eq!(l.spring(5).upper, Terminal::Top);
        assert_eq!(l.spring(6).upper, Terminal::Node(1));
        assert!(Lattice::cubic(2, 3, 3, LateralBoundary::Periodic).is_err());
        assert!(Lattice::cubic(3, 3, 0, LateralBoundary::Free).is_err());
        assert!(Lattice::cubic(1, 1, 3, LateralBoundary::Free).is_ok());
        assert!(Lattice::cubic(MAX_CUBIC_SIDE + 1, 3, 3, LateralBoundary::Free).is_err());
    }

    #[test]
    fn rejects_degenerate_geometries() {
        assert!(matches!(
            Lattice::square(2, 5, LateralBoundary::Periodic),
            Err(GeometryError::TooSmall { name: "Lx", .. })
        ));
        assert!(Lattice::square(1, 5, LateralBoundary::Free).is_ok());
        assert!(Lattice::square(5, 0, LateralBoundary::Free).is_err());
        assert!(Lattice::square(MAX_SIDE + 1, 3, LateralBoundary::Free).is_err());
    }
}
