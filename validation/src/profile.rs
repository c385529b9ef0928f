//! The two validation profiles: `quick` (small lattices and ensembles, run by CI) and
//! `full` (the paper's sizes and statistics).

use serde::Serialize;

/// Sizes and sample counts of one validation run.
#[derive(Debug, Clone, Serialize)]
pub struct Profile {
    /// `quick` or `full`.
    pub name: &'static str,
    /// Lattice side of Fig. 1 (the paper: 100).
    pub elastic_side: usize,
    /// Runs per porosity in Fig. 1 (the paper: 100).
    pub elastic_runs: usize,
    /// Lattice side of the lifetime figures (the paper: 50).
    pub lifetime_side: usize,
    /// Runs per porosity of the plastic-bound check (at the lifetime side).
    pub plastic_runs: usize,
    /// Runs per lifetime point (Figs. 2–4 and homogenisation).
    pub lifetime_runs: usize,
    /// Relative standard error of `⟨τ⟩` to reach per point by topping up runs
    /// (`None`: no top-up).
    pub lifetime_stderr: Option<f64>,
    /// Targets of `(F_c − F0)²/(2E k_BT)` per temperature and porosity.
    pub targets: Vec<f64>,
    /// Runs per porosity and ensemble in Fig. 5.
    pub distribution_runs: usize,
    /// Runs per point in Fig. 7 (the paper: 10).
    pub precursor_runs: usize,
    /// Lattice sides of the single-missing-spring anchor.
    pub defect_sides: Vec<usize>,
    /// Runs per dynamics in the stepped-vs-event anchor.
    pub dynamics_runs: usize,
    /// Fixed porosity patterns per porosity in the quenched average of `g(Φ)`.
    pub quenched_patterns: usize,
    /// Runs per pattern and target there (noise redrawn).
    pub quenched_runs: usize,
    /// Lifetimes per case and dynamics in the bundle's Markov-chain anchor.
    pub bundle_runs: usize,
    /// Bundle sizes of Daniels' anchor.
    pub daniels_fibres: Vec<usize>,
    /// Lattice sides of the Keller–Dykhne anchor (stiffness disorder).
    pub dual_sides: Vec<usize>,
    /// Samples per side and law there.
    pub dual_runs: usize,
    /// Fixed threshold-disorder patterns per spread in `disorder-vs-porosity`.
    pub disorder_patterns: usize,
    /// Runs per pattern and target there (noise redrawn).
    pub disorder_runs: usize,
    /// Side of the 3D cubic lattice's elastic and percolation anchors.
    pub cubic_side: usize,
    /// Redrawn patterns per porosity there.
    pub cubic_runs: usize,
    /// Sides of the 3D single-missing-spring anchor.
    pub cubic_defect_sides: Vec<usize>,
    /// Side of the 3D lifetime law's lattices.
    pub cubic_law_side: usize,
    /// Fixed patterns per porosity there.
    pub cubic_patterns: usize,
    /// Runs per pattern and target there.
    pub cubic_law_runs: usize,
    /// Lattice side of the approach to failure.
    pub failure_side: usize,
    /// Traced thermal runs per group there.
    pub failure_runs: usize,
}

impl Profile {
    /// Small lattices and ensembles: minutes on two cores, for CI.
    pub fn quick() -> Self {
        Self {
            name: "quick",
            elastic_side: 40,
            elastic_runs: 40,
            lifetime_side: 32,
            plastic_runs: 16,
            lifetime_runs: 64,
            lifetime_stderr: None,
            targets: vec![0.5, 1.25, 2.0, 2.75],
            distribution_runs: 160,
            precursor_runs: 10,
            defect_sides: vec![8, 16, 32, 64],
            dynamics_runs: 200,
            quenched_patterns: 6,
            quenched_runs: 32,
            bundle_runs: 1000,
            daniels_fibres: vec![1_000, 10_000, 100_000],
            dual_sides: vec![16, 32, 64],
            dual_runs: 16,
            disorder_patterns: 4,
            disorder_runs: 24,
            cubic_side: 10,
            cubic_runs: 8,
            cubic_defect_sides: vec![4, 8, 12],
            cubic_law_side: 8,
            cubic_patterns: 4,
            cubic_law_runs: 16,
            failure_side: 64,
            failure_runs: 48,
        }
    }

    /// The paper's sizes and statistics.
    pub fn full() -> Self {
        Self {
            name: "full",
            elastic_side: 100,
            elastic_runs: 100,
            lifetime_side: 50,
            plastic_runs: 40,
            lifetime_runs: 160,
            // Under the 5% the full profile promises, with room for the scatter of the CV estimate.
            lifetime_stderr: Some(0.04),
            targets: vec![0.5, 1.0, 1.5, 2.0, 2.5, 3.0],
            distribution_runs: 400,
            precursor_runs: 20,
            defect_sides: vec![8, 16, 32, 64, 128],
            dynamics_runs: 500,
            quenched_patterns: 16,
            quenched_runs: 60,
            bundle_runs: 4000,
            daniels_fibres: vec![1_000, 10_000, 100_000, 1_000_000],
            dual_sides: vec![16, 32, 64, 128, 256],
            dual_runs: 32,
            // Disordered lifetimes cost about 4× a porous one (more thermal breaks):
            // 8 patterns × 30 runs keep the check near two minutes.
            disorder_patterns: 8,
            disorder_runs: 30,
            cubic_side: 16,
            cubic_runs: 16,
            cubic_defect_sides: vec![4, 8, 12, 16, 24],
            cubic_law_side: 12,
            cubic_patterns: 8,
            cubic_law_runs: 30,
            failure_side: 128,
            failure_runs: 160,
        }
    }
}
