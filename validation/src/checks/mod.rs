//! The checks, one module per claim of the paper, and what they share.
//!
//! Modules only import downwards: `paper` (the paper's numbers) → `laws` (the shared
//! fits) → `baseline`, `lifetimes` (the lifetime runs of Figs. 2–4 and their machinery)
//! → `patterns` (slopes of many fixed patterns) → `context` (the [`context::Check`]
//! trait and the [`context::Context`] that holds the shared measurements) → the check
//! modules → `registry` (the checks in report order). A measurement two checks need is
//! made once through the context, never by one check calling another.

pub mod anchors;
pub mod arrhenius;
pub mod baseline;
pub mod bundle;
pub mod context;
pub mod cracks;
pub mod cubic;
pub mod cubic_law;
pub mod disorder;
pub mod distribution;
pub mod elastic;
pub mod failure;
pub mod homogenisation;
pub mod laws;
pub mod lifetimes;
pub mod paper;
pub mod patterns;
pub mod plastic;
pub mod precursors;
pub mod quenched;
pub mod registry;
