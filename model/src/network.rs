//! The state of one sample: which springs are intact, and which of them can carry
//! force (lie in a cluster joined to both bars).

use crate::geometry::{Lattice, SpringId, Terminal};
use crate::thresholds::Thresholds;
use std::sync::Arc;
use thiserror::Error;

/// A network that cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NetworkError {
    /// The threshold list does not have one value per spring.
    #[error("{given} thresholds given for {expected} springs")]
    ThresholdCount {
        /// Springs in the lattice.
        expected: usize,
        /// Thresholds given.
        given: usize,
    },
    /// An absent spring id is not a spring of the lattice.
    #[error("absent spring {0} does not exist")]
    UnknownSpring(SpringId),
}

/// What one call to [`Network::break_springs`] changed, in the terms a linear
/// backend needs.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Removal {
    /// Springs that broke in this call (active or not).
    pub broken: Vec<SpringId>,
    /// Springs that carried force before and no longer do: the broken active ones and
    /// the intact springs of clusters that just lost their path between the bars.
    /// Their stiffness leaves the system.
    pub deactivated_springs: Vec<SpringId>,
    /// Free nodes that just left the force-carrying cluster; a backend grounds them.
    pub detached_nodes: Vec<usize>,
}

impl Removal {
    /// True when the linear system did not change.
    pub fn leaves_system_unchanged(&self) -> bool {
        self.deactivated_springs.is_empty()
    }
}

/// One sample's network: lattice, thresholds, intact springs and connectivity.
///
/// A free node is *active* when its cluster (connected through intact springs between
/// free nodes) touches both bars; a spring is active when it is intact and both its
/// ends are active (bars count as active). Only active springs carry force, so a
/// detached cluster never reaches a solver.
#[derive(Debug, Clone)]
pub struct Network {
    lattice: Arc<Lattice>,
    thresholds: Arc<Thresholds>,
    intact: Vec<bool>,
    active_spring: Vec<bool>,
    active_node: Vec<bool>,
    spanning: bool,
    absent_at_start: usize,
    intact_count: usize,
}

impl Network {
    /// A network with the springs `absent` missing from the start.
    pub fn new(
        lattice: Arc<Lattice>,
        thresholds: Arc<Thresholds>,
        absent: &[SpringId],
    ) -> Result<Self, NetworkError> {
        let n = lattice.spring_count();
        if thresholds.values().len() != n {
            return Err(NetworkError::ThresholdCount {
                expected: n,
                given: thresholds.values().len(),
            });
        }
        let mut intact = vec![true; n];
        for &s in absent {
            *intact.get_mut(s).ok_or(NetworkError::UnknownSpring(s))? = false;
        }
        let intact_count = intact.iter().filter(|&&b| b).count();
        let mut network = Self {
            active_spring: vec![false; n],
            active_node: vec![false; lattice.node_count()],
            lattice,
            thresholds,
            intact,
            spanning: false,
            absent_at_start: n - intact_count,
            intact_count,
        };
        network.update_connectivity();
        Ok(network)
    }

    /// The lattice.
    pub fn lattice(&self) -> &Arc<Lattice> {
        &self.lattice
    }

    /// The thresholds.
    pub fn thresholds(&self) -> &Arc<Thresholds> {
        &self.thresholds
    }

    /// True while an intact path joins the two bars.
    pub fn is_spanning(&self) -> bool {
        self.spanning
    }

    /// Whether spring `s` is intact (not absent, not broken).
    pub fn is_intact(&self, s: SpringId) -> bool {
        self.intact[s]
    }

    /// Whether spring `s` can carry force.
    pub fn is_active_spring(&self, s: SpringId) -> bool {
        self.active_spring[s]
    }

    /// Whether a terminal is in the force-carrying cluster (bars always are while the
    /// network spans).
    pub fn is_active_terminal(&self, t: Terminal) -> bool {
        match t {
            Terminal::Node(n) => self.active_node[n],
            Terminal::Bottom | Terminal::Top => self.spanning,
        }
    }

    /// Springs absent before loading.
    pub fn absent_at_start(&self) -> usize {
        self.absent_at_start
    }

    /// Springs intact now.
    pub fn intact_count(&self) -> usize {
        self.intact_count
    }

    /// Springs absent or broken, as a mask (true = intact).
    pub fn intact_mask(&self) -> &[bool] {
        &self.intact
    }

    /// Breaks the given springs (each must be intact) and updates connectivity.
    pub fn break_springs(&mut self, springs: &[SpringId]) -> Removal {
        let was_active_spring = self.active_spring.clone();
        let was_active_node = self.active_node.clone();
        for &s in springs {
            debug_assert!(self.intact[s], "spring {s} broken twice");
            if self.intact[s] {
                self.intact[s] = false;
                self.intact_count -= 1;
            }
        }
        self.update_connectivity();
        let deactivated_springs = (0..self.intact.len())
            .filter(|&s| was_active_spring[s] && !self.active_spring[s])
            .collect();
        let detached_nodes = (0..self.active_node.len())
            .filter(|&n| was_active_node[n] && !self.active_node[n])
            .collect();
        Removal {
            broken: springs.to_vec(),
            deactivated_springs,
            detached_nodes,
        }
    }

    /// For every free node, whether its cluster (free nodes joined by intact springs)
    /// touches the bottom bar and the top bar. After rupture it tells the two sides of
    /// the crack apart.
    pub fn bar_contacts(&self) -> Vec<(bool, bool)> {
        let lattice = &self.lattice;
        let nodes = lattice.node_count();
        const UNSEEN: usize = usize::MAX;
        let mut cluster = vec![UNSEEN; nodes];
        let mut touches: Vec<(bool, bool)> = Vec::new();
        let mut stack = Vec::new();
        for start in 0..nodes {
            if cluster[start] != UNSEEN {
                continue;
            }
            let id = touches.len();
            let mut touch = (false, false);
            cluster[start] = id;
            stack.push(start);
            while let Some(n) = stack.pop() {
                for &s in lattice.incident(n) {
                    if !self.intact[s] {
                        continue;
                    }
                    let spring = lattice.spring(s);
                    let other = if spring.lower == Terminal::Node(n) {
                        spring.upper
                    } else {
                        spring.lower
                    };
                    match other {
                        Terminal::Bottom => touch.0 = true,
                        Terminal::Top => touch.1 = true,
                        Terminal::Node(m) => {
                            if cluster[m] == UNSEEN {
                                cluster[m] = id;
                                stack.push(m);
                            }
                        }
                    }
                }
            }
            touches.push(touch);
        }
        cluster.iter().map(|&c| touches[c]).collect()
    }

    /// Recomputes which nodes and springs belong to clusters touching both bars.
    fn update_connectivity(&mut self) {
        let contacts = self.bar_contacts();
        let mut spanning = false;
        for (n, &(bottom, top)) in contacts.iter().enumerate() {
            self.active_node[n] = bottom && top;
            spanning |= bottom && top;
        }
        self.spanning = spanning;
        let lattice = Arc::clone(&self.lattice);
        for (s, spring) in lattice.springs().iter().enumerate() {
            self.active_spring[s] = self.intact[s]
                && self.is_active_terminal(spring.lower)
                && self.is_active_terminal(spring.upper);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::LateralBoundary;

    fn network(width: usize, height: usize, absent: &[SpringId]) -> Network {
        let lattice = Arc::new(Lattice::square(width, height, LateralBoundary::Free).unwrap());
        let thresholds = Arc::new(Thresholds::homogeneous(lattice.spring_count(), 1.0).unwrap());
        Network::new(lattice, thresholds, absent).unwrap()
    }

    #[test]
    fn cutting_a_column_detaches_its_upper_part() {
        // 2 columns × 3 rows, free lateral: vertical ids 0..4 (col 0), 4..8 (col 1).
        let mut net = network(2, 3, &[]);
        assert!(net.is_spanning());
        let removal = net.break_springs(&[1]);
        // Column 0 still joins via the horizontal springs: nothing detaches.
        assert!(removal.detached_nodes.is_empty());
        assert_eq!(removal.deactivated_springs, vec![1]);
        // Cut every horizontal spring.
        let horizontal: Vec<_> = (8..11).collect();
        let removal = net.break_springs(&horizontal);
        assert!(net.is_spanning());
        // Node (0,0) now hangs from the bottom bar only, nodes (0,1), (0,2) from the top.
        assert_eq!(removal.detached_nodes, vec![0, 2, 4]);
        assert!(removal.deactivated_springs.contains(&0));
        assert!(!net.is_active_spring(0) && net.is_intact(0));
        let removal = net.break_springs(&[5]);
        assert!(!net.is_spanning());
        assert_eq!(removal.detached_nodes, vec![1, 3, 5]);
    }

    #[test]
    fn broken_from_the_start() {
        let net = network(1, 4, &[2]);
        assert!(!net.is_spanning());
        assert_eq!(net.absent_at_start(), 1);
        assert!((0..5).all(|s| !net.is_active_spring(s)));
    }
}
