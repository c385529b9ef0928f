//! Post-processing of simulated and measured data: fits of the lifetime laws (eq. 1/3
//! of the paper against Pomeau's eq. 2) as constrained least squares, the plastic-limit
//! upper bound on `F_c` as a max-flow linear program (both solved with clarabel), and
//! the figures they are drawn in.

pub mod creep_figure;
pub mod data;
pub mod figure;
pub mod lifetime;
pub mod lsq;
pub mod plastic;
pub mod synthetic;
