//! Post-processing of simulated and measured data: the project's statistics
//! ([`stats`]: summaries, moments, KS tests, rank correlation) and least squares
//! ([`lsq`]: weighted and constrained), fits of the lifetime laws (eq. 1/3 of the
//! paper against Pomeau's eq. 2), the plastic-limit upper bound on `F_c` as a max-flow
//! linear program (clarabel), and the figures they are drawn in.

pub mod creep_figure;
pub mod data;
pub mod figure;
pub mod files;
pub mod lifetime;
pub mod lsq;
pub mod numbers;
pub mod plastic;
pub mod stats;
pub mod synthetic;
