//! Campaigns of thermofrac samples, as a library: the one-sample runner
//! ([`sample`]), the parallel runner ([`runner`]), batches of one scenario's samples
//! ([`batch`], what the command line's simulation commands run), the memory estimate
//! every entry point asks before it allocates ([`memory`]), the output schema ([`schema`]) and
//! writers ([`output`]), and sweeps — TOML [`plan`]s run ([`execute`]) into an SQLite
//! [`store`] that survives interruption, exported ([`export`]), merged ([`merge`]), split into [`shard`]s and
//! Slurm job arrays ([`slurm`]). The `thermofrac` command line is a thin layer over it.
//!
//! Running a plan from Rust:
//!
//! ```
//! use std::path::Path;
//! use thermofrac_sweep::{Plan, RunOptions, Store, export};
//!
//! let plan = Plan::parse(
//!     Path::new("tiny.toml"),
//!     r#"
//!         observable = "strength"
//!         samples = 4
//!         seed = 1
//!         [grid]
//!         size = [8]
//!         porosity = [0.0, 0.1]
//!     "#,
//! )?;
//! let db = std::env::temp_dir().join(format!("thermofrac-doc-{}.sqlite", std::process::id()));
//! let outcome = thermofrac_sweep::run(&plan, &db, &RunOptions::default())?;
//! assert_eq!(outcome.written, 8);
//! let summary = export::export(&Store::open(&db)?, export::ExportFormat::Csv, true)?;
//! assert!(summary.lines().count() == 3, "a header and one row per point");
//! # drop(std::fs::remove_file(&db));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod batch;
pub mod execute;
pub mod export;
pub mod memory;
pub mod merge;
pub mod output;
pub mod plan;
pub mod runner;
pub mod sample;
pub mod schema;
pub mod shard;
pub mod slurm;
pub mod store;
pub mod trace;

pub use execute::{RunOptions, RunOutcome, SweepError, run};
pub use plan::{Plan, PlanError, Point};
pub use runner::{Backends, Interrupted, Progress, ProgressLine, Runner, RunnerError, Silent};
pub use sample::{Observable, RunError, RunListener, SampleRecord, run_sample};
pub use shard::Shard;
pub use store::{Store, StoreError};
