//! Runs a sweep plan from Rust and prints its per-point summary:
//!
//! ```sh
//! cargo run --release -p thermofrac-sweep --example run_plan -- plans/demo.toml
//! ```
//!
//! The store goes beside the plan (`plans/demo.sqlite`); a second run resumes it.

use std::path::PathBuf;
use thermofrac_sweep::export::{ExportFormat, export};
use thermofrac_sweep::{Plan, ProgressLine, RunOptions, Store};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("plans/demo.toml"), PathBuf::from);
    let plan = Plan::read(&path)?;
    let db = path.with_extension("sqlite");
    let progress = ProgressLine::default();
    let options = RunOptions {
        progress: &progress,
        ..RunOptions::default()
    };
    let outcome = thermofrac_sweep::run(&plan, &db, &options)?;
    eprintln!(
        "{}: {} samples stored by this run, {} already there",
        db.display(),
        outcome.written,
        outcome.already
    );
    print!("{}", export(&Store::open(&db)?, ExportFormat::Csv, true)?);
    Ok(())
}
