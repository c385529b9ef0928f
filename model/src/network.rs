//! The state of one sample: which springs are intact, and which of them can carry
//! force (lie in a cluster joined to both bars).

use crate::geometry::{Lattice, SpringId, Terminal};
use crate::stiffness::Stiffnesses;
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
    /// The stiffness list does not have one value per spring.
    #[error("{given} stiffnesses given for {expected} springs")]
    StiffnessCount {
        /// Springs in the lattice.
        expected: usize,
        /// Stiffnesses given.
        given: usize,
    },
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
    /// `None`: every spring has `k = 1`.
    stiffnesses: Option<Arc<Stiffnesses>>,
    intact: Vec<bool>,
    active_spring: Vec<bool>,
    active_node: Vec<bool>,
    spanning: bool,
    /// Whether a cluster of free nodes touches both bars.
    nodes_span: bool,
    /// Intact springs joining the two bars directly (a bundle's fibres).
    bridges: usize,
    absent_at_start: usize,
    intact_count: usize,
    search: Search,
}

/// Whether a spring joins the two bars directly.
fn is_bridge(spring: &crate::geometry::Spring) -> bool {
    !matches!(spring.lower, Terminal::Node(_)) && !matches!(spring.upper, Terminal::Node(_))
}

/// Scratch of the local connectivity search in [`Network::break_springs`]: a stamp per
/// node (`2 · generation + side`) and the two frontiers.
#[derive(Debug, Clone, Default)]
struct Search {
    stamp: Vec<u64>,
    generation: u64,
    frontier: [Vec<usize>; 2],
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
            stiffnesses: None,
            intact,
            spanning: false,
            nodes_span: false,
            bridges: 0,
            absent_at_start: n - intact_count,
            intact_count,
            search: Search::default(),
        };
        network.bridges = (0..n)
            .filter(|&s| network.intact[s] && is_bridge(network.lattice.spring(s)))
            .count();
        network.update_connectivity();
        Ok(network)
    }

    /// The same network with spring stiffnesses `stiffnesses` (one per spring id)
    /// instead of 1.
    pub fn with_stiffnesses(mut self, stiffnesses: Arc<Stiffnesses>) -> Result<Self, NetworkError> {
        let expected = self.lattice.spring_count();
        if stiffnesses.values().len() != expected {
            return Err(NetworkError::StiffnessCount {
                expected,
                given: stiffnesses.values().len(),
            });
        }
        self.stiffnesses = Some(stiffnesses);
        Ok(self)
    }

    /// The lattice.
    pub fn lattice(&self) -> &Arc<Lattice> {
        &self.lattice
    }

    /// The stiffnesses, when they are not all 1.
    pub fn stiffnesses(&self) -> Option<&Arc<Stiffnesses>> {
        self.stiffnesses.as_ref()
    }

    /// Stiffness `k_s` of spring `s`.
    pub fn stiffness(&self, s: SpringId) -> f64 {
        self.stiffnesses.as_ref().map_or(1.0, |k| k.get(s))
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

    /// [`is_active_spring`](Self::is_active_spring) of every spring, by id.
    pub fn active_mask(&self) -> &[bool] {
        &self.active_spring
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
    ///
    /// When the two ends of every broken spring are still joined by intact springs
    /// (found by a local search from both ends, the usual case), no cluster changed
    /// and only the broken springs leave the system; otherwise the clusters are
    /// recomputed.
    pub fn break_springs(&mut self, springs: &[SpringId]) -> Removal {
        let lattice = Arc::clone(&self.lattice);
        for &s in springs {
            debug_assert!(self.intact[s], "spring {s} broken twice");
            if self.intact[s] {
                self.intact[s] = false;
                self.intact_count -= 1;
                if is_bridge(lattice.spring(s)) {
                    self.bridges -= 1;
                }
            }
        }
        // A bridge joins no clusters: removing one changes nothing while the bars stay
        // joined (by another bridge or a cluster).
        let unchanged = !self.spanning
            || springs.iter().all(|&s| {
                let spring = lattice.spring(s);
                if is_bridge(spring) {
                    self.bridges > 0 || self.nodes_span
                } else {
                    self.still_joined(spring.lower, spring.upper)
                }
            });
        if unchanged {
            // Marking springs broken does not touch the activity masks yet.
            let mut deactivated_springs: Vec<SpringId> = springs
                .iter()
                .copied()
                .filter(|&s| self.active_spring[s])
                .collect();
            deactivated_springs.sort_unstable();
            deactivated_springs.dedup();
            for &s in &deactivated_springs {
                self.active_spring[s] = false;
            }
            return Removal {
                broken: springs.to_vec(),
                deactivated_springs,
                detached_nodes: Vec::new(),
            };
        }
        let was_active_spring = self.active_spring.clone();
        let was_active_node = self.active_node.clone();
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

    /// Whether the ends `a` and `b` of a removed spring are still joined: two free nodes
    /// by a path of intact springs through free nodes, a node and a bar by its cluster
    /// still touching that bar. Then no cluster and no contact changed. Searches from
    /// both ends in turn, one node at a time, and stops when the searches meet or one
    /// has exhausted its cluster, so it costs about the smaller of the two sides.
    fn still_joined(&mut self, a: Terminal, b: Terminal) -> bool {
        if !matches!(a, Terminal::Node(_)) && !matches!(b, Terminal::Node(_)) {
            return false;
        }
        let lattice = Arc::clone(&self.lattice);
        let search = &mut self.search;
        if search.stamp.len() != lattice.node_count() {
            search.stamp = vec![0; lattice.node_count()];
        }
        search.generation += 1;
        let mark = |side: usize| 2 * search.generation + side as u64;
        // Bars reached per side: (bottom, top).
        let mut bars = [(false, false); 2];
        let mut heads = [0usize; 2];
        for (side, t) in [a, b].into_iter().enumerate() {
            search.frontier[side].clear();
            match t {
                Terminal::Node(n) => {
                    search.stamp[n] = mark(side);
                    search.frontier[side].push(n);
                }
                Terminal::Bottom => bars[side].0 = true,
                Terminal::Top => bars[side].1 = true,
            }
        }
        // Clusters are of free nodes: two node ends are joined only through free nodes
        // (a bar reached by both would join different clusters). A bar end is joined
        // when the node end's cluster still touches that bar.
        let shares_bar = |bars: &[(bool, bool); 2]| {
            let bar_end = !matches!(a, Terminal::Node(_)) || !matches!(b, Terminal::Node(_));
            bar_end && ((bars[0].0 && bars[1].0) || (bars[0].1 && bars[1].1))
        };
        loop {
            for side in 0..2 {
                let other = 1 - side;
                // A bar end alone has nothing to expand: it waits for the other side.
                if search.frontier[side].is_empty() && !matches!([a, b][side], Terminal::Node(_)) {
                    continue;
                }
                let Some(&n) = search.frontier[side].get(heads[side]) else {
                    return false;
                };
                heads[side] += 1;
                for &s in lattice.incident(n) {
                    if !self.intact[s] {
                        continue;
                    }
                    let spring = lattice.spring(s);
                    let next = if spring.lower == Terminal::Node(n) {
                        spring.upper
                    } else {
                        spring.lower
                    };
                    match next {
                        Terminal::Bottom => bars[side].0 = true,
                        Terminal::Top => bars[side].1 = true,
                        Terminal::Node(m) => {
                            let stamp = search.stamp[m];
                            if stamp == mark(other) {
                                return true;
                            }
                            if stamp != mark(side) {
                                search.stamp[m] = mark(side);
                                search.frontier[side].push(m);
                            }
                        }
                    }
                }
                if shares_bar(&bars) {
                    return true;
                }
            }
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
        self.nodes_span = spanning;
        self.spanning = spanning || self.bridges > 0;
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
    fn local_search_gives_the_same_clusters_as_recomputing() {
        use rand::{Rng, SeedableRng};
        for (w, h, lateral) in [
            (6, 5, LateralBoundary::Free),
            (8, 8, LateralBoundary::Periodic),
        ] {
            let lattice = Arc::new(Lattice::square(w, h, lateral).unwrap());
            let thresholds =
                Arc::new(Thresholds::homogeneous(lattice.spring_count(), 1.0).unwrap());
            for seed in 0..20 {
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                let mut net =
                    Network::new(Arc::clone(&lattice), Arc::clone(&thresholds), &[]).unwrap();
                while net.intact_count() > 0 {
                    let intact: Vec<SpringId> = (0..lattice.spring_count())
                        .filter(|&s| net.is_intact(s))
                        .collect();
                    let batch: Vec<SpringId> = if rng.random_bool(0.2) && intact.len() > 2 {
                        vec![intact[0], intact[intact.len() - 1]]
                    } else {
                        vec![intact[rng.random_range(0..intact.len())]]
                    };
                    let before = net.clone();
                    let removal = net.break_springs(&batch);
                    let absent: Vec<SpringId> = (0..lattice.spring_count())
                        .filter(|&s| !net.is_intact(s))
                        .collect();
                    let fresh =
                        Network::new(Arc::clone(&lattice), Arc::clone(&thresholds), &absent)
                            .unwrap();
                    assert_eq!(net.active_spring, fresh.active_spring, "seed {seed}");
                    assert_eq!(net.active_node, fresh.active_node, "seed {seed}");
                    assert_eq!(net.spanning, fresh.spanning, "seed {seed}");
                    let deactivated: Vec<SpringId> = (0..lattice.spring_count())
                        .filter(|&s| before.active_spring[s] && !fresh.active_spring[s])
                        .collect();
                    assert_eq!(removal.deactivated_springs, deactivated, "seed {seed}");
                    let detached: Vec<usize> = (0..lattice.node_count())
                        .filter(|&n| before.active_node[n] && !fresh.active_node[n])
                        .collect();
                    assert_eq!(removal.detached_nodes, detached, "seed {seed}");
                }
            }
        }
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
