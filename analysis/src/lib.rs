//! Post-processing of simulated and measured data: the project's statistics
//! ([`stats`]: summaries, moments, KS tests, rank correlation) and least squares
//! ([`lsq`]: weighted and constrained), fits of the lifetime laws (eq. 1/3 of the
//! paper against Pomeau's eq. 2), the plastic-limit upper bound on `F_c` as a max-flow
//! linear program (clarabel), and the figures they are drawn in.
//!
//! A summary of some values and a weighted straight-line fit `y ≈ a + b x`:
//!
//! ```
//! use thermofrac_analysis::{lsq, stats::Summary};
//!
//! let summary = Summary::of(&[1.0, 2.0, 3.0]);
//! assert_eq!((summary.mean, summary.std, summary.n), (2.0, 1.0, 3));
//!
//! let x = [0.0, 1.0, 2.0, 3.0];
//! let y: Vec<f64> = x.iter().map(|x| 1.0 + 2.0 * x).collect();
//! let design: Vec<Vec<f64>> = x.iter().map(|&x| vec![1.0, x]).collect();
//! let fit = lsq::weighted_least_squares(&design, &y, &[0.1; 4]).expect("a full-rank design");
//! assert!((fit.params[0] - 1.0).abs() < 1e-12 && (fit.params[1] - 2.0).abs() < 1e-12);
//! ```

pub mod creep_figure;
pub mod data;
pub mod failure;
pub mod figure;
pub mod files;
pub mod film;
pub mod lifetime;
pub mod lsq;
pub mod numbers;
pub mod pictures;
pub mod plastic;
pub mod stats;
pub mod synthetic;
